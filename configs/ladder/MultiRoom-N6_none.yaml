# The ladder's MultiRoom-N6 rung (issue 12): plain PPO, the baseline every bonus is compared with. The same env, PPO
# and protocol as configs/ladder/MultiRoom-N6.yaml, with no bonus (and no state-key wrapper), 2M steps.
#   python -m sb3_intrinsic.train --config configs/ladder/MultiRoom-N6_none.yaml --set train.seed=1
env:
  id: MiniGrid-MultiRoom-N6-v0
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
  name: none
train:
  total_timesteps: 2000000
  seed: 0
  eval_freq: 50000           # evaluation without the bonus every 50k steps
  n_eval_episodes: 20
  eval_deterministic: false  # the policy samples its actions (a greedy MiniGrid policy often loops forever)
  checkpoint_freq: 250000
logging:
  run_dir: runs
  tensorboard: false
  progress_bar: false
