# The ladder's KeyCorridorS3R3 rung (issue 12): NovelD at its authors' settings (as
# configs/ladder/KeyCorridorS3R3_noveld_image.yaml: coef 0.05, no normaliser, the total reward clipped to [-1, 1], its
# first-visit gate on the full state, the image observation + MiniGrid CNN, PPO batch 256, lr 7e-4) with one change:
# PPO's 10 epochs instead of 4. Added 2026-12-25, session 36: each seed of the authors' cell climbs for 150k-300k steps
# after it first reaches the ball, and 4 epochs of batch 256 are 16 gradient steps per 1,024-step rollout. Its baseline
# is configs/ladder/KeyCorridorS3R3_none_image_epochs10.yaml (plain PPO with the same 10 epochs).
# Target (issue 12, 5 seeds): IQM success >= 0.95 by 500k, and no drop after it to 1M.
#   python -m sb3_intrinsic.train --config configs/ladder/KeyCorridorS3R3_noveld_image_epochs10.yaml --set train.seed=1
env:
  id: MiniGrid-KeyCorridorS3R3-v0
  n_envs: 8
  vec_env_class: dummy
  minigrid_obs: image        # ImgObsWrapper + the MiniGrid CNN (MiniGridExtractor)
  wrappers:                  # the key NovelD's first-visit gate counts (the full state)
    - sb3_intrinsic.wrappers.MiniGridStateKey: {}
algo:
  name: PPO
  policy: auto               # CnnPolicy with the MiniGrid extractor for image observations
  kwargs:
    n_steps: 128
    batch_size: 256
    n_epochs: 10               # the one change from the authors' cell (4 there)
    learning_rate: 7.0e-4
    gamma: 0.99
    gae_lambda: 0.95
    ent_coef: 0.01
    clip_range: 0.2
bonus:
  name: noveld
  coef: 0.05                 # NovelD's README (MiniGrid): --intrinsic_reward_coef 0.05
  normalize_rewards: none
  clip_rewards: 1.0          # bebold.py: clamp(ext + int, -1, 1)
  kwargs:
    key: state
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
