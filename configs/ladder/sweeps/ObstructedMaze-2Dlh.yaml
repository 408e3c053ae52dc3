# The ladder's ObstructedMaze-2Dlh rung (issue 12): each variant x 5 seeds, 5M steps, evaluation without the bonus
# every 50k steps on 20 episodes (the policy samples its actions). The base is configs/ladder/ObstructedMaze-2Dlh.yaml.
#   python -m sb3_intrinsic.sweep configs/ladder/sweeps/ObstructedMaze-2Dlh.yaml --workers 2   # --resume continues, run by run
#   python -m sb3_intrinsic.report runs/ladder/ObstructedMaze-2Dlh                             # baseline: the none variant
# A variant that sets `bonus` as one mapping replaces the base's whole bonus section (its coef, kwargs, preset);
# dotted keys (`bonus.coef: 0.02`) change that key only. Such a mapping naming `count` without coef or preset gets
# the built-in default's coef 0.5 and normalize_rewards return (count is the default's bonus), not count's
# reference 0.01: write them, or a preset. A learned bonus with its preset, for example:
#   noveld: {bonus: {name: noveld, preset: minigrid}}
base: ../ObstructedMaze-2Dlh.yaml
sweep_dir: runs/ladder/ObstructedMaze-2Dlh
overrides:
  logging.tensorboard: false
  logging.progress_bar: false
grid:
  variant:
    none: {bonus: {name: none}, env.wrappers: []}   # = configs/ladder/ObstructedMaze-2Dlh_none.yaml
    count: {}                                      # the base's state count = configs/ladder/ObstructedMaze-2Dlh.yaml
  train.seed: [0, 1, 2, 3, 4]
