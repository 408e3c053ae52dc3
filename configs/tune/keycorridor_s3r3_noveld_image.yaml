# Tune NovelD (the RND novelty's increase along a transition, paid on the first visit of the next state in the
# episode) on MiniGrid-KeyCorridorS3R3-v0, the rung no cell has met (IQM >= 0.95 by 500k). NovelD at its authors'
# settings was the closest at 500k (IQM 0.58 [0.35, 0.78]; every seed first >= 0.95 at 450k-700k:
# benchmarks/results/ladder/KeyCorridorS3R3/, configs/ladder/KeyCorridorS3R3_noveld_image.yaml). Tuned: its
# coefficient and the learning rate of its RND predictor (how fast novelty fades); the rest as the authors ran it
# (no normaliser, the total reward clipped to [-1, 1], 4 RND epochs on every row, alpha 0.5, the first-visit gate
# on the full state). Env, policy and PPO as that ladder cell (the image observation + MiniGrid CNN, PPO batch 256,
# 4 epochs, lr 7e-4).
# Trial 0 is the config's own settings, the authors' (`first_trial_from_config`), so the study says how far its best
# is ahead of them on the same seed. Each trial trains seed 5 for 500k steps (the target's step), a seed the
# ladder's cells (seeds 0-4) do not use; evaluation without the bonus every 50k steps on 20 episodes (the policy
# sampling its actions), as the ladder; the objective is the area under the success-rate curve. Space: coef 0.01 to
# 0.3 and RND lr 3e-5 to 1e-3 (log), each around the authors' value (0.05, 1e-4). 8 trials (4 random after trial 0,
# then TPE), the median pruner from the seventh evaluation on (350k): NovelD's ladder seeds began to climb at
# 150k-400k.
#   python -m sb3_intrinsic.tune configs/tune/keycorridor_s3r3_noveld_image.yaml &   # run twice: two workers, one study
#   python -m sb3_intrinsic.tune configs/tune/keycorridor_s3r3_noveld_image.yaml
env:
  id: MiniGrid-KeyCorridorS3R3-v0
  n_envs: 8
  vec_env_class: dummy
  minigrid_obs: image        # ImgObsWrapper + the MiniGrid CNN (MiniGridExtractor)
  wrappers:                  # the key NovelD's first-visit gate counts (the full state)
    - sb3_intrinsic.wrappers.MiniGridStateKey: {}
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
  name: noveld
  coef: 0.05                 # NovelD's README (MiniGrid): --intrinsic_reward_coef 0.05
  normalize_rewards: none
  clip_rewards: 1.0          # bebold.py: clamp(ext + int, -1, 1)
  kwargs:
    key: state
    rnd_kwargs:
      lr: 1.0e-4             # RNDBonus's reference lr, written out so that trial 0 reads it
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
    bonus.coef: {low: 1.0e-2, high: 3.0e-1, log: true}
    bonus.kwargs.rnd_kwargs.lr: {low: 3.0e-5, high: 1.0e-3, log: true}
  trials: 8
  seeds: [5]
  objective: auc
  direction: maximize
  pruner: median
  n_startup_trials: 5        # trial 0 (the config's) and 4 random
  n_warmup_evals: 6          # never before its seventh evaluation (350k)
  first_trial_from_config: true
  sampler_seed: 0
  study_dir: runs/tune/keycorridor_s3r3_noveld_image
