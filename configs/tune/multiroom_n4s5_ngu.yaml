# Tune NGU (the learned episodic bonus, no state key) on MiniGrid-MultiRoom-N4-S5-v1: its coefficient, whether the
# bonus is divided by the running std of its return, and the learning rate of its embedding and RND networks. The
# study behind an `ngu` preset `minigrid`. Env, policy and PPO as the ladder (configs/ladder/MultiRoom-N4-S5.yaml:
# FlatObsWrapper + MlpPolicy, zoo PPO with ent 0.01); the starting point is configs/doorkey8x8_ngu.yaml's settings.
# Each trial trains seed 0 for 300k steps (evaluation without the bonus every 25k steps on 20 episodes, the policy
# sampling its actions); the objective is the area under the success-rate curve. 8 trials (4 random, then TPE), the
# median pruner from the sixth evaluation on (150k).
#   python -m sb3_intrinsic.tune configs/tune/multiroom_n4s5_ngu.yaml &   # run twice: two workers, one study
#   python -m sb3_intrinsic.tune configs/tune/multiroom_n4s5_ngu.yaml
env:
  id: MiniGrid-MultiRoom-N4-S5-v1
  n_envs: 8
  vec_env_class: dummy
  minigrid_obs: flat
algo:
  name: PPO
  policy: auto
  kwargs:
    n_steps: 128
    batch_size: 64
    n_epochs: 10
    learning_rate: 2.5e-4
    gamma: 0.99
    gae_lambda: 0.95
    ent_coef: 0.01
    clip_range: 0.2
bonus:
  name: ngu
  coef: 0.01
  normalize_rewards: return
  kwargs:
    lr: 1.0e-3
train:
  total_timesteps: 300000
  seed: 0
  eval_freq: 25000
  n_eval_episodes: 20
  eval_deterministic: false
  checkpoint_freq: 0         # an interrupted trial is run again from its start
logging:
  run_dir: runs
  tensorboard: false
  progress_bar: false
tune:
  space:
    bonus.coef: {low: 1.0e-3, high: 1.0e-1, log: true}
    bonus.normalize_rewards: [none, return]
    bonus.kwargs.lr: {low: 1.0e-4, high: 3.0e-3, log: true}
  trials: 8
  seeds: [0]
  objective: auc
  direction: maximize
  pruner: median
  n_startup_trials: 4
  n_warmup_evals: 5          # never before its sixth evaluation (150k): at 75k most count settings were still at 0.00 here (benchmarks/results/tune/multiroom_n4s5_count_state)
  sampler_seed: 0
  study_dir: runs/tune/multiroom_n4s5_ngu
