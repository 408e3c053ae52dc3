# Tune NGU (the learned episodic bonus, no state key) on MiniGrid-KeyCorridorS3R3-v0, the rung where neither of NGU's
# settings met issue 12's target (IQM >= 0.95 by 500k: the reference settings 0.37, the `minigrid` preset, tuned on
# MultiRoom-N4-S5, 0.08; benchmarks/results/ladder/KeyCorridorS3R3/). Its coefficient and the learning rate of its
# embedding and RND networks; the normaliser is the one both of those used (the running std of the bonus's return).
# Env, policy and PPO as the rung's NGU image cell (configs/ladder/KeyCorridorS3R3_ngu_image.yaml: the image
# observation + MiniGrid CNN, PPO batch 256, 4 epochs, lr 7e-4). The space is wider than the MultiRoom study's on
# both sides of where it ended: its best coef (0.0955) lay at its top, and on this rung a one-seed probe learned
# later with the slower lr (benchmarks/results/keycorridor_ngu_preset/).
# Each trial trains seed 5 for 500k steps (the target's step), a seed the ladder's cells (seeds 0-4) do not use, so
# the ladder's five seeds validate the result on layouts it was not tuned on. Evaluation without the bonus every
# 50k steps on 20 episodes (the policy sampling its actions), as the ladder; the objective is the area under the
# success-rate curve. 8 trials (4 random, then TPE), the median pruner from the seventh evaluation on (350k): on
# this rung NGU's seeds read 0.00-0.25 to 300k (benchmarks/results/ladder/README.md).
#   python -m sb3_intrinsic.tune configs/tune/keycorridor_s3r3_ngu_image.yaml &   # run twice: two workers, one study
#   python -m sb3_intrinsic.tune configs/tune/keycorridor_s3r3_ngu_image.yaml
env:
  id: MiniGrid-KeyCorridorS3R3-v0
  n_envs: 8
  vec_env_class: dummy
  minigrid_obs: image        # ImgObsWrapper + the MiniGrid CNN (MiniGridExtractor)
  wrappers: []
algo:
  name: PPO
  policy: auto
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
  normalize_rewards: return
  kwargs:
    lr: 1.0e-3
train:
  total_timesteps: 500000
  seed: 5
  eval_freq: 50000
  n_eval_episodes: 20
  eval_deterministic: false
  checkpoint_freq: 0         # an interrupted trial is run again from its start
logging:
  run_dir: runs
  tensorboard: false
  progress_bar: false
tune:
  space:
    bonus.coef: {low: 3.0e-3, high: 3.0e-1, log: true}
    bonus.kwargs.lr: {low: 3.0e-4, high: 1.0e-2, log: true}
  trials: 8
  seeds: [5]
  objective: auc
  direction: maximize
  pruner: median
  n_startup_trials: 4
  n_warmup_evals: 6          # never before its seventh evaluation (350k)
  sampler_seed: 0
  study_dir: runs/tune/keycorridor_s3r3_ngu_image
