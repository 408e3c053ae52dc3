# The ladder's first rung (issue 12): MiniGrid-DoorKey-8x8, 500k steps, 5 seeds, evaluation without the bonus every
# 50k steps on 20 episodes (stochastic policy, as rl-zoo3 evaluates MiniGrid). The base is the baseline policy and
# PPO settings (FlatObsWrapper + MlpPolicy, zoo PPO with ent 0.01); variants: plain PPO and the tuned state count.
#   python -m sb3_intrinsic.sweep configs/ladder/sweeps/DoorKey-8x8.yaml --workers 2     # --resume continues
#   python -m sb3_intrinsic.report runs/ladder/DoorKey-8x8
base: ../../doorkey8x8_count_state.yaml
sweep_dir: runs/ladder/DoorKey-8x8
overrides:
  train.total_timesteps: 500000
  train.eval_freq: 50000
  train.n_eval_episodes: 20
  train.checkpoint_freq: 100000
  logging.progress_bar: false
  logging.tensorboard: false
grid:
  variant:
    none: {bonus.name: none}
  train.seed: [0, 1, 2, 3, 4]
