# The ladder's KeyCorridorS4R3 rung (issue 12): each variant x 5 seeds, 3M steps, evaluation without the bonus
# every 50k steps on 20 episodes (the policy samples its actions). The base is configs/ladder/KeyCorridorS4R3.yaml.
#   python -m sb3_intrinsic.sweep configs/ladder/sweeps/KeyCorridorS4R3.yaml --workers 2   # --resume continues, run by run
#   python -m sb3_intrinsic.report runs/ladder/KeyCorridorS4R3                             # baseline: the none variant
# A variant that sets `bonus` as one mapping replaces the base's whole bonus section (its coef, kwargs, preset);
# dotted keys (`bonus.coef: 0.02`) change that key only. Such a mapping naming `count` without coef or preset gets
# the built-in default's coef 0.5 and normalize_rewards return (count is the default's bonus), not count's
# reference 0.01: write them, or a preset. A learned bonus with its preset, for example:
#   noveld: {bonus: {name: noveld, preset: minigrid}}
base: ../KeyCorridorS4R3.yaml
sweep_dir: runs/ladder/KeyCorridorS4R3
overrides:
  logging.tensorboard: false
  logging.progress_bar: false
grid:
  variant:
    # The image-policy pair first (added 2026-12-22, session 19): NGU on the image observation + MiniGrid CNN with PPO
    # batch 256, 4 epochs, lr 7e-4, the best of the KeyCorridorS3R3 rung (IQM 0.95 at 1M), and its plain PPO on the
    # same policy (the report compares each variant with the plain one of its own policy). The flat pair below was not
    # run: the count misses KeyCorridorS3R3 (it never learns to put the key down, benchmarks/results/keycorridor_count_keys/).
    ngu_image: {bonus: {name: ngu, coef: 0.01, normalize_rewards: true, kwargs: {lr: 1.0e-3}}, env.wrappers: [],
                <<: &image_policy {env.minigrid_obs: image, algo.kwargs.batch_size: 256, algo.kwargs.n_epochs: 4, algo.kwargs.learning_rate: 7.0e-4}}  # = configs/ladder/KeyCorridorS4R3_ngu_image.yaml
    none_image: {bonus: {name: none}, env.wrappers: [], <<: *image_policy}  # = configs/ladder/KeyCorridorS4R3_none_image.yaml
    # NGU's `keycorridor` preset (coef 0.048, lr 2.0e-3; tuned on KeyCorridorS3R3's image policy, where it read IQM 0.52
    # at 500k and 1.00 at 1M against the reference's 0.37 and 0.95): its check on a task it was not tuned on (added
    # 2026-12-24, session 27).
    ngu_keycorridor_image: {bonus: {name: ngu, preset: keycorridor}, env.wrappers: [], <<: *image_policy}  # = configs/ladder/KeyCorridorS4R3_ngu_keycorridor_image.yaml
    # NovelD's `keycorridor` preset (coef 0.020, RND lr 3.4e-5; tuned on KeyCorridorS3R3's image policy): its check on a
    # task it was not tuned on (added 2026-12-24, session 33).
    noveld_keycorridor_image: {bonus: {name: noveld, preset: keycorridor}, env.wrappers: [{sb3_intrinsic.wrappers.MiniGridStateKey: {}}], <<: *image_policy}  # = configs/ladder/KeyCorridorS4R3_noveld_keycorridor_image.yaml
    # NovelD at its authors' settings, as the rung below's noveld_image (added 2026-12-25, session 33), beside its preset.
    noveld_image: {bonus: {name: noveld, coef: 0.05, normalize_rewards: none, clip_rewards: 1.0, kwargs: {key: state}}, env.wrappers: [{sb3_intrinsic.wrappers.MiniGridStateKey: {}}], <<: *image_policy}  # = configs/ladder/KeyCorridorS4R3_noveld_image.yaml
    none: {bonus: {name: none}, env.wrappers: []}   # = configs/ladder/KeyCorridorS4R3_none.yaml
    count: {}                                      # the base's state count = configs/ladder/KeyCorridorS4R3.yaml
  train.seed: [0, 1, 2, 3, 4]
