# DQN with the count preset `deepsea_dqn` on deep sea 24, a size it was not tuned on (issue 12: presets are
# validated on tasks they were not tuned on). The study behind the preset (configs/tune/deepsea20_dqn_count.yaml)
# trained on deep sea 20, seeds 0 and 1; here DQN and the protocol are the study's, scaled to N = 24: 1,500 episodes
# of 24 steps (36,000 steps), epsilon 1 -> 0.01 over the first 50 episodes, evaluation every 3,600 steps on 10
# greedy episodes (env and greedy policy are deterministic: each evaluation reads 0 or 1).
#   python -m sb3_intrinsic.train --config configs/deepsea24_dqn_count.yaml --set train.seed=1
# Its plain-DQN twin and five seeds of both: configs/sweeps/deepsea24_dqn_count_vs_none.yaml.
env:
  id: sb3_intrinsic/DeepSea-v0
  n_envs: 1
  vec_env_class: dummy
  env_kwargs: {size: 24, observation: index}
  wrappers: []
algo:
  name: DQN
  policy: auto
  kwargs:
    learning_rate: 1.0e-3
    buffer_size: 200000
    learning_starts: 1000
    batch_size: 64
    gamma: 0.99
    train_freq: 1
    target_update_interval: 200
    exploration_initial_eps: 1.0
    exploration_final_eps: 0.01
    exploration_fraction: 0.0333333   # 50 episodes of 24 steps out of 36,000
    n_steps: 5
  policy_kwargs: {net_arch: [64, 64]}
bonus:
  name: count                # beta / sqrt(N(s')), exact counts of the observation, over the whole of training
  preset: deepsea_dqn        # coef 0.121, rewards divided by the running std of their return
train:
  total_timesteps: 36000
  seed: 0
  eval_freq: 3600
  n_eval_episodes: 10
  eval_deterministic: true
  checkpoint_freq: 0
logging:
  run_dir: runs
  tensorboard: false
  progress_bar: false
