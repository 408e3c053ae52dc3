# Tune ICM (the lifelong learned bonus, no state key: the forward model's prediction error in the features its inverse
# model learns, nothing reset between episodes) on MiniGrid-MultiRoom-N4-S5-v1: its coefficient, whether the bonus is
# divided by the running std of its return, and the learning rate of its networks. The study behind an `icm` preset
# `minigrid`. Env, policy and PPO as the ladder (configs/ladder/MultiRoom-N4-S5.yaml: FlatObsWrapper + MlpPolicy, zoo
# PPO with ent 0.01); the starting point is configs/ladder/MultiRoom-N4-S5_icm.yaml's settings (coef 0.01, the
# normaliser on, lr 1e-3, beta 0.2: IQM 0.03 at 200k, 0.95 from 300k over five seeds). The coefficient's range reaches
# higher than the NGU study's (up to 0.3): that study's best lay near its top (0.0955 of 1e-3..1e-1).
# Each trial trains seed 0 for 300k steps (evaluation without the bonus every 25k steps on 20 episodes, the policy
# sampling its actions); the objective is the area under the success-rate curve. 10 trials (4 random, then TPE), the
# median pruner from the sixth evaluation on (150k).
#   python -m sb3_intrinsic.tune configs/tune/multiroom_n4s5_icm.yaml &   # run twice: two workers, one study
#   python -m sb3_intrinsic.tune configs/tune/multiroom_n4s5_icm.yaml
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
  name: icm
  coef: 0.01
  normalize_rewards: return
  clip_rewards: false
  kwargs:
    lr: 1.0e-3
    beta: 0.2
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
    bonus.coef: {low: 1.0e-3, high: 3.0e-1, log: true}
    bonus.normalize_rewards: [none, return]
    bonus.kwargs.lr: {low: 1.0e-4, high: 3.0e-3, log: true}
  trials: 10
  seeds: [0]
  objective: auc
  direction: maximize
  pruner: median
  n_startup_trials: 4
  n_warmup_evals: 5          # never before its sixth evaluation (150k): at the reference settings four of five seeds were still at 0.00 there
  sampler_seed: 0
  study_dir: runs/tune/multiroom_n4s5_icm
