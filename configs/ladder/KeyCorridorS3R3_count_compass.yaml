# The ladder's KeyCorridorS3R3 rung (issue 12): the flat policy's count (as configs/ladder/KeyCorridorS3R3.yaml: the
# count's tuned preset `minigrid` on MiniGrid's state, FlatObsWrapper + MlpPolicy, the 20-line baseline's PPO settings)
# with one change, the agent's heading in its observation (sb3_intrinsic.envs.minigrid_compass.MiniGridCompass writes
# MiniGrid's own `direction`, which FlatObsWrapper drops, into the agent's cell of the view). Added 2026-12-19
# (session 14): the heading turned the same count on DoorKey-16x16 from a peak it lost (0.85-1.00, then 0.00-0.70)
# into 1.00 held to 2M (configs/ladder/DoorKey-16x16_count_compass.yaml), and without it this count never learned here
# (0.00-0.05 at every evaluation of five seeds). Same env, seeds, 1M budget and evaluation as the rest of the rung.
# Target (issue 12, 5 seeds): >= 0.95 by 500k, and no drop after it.
#   python -m sb3_intrinsic.train --config configs/ladder/KeyCorridorS3R3_count_compass.yaml --set train.seed=1
env:
  id: MiniGrid-KeyCorridorS3R3-v0
  n_envs: 8
  vec_env_class: dummy
  minigrid_obs: flat         # FlatObsWrapper + MlpPolicy
  wrappers:                  # the key counted: (position, direction, carried object, door states)
    - sb3_intrinsic.wrappers.MiniGridStateKey: {fields: [position, direction, carrying, doors]}
    - sb3_intrinsic.envs.minigrid_compass.MiniGridCompass  # the heading into the view (the one change)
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
  name: count
  preset: minigrid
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
