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
    # The image-policy pair (added 2026-12-25, session 34): NovelD at its authors' settings, as KeyCorridorS4R3's
    # noveld_image (the learned episodic bonus of this rung), and plain PPO on the same policy.
    noveld_image: {bonus: {name: noveld, coef: 0.05, normalize_rewards: none, clip_rewards: 1.0, kwargs: {key: state}}, env.wrappers: [{sb3_intrinsic.wrappers.MiniGridStateKey: {}}],
                   <<: &image_policy {env.minigrid_obs: image, algo.kwargs.batch_size: 256, algo.kwargs.n_epochs: 4, algo.kwargs.learning_rate: 7.0e-4}}  # = configs/ladder/ObstructedMaze-2Dlh_noveld_image.yaml
    none_image: {bonus: {name: none}, env.wrappers: [], <<: *image_policy}  # = configs/ladder/ObstructedMaze-2Dlh_none_image.yaml
    none: {bonus: {name: none}, env.wrappers: []}   # = configs/ladder/ObstructedMaze-2Dlh_none.yaml
    count: {}                                      # the base's state count = configs/ladder/ObstructedMaze-2Dlh.yaml
  train.seed: [0, 1, 2, 3, 4]
