env:
  id: MiniGrid-KeyCorridorS3R3-v0
  n_envs: 8
  vec_env_class: dummy
  env_kwargs: {}
  wrappers: []
  minigrid_obs: image
  normalize: false
  normalize_kwargs: {}
algo:
  name: PPO
  policy: auto
  kwargs:
    n_steps: 128
    batch_size: 256
    n_epochs: 10
    learning_rate: 0.00025
    gamma: 0.99
    gae_lambda: 0.95
    ent_coef: 0.01
    clip_range: 0.2
  policy_kwargs: {}
  fused_adam: true
bonus:
  name: none
  preset: null
  coef: null
  schedule: constant
  final_coef: 0.0
  normalize_rewards: null
  clip_rewards: null
  gamma_int: 0.99
  min_update_size: 256
  recompute_replay: false
  kwargs: {}
train:
  total_timesteps: 1000000
  seed: 4
  eval_freq: 50000
  n_eval_episodes: 20
  eval_deterministic: false
  success_return: 0.0
  checkpoint_freq: 100000
  device: cpu
  torch_threads: 1
logging:
  run_dir: runs/ladder/KeyCorridorS3R3
  run_name: variant-none_image_epochs10_lr25__seed-4
  tensorboard: false
  progress_bar: false
  verbose: 0
  visitation_heatmap: false
  visitation_freq: 10000
