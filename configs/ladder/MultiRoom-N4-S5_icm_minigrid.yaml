# The ladder's MultiRoom-N4-S5 rung (issue 12): ICM (the lifelong learned bonus, no state key) with its tuned preset
# `minigrid` (sb3_intrinsic/bonuses/presets.py: coef 0.0063, no normaliser, no clipping, lr 2.75e-3), on the task it
# was tuned on (benchmarks/results/tune/multiroom_n4s5_icm: seed 0, 300k, AUC of the success curve every 25k), so
# seeds 1-4 are the fresh evidence and seed 0 repeats the tuning run at the ladder's protocol. Everything else as
# configs/ladder/MultiRoom-N4-S5_icm.yaml (the project's DoorKey settings: coef 0.01, return-normalised, lr 1e-3).
# Target (issue 12, 5 seeds): IQM success >= 0.95 by 200k, for the best bonus without a state key as for any.
#   python -m sb3_intrinsic.train --config configs/ladder/MultiRoom-N4-S5_icm_minigrid.yaml --set train.seed=1
env:
  id: MiniGrid-MultiRoom-N4-S5-v1
  n_envs: 8
  vec_env_class: dummy
  minigrid_obs: flat         # FlatObsWrapper + MlpPolicy
  wrappers: []
algo:
  name: PPO
  policy: auto               # MlpPolicy for flat observations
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
  preset: minigrid           # the tuned values; a key written here would win over the preset's
train:
  total_timesteps: 500000
  seed: 0
  eval_freq: 50000           # evaluation without the bonus every 50k steps
  n_eval_episodes: 20
  eval_deterministic: false  # the policy samples its actions (a greedy MiniGrid policy often loops forever)
  checkpoint_freq: 100000
logging:
  run_dir: runs
  tensorboard: false
  progress_bar: false
