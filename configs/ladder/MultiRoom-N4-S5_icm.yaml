# The ladder's MultiRoom-N4-S5 rung (issue 12): ICM, the lifelong learned bonus that needs no state key (the forward
# model's prediction error in the features its inverse model learns; nothing reset between episodes), from
# observations alone. The same env, PPO and protocol as configs/ladder/MultiRoom-N4-S5.yaml, 500k steps; the bonus as
# configs/doorkey8x8_icm.yaml (coef 0.01, rewards divided by the running std of their return, no clipping, lr 1e-3,
# beta 0.2): the project's DoorKey settings, not a tuned preset (ICM's reference leaves rewards unnormalised and clips
# them to [-1, 1]). Target (issue 12, 5 seeds): IQM success >= 0.95 by 200k, for the best bonus without a state key
# as for any.
#   python -m sb3_intrinsic.train --config configs/ladder/MultiRoom-N4-S5_icm.yaml --set train.seed=1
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
  coef: 0.01
  normalize_rewards: true
  clip_rewards: false
  kwargs:
    lr: 1.0e-3
    beta: 0.2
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
