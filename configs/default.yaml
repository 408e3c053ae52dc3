# The built-in default of `python -m sb3_intrinsic.train` (no arguments); a copy lives in configs/default.yaml.
#
# PPO + a lifelong count bonus on MiniGrid-DoorKey-6x6 (pick up the key, open the door, reach the goal; the
# only reward is at the goal), for 60k environment steps: 47 s at ~1,400 steps/s on an idle 2-core CPU.
# Measured with benchmarks/default_config_candidates.py (this config, seeds 0-3, 20 evaluation episodes on envs
# without the bonus, success rate at 60k steps; 2-core shared CPU):
#   PPO alone:          0.60, 0.20, 0.10, 0.05   (mean 0.24; no seed reaches 0.9)
#   PPO + count bonus:  1.00, 1.00, 0.90, 0.00   (mean 0.72; 3 of 4 seeds reach 0.9)
# At 100k steps PPO alone catches up (1.00, 1.00, 0.85, 0.00 vs 1.00, 1.00, 1.00, 0.05 with the bonus): the bonus
# buys speed of discovery here, not a different optimum. Seed 3 fails either way.
# Compare:  python -m sb3_intrinsic.train --set bonus.name=none
env:
  id: MiniGrid-DoorKey-6x6-v0
  n_envs: 8
  vec_env_class: dummy
  env_kwargs: {}
  wrappers: []
  minigrid_obs: image        # ImgObsWrapper: the 7x7x3 grid of codes, read by MiniGridExtractor
algo:
  name: PPO
  policy: auto               # CnnPolicy + MiniGridExtractor, normalize_images: false
  kwargs:
    n_steps: 128
    batch_size: 256
    n_epochs: 4
    learning_rate: 7.0e-4
    gamma: 0.99
    gae_lambda: 0.95
    ent_coef: 0.01
    clip_range: 0.2
  policy_kwargs: {}
bonus:
  name: count                # beta / sqrt(N(s')) on exact counts of the view, kept over the whole of training
  coef: 0.005
  schedule: constant
  kwargs:
    beta: 1.0
    episodic: false
train:
  total_timesteps: 60000
  seed: 0
  eval_freq: 20000
  n_eval_episodes: 20
  checkpoint_freq: 20000
logging:
  run_dir: runs
  tensorboard: true
  progress_bar: true
