# Tune the state count (configs/doorkey8x8_count_state.yaml: the baseline policy and PPO settings, FlatObsWrapper +
# MlpPolicy, zoo PPO with ent 0.01) on MiniGrid-DoorKey-8x8: its coefficient, lifelong vs episodic counts, and
# whether the bonus is divided by the running std of its return. The study behind the `count` preset `minigrid`.
# Each trial trains seed 0 for 200k steps (evaluation without the bonus every 25k steps on 20 episodes); the
# objective is the area under the success-rate curve, so a trial that solves the task sooner scores higher even
# where both end at 1.0. 10 trials (4 random, then TPE), the median pruner from the third evaluation on.
#   python -m sb3_intrinsic.tune configs/tune/doorkey8x8_count_state.yaml &   # run twice: two workers, one study
#   python -m sb3_intrinsic.tune configs/tune/doorkey8x8_count_state.yaml
#   python -m sb3_intrinsic.train --config runs/tune/doorkey8x8_count_state/best_config.yaml
env:
  id: MiniGrid-DoorKey-8x8-v0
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
  total_timesteps: 200000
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
  study_dir: runs/tune/doorkey8x8_count_state
