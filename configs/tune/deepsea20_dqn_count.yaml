# Tune the count bonus for DQN on deep sea 20 (the study behind the `count` preset `deepsea_dqn`, issue 12's "presets
# cover DQN as well as PPO"): the coefficient and whether the bonus is divided by the running std of its return.
# DQN as benchmarks/deep_sea.py's rows (one env, n-step 5 returns, train_freq 1, epsilon 1 -> 0.01 over the first 50
# episodes), where plain DQN never solves N = 20 and a hand-set coef 0.3 did at a median of 538 episodes. Each trial
# trains seeds 0 and 1 for 30,000 steps (1,500 episodes); evaluation every 3,000 steps on 10 greedy episodes (the
# env and the greedy policy are deterministic, so each evaluation reads 0 or 1); the objective is the mean over the
# seeds of the area under the success-rate curve. 12 trials (4 random, then TPE), the median pruner from the fourth
# evaluation on.
#   python -m sb3_intrinsic.tune configs/tune/deepsea20_dqn_count.yaml
env:
  id: sb3_intrinsic/DeepSea-v0
  n_envs: 1
  vec_env_class: dummy
  env_kwargs: {size: 20, observation: index}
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
    exploration_fraction: 0.0333333   # 50 episodes of 20 steps out of 30,000
    n_steps: 5
  policy_kwargs: {net_arch: [64, 64]}
bonus:
  name: count                # beta / sqrt(N(s')), exact counts of the observation, over the whole of training
  coef: 0.3
  normalize_rewards: none
  clip_rewards: false
  kwargs: {beta: 1.0, episodic: false}
train:
  total_timesteps: 30000
  seed: 0
  eval_freq: 3000
  n_eval_episodes: 10
  eval_deterministic: true
  checkpoint_freq: 0
logging:
  run_dir: runs
  tensorboard: false
  progress_bar: false
tune:
  space:
    bonus.coef: {low: 1.0e-2, high: 3.0, log: true}
    bonus.normalize_rewards: [none, return]
  trials: 12
  seeds: [0, 1]
  objective: auc
  direction: maximize
  pruner: median
  n_startup_trials: 4
  n_warmup_evals: 3          # never before its fourth evaluation (12k steps)
  sampler_seed: 0
  study_dir: runs/tune/deepsea20_dqn_count
