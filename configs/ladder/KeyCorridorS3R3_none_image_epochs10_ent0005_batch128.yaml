# The ladder's KeyCorridorS3R3 rung (issue 12): plain PPO on the image policy with 10 epochs, ent_coef 0.0005 and
# minibatches of 128, the baseline of configs/ladder/KeyCorridorS3R3_noveld_image_epochs10_ent0005_batch128.yaml: as
# configs/ladder/KeyCorridorS3R3_none_image_epochs10_ent0005.yaml (the image observation and the MiniGrid CNN, PPO
# 10 epochs, lr 7e-4, ent_coef 0.0005, no bonus, 1M steps) but batch_size 128 instead of 256.
#   python -m sb3_intrinsic.train --config configs/ladder/KeyCorridorS3R3_none_image_epochs10_ent0005_batch128.yaml --set train.seed=1
env:
  id: MiniGrid-KeyCorridorS3R3-v0
  n_envs: 8
  vec_env_class: dummy
  minigrid_obs: image        # ImgObsWrapper + the MiniGrid CNN (MiniGridExtractor)
  wrappers: []
algo:
  name: PPO
  policy: auto               # CnnPolicy with the MiniGrid extractor for image observations
  kwargs:
    n_steps: 128
    batch_size: 128
    n_epochs: 10               # 4 in KeyCorridorS3R3_none_image.yaml
    learning_rate: 7.0e-4
    gamma: 0.99
    gae_lambda: 0.95
    ent_coef: 0.0005
    clip_range: 0.2
bonus:
  name: none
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
