# The `count` preset `deepsea_dqn` (tuned on deep sea 20, seeds 0-1) against plain DQN on deep sea 24: same config,
# seeds and budget (configs/deepsea24_dqn_count.yaml; 36,000 steps, evaluation every 3,600 on 10 greedy episodes).
#   python -m sb3_intrinsic.sweep configs/sweeps/deepsea24_dqn_count_vs_none.yaml --workers 2
#   python -m sb3_intrinsic.report runs/sweeps/deepsea24_dqn_count_vs_none --threshold 1.0
base: ../deepsea24_dqn_count.yaml
sweep_dir: runs/sweeps/deepsea24_dqn_count_vs_none
grid:
  variant:
    deepsea_dqn: {}                    # the base: count with the preset
    none: {bonus: {name: none}}        # plain DQN
  train.seed: [0, 1, 2, 3, 4]
