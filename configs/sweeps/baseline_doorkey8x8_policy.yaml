# Which policy and PPO settings the MiniGrid configs use, by measurement: plain PPO (no bonus) on DoorKey-8x8,
# 3 seeds, 500k steps, evaluation without a bonus every 50k steps on 20 episodes (stochastic policy).
#   image_extractor: ImgObsWrapper + MiniGridExtractor (CnnPolicy), n_steps 128, batch 256, 4 epochs, lr 7e-4,
#                    ent 0.01: the project's configs before the baseline work (issue 11)
#   flat_mlp:        FlatObsWrapper + MlpPolicy, n_steps 128, batch 64, 10 epochs, lr 2.5e-4, ent 0.01: rl-zoo3's
#                    MiniGrid settings with the entropy bonus of the "20-line" state-count baseline
#   python -m sb3_intrinsic.sweep configs/sweeps/baseline_doorkey8x8_policy.yaml --workers 2   # --resume continues
#   python -m sb3_intrinsic.report runs/sweeps/baseline_doorkey8x8_policy
base: ../doorkey8x8_none.yaml
sweep_dir: runs/sweeps/baseline_doorkey8x8_policy
overrides:
  train.total_timesteps: 500000
  train.eval_freq: 50000
  train.n_eval_episodes: 20
  train.checkpoint_freq: 100000
  logging.progress_bar: false
  logging.tensorboard: false
grid:
  train.seed: [0, 1, 2]
  policy:
    image_extractor: {env.minigrid_obs: image, algo.policy: auto, algo.kwargs: {n_steps: 128, batch_size: 256, n_epochs: 4, learning_rate: 7.0e-4, gamma: 0.99, gae_lambda: 0.95, ent_coef: 0.01, clip_range: 0.2}}
    flat_mlp: {env.minigrid_obs: flat, algo.policy: MlpPolicy, algo.kwargs: {n_steps: 128, batch_size: 64, n_epochs: 10, learning_rate: 2.5e-4, gamma: 0.99, gae_lambda: 0.95, ent_coef: 0.01, clip_range: 0.2}}
