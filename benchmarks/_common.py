"""What the benchmark programs that keep a ``runs.jsonl`` share: their output options, the loop that runs, times
and records each job, and reading the records back for the report.

Each program (``deep_sea.py``, ``noisy_tv.py``, ``seed_gridworld.py``) appends one JSON line per run to
``<out>/runs.jsonl`` and rebuilds its report from that file, so several invocations (other seeds, other agents)
add up, and ``--report-only`` rebuilds the report without training. The programs import this module as
``_common`` (they are run as scripts, ``python benchmarks/<name>.py``, so their folder is on ``sys.path``).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable

import torch as th

RUNS_FILE = "runs.jsonl"


#: MiniGrid observation wrappers by ``--obs`` name: the 7x7x3 grid of codes, or that grid and the mission flattened
#: into one uint8 vector of 2,835 (what an MLP reads).
OBS_WRAPPERS = ("image", "flat")


def minigrid_wrapper(obs: str) -> Callable[[Any], Any]:
    """The MiniGrid observation wrapper named by ``obs`` (see :data:`OBS_WRAPPERS`)."""
    from minigrid.wrappers import FlatObsWrapper, ImgObsWrapper

    if obs not in OBS_WRAPPERS:
        raise ValueError(f"obs must be one of {OBS_WRAPPERS}, got {obs!r}")
    return ImgObsWrapper if obs == "image" else FlatObsWrapper


def add_output_arguments(parser: argparse.ArgumentParser, results_name: str) -> None:
    """``--out`` (default ``benchmarks/results/<results_name>``) and ``--report-only``."""
    parser.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "results", results_name))
    parser.add_argument("--report-only", action="store_true", help=f"rebuild the report from <out>/{RUNS_FILE}")


def prepare(args: argparse.Namespace) -> None:
    """One torch thread (small networks on two cores run fastest so) and the output folder."""
    th.set_num_threads(1)
    os.makedirs(args.out, exist_ok=True)


@dataclass
class Job:
    """One run: ``run()`` returns its results; its record is ``{**fields, "wall_s": ..., **extra, **results}``."""

    fields: dict[str, Any]
    run: Callable[[], dict[str, Any]]
    extra: dict[str, Any] = field(default_factory=dict)


def record_runs(out: str, jobs: Iterable[Job], describe: Callable[[dict[str, Any]], str]) -> None:
    """Run each job in turn, append its record to ``<out>/runs.jsonl`` at once (a killed invocation keeps the
    runs it finished), and print ``describe(record)``."""
    for job in jobs:
        start = time.perf_counter()
        result = job.run()
        record = {**job.fields, "wall_s": time.perf_counter() - start, **job.extra, **result}
        with open(os.path.join(out, RUNS_FILE), "a") as f:
            f.write(json.dumps(record) + "\n")
        print(describe(record), flush=True)


def load_runs(
    path: str, key: Callable[[dict[str, Any]], tuple], config_of: Callable[[dict[str, Any]], str]
) -> dict[tuple, dict[str, Any]]:
    """The records of ``path`` by ``key(record)``, the latest of each key, made with the current settings.

    A record whose ``config`` fingerprint differs from ``config_of(record)`` was made with other
    hyperparameters: it stays in the file and is left out of the report.
    """
    runs: dict[tuple, dict[str, Any]] = {}
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                record = json.loads(line)
                if record.get("config") != config_of(record):
                    continue
                runs[key(record)] = record  # latest wins
    return runs
