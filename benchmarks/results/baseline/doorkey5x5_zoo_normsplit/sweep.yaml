# Which half of VecNormalize breaks the rl-zoo3 DoorKey-5x5 recipe here (without it the recipe solves the task:
# baseline_doorkey5x5_zoo_nonorm.yaml): observations only, and rewards only. Seed 0 of each, 100k steps.
#   python -m sb3_intrinsic.sweep configs/sweeps/baseline_doorkey5x5_zoo_normsplit.yaml --workers 2     # --resume continues
base: ../baseline/doorkey5x5_zoo_ppo.yaml
sweep_dir: runs/sweeps/baseline_doorkey5x5_zoo_normsplit
overrides:
  logging.progress_bar: false
  logging.tensorboard: false
grid:
  variant:
    obs_only: {env.normalize_kwargs: {norm_obs: true, norm_reward: false}}
    reward_only: {env.normalize_kwargs: {norm_obs: false, norm_reward: true}}
  train.seed: [0]
