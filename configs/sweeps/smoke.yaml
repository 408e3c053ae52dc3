# Smoke sweep: seconds, used by the tests. 2 bonuses x 2 seeds on a tiny MiniGrid task, a few hundred steps each.
#   python -m sb3_intrinsic.sweep configs/sweeps/smoke.yaml --sweep-dir /tmp/smoke
#   python -m sb3_intrinsic.report /tmp/smoke
base: ../default.yaml
sweep_dir: runs/sweeps/smoke
overrides:
  env.id: MiniGrid-Empty-5x5-v0
  env.n_envs: 2
  env.env_kwargs: {max_steps: 40}
  algo.kwargs: {n_steps: 64, batch_size: 64, n_epochs: 1}
  train.total_timesteps: 384
  train.eval_freq: 128
  train.n_eval_episodes: 2
  train.checkpoint_freq: 256
  logging.tensorboard: false
grid:
  bonus.name: [none, count]
  train.seed: [0, 1]
