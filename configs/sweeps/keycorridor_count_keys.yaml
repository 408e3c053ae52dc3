# Why the state count misses on KeyCorridorS3R3 (issue 12), one seed each, 500k steps: a diagnostic, not the
# ladder's protocol (which is 5 seeds at 1M, configs/ladder/sweeps/KeyCorridorS3R3.yaml). The base is the ladder's
# count cell, configs/ladder/KeyCorridorS3R3.yaml (preset `minigrid`: 0.0125/sqrt(N), one lifelong table shared by the
# 8 envs, key (position, direction, carrying, doors)). Each variant changes one thing:
#   coef028   0.028/sqrt(N): about what a 20-line Gymnasium wrapper pays early on at 0.01, since it keeps one table
#             per env copy (8 envs: N_env ~ N/8, 0.01/sqrt(N/8) = 0.028/sqrt(N)); the issue reports 0.81 @1M for it
#   multiroom the preset `multiroom` (0.004/sqrt(N)): a third of the weight
#   no_doors  the key without the doors' states: opening or closing one of the 7 doors is no longer a new state
#   python -m sb3_intrinsic.sweep configs/sweeps/keycorridor_count_keys.yaml --workers 2   # --resume continues
#   python -m sb3_intrinsic.report runs/sweeps/keycorridor_count_keys --threshold 0.95
base: ../ladder/KeyCorridorS3R3.yaml
sweep_dir: runs/sweeps/keycorridor_count_keys
overrides:
  train.total_timesteps: 500000
  logging.tensorboard: false
  logging.progress_bar: false
grid:
  variant:
    minigrid: {}
    coef028: {bonus.coef: 0.028}
    multiroom: {bonus: {name: count, preset: multiroom}}
    no_doors: {env.wrappers: [{sb3_intrinsic.wrappers.MiniGridStateKey: {fields: [position, direction, carrying]}}]}
  train.seed: [0]
