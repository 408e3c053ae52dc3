import os

import torch as th

# Small networks on two cores run fastest with one torch thread per process (measured: see README).
th.set_num_threads(1)
os.environ.setdefault("MPLBACKEND", "Agg")
