# Why NGU is slow on MultiRoom-N6 (issue 12): a diagnostic, not the ladder's protocol (5 seeds of every variant on
# one policy, configs/ladder/sweeps/MultiRoom-N6.yaml). The ladder's NGU cell (configs/ladder/MultiRoom-N6_ngu.yaml:
# FlatObsWrapper + MlpPolicy, PPO with batch 64, 10 epochs, lr 2.5e-4) read 0.35 and 0.05 at 1M on seeds 0 and 1,
# where issue 12 reports 0.90 at 600k for seed 0 of configs/doorkey8x8_ngu.yaml as shipped then (commit da1bc6f): the
# same bonus on the image observation (ImgObsWrapper + MiniGridExtractor CNN) with PPO batch 256, 4 epochs, lr 7e-4.
# One variant, that policy and PPO, on the ladder's seeds 0 and 1 and budget (2M), evaluation as the ladder's.
#   python -m sb3_intrinsic.sweep configs/sweeps/multiroom_n6_ngu_policy.yaml --workers 2   # --resume continues
#   python -m sb3_intrinsic.report runs/sweeps/multiroom_n6_ngu_policy --threshold 0.95
base: ../ladder/MultiRoom-N6_ngu.yaml
sweep_dir: runs/sweeps/multiroom_n6_ngu_policy
overrides:
  logging.tensorboard: false
  logging.progress_bar: false
grid:
  variant:
    image: {env.minigrid_obs: image, algo.kwargs.batch_size: 256, algo.kwargs.n_epochs: 4, algo.kwargs.learning_rate: 7.0e-4}
  train.seed: [0, 1]
