# The ladder's DoorKey-16x16 rung (issue 12): plain PPO with the agent's heading in its view, the baseline of
# configs/ladder/DoorKey-16x16_count_compass.yaml. As configs/ladder/DoorKey-16x16_none.yaml (no bonus, 2M steps) but
# for sb3_intrinsic.envs.minigrid_compass.MiniGridCompass (MiniGrid's own `direction` in the agent's cell of the view).
#   python -m sb3_intrinsic.train --config configs/ladder/DoorKey-16x16_none_compass.yaml --set train.seed=1
env:
  id: MiniGrid-DoorKey-16x16-v0
  n_envs: 8
  vec_env_class: dummy
  minigrid_obs: flat         # FlatObsWrapper + MlpPolicy
  wrappers:                  # the one change from configs/ladder/DoorKey-16x16_none.yaml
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
