# Which MiniGrid policy and PPO settings the configs use, measured with the bonus that solves DoorKey-8x8 (so that
# success at equal steps separates them; plain PPO reads 0 for both at these budgets): a lifelong count of
# (position, direction, carried object, doors), 3 seeds, 150k steps, 20 evaluation episodes every 25k steps.
#   flat_mlp:         configs/doorkey8x8_count_state.yaml as it is (FlatObsWrapper + MlpPolicy; n_steps 128, batch 64,
#                     10 epochs, lr 2.5e-4, ent 0.01: the "20-line" baseline's settings), coef 0.01
#   flat_mlp_coef028: the same with coef 0.028 = 0.01 * sqrt(8): what a per-env count table (one per env copy, as a
#                     Gymnasium wrapper keeps) pays early on with 8 envs
#   image_extractor:  ImgObsWrapper + MiniGridExtractor, n_steps 128, batch 256, 4 epochs, lr 7e-4 (the project's
#                     earlier MiniGrid settings), coef 0.01
#   python -m sb3_intrinsic.sweep configs/sweeps/baseline_doorkey8x8_count_state.yaml --workers 2   # --resume continues
#   python -m sb3_intrinsic.report runs/sweeps/baseline_doorkey8x8_count_state
base: ../doorkey8x8_count_state.yaml
sweep_dir: runs/sweeps/baseline_doorkey8x8_count_state
overrides:
  logging.progress_bar: false
  logging.tensorboard: false
grid:
  train.seed: [0, 1, 2]
  variant:
    flat_mlp: {}
    flat_mlp_coef028: {bonus.coef: 0.028}
    image_extractor: {env.minigrid_obs: image, algo.kwargs: {n_steps: 128, batch_size: 256, n_epochs: 4, learning_rate: 7.0e-4, gamma: 0.99, gae_lambda: 0.95, ent_coef: 0.01, clip_range: 0.2}}
