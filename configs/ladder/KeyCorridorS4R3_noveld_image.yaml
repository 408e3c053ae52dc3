# The ladder's KeyCorridorS4R3 rung (issue 12): NovelD (Zhang et al. 2021) at its authors' settings (coef 0.05, no
# normaliser, the total reward clipped to [-1, 1]: NovelDBonus's reference ones, written out; RND inside with its own
# reference lr 1e-4, 4 epochs on every row), its first-visit gate counting the full state as the authors' code does
# (`key: state`, MiniGridStateKey's default fields), as configs/ladder/KeyCorridorS3R3_noveld_image.yaml on the rung
# below: the rung where NovelD's and RIDE's papers report results. Env, policy and PPO as
# configs/ladder/KeyCorridorS4R3_ngu_image.yaml (the image observation + MiniGrid CNN, PPO batch 256, 4 epochs, lr
# 7e-4). Its baseline is configs/ladder/KeyCorridorS4R3_none_image.yaml (plain PPO on the same policy).
# Target (issue 12, 5 seeds): IQM success >= 0.9 by 3M.
#   python -m sb3_intrinsic.train --config configs/ladder/KeyCorridorS4R3_noveld_image.yaml --set train.seed=1
env:
  id: MiniGrid-KeyCorridorS4R3-v0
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
    n_epochs: 4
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
  total_timesteps: 3000000
  seed: 0
  eval_freq: 50000           # evaluation without the bonus every 50k steps
  n_eval_episodes: 20
  eval_deterministic: false  # the policy samples its actions (a greedy MiniGrid policy often loops forever)
  checkpoint_freq: 250000
logging:
  run_dir: runs
  tensorboard: false
  progress_bar: false
