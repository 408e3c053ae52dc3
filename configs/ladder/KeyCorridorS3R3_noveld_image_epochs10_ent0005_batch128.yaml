# The ladder's KeyCorridorS3R3 rung (issue 12): NovelD at its authors' settings with PPO's 10 epochs, its authors'
# entropy cost, and PPO minibatches of 128 (as configs/ladder/KeyCorridorS3R3_noveld_image_epochs10_ent0005.yaml with
# one change, batch_size 256 -> 128: 80 gradient steps a rollout of 1,024 transitions instead of 40). Added 2026-12-25,
# session 38: 10 epochs against 4 (two and a half times the gradient steps) brought every seed's first climb 150k-250k
# sooner; the 10-epoch, ent_coef 0.0005 cell then read IQM 0.97 at 450k and 0.88 at 500k, three of its five seeds at
# the ball in 95-99% of training episodes in 400k-500k but short of the bar in evaluation. Its baseline is
# configs/ladder/KeyCorridorS3R3_none_image_epochs10_ent0005_batch128.yaml.
# Target (issue 12, 5 seeds): IQM success >= 0.95 by 500k, and no drop after it to 1M.
#   python -m sb3_intrinsic.train --config configs/ladder/KeyCorridorS3R3_noveld_image_epochs10_ent0005_batch128.yaml --set train.seed=1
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
    batch_size: 128            # the one change (256 in the ent_coef 0.0005 cell)
    n_epochs: 10
    learning_rate: 7.0e-4
    gamma: 0.99
    gae_lambda: 0.95
    ent_coef: 0.0005           # NovelD's README --entropy_cost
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
