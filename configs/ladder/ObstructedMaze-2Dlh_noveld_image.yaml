# The ladder's ObstructedMaze-2Dlh rung (issue 12): NovelD (Zhang et al. 2021) at its authors' settings (coef 0.05, no
# normaliser, the total reward clipped to [-1, 1]: NovelDBonus's reference ones, written out; RND inside with its own
# reference lr 1e-4), its first-visit gate counting the full state (`key: state`, MiniGridStateKey's default fields,
# which include the boxes, balls and keys' cells), as configs/ladder/KeyCorridorS4R3_noveld_image.yaml: the learned
# episodic bonus of this rung, one where NovelD's paper reports results and plain PPO gets nothing. Env, policy and PPO
# as the KeyCorridor image-policy cells (the image observation + MiniGrid CNN, PPO batch 256, 4 epochs, lr 7e-4).
# Its baseline is configs/ladder/ObstructedMaze-2Dlh_none_image.yaml (plain PPO on the same policy).
# minigrid 3.3.0 registers only MiniGrid-ObstructedMaze-2Dlh-v0 (the -v1 fix exists for 2Dlhb and Full only).
# Target (issue 12, 5 seeds): better than every published figure at a tenth of its steps (rl-zoo3 PPO 0.0 @10M).
#   python -m sb3_intrinsic.train --config configs/ladder/ObstructedMaze-2Dlh_noveld_image.yaml --set train.seed=1
env:
  id: MiniGrid-ObstructedMaze-2Dlh-v0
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
  total_timesteps: 5000000
  seed: 0
  eval_freq: 50000           # evaluation without the bonus every 50k steps
  n_eval_episodes: 20
  eval_deterministic: false  # the policy samples its actions (a greedy MiniGrid policy often loops forever)
  checkpoint_freq: 500000
logging:
  run_dir: runs
  tensorboard: false
  progress_bar: false
