# The ladder's KeyCorridorS4R3 rung (issue 12), image-policy pair: NGU from observations alone (no state key) on the
# image observation and the MiniGrid CNN, with PPO batch 256, 4 epochs, lr 7e-4, as
# configs/ladder/KeyCorridorS3R3_ngu_image.yaml (the best of the KeyCorridorS3R3 rung: IQM 0.95 at 1M, 0.37 at 500k)
# with env.id and the 3M budget changed. The bonus: coef 0.01, return-std normaliser, lr 1e-3 (reference settings, no
# tuned preset). Its baseline is configs/ladder/KeyCorridorS4R3_none_image.yaml (plain PPO on the same policy and PPO
# settings). The rung's count (configs/ladder/KeyCorridorS4R3.yaml) was not run: the count misses the smaller
# KeyCorridorS3R3 (benchmarks/results/keycorridor_count_keys/README.md).
# Target (issue 12, 5 seeds): IQM success >= 0.9 by 3M.
#   python -m sb3_intrinsic.train --config configs/ladder/KeyCorridorS4R3_ngu_image.yaml --set train.seed=1
env:
  id: MiniGrid-KeyCorridorS4R3-v0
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
  name: ngu
  coef: 0.01
  normalize_rewards: true
  kwargs:
    lr: 1.0e-3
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
