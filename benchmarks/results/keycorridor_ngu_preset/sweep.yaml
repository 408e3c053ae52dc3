# Why NGU's preset `minigrid` slows on KeyCorridorS3R3's image policy (issue 12): a one-seed probe, not the ladder's
# protocol (5 seeds). The preset changes two things against NGU's reference settings there
# (configs/ladder/KeyCorridorS3R3_ngu_image.yaml: coef 0.01, lr 1e-3; both divide by the return's running std): the
# coef, 0.0955, and the networks' lr, 2.9e-4. On seed 4 the reference read 1.00 from 550k and the preset 0.00 at every
# evaluation to 1M (configs/ladder/KeyCorridorS3R3_ngu_minigrid_image.yaml, benchmarks/results/ladder/KeyCorridorS3R3/).
# Each variant here puts one of the two back to the reference value, everything else as the ladder's preset cell:
#   ref_lr    the preset's coef 0.0955 with the reference lr 1e-3
#   ref_coef  the reference coef 0.01 with the preset's lr 2.9e-4
#   python -m sb3_intrinsic.sweep configs/sweeps/keycorridor_ngu_preset.yaml --workers 2   # --resume continues
#   python -m sb3_intrinsic.report runs/sweeps/keycorridor_ngu_preset --threshold 0.95
base: ../ladder/KeyCorridorS3R3_ngu_minigrid_image.yaml
sweep_dir: runs/sweeps/keycorridor_ngu_preset
grid:
  variant:
    ref_lr: {bonus.kwargs.lr: 1.0e-3}
    ref_coef: {bonus.coef: 0.01}
  train.seed: [4]
