# The ladder's MultiRoom-N6 rung (issue 12): NGU, the learned episodic bonus that needs no state key (k-NN novelty
# of controllable embeddings within the episode times a lifelong RND multiplier), from observations alone. The same
# env, PPO and protocol as configs/ladder/MultiRoom-N6.yaml, 2M steps; the bonus as configs/doorkey8x8_ngu.yaml
# (coef 0.01, rewards divided by the running std of their return, lr 1e-3): reference settings, not a tuned preset,
# as on the MultiRoom-N4-S5 rung (configs/ladder/MultiRoom-N4-S5_ngu.yaml), where it met its target.
# Target (issue 12, 5 seeds): IQM success >= 0.95 by 1M, for the best bonus without a state key as for any.
#   python -m sb3_intrinsic.train --config configs/ladder/MultiRoom-N6_ngu.yaml --set train.seed=1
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
  name: ngu
  coef: 0.01
  normalize_rewards: true
  kwargs:
    lr: 1.0e-3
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
