# The ladder's MultiRoom-N6 rung (issue 12): ICM (the lifelong learned bonus, no state key) with its tuned preset
# `minigrid` (sb3_intrinsic/bonuses/presets.py: coef 0.0063, no normaliser, no clipping, lr 2.75e-3; tuned on
# MultiRoom-N4-S5-v1 seed 0, 300k, the flat policy: benchmarks/results/tune/multiroom_n4s5_icm), on a task it was not
# tuned on, and on the rung's best policy: everything else as configs/ladder/MultiRoom-N6_ngu_image.yaml (the image
# observation + MiniGrid CNN, PPO batch 256, 4 epochs, lr 7e-4). Its baseline is
# configs/ladder/MultiRoom-N6_none_image.yaml (plain PPO on the same policy).
# Target (issue 12, 5 seeds): IQM success >= 0.95 by 1M.
#   python -m sb3_intrinsic.train --config configs/ladder/MultiRoom-N6_icm_minigrid_image.yaml --set train.seed=1
env:
  id: MiniGrid-MultiRoom-N6-v0
  n_envs: 8
  vec_env_class: dummy
  minigrid_obs: image        # ImgObsWrapper + the MiniGrid CNN (MiniGridExtractor)
  wrappers: []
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
  name: icm
  preset: minigrid           # the tuned values; a key written here would win over the preset's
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
