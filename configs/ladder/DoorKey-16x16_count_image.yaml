# The ladder's DoorKey-16x16 rung (issue 12), image-policy pair: the count's tuned preset `minigrid` on MiniGrid's
# state (as configs/ladder/DoorKey-16x16.yaml) on the image observation and the MiniGrid CNN, with PPO batch 256,
# 4 epochs, lr 7e-4: the policy that turned NGU's misses into 0.95+ on MultiRoom-N6 (configs/ladder/MultiRoom-N6_ngu_image.yaml).
# Added after the flat policy's count seed 0 reached 0.85 at 750k and fell to 0.05 at 900k (its training episodes too:
# 84% then 17% reached the goal). Same env, seeds, 2M budget and evaluation as the rest of the rung; its baseline is
# configs/ladder/DoorKey-16x16_none_image.yaml (plain PPO on the same policy and PPO settings).
# Target (issue 12, 5 seeds): >= 0.9 by 1M, and still >= 0.9 at 2M.
#   python -m sb3_intrinsic.train --config configs/ladder/DoorKey-16x16_count_image.yaml --set train.seed=1
env:
  id: MiniGrid-DoorKey-16x16-v0
  n_envs: 8
  vec_env_class: dummy
  minigrid_obs: image        # ImgObsWrapper + the MiniGrid CNN (MiniGridExtractor)
  wrappers:                  # the key counted: (position, direction, carried object, door states)
    - sb3_intrinsic.wrappers.MiniGridStateKey: {fields: [position, direction, carrying, doors]}
algo:
  name: PPO
  policy: auto               # CnnPolicy with the MiniGrid extractor for image observations
  kwargs:
    n_steps: 128
    batch_size: 256
    n_epochs: 4
    learning_rate: 7.0e-4
    gamma: 0.99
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
