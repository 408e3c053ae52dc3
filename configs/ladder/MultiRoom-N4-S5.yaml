# The ladder's MultiRoom-N4-S5 rung (issue 12), one cell of its table: PPO with the count's tuned preset on MiniGrid's
# state, 500k steps. PPO and env as configs/doorkey8x8_count_state.yaml (the "20-line" baseline's settings:
# FlatObsWrapper + MlpPolicy, 8 envs, n_steps 128, batch 64, 10 epochs, lr 2.5e-4, ent 0.01), env.id changed.
# MiniGrid-MultiRoom-N4-S5-v1 is the four-room layout (-v0 generates six rooms: minigrid's own kwargs).
# Target (issue 12, 5 seeds): >= 0.95 by 200k.
#   python -m sb3_intrinsic.train --config configs/ladder/MultiRoom-N4-S5.yaml --set train.seed=1
# Its plain-PPO twin: configs/ladder/MultiRoom-N4-S5_none.yaml; the rung's sweep (5 seeds of both):
# configs/ladder/sweeps/MultiRoom-N4-S5.yaml.
# The bonus is the count's tuned preset `minigrid` (benchmarks/results/tune/doorkey8x8_count_state: 0.0125 /
# sqrt(N(state)), lifelong, no normalisation, no clipping; tuned on DoorKey-8x8 seed 0, 200k), counting the key of
# the wrapper below; a key written here would win over the preset's.
# The rung's best config so far (its figures beside the others': benchmarks/results/ladder/table.md):
# configs/ladder/MultiRoom-N4-S5_count_multiroom.yaml; without a state key, configs/ladder/MultiRoom-N4-S5_ngu.yaml
# (episodic) and configs/ladder/MultiRoom-N4-S5_icm_minigrid.yaml (lifelong), both IQM >= 0.95 at 200k.
env:
  id: MiniGrid-MultiRoom-N4-S5-v1
  n_envs: 8
  vec_env_class: dummy
  minigrid_obs: flat         # FlatObsWrapper + MlpPolicy
  wrappers:                  # the key counted: (position, direction, carried object, door states)
    - sb3_intrinsic.wrappers.MiniGridStateKey: {fields: [position, direction, carrying, doors]}
algo:
  name: PPO
  policy: auto               # MlpPolicy for flat observations
  kwargs:
    n_steps: 128
    batch_size: 64
    n_epochs: 10
    learning_rate: 2.5e-4
    gamma: 0.99
    gae_lambda: 0.95
    ent_coef: 0.01
    clip_range: 0.2
bonus:
  name: count
  preset: minigrid
train:
  total_timesteps: 500000
  seed: 0
  eval_freq: 50000           # evaluation without the bonus every 50k steps
  n_eval_episodes: 20
  eval_deterministic: false  # the policy samples its actions (a greedy MiniGrid policy often loops forever)
  checkpoint_freq: 100000
logging:
  run_dir: runs
  tensorboard: false
  progress_bar: false
