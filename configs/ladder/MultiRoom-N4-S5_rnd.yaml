# The ladder's MultiRoom-N4-S5 rung (issue 12): RND, a lifelong learned bonus that needs no state key (the error of
# a predictor trained to match a fixed random network on the observations seen; nothing reset between episodes), from
# observations alone. The same env, PPO and protocol as configs/ladder/MultiRoom-N4-S5.yaml, 500k steps; the bonus
# with its authors' settings (RNDBonus's reference: coef 0.5, rewards divided by the running std of their return,
# lr 1e-4, 4 predictor epochs on every row of each rollout), not a tuned preset, as configs/ladder/DoorKey-8x8_rnd.yaml.
# Target (issue 12, 5 seeds): IQM success >= 0.95 by 200k, for any bonus and for the best without a state key.
#   python -m sb3_intrinsic.train --config configs/ladder/MultiRoom-N4-S5_rnd.yaml --set train.seed=1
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
  name: rnd
  coef: 0.5
  normalize_rewards: return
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
