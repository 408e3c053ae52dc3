base: ../../../configs/doorkey8x8_none.yaml
sweep_dir: runs/sweeps/doorkey8x8_all_bonuses
overrides:
  train.total_timesteps: 400000
  train.eval_freq: 50000
  train.n_eval_episodes: 10
  train.checkpoint_freq: 100000
  logging.progress_bar: false
grid:
  train.seed:
  - 2
  bonus:
    none:
      bonus.name: none
      bonus.kwargs: {}
    count_episodic:
      bonus.name: count
      bonus.coef: 0.005
      bonus.normalize_rewards: false
      bonus.kwargs:
        episodic: true
    icm:
      bonus.name: icm
      bonus.coef: 0.01
      bonus.normalize_rewards: true
      bonus.kwargs:
        lr: 0.001
    re3:
      bonus.name: re3
      bonus.coef: 0.01
      bonus.normalize_rewards: true
      bonus.kwargs: {}
    ngu:
      bonus.name: ngu
      bonus.coef: 0.01
      bonus.normalize_rewards: true
      bonus.kwargs:
        lr: 0.001
