# The ladder's ObstructedMaze-2Dlh rung (issue 12), image-policy pair: plain PPO, the baseline of
# ObstructedMaze-2Dlh_noveld_image.yaml: the image observation and the MiniGrid CNN, PPO batch 256, 4 epochs, lr 7e-4,
# no bonus, 5M steps.
#   python -m sb3_intrinsic.train --config configs/ladder/ObstructedMaze-2Dlh_none_image.yaml --set train.seed=1
env:
  id: MiniGrid-ObstructedMaze-2Dlh-v0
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
  name: none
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
