# The ladder's KeyCorridorS3R3 rung (issue 12): each variant x 5 seeds, 1M steps, evaluation without the bonus
# every 50k steps on 20 episodes (the policy samples its actions). The base is configs/ladder/KeyCorridorS3R3.yaml.
#   python -m sb3_intrinsic.sweep configs/ladder/sweeps/KeyCorridorS3R3.yaml --workers 2   # --resume continues, run by run
#   python -m sb3_intrinsic.report runs/ladder/KeyCorridorS3R3                             # baseline: the none variant
# A variant that sets `bonus` as one mapping replaces the base's whole bonus section (its coef, kwargs, preset);
# dotted keys (`bonus.coef: 0.02`) change that key only. Such a mapping naming `count` without coef or preset gets
# the built-in default's coef 0.5 and normalize_rewards return (count is the default's bonus), not count's
# reference 0.01: write them, or a preset. A learned bonus with its preset, for example:
#   noveld: {bonus: {name: noveld, preset: minigrid}}
base: ../KeyCorridorS3R3.yaml
sweep_dir: runs/ladder/KeyCorridorS3R3
overrides:
  logging.tensorboard: false
  logging.progress_bar: false
grid:
  variant:
    # The heading pair (added 2026-12-19, session 14), first: the other 25 runs are kept in
    # benchmarks/results/ladder/KeyCorridorS3R3/. The rung's count (`count`, below) never learned on the flat policy; on
    # DoorKey-16x16 the agent's heading in its view (MiniGridCompass: FlatObsWrapper drops MiniGrid's `direction`) made
    # the same count hold 1.00 to 2M. Its plain PPO on the same observation is its baseline. Here it did not help: seed 0
    # read 0.00 at every evaluation to 1M (session 15); the rest of the pair was not run.
    count_compass: {env.wrappers: [{sb3_intrinsic.wrappers.MiniGridStateKey: {fields: [position, direction, carrying, doors]}}, sb3_intrinsic.envs.minigrid_compass.MiniGridCompass]}  # = configs/ladder/KeyCorridorS3R3_count_compass.yaml
    none_compass: {bonus: {name: none}, env.wrappers: [sb3_intrinsic.envs.minigrid_compass.MiniGridCompass]}  # its baseline = configs/ladder/KeyCorridorS3R3_none_compass.yaml
    # The image-policy pair (added 2026-12-18, session 11), first: the other 15 runs finished on 2026-12-17 (kept in
    # benchmarks/results/ladder/KeyCorridorS3R3/), and a machine without their folders would rerun them first. NGU
    # reached 0.83 at 1M on the flat policy below (FlatObsWrapper + MLP, PPO batch 64, 10 epochs, the rung's protocol
    # for the other variants); on MultiRoom-N6 the image observation + MiniGrid CNN with PPO batch 256, 4 epochs, lr 7e-4 turned
    # NGU's 0.20 at 1M into 0.95+ (configs/ladder/sweeps/MultiRoom-N6.yaml). So NGU runs on that policy too, with plain
    # PPO on the same policy as its baseline (the report compares each variant with the plain one of its own policy).
    # &image_policy: the image observation + MiniGrid CNN and PPO batch 256, 4 epochs, lr 7e-4, shared by the pair.
    ngu_image: {bonus: {name: ngu, coef: 0.01, normalize_rewards: true, kwargs: {lr: 1.0e-3}}, env.wrappers: [],
                <<: &image_policy {env.minigrid_obs: image, algo.kwargs.batch_size: 256, algo.kwargs.n_epochs: 4, algo.kwargs.learning_rate: 7.0e-4}}  # = configs/ladder/KeyCorridorS3R3_ngu_image.yaml
    none_image: {bonus: {name: none}, env.wrappers: [], <<: *image_policy}  # = configs/ladder/KeyCorridorS3R3_none_image.yaml
    # NGU with its tuned preset `minigrid` (added 2026-12-23: tuned on MultiRoom-N4-S5, benchmarks/results/tune/multiroom_n4s5_ngu)
    # on the same image policy, validated here on a task it was not tuned on; none_image is its baseline too.
    ngu_minigrid_image: {bonus: {name: ngu, preset: minigrid}, env.wrappers: [], <<: *image_policy}  # = configs/ladder/KeyCorridorS3R3_ngu_minigrid_image.yaml
    # ICM with its tuned preset `minigrid` (added 2026-12-24, session 25: tuned on MultiRoom-N4-S5's flat policy,
    # benchmarks/results/tune/multiroom_n4s5_icm): the rung's lifelong learned bonus (no state key), which it lacked,
    # on the same image policy; none_image is its baseline too.
    icm_minigrid_image: {bonus: {name: icm, preset: minigrid}, env.wrappers: [], <<: *image_policy}  # = configs/ladder/KeyCorridorS3R3_icm_minigrid_image.yaml
    # NGU with its preset `keycorridor` (added 2026-12-24, session 26: tuned on this rung's image policy with seed 5,
    # benchmarks/results/tune/keycorridor_s3r3_ngu_image), validated on the rung's five seeds; none_image is its baseline.
    ngu_keycorridor_image: {bonus: {name: ngu, preset: keycorridor}, env.wrappers: [], <<: *image_policy}  # = configs/ladder/KeyCorridorS3R3_ngu_keycorridor_image.yaml
    # NovelD with one of its preset's two changes reversed each (added 2026-12-25, session 35): the preset `keycorridor`
    # (coef 0.020 and RND lr 3.4e-5 together) was slower than the authors' settings here; twice their weight, and a
    # predictor three times as fast, each alone. none_image is their baseline.
    noveld_coef01_image: {bonus: {name: noveld, coef: 0.1, normalize_rewards: none, clip_rewards: 1.0, kwargs: {key: state}}, env.wrappers: [{sb3_intrinsic.wrappers.MiniGridStateKey: {}}], <<: *image_policy}  # = configs/ladder/KeyCorridorS3R3_noveld_coef01_image.yaml
    noveld_fastrnd_image: {bonus: {name: noveld, coef: 0.05, normalize_rewards: none, clip_rewards: 1.0, kwargs: {key: state, rnd_kwargs: {lr: 3.0e-4}}}, env.wrappers: [{sb3_intrinsic.wrappers.MiniGridStateKey: {}}], <<: *image_policy}  # = configs/ladder/KeyCorridorS3R3_noveld_fastrnd_image.yaml
    # NovelD at its authors' settings with PPO's 10 epochs (added 2026-12-25, session 36): each NovelD seed above climbs
    # for 150k-300k steps after it first reaches the ball, and this policy takes 16 gradient steps per 1,024-step rollout
    # (4 epochs of batch 256; SB3's default and the 20-line wrapper take 10 epochs). One change, n_epochs 4 -> 10, with
    # its own plain PPO as the baseline (the report compares each bonus with plain PPO of its own settings).
    noveld_image_epochs10: {bonus: {name: noveld, coef: 0.05, normalize_rewards: none, clip_rewards: 1.0, kwargs: {key: state}}, env.wrappers: [{sb3_intrinsic.wrappers.MiniGridStateKey: {}}], <<: *image_policy, algo.kwargs.n_epochs: 10}  # = configs/ladder/KeyCorridorS3R3_noveld_image_epochs10.yaml
    none_image_epochs10: {bonus: {name: none}, env.wrappers: [], <<: *image_policy, algo.kwargs.n_epochs: 10}  # its baseline = configs/ladder/KeyCorridorS3R3_none_image_epochs10.yaml
    # The same with lr 2.5e-4 (added 2026-12-25, session 36): 10 epochs at lr 7e-4 started every seed's climb sooner but
    # left the IQM at 0.62-0.83 from 300k to 600k, seeds up and down; 40 gradient steps at 2.5e-4 (the 20-line wrapper's lr) move
    # the policy about as far per rollout as 16 at 7e-4, in smaller steps. One change from the 10-epoch pair, n_epochs
    # 10 and lr 2.5e-4, with its own plain PPO as the baseline.
    noveld_image_epochs10_lr25: {bonus: {name: noveld, coef: 0.05, normalize_rewards: none, clip_rewards: 1.0, kwargs: {key: state}}, env.wrappers: [{sb3_intrinsic.wrappers.MiniGridStateKey: {}}], <<: *image_policy, algo.kwargs.n_epochs: 10, algo.kwargs.learning_rate: 2.5e-4}  # = configs/ladder/KeyCorridorS3R3_noveld_image_epochs10_lr25.yaml
    none_image_epochs10_lr25: {bonus: {name: none}, env.wrappers: [], <<: *image_policy, algo.kwargs.n_epochs: 10, algo.kwargs.learning_rate: 2.5e-4}  # its baseline = configs/ladder/KeyCorridorS3R3_none_image_epochs10_lr25.yaml
    # The 10-epoch pair with NovelD's own entropy cost (added 2026-12-25, session 37; its README: --entropy_cost
    # 0.0005): at 500k the 10-epoch NovelD's seed 1 held the key in 36 of 40 episodes, opened the locked door in 27,
    # sampling actions at 1.11 nats of entropy (ln 7 = 1.95). One change from the 10-epoch pair, ent_coef 0.01 ->
    # 0.0005, with its own plain PPO as the baseline.
    noveld_image_epochs10_ent0005: {bonus: {name: noveld, coef: 0.05, normalize_rewards: none, clip_rewards: 1.0, kwargs: {key: state}}, env.wrappers: [{sb3_intrinsic.wrappers.MiniGridStateKey: {}}], <<: *image_policy, algo.kwargs.n_epochs: 10, algo.kwargs.ent_coef: 0.0005}  # = configs/ladder/KeyCorridorS3R3_noveld_image_epochs10_ent0005.yaml
    none_image_epochs10_ent0005: {bonus: {name: none}, env.wrappers: [], <<: *image_policy, algo.kwargs.n_epochs: 10, algo.kwargs.ent_coef: 0.0005}  # its baseline = configs/ladder/KeyCorridorS3R3_none_image_epochs10_ent0005.yaml
    # The same NovelD with its weight decaying linearly from 0.05 to 0 over the 1M budget (added 2026-12-25, session
    # 38): the constant-weight cell read IQM 0.97 at 450k and 0.88 at 500k, seeds near the bar dipping and climbing
    # again. One change, bonus.schedule linear; its baseline is the ent_coef 0.0005 pair's plain PPO just above.
    noveld_lindecay_image_epochs10_ent0005: {bonus: {name: noveld, coef: 0.05, schedule: linear, final_coef: 0.0, normalize_rewards: none, clip_rewards: 1.0, kwargs: {key: state}}, env.wrappers: [{sb3_intrinsic.wrappers.MiniGridStateKey: {}}], <<: *image_policy, algo.kwargs.n_epochs: 10, algo.kwargs.ent_coef: 0.0005}  # = configs/ladder/KeyCorridorS3R3_noveld_lindecay_image_epochs10_ent0005.yaml
    # The ent_coef 0.0005 pair with PPO minibatches of 128 (added 2026-12-25, session 38): 10 epochs against 4 brought
    # every seed's first climb sooner; twice the gradient steps again (80 a rollout) to sharpen the policies that sat
    # just short of the bar at 500k. One change, batch_size 256 -> 128, with its own plain PPO as the baseline.
    noveld_image_epochs10_ent0005_batch128: {bonus: {name: noveld, coef: 0.05, normalize_rewards: none, clip_rewards: 1.0, kwargs: {key: state}}, env.wrappers: [{sb3_intrinsic.wrappers.MiniGridStateKey: {}}], <<: *image_policy, algo.kwargs.n_epochs: 10, algo.kwargs.ent_coef: 0.0005, algo.kwargs.batch_size: 128}  # = configs/ladder/KeyCorridorS3R3_noveld_image_epochs10_ent0005_batch128.yaml
    none_image_epochs10_ent0005_batch128: {bonus: {name: none}, env.wrappers: [], <<: *image_policy, algo.kwargs.n_epochs: 10, algo.kwargs.ent_coef: 0.0005, algo.kwargs.batch_size: 128}  # its baseline = configs/ladder/KeyCorridorS3R3_none_image_epochs10_ent0005_batch128.yaml
    # The count first, then NGU, then the baseline: the bonuses' seeds are the rung's answer, so they finish before
    # plain PPO's when the sweep runs in pieces (names, not order, identify runs, so --resume is unaffected).
    count: {}                                      # the base's state count = configs/ladder/KeyCorridorS3R3.yaml
    # The learned episodic bonus from observations alone (no state key), as on the DoorKey-8x8 and MultiRoom-N4-S5
    # rungs: NGU with configs/doorkey8x8_ngu.yaml's settings (reference settings, no tuned preset).
    ngu: {bonus: {name: ngu, coef: 0.01, normalize_rewards: true, kwargs: {lr: 1.0e-3}}, env.wrappers: []}  # = configs/ladder/KeyCorridorS3R3_ngu.yaml
    none: {bonus: {name: none}, env.wrappers: []}   # = configs/ladder/KeyCorridorS3R3_none.yaml
    # NovelD at its authors' settings (added 2026-12-24, session 29), written out: coef 0.05, no normaliser, the total
    # reward clipped to [-1, 1], its first-visit gate on the full state (`key: state`, as the authors' code counts the
    # grid), on the same image policy: the learned episodic bonus the NovelD and RIDE papers ran on KeyCorridor.
    noveld_image: {bonus: {name: noveld, coef: 0.05, normalize_rewards: none, clip_rewards: 1.0, kwargs: {key: state}}, env.wrappers: [{sb3_intrinsic.wrappers.MiniGridStateKey: {}}], <<: *image_policy}  # = configs/ladder/KeyCorridorS3R3_noveld_image.yaml
    # NovelD with its preset `keycorridor` (added 2026-12-24, session 33: tuned on this rung's image policy with seed 5,
    # benchmarks/results/tune/keycorridor_s3r3_noveld_image), validated on the rung's five seeds; none_image is its baseline.
    noveld_keycorridor_image: {bonus: {name: noveld, preset: keycorridor}, env.wrappers: [{sb3_intrinsic.wrappers.MiniGridStateKey: {}}], <<: *image_policy}  # = configs/ladder/KeyCorridorS3R3_noveld_keycorridor_image.yaml
  train.seed: [0, 1, 2, 3, 4]
