# Tune the state count on MiniGrid-MultiRoom-N4-S5-v1, the ladder's second rung, where the count preset `minigrid`
# (tuned on DoorKey-8x8 alone) reached IQM 0.87 at 200k and missed the rung's 0.95 (1.00 on two seeds, 0.15 on one;
# benchmarks/results/ladder/MultiRoom-N4-S5): the same space as configs/tune/doorkey8x8_count_state.yaml (the
# coefficient, lifelong vs episodic counts, the return normaliser) on the ladder's env, policy and PPO
# (configs/ladder/MultiRoom-N4-S5.yaml: FlatObsWrapper + MlpPolicy, zoo PPO with ent 0.01, the state key of
# (position, direction, carried object, doors)). The 20-line wrapper of issue 12 counted episodically here (0.92 at
# 200k, one seed). Each trial trains seed 0 for 300k steps (evaluation without the bonus every 25k steps on 20
# episodes, the policy sampling its actions); the objective is the area under the success-rate curve. 10 trials
# (4 random, then TPE), the median pruner from the third evaluation on.
#   python -m sb3_intrinsic.tune configs/tune/multiroom_n4s5_count_state.yaml &   # run twice: two workers, one study
#   python -m sb3_intrinsic.tune configs/tune/multiroom_n4s5_count_state.yaml
env:
  id: MiniGrid-MultiRoom-N4-S5-v1
  n_envs: 8
  vec_env_class: dummy
  minigrid_obs: flat         # FlatObsWrapper + MlpPolicy
  wrappers:
    - sb3_intrinsic.wrappers.MiniGridStateKey: {fields: [position, direction, carrying, doors]}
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
  name: count
  coef: 0.01
  normalize_rewards: none
  clip_rewards: false
  kwargs:
    beta: 1.0
    episodic: false
    key: state
train:
  total_timesteps: 300000
  seed: 0
  eval_freq: 25000
  n_eval_episodes: 20
  checkpoint_freq: 0         # an interrupted trial is run again from its start
logging:
  run_dir: runs
  tensorboard: false
  progress_bar: false
tune:
  space:
    bonus.coef: {low: 1.0e-3, high: 1.0e-1, log: true}
    bonus.kwargs.episodic: [false, true]
    bonus.normalize_rewards: [none, return]
  trials: 10
  seeds: [0]
  objective: auc
  direction: maximize
  pruner: median
  n_startup_trials: 4
  n_warmup_evals: 2          # never before its third evaluation (75k steps)
  sampler_seed: 0
  study_dir: runs/tune/multiroom_n4s5_count_state
