env:
  id: sb3_intrinsic/DeepSea-v0
  n_envs: 1
  vec_env_class: dummy
  env_kwargs:
    size: 24
    observation: index
  wrappers: []
  minigrid_obs: image
  normalize: false
  normalize_kwargs: {}
algo:
  name: DQN
  policy: auto
  kwargs:
    learning_rate: 0.001
    buffer_size: 200000
    learning_starts: 1000
    batch_size: 64
    gamma: 0.99
    train_freq: 1
    target_update_interval: 200
    exploration_initial_eps: 1.0
    exploration_final_eps: 0.01
    exploration_fraction: 0.0333333
    n_steps: 5
  policy_kwargs:
    net_arch:
    - 64
    - 64
  fused_adam: true
bonus:
  name: count
  preset: deepsea_dqn
  coef: 0.12132675491046145
  schedule: constant
  final_coef: 0.0
  normalize_rewards: return
  clip_rewards: false
  gamma_int: 0.99
  min_update_size: 256
  recompute_replay: false
  kwargs:
    beta: 1.0
    episodic: false
train:
  total_timesteps: 36000
  seed: 4
  eval_freq: 3600
  n_eval_episodes: 10
  eval_deterministic: true
  success_return: 0.0
  checkpoint_freq: 0
  device: cpu
  torch_threads: 1
logging:
  run_dir: runs/sweeps/deepsea24_dqn_count_vs_none
  run_name: variant-deepsea_dqn__seed-4
  tensorboard: false
  progress_bar: false
  verbose: 0
  visitation_heatmap: false
  visitation_freq: 10000
