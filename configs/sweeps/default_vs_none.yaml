# The former default (DoorKey-6x6, configs/doorkey6x6_count.yaml) against plain PPO: same config, seeds and budget.
# About 8 runs x 50 s; the README's "It learns" curves come from it.
#   python -m sb3_intrinsic.sweep configs/sweeps/default_vs_none.yaml --workers 2
#   python -m sb3_intrinsic.report runs/sweeps/default_vs_none
base: ../doorkey6x6_count.yaml
sweep_dir: runs/sweeps/default_vs_none
overrides:
  train.eval_freq: 10000
  train.checkpoint_freq: 0
  logging.tensorboard: false
grid:
  bonus.name: [none, count]
  train.seed: [0, 1, 2, 3]
