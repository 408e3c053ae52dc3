# The rl-zoo3 DoorKey-5x5 recipe (configs/baseline/doorkey5x5_zoo_ppo.yaml) with one change, ent_coef 0.0 -> 0.01:
# tests the explanation that the zoo recipe fails here because the policy's entropy collapses before the
# key-door-goal sequence is reinforced (benchmarks/results/baseline/doorkey5x5_zoo/README.md). 5 seeds, 100k steps.
#   python -m sb3_intrinsic.sweep configs/sweeps/baseline_doorkey5x5_zoo_ent001.yaml --workers 2     # --resume continues
#   python -m sb3_intrinsic.report runs/sweeps/baseline_doorkey5x5_zoo_ent001
base: ../baseline/doorkey5x5_zoo_ppo.yaml
sweep_dir: runs/sweeps/baseline_doorkey5x5_zoo_ent001
overrides:
  logging.progress_bar: false
  logging.tensorboard: false
  algo.kwargs.ent_coef: 0.01
grid:
  train.seed: [0, 1, 2, 3, 4]
