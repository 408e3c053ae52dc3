# The rl-zoo3 DoorKey-5x5 recipe (configs/baseline/doorkey5x5_zoo_ppo.yaml) without VecNormalize (env.normalize:
# false), everything else as the zoo file: tests whether observation/reward normalisation is what makes the recipe
# fail here (ent_coef 0.01 did not help: baseline_doorkey5x5_zoo_ent001.yaml). 3 seeds, 100k steps.
#   python -m sb3_intrinsic.sweep configs/sweeps/baseline_doorkey5x5_zoo_nonorm.yaml --workers 2     # --resume continues
base: ../baseline/doorkey5x5_zoo_ppo.yaml
sweep_dir: runs/sweeps/baseline_doorkey5x5_zoo_nonorm
overrides:
  logging.progress_bar: false
  logging.tensorboard: false
  env.normalize: false
grid:
  train.seed: [0, 1, 2]
