# The ladder's DoorKey-16x16 rung (issue 12): the flat policy's count (as configs/ladder/DoorKey-16x16.yaml: the
# count's tuned preset `minigrid` on MiniGrid's state, FlatObsWrapper + MlpPolicy, the 20-line baseline's PPO settings)
# with one change, the discount gamma 0.999 instead of 0.99. Added 2026-12-19 (session 13): at its peak the gamma-0.99
# count's successful training episodes still took 700-1,000 of the 2,560 steps allowed, and 0.99^700 ~ 1e-3 leaves
# the goal's reward nothing to pull the route with (0.999^700 ~ 0.5); the runs then fell from 0.85-1.00 to 0.05-0.20.
# Same env, seeds, 2M budget and evaluation as the rest of the rung; its baseline is
# configs/ladder/DoorKey-16x16_none_gamma999.yaml (plain PPO with the same gamma).
# Target (issue 12, 5 seeds): >= 0.9 by 1M, and still >= 0.9 at 2M.
#   python -m sb3_intrinsic.train --config configs/ladder/DoorKey-16x16_count_gamma999.yaml --set train.seed=1
env:
  id: MiniGrid-DoorKey-16x16-v0
  n_envs: 8
  vec_env_class: dummy
  minigrid_obs: flat         # FlatObsWrapper + MlpPolicy
  wrappers:                  # the key counted: (position, direction, carried object, door states)
    - sb3_intrinsic.wrappers.MiniGridStateKey: {fields: [position, direction, carrying, doors]}
algo:
  name: PPO
  policy: auto               # MlpPolicy for flat observations
  kwargs:
    n_steps: 128
    batch_size: 64
    n_epochs: 10
    learning_rate: 2.5e-4
    gamma: 0.999               # the one change from configs/ladder/DoorKey-16x16.yaml
    gae_lambda: 0.95
    ent_coef: 0.01
    clip_range: 0.2
bonus:
  name: count
  preset: minigrid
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
