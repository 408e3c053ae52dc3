"""``python -m sb3_intrinsic.sweep SWEEP.yaml``: a grid of training runs, on one machine or a Ray cluster.

A sweep file names a base config and a grid::

    base: ../default.yaml            # relative to this file; "default" is the built-in default
    sweep_dir: runs/sweeps/minigrid  # each point is a run folder in here
    overrides:                       # for every point
      train.total_timesteps: 500000
    grid:                            # the product of the axes, in this order
      env.id: [MiniGrid-DoorKey-8x8-v0, MiniGrid-DoorKey-16x16-v0]   # a key path and its values
      bonus:                                                          # a named axis: label -> overrides
        none: {bonus.name: none}
        count_episodic: {bonus.name: count, bonus.kwargs: {episodic: true}}
      train.seed: [0, 1, 2]

Every point is checked before any runs. ``--resume`` continues a sweep: finished points are skipped, the others
resume from their last checkpoint; ``--only 'variant-count__seed-1'`` (shell-style patterns of point names,
repeatable) runs a piece of it, the same points in the same folders. A failing point is recorded (``error.txt`` in
its folder) and the rest go on; ``summary.csv`` has one row per point (status ``finished``, ``failed``, ``unfinished``:
started, with ``steps`` at its last checkpoint, or ``not run``), and the exit status is 1 if any point failed.
Workers die with the sweep, even when it is killed with SIGKILL, and each run folder takes one writer at a time (see
:func:`runs.run_lock`).
"""

from __future__ import annotations

import argparse
import csv
import ctypes
import fnmatch
import io
import itertools
import multiprocessing
import os
import re
import signal
import sys
import threading
import time
import traceback
from dataclasses import dataclass, field
from multiprocessing.connection import wait
from pathlib import Path
from typing import Any, Sequence

from sb3_intrinsic import runs
from sb3_intrinsic.experiments.config import build, config_from_dict, default_config_text, parse_yaml, read_yaml_file
from sb3_intrinsic.experiments.schema import Config, ConfigError

# Axes that are not "the method": the report groups runs by env and by every other axis's label.
ENV_KEY, SEED_KEY = "env.id", "train.seed"
SUMMARY_COLUMNS = ("name", "status", "env_id", "variant", "seed", "final_success_rate", "final_return", "steps",
                   "steps_per_s", "wall_time_s", "error", "run_dir")  # fmt: skip


class SweepError(Exception):
    """A user mistake about a sweep (one line on stderr, exit status 2)."""


@dataclass
class SweepConfig:
    base: str = "default"
    """The config every point starts from, relative to the sweep file; ``default``: the built-in default."""
    sweep_dir: str = ""
    """Folder of the sweep's run folders; empty: ``runs/sweeps/<sweep file name>``."""
    overrides: dict[str, Any] = field(default_factory=dict)
    """Key path -> value for every point (``train.total_timesteps: 500000``)."""
    grid: dict[str, Any] = field(default_factory=dict)
    """Axes: ``key.path: [values]``, or ``axis_name: {label: {key.path: value, ...}}`` for values set together."""


@dataclass
class Point:
    name: str
    labels: dict[str, str]
    assignments: list[tuple[str, Any, str]]
    variant: str
    config: Config | None = None

    def record(self) -> dict[str, Any]:
        return {"name": self.name, "labels": self.labels, "variant": self.variant,
                "overrides": {key: value for key, value, _ in self.assignments}}  # fmt: skip


def _safe(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._+-]+", "_", text).strip("_") or "_"


def _short(key: str) -> str:
    """``train.seed`` -> ``seed``; ``bonus.name`` -> ``bonus``, ``env.id`` -> ``env``."""
    parts = key.split(".")
    return parts[-2] if len(parts) > 1 and parts[-1] in ("name", "id") else parts[-1]


def expand_grid(grid: dict[str, Any], source: str = "sweep") -> list[Point]:
    """The points of a grid, in product order; names say each axis's label.

    >>> points = expand_grid({"bonus": {"none": {"bonus.name": "none"}, "count": {"bonus.name": "count"}},
    ...                       "train.seed": [0, 1]})
    >>> [p.name for p in points]
    ['bonus-none__seed-0', 'bonus-none__seed-1', 'bonus-count__seed-0', 'bonus-count__seed-1']
    >>> points[2].assignments, points[2].variant
    ([('bonus.name', 'count', 'sweep: grid.bonus.count'), ('train.seed', 0, 'sweep: grid.train.seed')], 'count')
    """
    axes = []
    short_names = [_short(key) if isinstance(values, list) else key for key, values in grid.items()]
    for (key, values), short in zip(grid.items(), short_names):
        if short_names.count(short) > 1:
            short = key.replace(".", "_")
        if isinstance(values, list):
            if not values:
                raise ConfigError(f"grid.{key}", "an axis needs at least one value, got []", source)
            options = [(str(v), [(key, v, f"{source}: grid.{key}")]) for v in values]
        elif isinstance(values, dict) and values:
            options = []
            for label, sets in values.items():
                if not isinstance(sets, dict):
                    raise ConfigError(f"grid.{key}.{label}", f"expected a mapping of key paths to values, got {sets!r}", source)
                options.append((str(label), [(k, v, f"{source}: grid.{key}.{label}") for k, v in sets.items()]))
        else:
            raise ConfigError(f"grid.{key}", f"expected a list of values or a mapping of labels, got {values!r}", source)
        # An axis that sets the env or the seed is not "the method" (a named env axis may carry per-env budgets).
        method = not any(k in (ENV_KEY, SEED_KEY) for _, sets in options for k, _, _ in sets)
        axes.append((key, short, options, method))
    points = []
    for combo in itertools.product(*(options for _, _, options, _ in axes)):
        labels = {key: label for (key, _, _, _), (label, _) in zip(axes, combo)}
        name = "__".join(f"{short}-{_safe(label)}" for (_, short, _, _), (label, _) in zip(axes, combo)) or "point"
        variant = "+".join(label for (_, _, _, method), (label, _) in zip(axes, combo) if method)
        assignments = [a for _, sets in combo for a in sets]
        points.append(Point(name, labels, assignments, variant))
    return points


def load_sweep(path: str | Path, sweep_dir: str | None = None) -> tuple[Path, list[Point]]:
    """Read a sweep file and build (and check) the config of every point."""
    path = Path(path)
    spec: SweepConfig = build(SweepConfig, read_yaml_file(path))
    if spec.base == "default":
        base_source, base = "<built-in default.yaml>", parse_yaml(default_config_text(), "<built-in default.yaml>")
    else:
        base_path = (path.parent / spec.base).resolve() if not Path(spec.base).is_absolute() else Path(spec.base)
        base_source, base = str(base_path), read_yaml_file(base_path)
    root = Path(sweep_dir or spec.sweep_dir or Path("runs") / "sweeps" / path.stem)
    common = [(key, value, f"{path}: overrides.{key}") for key, value in spec.overrides.items()]
    points = expand_grid(spec.grid, str(path))
    for point in points:
        where = [(k, v, f"{path}: sweep_dir") for k, v in (("logging.run_dir", str(root)), ("logging.run_name", point.name))]
        point.assignments = common + point.assignments
        point.config = config_from_dict(base, base_source, assignments=point.assignments + where)
        if not point.variant:
            point.variant = point.config.bonus.name
    names = [p.name for p in points]
    if len(set(names)) != len(names):
        raise ConfigError("grid", f"two points would share a run folder: {sorted({n for n in names if names.count(n) > 1})}", str(path))
    return root, points


# -- running one point (in a worker process) -----------------------------------------------------------------------
def run_point(config: Config, run_dir: str, point: dict[str, Any]) -> dict[str, Any]:
    """Train one point, resuming whatever its folder holds; never raises: a failure is returned and written."""
    from sb3_intrinsic.experiments.train import run_training

    try:
        summary = run_training(config, run_dir, resume=True, point=point, quiet=True)
        return {"status": "finished", **summary}
    except Exception as exc:  # noqa: BLE001  (any failure of a point is recorded; the sweep goes on)
        if isinstance(exc, runs.RunLocked):  # the folder is another process's: write nothing into it
            return {"status": "failed", "error": " ".join(f"{type(exc).__name__}: {exc}".split())}
        return {"status": "failed", "error": record_failure(run_dir, exc)}


def record_failure(run_dir: str | Path, exc: BaseException) -> str:
    """Write ``error.txt`` (the one-line message, then the traceback) into ``run_dir``; return the message.

    Call it in the ``except`` block that caught ``exc``, so the traceback is the one being handled. On a full disk
    nothing is written, and the returned line still says what happened.
    """
    if isinstance(exc, ConfigError) and exc.source == "config":  # raised while building its env or model
        exc = exc.with_source(str(Path(run_dir) / runs.CONFIG_FILE))
    message = " ".join(f"{type(exc).__name__}: {exc}".split())
    try:
        Path(run_dir).mkdir(parents=True, exist_ok=True)
        runs.atomic_write_text(Path(run_dir) / runs.ERROR_FILE, message + "\n\n" + traceback.format_exc())
    except OSError:
        pass
    return message


def die_with_parent(parent: int) -> None:
    """End this process when process ``parent`` (the sweep) dies, even by SIGKILL, which no handler sees.

    On Linux the kernel sends SIGKILL on the parent's death (``prctl(PR_SET_PDEATHSIG)``); elsewhere a thread
    polls the parent pid. Without this a killed sweep leaves its workers training, and a ``--resume`` started at
    once would put two writers on one run folder (the run folder's lock refuses the second one anyway).
    """
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # 1: PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
        else:
            if os.getppid() != parent:  # it died before prctl took effect
                os._exit(1)
            return

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, name="die-with-sweep", daemon=True).start()


def _worker(conn: Any, config: Config, run_dir: str, point: dict[str, Any], parent: int) -> None:
    die_with_parent(parent)
    conn.send(run_point(config, run_dir, point))
    conn.close()


def run_local(tasks: list[tuple[Config, str, dict[str, Any]]], workers: int, report: Any) -> None:
    """One fresh process per point (``spawn``), at most ``workers`` at a time; a crashed worker fails its point only."""
    if workers == 0:  # in this process, one after the other (debugging)
        for task in tasks:
            report(task, run_point(*task))
        return
    ctx = multiprocessing.get_context("spawn")
    queue, running = list(tasks), {}
    while queue or running:
        while queue and len(running) < workers:
            task = queue.pop(0)
            receiver, sender = ctx.Pipe(duplex=False)
            process = ctx.Process(target=_worker, args=(sender, *task, os.getpid()), daemon=False)
            process.start()
            sender.close()
            running[process.sentinel] = (process, receiver, task)
        for sentinel in wait(list(running)):
            process, receiver, task = running.pop(sentinel)
            result = receiver.recv() if receiver.poll() else None
            process.join()
            if result is None:
                message = f"worker process died with exit code {process.exitcode}"
                runs.atomic_write_text(Path(task[1]) / runs.ERROR_FILE, message + "\n")
                result = {"status": "failed", "error": message}
            report(task, result)


def run_ray(tasks: list[tuple[Config, str, dict[str, Any]]], address: str | None, workers: int, report: Any) -> None:
    """Each point a Ray task with one CPU; ``address`` joins a cluster (the sweep folder must then be shared)."""
    try:
        import ray
    except ImportError:
        raise SweepError("the Ray backend needs ray: pip install 'sb3-intrinsic[ray]'") from None
    if address:
        ray.init(address=address)
    else:
        ray.init(num_cpus=workers or None, include_dashboard=False)
    try:
        remote = ray.remote(num_cpus=1, max_retries=0)(run_point)
        pending = {remote.remote(*task): task for task in tasks}
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                task = pending.pop(ref)
                try:
                    result = ray.get(ref)
                except Exception as exc:  # noqa: BLE001  (a dead Ray worker fails its point only)
                    result = {"status": "failed", "error": " ".join(f"{type(exc).__name__}: {exc}".split())}
                report(task, result)
    finally:
        ray.shutdown()


# -- the sweep -----------------------------------------------------------------------------------------------------
def point_row(point: Point, run_dir: Path) -> dict[str, Any]:
    """One row of ``summary.csv``, read from the point's run folder (so it is right after a resume too)."""
    assert point.config is not None
    row: dict[str, Any] = {"name": point.name, "env_id": point.config.env.id, "variant": point.variant,
                           "seed": point.config.train.seed, "run_dir": str(run_dir)}  # fmt: skip
    summary = runs.read_json(run_dir / runs.SUMMARY_FILE)
    if summary is not None and summary.get("status") == "finished":
        row.update({k: summary.get(k) for k in SUMMARY_COLUMNS if k in summary and k not in row})
    elif (run_dir / runs.ERROR_FILE).exists():
        row.update(status="failed", error=(run_dir / runs.ERROR_FILE).read_text().split("\n", 1)[0])
    elif (run_dir / runs.CONFIG_FILE).exists():
        # Started and not finished (stopped, or still training in another process): `steps` is its last checkpoint,
        # where --resume continues (0 without one), so a long sweep run in pieces shows what is left.
        found = runs.checkpoints(run_dir)
        row.update(status="unfinished", steps=found[-1][0] if found else 0)
    else:
        row.update(status="not run")
    return row


def write_summary_csv(root: Path, points: list[Point]) -> list[dict[str, Any]]:
    rows = [point_row(p, root / p.name) for p in points]
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=SUMMARY_COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows({k: ("" if row.get(k) is None else row.get(k)) for k in SUMMARY_COLUMNS} for row in rows)
    runs.atomic_write_text(root / "summary.csv", buffer.getvalue())
    return rows


def select_points(points: list[Point], patterns: Sequence[str] | None, source: str) -> list[Point]:
    """The points whose names match any of the shell-style ``patterns`` (all of them without any), in sweep order;
    a pattern that matches no point is an error naming it (a typo would otherwise run nothing and exit 0)."""
    if not patterns:
        return points
    matched = {pattern: {p.name for p in points if fnmatch.fnmatchcase(p.name, pattern)} for pattern in patterns}
    for pattern, names in matched.items():
        if not names:
            raise SweepError(f"{source}: --only {pattern!r} matches none of its {len(points)} points "
                             f"(their names look like {points[0].name!r})")  # fmt: skip
    chosen = set().union(*matched.values())
    return [p for p in points if p.name in chosen]


def run_sweep(path: str | Path, backend: str = "local", workers: int | None = None, resume: bool = False,
              address: str | None = None, sweep_dir: str | None = None, only: Sequence[str] | None = None) -> int:  # fmt: skip
    """Run a sweep file; the exit status: 0 all finished, 1 some point failed.

    :param only: shell-style patterns of point names (``variant-count__seed-1``, ``variant-none__*``): run those
        points alone, as a piece of the sweep; the others are left as they are, and the exit status is theirs alone
    """
    root, all_points = load_sweep(path, sweep_dir)
    points = select_points(all_points, only, str(path))
    existing = [p.name for p in all_points if (root / p.name / runs.CONFIG_FILE).exists()]
    if existing and not resume:
        raise SweepError(f"{root} already holds runs of this sweep ({len(existing)} of {len(all_points)}): "
                         "continue with --resume, or choose another --sweep-dir")  # fmt: skip
    root.mkdir(parents=True, exist_ok=True)
    runs.atomic_write_text(root / "sweep.yaml", Path(path).read_text())
    todo = [p for p in points if not runs.is_finished(root / p.name)]
    chosen = f" ({len(points)} chosen by --only)" if only else ""
    print(f"sweep {path}: {len(all_points)} points in {root}{chosen}; {len(points) - len(todo)} finished already (skipped), {len(todo)} to run")
    tasks = [(p.config, str(root / p.name), p.record()) for p in todo]
    n_workers = min(len(tasks), os.cpu_count() or 1) if workers is None else workers
    done, started = [0], time.monotonic()

    def report(task: tuple[Config, str, dict[str, Any]], result: dict[str, Any]) -> None:
        done[0] += 1
        name = task[2]["name"]
        if result["status"] == "finished":
            status = f"success {result.get('final_success_rate', float('nan')):.2f}, return {result.get('final_return', float('nan')):.3f}"
        else:
            status = f"FAILED: {result.get('error')}"
        print(f"[{done[0]}/{len(tasks)}, {time.monotonic() - started:.0f} s] {name}: {status}", flush=True)

    if tasks:
        if backend == "ray":
            run_ray(tasks, address, n_workers, report)
        else:
            run_local(tasks, max(n_workers, 0), report)
    rows = write_summary_csv(root, all_points)  # every point's row, so a piece does not hide the rest
    chosen_names = {p.name for p in points}
    rows = [r for r in rows if r["name"] in chosen_names]
    failed = [r for r in rows if r["status"] != "finished"]
    print(f"{len(rows) - len(failed)} finished, {len(failed)} failed: {root / 'summary.csv'}")
    return 1 if failed else 0


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m sb3_intrinsic.sweep", description=__doc__.split("\n")[0])
    p.add_argument("sweep", metavar="SWEEP.yaml", help="sweep file: base config and grid")
    p.add_argument("--backend", choices=("local", "ray"), default="local", help="worker processes here, or Ray tasks")
    p.add_argument("--workers", type=int, help="points at a time (default: the number of CPUs; 0: in this process)")
    p.add_argument("--resume", action="store_true", help="skip finished points, resume the others")
    p.add_argument("--address", help="Ray cluster to join (ray backend); without it Ray starts locally")
    p.add_argument("--sweep-dir", help="override the sweep file's sweep_dir")
    p.add_argument("--only", action="append", metavar="PATTERN",
                   help="run only the points whose names match this shell-style pattern (repeatable), "
                        "e.g. 'variant-count__seed-1' or 'variant-none__*'")  # fmt: skip
    args = p.parse_args(argv)
    try:
        if args.workers is not None and args.workers < 0:
            raise SweepError(f"--workers must be >= 0, got {args.workers}")
        return run_sweep(args.sweep, args.backend, args.workers, args.resume, args.address, args.sweep_dir, args.only)
    except ConfigError as exc:
        if exc.source == "config":
            exc = exc.with_source(args.sweep)
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except SweepError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        if not runs.is_disk_full(exc):
            raise
        print(f"error: the disk of the sweep folder is full (OSError errno {exc.errno}: {exc.strerror}): "
              "free some space and continue with --resume", file=sys.stderr)  # fmt: skip
        return 1
    except KeyboardInterrupt:
        print("interrupted: continue with --resume (finished points are kept, the others resume)", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
