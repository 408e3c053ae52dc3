env:
  id: MiniGrid-KeyCorridorS4R3-v0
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
    n_epochs: 4
    learning_rate: 0.0007
    gamma: 0.99
    gae_lambda: 0.95
    ent_coef: 0.01
    clip_range: 0.2
  policy_kwargs: {}
  fused_adam: true
bonus:
  name: ngu
  preset: keycorridor
  coef: 0.04815573400076286
  schedule: constant
  final_coef: 0.0
  normalize_rewards: return
  clip_rewards: null
  gamma_int: 0.99
  min_update_size: 256
  recompute_replay: false
  kwargs:
    lr: 0.0020272731701527604
train:
  total_timesteps: 3000000
  seed: 4
  eval_freq: 50000
  n_eval_episodes: 20
  eval_deterministic: false
  success_return: 0.0
  checkpoint_freq: 250000
  device: cpu
  torch_threads: 1
logging:
  run_dir: runs/ladder/KeyCorridorS4R3
  run_name: variant-ngu_keycorridor_image__seed-4
  tensorboard: false
  progress_bar: false
  verbose: 0
  visitation_heatmap: false
  visitation_freq: 10000
