# The ladder's KeyCorridorS3R3 rung (issue 12): NovelD at its authors' settings with PPO's 10 epochs at lr 2.5e-4 (as
# configs/ladder/KeyCorridorS3R3_noveld_image_epochs10.yaml with one change, lr 7e-4 -> 2.5e-4: the 20-line wrapper's
# lr). Added 2026-12-25, session 36: 10 epochs at lr 7e-4 started every seed's climb sooner than 4 epochs but left
# the IQM at 0.62-0.83 from 300k to 600k, seeds up and down; 40 gradient steps at 2.5e-4 move the policy about as far
# per rollout as 16 at 7e-4, in smaller steps. Its baseline is
# configs/ladder/KeyCorridorS3R3_none_image_epochs10_lr25.yaml.
# Target (issue 12, 5 seeds): IQM success >= 0.95 by 500k, and no drop after it to 1M.
#   python -m sb3_intrinsic.train --config configs/ladder/KeyCorridorS3R3_noveld_image_epochs10_lr25.yaml --set train.seed=1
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
    n_epochs: 10               # 4 in the authors' cell
    learning_rate: 2.5e-4      # 7e-4 in the 10-epoch pair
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
