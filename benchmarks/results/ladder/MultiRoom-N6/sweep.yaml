# The ladder's MultiRoom-N6 rung (issue 12): each variant x 5 seeds, 2M steps, evaluation without the bonus
# every 50k steps on 20 episodes (the policy samples its actions). The base is configs/ladder/MultiRoom-N6.yaml.
#   python -m sb3_intrinsic.sweep configs/ladder/sweeps/MultiRoom-N6.yaml --workers 2   # --resume continues, run by run
#   python -m sb3_intrinsic.report runs/ladder/MultiRoom-N6                             # baseline: the none variant
# A variant that sets `bonus` as one mapping replaces the base's whole bonus section (its coef, kwargs, preset);
# dotted keys (`bonus.coef: 0.02`) change that key only. Such a mapping naming `count` without coef or preset gets
# the built-in default's coef 0.5 and normalize_rewards return (count is the default's bonus), not count's
# reference 0.01: write them, or a preset. A learned bonus with its preset, for example:
#   noveld: {bonus: {name: noveld, preset: minigrid}}
base: ../MultiRoom-N6.yaml
sweep_dir: runs/ladder/MultiRoom-N6
overrides:
  logging.tensorboard: false
  logging.progress_bar: false
grid:
  variant:
    # The image-policy pair (added 2026-12-18, session 11), first: the flat policy below (FlatObsWrapper + MLP, PPO
    # batch 64, 10 epochs) is the rung's protocol for every other variant, but with it NGU reached only 0.35 and 0.05
    # at 1M, where the diagnostic configs/sweeps/multiroom_n6_ngu_policy.yaml (this ngu_image, seeds 0 and 1) read
    # 0.95 and 1.00. So NGU also runs on the image observation + MiniGrid CNN with PPO batch 256, 4 epochs, lr 7e-4,
    # and plain PPO on that same policy is its baseline (none_image), not the flat none: the report compares each
    # policy's variants with their own plain PPO. Seeds 0 and 1 of ngu_image are the diagnostic's run folders, copied
    # (their config.yaml matches this point's but for run_dir and run_name), not rerun.
    # &image_policy: the image observation + MiniGrid CNN and PPO batch 256, 4 epochs, lr 7e-4, shared by the pair.
    ngu_image: {bonus: {name: ngu, coef: 0.01, normalize_rewards: true, kwargs: {lr: 1.0e-3}}, env.wrappers: [],
                <<: &image_policy {env.minigrid_obs: image, algo.kwargs.batch_size: 256, algo.kwargs.n_epochs: 4, algo.kwargs.learning_rate: 7.0e-4}}  # = configs/ladder/MultiRoom-N6_ngu_image.yaml
    none_image: {bonus: {name: none}, env.wrappers: [], <<: *image_policy}  # = configs/ladder/MultiRoom-N6_none_image.yaml
    # NGU with its tuned preset `minigrid` (added 2026-12-23: tuned on MultiRoom-N4-S5, benchmarks/results/tune/multiroom_n4s5_ngu)
    # on the same image policy, validated here on a task it was not tuned on; none_image is its baseline too.
    ngu_minigrid_image: {bonus: {name: ngu, preset: minigrid}, env.wrappers: [], <<: *image_policy}  # = configs/ladder/MultiRoom-N6_ngu_minigrid_image.yaml
    # ICM with its tuned preset `minigrid` (added 2026-12-24, session 25: tuned on MultiRoom-N4-S5's flat policy,
    # benchmarks/results/tune/multiroom_n4s5_icm): the rung's lifelong learned bonus (no state key), which it lacked,
    # on the same image policy; none_image is its baseline too.
    icm_minigrid_image: {bonus: {name: icm, preset: minigrid}, env.wrappers: [], <<: *image_policy}  # = configs/ladder/MultiRoom-N6_icm_minigrid_image.yaml
    # The bonuses first, the baseline last: the bonuses' seeds are the rung's answer, so they finish before plain
    # PPO's when the sweep runs in pieces (names, not order, identify runs, so --resume is unaffected). On 2026-12-18
    # NGU's seeds 0 and 1 ran first (0.35 and 0.05 at 1M), then the count preset tuned on MultiRoom-N4-S5 (seeds 0
    # and 1: 0.00 at 1.3M, after 0.25-0.30 at 200-300k); NGU, the one still learning (0.5-0.6 of its training
    # episodes reaching the goal at 2M), then went first again for its seeds 2-4.
    # The learned episodic bonus from observations alone (no state key), which met MultiRoom-N4-S5's target: NGU with
    # configs/doorkey8x8_ngu.yaml's settings (reference settings, no tuned preset).
    ngu: {bonus: {name: ngu, coef: 0.01, normalize_rewards: true, kwargs: {lr: 1.0e-3}}, env.wrappers: []}  # = configs/ladder/MultiRoom-N6_ngu.yaml
    # The count with the preset tuned on MultiRoom-N4-S5 (benchmarks/results/tune/multiroom_n4s5_count_state), on a
    # task it was not tuned on.
    count_multiroom: {bonus.preset: multiroom}      # = configs/ladder/MultiRoom-N6_count_multiroom.yaml
    count: {}                                      # the base's state count = configs/ladder/MultiRoom-N6.yaml
    none: {bonus: {name: none}, env.wrappers: []}   # = configs/ladder/MultiRoom-N6_none.yaml
  train.seed: [0, 1, 2, 3, 4]
