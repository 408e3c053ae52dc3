# The ladder's MultiRoom-N6 rung (issue 12): the state count with the preset tuned on MultiRoom-N4-S5, `multiroom`
# (benchmarks/results/tune/multiroom_n4s5_count_state: 0.0040 / sqrt(N(state)), lifelong, no normalisation, no
# clipping; tuned on N4-S5 seed 0 at 300k), validated here on a task it was not tuned on, against
# configs/ladder/MultiRoom-N6.yaml's `minigrid` (tuned on DoorKey-8x8). Everything else as that file: env, key
# wrapper, PPO, 2M steps, evaluation every 50k on 20 episodes.
# Target (issue 12, 5 seeds): >= 0.95 by 1M.
#   python -m sb3_intrinsic.train --config configs/ladder/MultiRoom-N6_count_multiroom.yaml --set train.seed=1
env:
  id: MiniGrid-MultiRoom-N6-v0
  n_envs: 8
  vec_env_class: dummy
  minigrid_obs: flat         # FlatObsWrapper + MlpPolicy
  wrappers:                  # the key counted: (position, direction, carried object, door states)
    - sb3_intrinsic.wrappers.MiniGridStateKey: {fields: [position, direction, carrying, doors]}
algo:
  name: PPO
  policy: auto               # MlpPolicy for flat observations
  kwargs:
    n_steps: 128
    batch_size: 64
    n_epochs: 10
    learning_rate: 2.5e-4
    gamma: 0.99
    gae_lambda: 0.95
    ent_coef: 0.01
    clip_range: 0.2
bonus:
  name: count
  preset: multiroom
train:
  total_timesteps: 2000000
  seed: 0
  eval_freq: 50000           # evaluation without the bonus every 50k steps
  n_eval_episodes: 20
  eval_deterministic: false  # the policy samples its actions (a greedy MiniGrid policy often loops forever)
  checkpoint_freq: 250000
logging:
  run_dir: runs
  tensorboard: false
  progress_bar: false
