# RE3 (Seo et al. 2021): k-nearest-neighbour state entropy in a fixed random encoder's space.
# Run:  python -m sb3_intrinsic.train --config configs/doorkey8x8_re3.yaml
# PPO on MiniGrid-DoorKey-8x8 (pick up the key, open the door, reach the goal; reward only at the goal).
# Hyperparameters of the bonus are reasonable starting points, not tuned results.
env:
  id: MiniGrid-DoorKey-8x8-v0
  n_envs: 8
  vec_env_class: dummy
  minigrid_obs: flat         # FlatObsWrapper + MlpPolicy: the baseline policy (benchmarks/results/baseline/)
algo:
  name: PPO
  policy: auto
  kwargs:
    n_steps: 128             # rl-zoo3's MiniGrid PPO, with ent 0.01 (its file: 0.0)
    batch_size: 64
    n_epochs: 10
    learning_rate: 2.5e-4
    gamma: 0.99
    gae_lambda: 0.95
    ent_coef: 0.01
    clip_range: 0.2
bonus:
  name: re3
  coef: 0.01
  normalize_rewards: true
train:
  total_timesteps: 500000
  seed: 0
  eval_freq: 25000
  n_eval_episodes: 20
  checkpoint_freq: 100000
logging:
  run_dir: runs
  tensorboard: true
  progress_bar: true
