# The ladder's DoorKey-8x8 rung (issue 12): each variant x 5 seeds, 500k steps, evaluation without the bonus
# every 50k steps on 20 episodes (the policy samples its actions). The base is configs/ladder/DoorKey-8x8.yaml.
#   python -m sb3_intrinsic.sweep configs/ladder/sweeps/DoorKey-8x8.yaml --workers 2   # --resume continues, run by run
#   python -m sb3_intrinsic.report runs/ladder/DoorKey-8x8                             # baseline: the none variant
# A variant that sets `bonus` as one mapping replaces the base's whole bonus section (its coef, kwargs, preset);
# dotted keys (`bonus.coef: 0.02`) change that key only. Such a mapping naming `count` without coef or preset gets
# the built-in default's coef 0.5 and normalize_rewards return (count is the default's bonus), not count's
# reference 0.01: write them, or a preset. A learned bonus with its preset, for example:
#   noveld: {bonus: {name: noveld, preset: minigrid}}
base: ../DoorKey-8x8.yaml
sweep_dir: runs/ladder/DoorKey-8x8
overrides:
  logging.tensorboard: false
  logging.progress_bar: false
# Points run in the order listed (variant, then seed): the count first, the baseline next, NGU, ICM, then RND.
grid:
  variant:
    count: {}                                      # the base's state count = configs/ladder/DoorKey-8x8.yaml
    none: {bonus: {name: none}, env.wrappers: []}   # = configs/ladder/DoorKey-8x8_none.yaml
    # The learned episodic bonus, from observations alone (no state key): NGU with configs/doorkey8x8_ngu.yaml's
    # settings (reference settings; its tuned preset is the next variant), which solved MultiRoom-N4-S5 at 200k (benchmarks/results/checks/).
    ngu: {bonus: {name: ngu, coef: 0.01, normalize_rewards: true, kwargs: {lr: 1.0e-3}}, env.wrappers: []}  # = configs/ladder/DoorKey-8x8_ngu.yaml
    # NGU with its tuned preset `minigrid` (added 2026-12-22: tuned on MultiRoom-N4-S5, benchmarks/results/tune/multiroom_n4s5_ngu),
    # validated here on a task it was not tuned on.
    ngu_minigrid: {bonus: {name: ngu, preset: minigrid}, env.wrappers: []}  # = configs/ladder/DoorKey-8x8_ngu_minigrid.yaml
    # The lifelong learned bonus (no state key, nothing reset between episodes): ICM with configs/doorkey8x8_icm.yaml's
    # settings (coef 0.01, return-normalised, no clipping, lr 1e-3, beta 0.2; its tuned preset is the next variant). RLeXplore's ICM
    # reached 0.83 here at 1M. Listed last, so the three variants above keep their finished runs.
    icm: {bonus: {name: icm, coef: 0.01, normalize_rewards: true, clip_rewards: false, kwargs: {lr: 1.0e-3, beta: 0.2}}, env.wrappers: []}  # = configs/ladder/DoorKey-8x8_icm.yaml
    # ICM with its tuned preset `minigrid` (added 2026-12-23: tuned on MultiRoom-N4-S5, benchmarks/results/tune/multiroom_n4s5_icm),
    # validated here on a task it was not tuned on.
    icm_minigrid: {bonus: {name: icm, preset: minigrid}, env.wrappers: []}  # = configs/ladder/DoorKey-8x8_icm_minigrid.yaml
    # RND, the other lifelong learned bonus (added 2026-12-24), with its authors' settings: coef 0.5 (the RND code's
    # int_coef 1 to ext_coef 2), rewards divided by the running std of their return, lr 1e-4, 4 predictor epochs on all
    # of each rollout (RNDBonus's reference; the sweep of 2026-12 ran it at coef 0.01 and 400k: 0.00 on two seeds).
    rnd: {bonus: {name: rnd, coef: 0.5, normalize_rewards: return}, env.wrappers: []}  # = configs/ladder/DoorKey-8x8_rnd.yaml
  train.seed: [0, 1, 2, 3, 4]
