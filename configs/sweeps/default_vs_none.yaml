# The built-in default against plain PPO: same config, seeds and budget, with and without the count bonus.
# About 8 runs x 50 s; the README's "It learns" curves come from it.
#   python -m sb3_intrinsic.sweep configs/sweeps/default_vs_none.yaml --workers 2
#   python -m sb3_intrinsic.report runs/sweeps/default_vs_none
base: ../default.yaml
sweep_dir: runs/sweeps/default_vs_none
overrides:
  train.eval_freq: 10000
  train.checkpoint_freq: 0
  logging.tensorboard: false
grid:
  bonus.name: [none, count]
  train.seed: [0, 1, 2, 3]
