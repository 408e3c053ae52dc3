# The ladder's DoorKey-16x16 rung (issue 12): plain PPO with gamma 0.999, the baseline of
# configs/ladder/DoorKey-16x16_count_gamma999.yaml. As configs/ladder/DoorKey-16x16_none.yaml (no bonus, no state-key
# wrapper, 2M steps) but for the discount.
#   python -m sb3_intrinsic.train --config configs/ladder/DoorKey-16x16_none_gamma999.yaml --set train.seed=1
env:
  id: MiniGrid-DoorKey-16x16-v0
  n_envs: 8
  vec_env_class: dummy
  minigrid_obs: flat         # FlatObsWrapper + MlpPolicy
  wrappers: []
algo:
  name: PPO
  policy: auto               # MlpPolicy for flat observations
  kwargs:
    n_steps: 128
    batch_size: 64
    n_epochs: 10
    learning_rate: 2.5e-4
    gamma: 0.999               # the one change from configs/ladder/DoorKey-16x16_none.yaml
    gae_lambda: 0.95
    ent_coef: 0.01
    clip_range: 0.2
bonus:
  name: none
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
