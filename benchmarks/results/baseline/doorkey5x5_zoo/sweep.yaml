# rl-zoo3's PPO on DoorKey-5x5 (its published reward is about 0.96 at 100k steps), 5 seeds.
#   python -m sb3_intrinsic.sweep configs/sweeps/baseline_doorkey5x5_zoo.yaml --workers 2     # --resume continues
#   python -m sb3_intrinsic.report runs/sweeps/baseline_doorkey5x5_zoo
base: ../baseline/doorkey5x5_zoo_ppo.yaml
sweep_dir: runs/sweeps/baseline_doorkey5x5_zoo
overrides:
  logging.progress_bar: false
  logging.tensorboard: false
grid:
  train.seed: [0, 1, 2, 3, 4]
