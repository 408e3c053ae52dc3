# The ladder's KeyCorridorS3R3 rung (issue 12): plain PPO with the agent's heading in its view, the baseline of
# configs/ladder/KeyCorridorS3R3_count_compass.yaml. As configs/ladder/KeyCorridorS3R3_none.yaml (no bonus, 1M steps)
# but for sb3_intrinsic.envs.minigrid_compass.MiniGridCompass (MiniGrid's own `direction` in the agent's cell of the view).
#   python -m sb3_intrinsic.train --config configs/ladder/KeyCorridorS3R3_none_compass.yaml --set train.seed=1
env:
  id: MiniGrid-KeyCorridorS3R3-v0
  n_envs: 8
  vec_env_class: dummy
  minigrid_obs: flat         # FlatObsWrapper + MlpPolicy
  wrappers:                  # the one change from configs/ladder/KeyCorridorS3R3_none.yaml
    - sb3_intrinsic.envs.minigrid_compass.MiniGridCompass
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
  total_timesteps: 1000000
  seed: 0
  eval_freq: 50000           # evaluation without the bonus every 50k steps
  n_eval_episodes: 20
  eval_deterministic: false  # the policy samples its actions (a greedy MiniGrid policy often loops forever)
  checkpoint_freq: 100000
logging:
  run_dir: runs
  tensorboard: false
  progress_bar: false
