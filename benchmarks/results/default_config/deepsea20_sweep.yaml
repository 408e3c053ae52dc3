base: default
sweep_dir: runs/sweeps/deepsea20
overrides:
  env.id: sb3_intrinsic/DeepSea-v0
  env.env_kwargs: {size: 20, observation: one_hot, render_mode: null}
  algo.kwargs: {n_steps: 128, batch_size: 256, n_epochs: 4, learning_rate: 2.5e-4, gamma: 0.99, gae_lambda: 0.95, ent_coef: 0.01}
  bonus.coef: 0.5
  bonus.normalize_rewards: true
  train.total_timesteps: 50000
  train.eval_freq: 10000
  train.checkpoint_freq: 0
  logging.tensorboard: false
grid:
  bonus.name: [none, count]
  train.seed: [0, 1, 2, 3]
