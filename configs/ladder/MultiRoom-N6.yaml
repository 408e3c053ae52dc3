# The ladder's MultiRoom-N6 rung (issue 12), one cell of its table: PPO with the count's tuned preset on MiniGrid's
# state, 2M steps. PPO and env as configs/doorkey8x8_count_state.yaml (the "20-line" baseline's settings:
# FlatObsWrapper + MlpPolicy, 8 envs, n_steps 128, batch 64, 10 epochs, lr 2.5e-4, ent 0.01), env.id changed.
# Target (issue 12, 5 seeds): >= 0.95 by 1M.
#   python -m sb3_intrinsic.train --config configs/ladder/MultiRoom-N6.yaml --set train.seed=1
# Its plain-PPO twin: configs/ladder/MultiRoom-N6_none.yaml; the rung's sweep (5 seeds of both):
# configs/ladder/sweeps/MultiRoom-N6.yaml.
# The bonus is the count's tuned preset `minigrid` (benchmarks/results/tune/doorkey8x8_count_state: 0.0125 /
# sqrt(N(state)), lifelong, no normalisation, no clipping; tuned on DoorKey-8x8 seed 0, 200k), counting the key of
# the wrapper below; a key written here would win over the preset's.
# The rung's best config so far (its figures beside the others': benchmarks/results/ladder/table.md):
# configs/ladder/MultiRoom-N6_ngu_image.yaml; NGU's preset on the same policy reaches IQM 0.95 at the same step
# (configs/ladder/MultiRoom-N6_ngu_minigrid_image.yaml).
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
  preset: minigrid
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
