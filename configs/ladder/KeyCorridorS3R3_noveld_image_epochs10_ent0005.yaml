# The ladder's KeyCorridorS3R3 rung (issue 12): NovelD at its authors' settings with PPO's 10 epochs and its authors'
# entropy cost (as configs/ladder/KeyCorridorS3R3_noveld_image_epochs10.yaml with one change, ent_coef 0.01 -> 0.0005:
# NovelD's README trains MiniGrid with --entropy_cost 0.0005). Added 2026-12-25, session 37: at 500k the 10-epoch
# cell's seed 1 (0.60) picked up the key in 36 of 40 episodes but opened the locked door in 27, its sampled actions
# spread wide (mean entropy 1.11 nats of ln 7 = 1.95; toggle 0.13 facing something while holding the key,
# benchmarks/doorkey_stages.py --actions). Its baseline is
# configs/ladder/KeyCorridorS3R3_none_image_epochs10_ent0005.yaml.
# Target (issue 12, 5 seeds): IQM success >= 0.95 by 500k, and no drop after it to 1M.
#   python -m sb3_intrinsic.train --config configs/ladder/KeyCorridorS3R3_noveld_image_epochs10_ent0005.yaml --set train.seed=1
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
    n_epochs: 10
    learning_rate: 7.0e-4
    gamma: 0.99
    gae_lambda: 0.95
    ent_coef: 0.0005           # the one change from the 10-epoch cell (0.01 there): NovelD's README --entropy_cost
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
