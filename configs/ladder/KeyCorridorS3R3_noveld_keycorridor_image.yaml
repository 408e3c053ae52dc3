# The ladder's KeyCorridorS3R3 rung (issue 12): NovelD with its tuned preset `keycorridor` (tuned on this rung's image
# policy with seed 5, a seed the ladder's cells do not use: benchmarks/results/tune/keycorridor_s3r3_noveld_image; coef
# 0.020 and the RND predictor's lr 3.4e-5, against the authors' 0.05 and 1e-4; no normaliser, the total reward clipped
# to [-1, 1], 4 RND epochs on every row, the first-visit gate on the full state, as the authors ran it), validated on
# the rung's five seeds. Env, policy and PPO as configs/ladder/KeyCorridorS3R3_noveld_image.yaml (the authors'
# settings); its baseline is configs/ladder/KeyCorridorS3R3_none_image.yaml (plain PPO on the same policy).
# Target (issue 12, 5 seeds): IQM success >= 0.95 by 500k and no drop after it.
#   python -m sb3_intrinsic.train --config configs/ladder/KeyCorridorS3R3_noveld_keycorridor_image.yaml --set train.seed=1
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
    n_epochs: 4
    learning_rate: 7.0e-4
    gamma: 0.99
    gae_lambda: 0.95
    ent_coef: 0.01
    clip_range: 0.2
bonus:
  name: noveld
  preset: keycorridor        # sb3_intrinsic/bonuses/presets.py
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
