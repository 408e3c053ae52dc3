# The ladder's DoorKey-16x16 rung (issue 12): each variant x 5 seeds, 2M steps, evaluation without the bonus
# every 50k steps on 20 episodes (the policy samples its actions). The base is configs/ladder/DoorKey-16x16.yaml.
#   python -m sb3_intrinsic.sweep configs/ladder/sweeps/DoorKey-16x16.yaml --workers 2   # --resume continues, run by run
#   python -m sb3_intrinsic.report runs/ladder/DoorKey-16x16                             # baseline: the none variant
# A variant that sets `bonus` as one mapping replaces the base's whole bonus section (its coef, kwargs, preset);
# dotted keys (`bonus.coef: 0.02`) change that key only. Such a mapping naming `count` without coef or preset gets
# the built-in default's coef 0.5 and normalize_rewards return (count is the default's bonus), not count's
# reference 0.01: write them, or a preset. A learned bonus with its preset, for example:
#   noveld: {bonus: {name: noveld, preset: minigrid}}
base: ../DoorKey-16x16.yaml
sweep_dir: runs/ladder/DoorKey-16x16
overrides:
  logging.tensorboard: false
  logging.progress_bar: false
grid:
  variant:
    # The image-policy pair (added 2026-12-18, session 12), first: the flat policy's count seed 0 reached 0.85 at 750k
    # and fell to 0.05 at 900k. On MultiRoom-N6 the image observation + MiniGrid CNN with PPO batch 256, 4 epochs,
    # lr 7e-4 turned NGU's misses into 0.95+ (configs/ladder/sweeps/MultiRoom-N6.yaml), so the count runs on that
    # policy too, with plain PPO on the same policy as its baseline (the report compares each variant with the plain
    # one of its own policy). &image_policy: the four settings the pair shares.
    count_image: {<<: &image_policy {env.minigrid_obs: image, algo.kwargs.batch_size: 256, algo.kwargs.n_epochs: 4, algo.kwargs.learning_rate: 7.0e-4}}  # = configs/ladder/DoorKey-16x16_count_image.yaml
    none_image: {bonus: {name: none}, env.wrappers: [], <<: *image_policy}  # = configs/ladder/DoorKey-16x16_none_image.yaml
    # Then the flat policy's count: its seeds are the rung's answer, so they finish before plain PPO's when the sweep runs in
    # pieces (names, not order, identify runs, so --resume is unaffected).
    count: {}                                      # the base's state count = configs/ladder/DoorKey-16x16.yaml
    # The flat count with the agent's heading in its view (added 2026-12-19, session 13): at the gamma-0.99 count's peak
    # (seed 1, 1.25M) the sampled policy had the key by step 24 and the door open by step 172 but reached the goal at
    # step 603 (medians of 20 episodes, benchmarks/doorkey_stages.py): the last leg, to a goal always in the bottom-right corner, is a search, as
    # FlatObsWrapper drops MiniGrid's `direction` and every heading's view looks alike.
    # (A longer discount, gamma 0.999, was tried first and dropped: seed 0 read 0.00-0.45 to 1.55M (stopped there), seed 1
    # 0.00-0.30 to 800k; benchmarks/results/ladder/README.md, DoorKey-16x16.)
    count_compass: {env.wrappers: [{sb3_intrinsic.wrappers.MiniGridStateKey: {fields: [position, direction, carrying, doors]}}, sb3_intrinsic.envs.minigrid_compass.MiniGridCompass]}  # = configs/ladder/DoorKey-16x16_count_compass.yaml
    none_compass: {bonus: {name: none}, env.wrappers: [sb3_intrinsic.envs.minigrid_compass.MiniGridCompass]}  # its baseline = configs/ladder/DoorKey-16x16_none_compass.yaml
    none: {bonus: {name: none}, env.wrappers: []}   # = configs/ladder/DoorKey-16x16_none.yaml
  train.seed: [0, 1, 2, 3, 4]
