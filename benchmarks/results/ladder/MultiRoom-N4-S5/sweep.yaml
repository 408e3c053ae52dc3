# The ladder's MultiRoom-N4-S5 rung (issue 12): each variant x 5 seeds, 500k steps, evaluation without the bonus
# every 50k steps on 20 episodes (the policy samples its actions). The base is configs/ladder/MultiRoom-N4-S5.yaml.
#   python -m sb3_intrinsic.sweep configs/ladder/sweeps/MultiRoom-N4-S5.yaml --workers 2   # --resume continues, run by run
#   python -m sb3_intrinsic.report runs/ladder/MultiRoom-N4-S5                             # baseline: the none variant
# A variant that sets `bonus` as one mapping replaces the base's whole bonus section (its coef, kwargs, preset);
# dotted keys (`bonus.coef: 0.02`) change that key only. Such a mapping naming `count` without coef or preset gets
# the built-in default's coef 0.5 and normalize_rewards return (count is the default's bonus), not count's
# reference 0.01: write them, or a preset. A learned bonus with its preset, for example:
#   noveld: {bonus: {name: noveld, preset: minigrid}}
base: ../MultiRoom-N4-S5.yaml
sweep_dir: runs/ladder/MultiRoom-N4-S5
overrides:
  logging.tensorboard: false
  logging.progress_bar: false
grid:
  variant:
    count: {}                                      # the base's state count = configs/ladder/MultiRoom-N4-S5.yaml
    none: {bonus: {name: none}, env.wrappers: []}   # = configs/ladder/MultiRoom-N4-S5_none.yaml
    # The learned episodic bonus from observations alone (no state key), as on DoorKey-8x8's rung: NGU with
    # configs/doorkey8x8_ngu.yaml's settings (no tuned preset yet). Issue 12's seed-0 run reached 1.00 at 200k; here seed 0
    # was the slowest of five (0.95 at 350k), IQM 0.97 at 200k (benchmarks/results/ladder/MultiRoom-N4-S5).
    ngu: {bonus: {name: ngu, coef: 0.01, normalize_rewards: true, kwargs: {lr: 1.0e-3}}, env.wrappers: []}  # = configs/ladder/MultiRoom-N4-S5_ngu.yaml
    # The count with the preset tuned on this task (benchmarks/results/tune/multiroom_n4s5_count_state), after the rest.
    count_multiroom: {bonus.preset: multiroom}      # = configs/ladder/MultiRoom-N4-S5_count_multiroom.yaml
    # The lifelong learned bonus (no state key), as on DoorKey-8x8's rung: ICM with configs/doorkey8x8_icm.yaml's settings.
    icm: {bonus: {name: icm, coef: 0.01, normalize_rewards: true, clip_rewards: false, kwargs: {lr: 1.0e-3, beta: 0.2}}, env.wrappers: []}  # = configs/ladder/MultiRoom-N4-S5_icm.yaml
    # ICM with its preset `minigrid` (added 2026-12-23), tuned on this task's seed 0 (benchmarks/results/tune/multiroom_n4s5_icm):
    # seeds 1-4 say whether the tuned setting holds beyond the seed it was chosen on.
    icm_minigrid: {bonus: {name: icm, preset: minigrid}, env.wrappers: []}  # = configs/ladder/MultiRoom-N4-S5_icm_minigrid.yaml
    # RND, the other lifelong learned bonus (added 2026-12-24), with its authors' settings as on DoorKey-8x8's rung:
    # coef 0.5, rewards divided by the running std of their return, lr 1e-4, 4 predictor epochs on all of each rollout.
    rnd: {bonus: {name: rnd, coef: 0.5, normalize_rewards: return}, env.wrappers: []}  # = configs/ladder/MultiRoom-N4-S5_rnd.yaml
  train.seed: [0, 1, 2, 3, 4]
