"""``python -m sb3_intrinsic.report SWEEP_DIR``: learning curves and a table across seeds, from run folders only.

For each env and each variant (the sweep's method label, else the bonus name), across seeds:

- ``<env>.png``: success rate and extrinsic return (on envs without the bonus) against environment steps,
  the mean over runs with a 95% percentile-bootstrap interval over runs;
- ``report.md``: final success rate and return (mean and interquartile mean, each with a 95% bootstrap interval),
  the environment steps at which a run first reached the success threshold (median over the runs that did), the
  first evaluation step at which the IQM over runs of the success rate reached it, the probability of improvement
  of the final success rate over a baseline variant (rliable's, with its stratified bootstrap interval; see
  :mod:`sb3_intrinsic.analysis.improvement`), the extrinsic return of the training episodes of the last 10% of
  steps (Monitor CSVs), and steps/s; then the probability of improvement over the baseline across tasks.

The baseline is ``--baseline VARIANT``, else, for each variant, the one variant of its env whose runs have
``bonus.name: none`` and the same policy and algorithm settings (the config's ``env`` observation settings and ``algo``
section: a bonus on the image policy is compared with plain PPO on the image policy, not on the flat one); none is
shown where there are several or none.

It reads nothing but the run folders (``config.yaml``, ``point.json``, ``eval.csv``, ``summary.json``, ``monitor/``), so it works
on a sweep that is still running (unfinished runs count with their last evaluation, and are flagged) or resumed.
The interquartile mean (Agarwal et al. 2021, "Deep RL at the edge of the statistical precipice") drops the
lowest and highest quarter of runs, ``floor(n / 4)`` each, and averages the rest.
"""

from __future__ import annotations

import argparse
import csv
import io
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import yaml

from sb3_intrinsic import runs
from sb3_intrinsic.analysis.improvement import probability_of_improvement_ci

N_BOOTSTRAP = 2000


@dataclass
class Run:
    path: Path
    env_id: str
    variant: str
    seed: int
    eval_rows: list[dict[str, float]]
    summary: dict[str, Any] | None
    bonus: str = ""
    """``bonus.name`` of the run's config (``none``: the task reward alone)."""
    bonus_key: str = ""
    """``bonus.kwargs.key`` of the run's config (``"state"``: the bonus counts MiniGrid's state, not the view)."""
    setup: str = ""
    """The policy and algorithm the run trained with, as YAML (see :func:`setup_of`): a variant's baseline has the same."""

    @property
    def finished(self) -> bool:
        return self.summary is not None and self.summary.get("status") == "finished"

    def final(self, key: str) -> float:
        """The final ``success_rate`` or ``mean_return``: the summary's, else the last evaluation's."""
        summary_key = {"success_rate": "final_success_rate", "mean_return": "final_return"}[key]
        if self.finished and self.summary.get(summary_key) is not None:  # type: ignore[union-attr]
            return float(self.summary[summary_key])  # type: ignore[index]
        return self.eval_rows[-1][key] if self.eval_rows else float("nan")


SETUP_ENV_KEYS = ("n_envs", "minigrid_obs", "normalize", "normalize_kwargs", "wrappers")
"""The ``env`` settings that shape the policy and its data. ``env.wrappers`` counts without the wrappers of
:data:`INFO_ONLY_WRAPPERS`: a count's state-key wrapper belongs to its bonus (its plain baseline runs without it),
while a wrapper that changes the observation (``MiniGridCompass``, ``NoisyTV``) changes the policy's task."""

INFO_ONLY_WRAPPERS = ("MiniGridStateKey",)
"""Wrappers (by class name) that only write into ``info``: what the policy observes and is paid is unchanged."""


def _observed_wrappers(wrappers: list[Any]) -> list[Any]:
    """``env.wrappers`` (``"pkg.Class"`` or ``{"pkg.Class": kwargs}``) without :data:`INFO_ONLY_WRAPPERS`."""
    name = lambda spec: str(next(iter(spec)) if isinstance(spec, dict) else spec).rsplit(".", 1)[-1]  # noqa: E731
    return [spec for spec in wrappers if name(spec) not in INFO_ONLY_WRAPPERS]


def setup_of(config: dict[str, Any]) -> str:
    """The run's policy and algorithm settings, comparable across runs: :data:`SETUP_ENV_KEYS` of ``env`` and the
    whole ``algo`` section, as sorted YAML.

    >>> print(setup_of({"env": {"id": "A", "minigrid_obs": "image", "wrappers": [{"sb3_intrinsic.wrappers.MiniGridStateKey": {}},
    ...                                                                          "sb3_intrinsic.envs.minigrid_compass.MiniGridCompass"]},
    ...                 "algo": {"name": "PPO"}}), end="")
    algo:
      name: PPO
    env:
      minigrid_obs: image
      wrappers:
      - sb3_intrinsic.envs.minigrid_compass.MiniGridCompass
    """
    env = dict(config.get("env") or {})
    if "wrappers" in env:
        env["wrappers"] = _observed_wrappers(list(env["wrappers"] or []))
        if not env["wrappers"]:
            del env["wrappers"]  # no wrapper and only info-only ones read alike
    picked = {"env": {k: env[k] for k in SETUP_ENV_KEYS if k in env}, "algo": config.get("algo") or {}}
    return yaml.safe_dump(picked, sort_keys=True)


def discover(sweep_dir: str | Path) -> list[Run]:
    """Every run folder under ``sweep_dir`` (a folder with ``config.yaml``), with whatever it has written so far."""
    found = []
    for config_path in sorted(Path(sweep_dir).rglob(runs.CONFIG_FILE)):
        folder = config_path.parent
        if runs.CHECKPOINTS in folder.parts:
            continue
        try:
            config = yaml.safe_load(config_path.read_text()) or {}
        except yaml.YAMLError:
            continue
        point = runs.read_json(folder / runs.POINT_FILE) or {}
        bonus = config.get("bonus", {})
        variant = point.get("variant") or (str(bonus.get("name", "?")) + ("_episodic" if bonus.get("kwargs", {}).get("episodic") else ""))
        found.append(Run(folder, str(config.get("env", {}).get("id", "?")), variant, int(config.get("train", {}).get("seed", 0)),
                         runs.read_eval(folder), runs.read_json(folder / runs.SUMMARY_FILE), str(bonus.get("name", "")),
                         str((bonus.get("kwargs") or {}).get("key") or ""), setup_of(config)))  # fmt: skip
    return found


def iqm(values: np.ndarray, axis: int = -1) -> np.ndarray:
    """Interquartile mean along ``axis``: drop ``floor(n / 4)`` runs at each end, average the rest.

    >>> float(iqm(np.array([0.0, 1.0, 2.0, 3.0, 100.0])))  # drops 0 and 100
    2.0
    """
    values = np.sort(values, axis=axis)
    n = values.shape[axis]
    k = n // 4
    return np.take(values, np.arange(k, n - k), axis=axis).mean(axis=axis)


def bootstrap_ci(values: np.ndarray, statistic: str = "mean", n_boot: int = N_BOOTSTRAP, seed: int = 0) -> tuple[float, float, float]:
    """``statistic`` of ``values`` (one per run) and its 95% percentile-bootstrap interval over runs.

    >>> bootstrap_ci(np.array([1.0, 1.0, 1.0]))
    (1.0, 1.0, 1.0)
    """
    values = np.asarray(values, dtype=np.float64)
    values = values[~np.isnan(values)]
    if values.size == 0:
        return float("nan"), float("nan"), float("nan")
    stat = iqm if statistic == "iqm" else (lambda x, axis=-1: x.mean(axis=axis))
    rng = np.random.default_rng(seed)
    samples = values[rng.integers(0, values.size, size=(n_boot, values.size))]
    boot = stat(samples, axis=1)
    return float(stat(values)), float(np.percentile(boot, 2.5)), float(np.percentile(boot, 97.5))


def curve_matrix(runs_: list[Run], key: str) -> tuple[np.ndarray, np.ndarray]:
    """The union of evaluation steps, and ``key`` of each run interpolated onto it, ``(runs, steps)``: NaN outside
    a run's own range (a run still going does not count beyond its last evaluation)."""
    steps = np.unique(np.concatenate([[r["timesteps"] for r in run.eval_rows] for run in runs_ if run.eval_rows] or [np.zeros(0)]))
    matrix = np.full((len(runs_), steps.size), np.nan)
    for i, run in enumerate(runs_):
        if run.eval_rows:
            x = np.array([r["timesteps"] for r in run.eval_rows])
            y = np.array([r[key] for r in run.eval_rows])
            inside = (steps >= x[0]) & (steps <= x[-1])
            matrix[i, inside] = np.interp(steps[inside], x, y)
    return steps, matrix


def curve_band(runs_: list[Run], key: str, n_boot: int = N_BOOTSTRAP, seed: int = 0) -> tuple[np.ndarray, ...]:
    """Steps, mean, low and high of ``key`` over runs (see :func:`curve_matrix`)."""
    steps, matrix = curve_matrix(runs_, key)
    rng = np.random.default_rng(seed)
    samples = matrix[rng.integers(0, len(runs_), size=(n_boot, len(runs_)))]  # (n_boot, runs, steps)
    with warnings.catch_warnings():  # all-NaN columns (no run evaluated there in a resample) are expected
        warnings.simplefilter("ignore", RuntimeWarning)
        mean = np.nanmean(matrix, axis=0)
        boot = np.nanmean(samples, axis=1)
        low, high = np.nanpercentile(boot, 2.5, axis=0), np.nanpercentile(boot, 97.5, axis=0)
    return steps, mean, low, high


# Success rates are counts over a few episodes (k / 20), and a mean of them is summed in floating point: the mean of
# 0.95, 0.95 and 0.95 is 0.9499999999999998. A value this close below the threshold reaches it.
THRESHOLD_TOLERANCE = 1e-9


def reaches(value: float | np.ndarray, threshold: float) -> np.bool_ | np.ndarray:
    """Whether a success rate (or an IQM or mean of them) reached ``threshold``, up to float rounding (False for NaN).

    >>> five = np.array([0.95, 0.95, 0.95, 0.95, 0.95])
    >>> bool(iqm(five) >= 0.95), bool(reaches(iqm(five), 0.95)), bool(reaches(0.9, 0.95))
    (False, True, False)
    """
    return np.asarray(value) >= threshold - THRESHOLD_TOLERANCE


def steps_to_threshold(run: Run, threshold: float) -> float:
    """The first evaluation step at which the success rate reached ``threshold`` (NaN if never)."""
    for row in run.eval_rows:
        if reaches(row["success_rate"], threshold):
            return row["timesteps"]
    return float("nan")


def steps_to_iqm_threshold(runs_: list[Run], threshold: float) -> float:
    """The first evaluation step at which the IQM over runs of the success rate reached ``threshold`` (NaN if never).

    Only steps that every run has reached count (an IQM over the runs that happen to be ahead would flatter a
    sweep still running); runs with other evaluation steps are interpolated as in :func:`curve_matrix`. This is
    how the issue's targets read ("IQM success >= 0.95 by 150k"), where the median of the per-run first steps
    (:func:`steps_to_threshold`) is not: a run that reaches the threshold once and falls back counts there.
    """
    steps, matrix = curve_matrix(runs_, "success_rate")
    every = ~np.isnan(matrix).any(axis=0)
    if not every.any():
        return float("nan")
    hit = np.flatnonzero(reaches(iqm(matrix[:, every], axis=0), threshold))
    return float(steps[every][hit[0]]) if hit.size else float("nan")


def baselines(groups: dict[tuple[str, str], list[Run]], baseline: str | None = None) -> dict[tuple[str, str], str]:
    """Each ``(env, variant)``'s baseline variant (a baseline maps to itself; a variant without one is left out):
    ``baseline`` where the env has it, else the env's one variant with ``bonus.name: none`` whose runs share the
    variant's policy and algorithm settings (:attr:`Run.setup`)."""

    def setup(members: list[Run]) -> str | None:
        found = {r.setup for r in members}
        return found.pop() if len(found) == 1 else None  # runs of one variant with mixed settings match nothing

    out = {}
    for (env_id, variant), members in groups.items():
        variants = [v for env, v in groups if env == env_id]
        if baseline is not None:
            if baseline in variants:
                out[(env_id, variant)] = baseline
            continue
        own = setup(members)
        plain = [v for v in variants if own is not None and setup(groups[(env_id, v)]) == own
                 and all(r.bonus == "none" for r in groups[(env_id, v)])]  # fmt: skip
        if len(plain) == 1:
            out[(env_id, variant)] = plain[0]
    return out


def _final_success(members: list[Run]) -> np.ndarray:
    return np.array([r.final("success_rate") for r in members])


def training_return(run_dir: str | Path, fraction: float = 0.1) -> float:
    """Mean extrinsic return of the training episodes that ended in the last ``fraction`` of the run's steps.

    Read from the Monitor CSVs (the task's return, below the bonus): each env's file is in the order its
    episodes ended, so an episode is "late" when its env's steps so far exceed ``1 - fraction`` of that env's
    total. Many more episodes than the evaluations, so it separates variants whose evaluations all read 0.
    NaN when the run has no Monitor files or episodes yet.
    """
    late: list[float] = []
    for path in sorted((Path(run_dir) / runs.MONITOR).glob("*.monitor.csv")):
        with open(path, newline="") as f:
            f.readline()  # Monitor's JSON header
            rows = [(float(row["r"]), int(row["l"])) for row in csv.DictReader(f)]
        if not rows:
            continue
        returns, ends = np.array([r for r, _ in rows]), np.cumsum([n for _, n in rows])
        late += returns[ends > (1.0 - fraction) * ends[-1]].tolist()
    return float(np.mean(late)) if late else float("nan")


def _fmt(mean: float, low: float, high: float, digits: int = 2) -> str:
    return "n/a" if np.isnan(mean) else f"{mean:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def table(groups: dict[tuple[str, str], list[Run]], threshold: float, baseline: str | None = None) -> str:
    header = ("| env | variant | runs | success rate, mean [95% CI] | success rate, IQM [95% CI] | return, mean [95% CI] "
              f"| return, IQM [95% CI] | steps to success >= {threshold:g} (median; reached) | steps to IQM success >= {threshold:g} "
              "| P(improvement) over the baseline [95% CI] | training return, last 10% of steps, mean [95% CI] | steps/s |")  # fmt: skip
    lines = [header, "|" + "---|" * 12]
    base = baselines(groups, baseline)
    for (env_id, variant), members in groups.items():
        success = _final_success(members)
        returns = np.array([r.final("mean_return") for r in members])
        reach = np.array([steps_to_threshold(r, threshold) for r in members])
        reached = reach[~np.isnan(reach)]
        reach_text = f"{np.median(reached):,.0f}; {reached.size}/{len(members)}" if reached.size else f"never; 0/{len(members)}"
        speeds = [r.summary["steps_per_s"] for r in members if r.finished and r.summary.get("steps_per_s")]  # type: ignore[union-attr]
        unfinished = sum(not r.finished for r in members)
        count = f"{len(members)}" + (f" ({unfinished} unfinished)" if unfinished else "")
        speed = f"{np.mean(speeds):,.0f}" if speeds else "n/a"
        training = np.array([training_return(r.path) for r in members])
        iqm_reach = steps_to_iqm_threshold(members, threshold)
        plain = base.get((env_id, variant))
        if plain is None:
            improvement = "n/a (no baseline)"
        elif plain == variant:
            improvement = "baseline"
        else:
            improvement = f"{_fmt(*probability_of_improvement_ci([success], [_final_success(groups[(env_id, plain)])]))} over {plain}"
        lines.append(
            f"| {env_id} | {variant} | {count} | {_fmt(*bootstrap_ci(success))} | {_fmt(*bootstrap_ci(success, 'iqm'))} "
            f"| {_fmt(*bootstrap_ci(returns), 3)} | {_fmt(*bootstrap_ci(returns, 'iqm'), 3)} | {reach_text} "
            f"| {'never' if np.isnan(iqm_reach) else f'{iqm_reach:,.0f}'} | {improvement} | {_fmt(*bootstrap_ci(training), 3)} | {speed} |"
        )
    return "\n".join(lines)


def improvement_table(groups: dict[tuple[str, str], list[Run]], baseline: str | None = None) -> str:
    """Each variant's probability of improvement over its baseline, averaged over the envs that have both
    (rliable's aggregate over tasks; the interval resamples each task's runs). Empty when no variant has a baseline."""
    base = baselines(groups, baseline)
    pairs: dict[str, list[tuple[np.ndarray, np.ndarray, str]]] = {}
    for (env_id, variant), members in groups.items():
        plain = base.get((env_id, variant))
        if plain is not None and plain != variant:
            pairs.setdefault(variant, []).append((_final_success(members), _final_success(groups[(env_id, plain)]), plain))
    if not pairs:
        return ""
    lines = ["| variant | baseline | tasks | P(improvement) of the final success rate [95% CI] |", "|---|---|---|---|"]
    for variant, tasks in pairs.items():
        value = probability_of_improvement_ci([x for x, _, _ in tasks], [y for _, y, _ in tasks])
        names = sorted({plain for _, _, plain in tasks})
        lines.append(f"| {variant} | {', '.join(names)} | {len(tasks)} | {_fmt(*value)} |")
    return "\n".join(lines)


def plot_env(env_id: str, groups: dict[str, list[Run]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(13, 4.5))
    # Beyond ten variants the default colour cycle repeats: tab20 keeps every variant's colour its own.
    colors = plt.get_cmap("tab10" if len(groups) <= 10 else "tab20").colors
    band_alpha = 0.2 if len(groups) <= 4 else 0.08  # many overlapping bands would hide the lines
    for i, (variant, members) in enumerate(groups.items()):
        for ax, key in zip(axes, ("success_rate", "mean_return")):
            steps, mean, low, high = curve_band(members, key)
            color = colors[i % len(colors)]
            ax.plot(steps, mean, color=color, label=f"{variant} ({len(members)} runs)")
            ax.fill_between(steps, low, high, color=color, alpha=band_alpha, linewidth=0)
    for ax, title in zip(axes, ("success rate", "extrinsic return")):
        ax.set(xlabel="environment steps", ylabel=title, title=f"{title} (evaluated without the bonus)")
        ax.grid(alpha=0.3)
    axes[0].set_ylim(-0.02, 1.02)
    axes[1].legend(fontsize="small", loc="center left", bbox_to_anchor=(1.02, 0.5))
    fig.suptitle(f"{env_id}: mean over runs, shaded 95% bootstrap interval")
    fig.tight_layout()
    # A palette PNG (256 colours): the anti-aliased lines and bands of many variants make a full-colour PNG about three
    # times as large, and these files are kept in git (benchmarks/results/). Pillow comes with matplotlib.
    from PIL import Image

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    plt.close(fig)
    image = Image.open(buffer).convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT)
    image.save(path, format="png", optimize=True)


def build_report(sweep_dir: str | Path, out_dir: str | Path | None = None, threshold: float = 0.9, baseline: str | None = None) -> Path:
    """Write ``report.md`` and one PNG per env into ``out_dir`` (default ``SWEEP_DIR/report``); return report.md.

    :param baseline: the variant the probability of improvement compares with (default: each env's variant
        without a bonus)
    """
    sweep_dir = Path(sweep_dir)
    found = discover(sweep_dir)
    if not found:
        raise FileNotFoundError(f"no run folders (with {runs.CONFIG_FILE}) under {sweep_dir}")
    out = Path(out_dir) if out_dir else sweep_dir / "report"
    out.mkdir(parents=True, exist_ok=True)
    groups: dict[tuple[str, str], list[Run]] = {}
    for run in sorted(found, key=lambda r: (r.env_id, r.variant, r.seed)):
        groups.setdefault((run.env_id, run.variant), []).append(run)
    lines = [f"# Report of {sweep_dir}", "",
             f"{len(found)} runs; evaluations on envs without the bonus; intervals: 95% percentile bootstrap over runs "
             f"({N_BOOTSTRAP} resamples). IQM: interquartile mean over runs. P(improvement): the probability that a "
             "random run of the variant ends with a higher success rate than a random run of the baseline (ties half).",
             "", table(groups, threshold, baseline), ""]  # fmt: skip
    across = improvement_table(groups, baseline)
    if across:
        lines += ["Probability of improvement over the baseline across tasks (mean over the tasks with both):", "", across, ""]
    for env_id in sorted({env for env, _ in groups}):
        png = out / f"{env_id.replace(':', '_').replace('/', '_')}.png"
        plot_env(env_id, {variant: members for (env, variant), members in groups.items() if env == env_id}, png)
        lines += [f"![{env_id}]({png.name})", ""]
    report = out / "report.md"
    runs.atomic_write_text(report, "\n".join(lines))
    return report


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m sb3_intrinsic.report", description=__doc__.split("\n")[0])
    p.add_argument("sweep_dir", metavar="SWEEP_DIR", help="a sweep folder (or any folder of run folders)")
    p.add_argument("--out", help="output folder (default SWEEP_DIR/report)")
    p.add_argument("--threshold", type=float, default=0.9, help="success rate that counts as solved (default 0.9)")
    p.add_argument("--baseline", metavar="VARIANT",
                   help="variant of the probability of improvement's comparison (default: each env's variant with bonus none)")  # fmt: skip
    args = p.parse_args(argv)
    try:
        report = build_report(args.sweep_dir, args.out, args.threshold, args.baseline)
    except FileNotFoundError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(report.read_text().split("\n\n")[2])
    print(f"\nreport: {report}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
