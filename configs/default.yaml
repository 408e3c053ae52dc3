# Built-in default of `python -m sb3_intrinsic.train` (no arguments). PROVISIONAL: being measured.
env:
  id: MiniGrid-DoorKey-6x6-v0
  n_envs: 8
algo:
  name: PPO
  policy: auto
  kwargs:
    n_steps: 128
    batch_size: 256
    n_epochs: 4
    learning_rate: 7.0e-4
    ent_coef: 0.01
bonus:
  name: count
  coef: 0.005
train:
  total_timesteps: 150000
  seed: 0
