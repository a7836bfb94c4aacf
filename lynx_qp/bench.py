"""The singularity-crossing benchmark: every benchmark task file under pinv, DLS, the QP and mink.

A task file takes part when it has a `benchmark:` section (see tasks/). Each (scenario,
controller) runs closed loop on the kinematic plant with the file's settings and the
controller's own options; the summary metrics of `lynx-qp run` are kept, plus the recovery
time: from the moment the reference is back in the reachable, non-singular region
(`benchmark.returns_at`) until the position error stays under 1 mm to the end, or "never".
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .exceptions import TaskFileError
from .rollout import Record, Scenario, rollout, summarize
from .taskfile import load_task

CONTROLLERS = ("pinv", "dls", "qp", "mink")
RECOVERY_TOLERANCE = 1e-3
"""Position error [m] under which a run counts as recovered."""


def recovery_time(record: Record, returns_at: float | None) -> float | str | None:
    """Seconds from `returns_at` [s] until the position error stays under 1 mm to the end:
    0.0 if it never rose above after `returns_at`, "never" if the run ends above it, None when
    the scenario has no return time (or the run ends before it)."""
    if returns_at is None:
        return None
    start = math.ceil(returns_at / record.dt - 1e-9)
    if start >= len(record.t):
        return None
    error = record.position_error[start:]
    above = np.flatnonzero(~(error < RECOVERY_TOLERANCE))  # NaN counts as not recovered
    if len(above) == 0:
        return 0.0
    last = int(above[-1])
    if last == len(error) - 1:
        return "never"
    return float(record.t[start + last + 1] - returns_at)


def benchmark_files(folder: Path) -> list[Path]:
    """The task files of `folder` that have a `benchmark:` section, sorted by name."""
    files = []
    for path in sorted(folder.glob("*.yaml")):
        scenario, _ = load_task(path)
        if scenario.benchmark is not None:
            files.append(path)
    if not files:
        raise TaskFileError(f"{folder}: no task file with a 'benchmark:' section")
    return files


def run_scenario(path: Path, controllers: Sequence[str] = CONTROLLERS) -> tuple[list[dict[str, Any]], list[Record]]:
    """Rows of results.json and the records of one task file under each controller."""
    rows, records = [], []
    for name in controllers:
        scenario, _ = load_task(path, controller=name)
        scenario.plant = "kinematic"
        scenario = _closed_loop(scenario)
        record = rollout(scenario)
        spec = scenario.benchmark
        summary = summarize(record)
        rows.append(
            {
                "scenario": scenario.name,
                **summary,
                "singular": spec.singular if spec else True,
                "returns_at_s": spec.returns_at if spec else None,
                "recovery_s": recovery_time(record, spec.returns_at if spec else None),
            }
        )
        records.append(record)
    return rows, records


def _closed_loop(scenario: Scenario) -> Scenario:
    from dataclasses import replace

    return replace(scenario, controller=replace(scenario.controller, closed_loop=True))


def write_results(rows: list[dict[str, Any]], notes: dict[str, str], folder: Path) -> None:
    """results.json ({"results": rows}) and results.md (one table per scenario) into `folder`."""
    (folder / "results.json").write_text(json.dumps({"results": rows}, indent=2) + "\n")
    (folder / "results.md").write_text(markdown(rows, notes))


def _cell(value: Any, digits: int = 3) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    return str(value)


def markdown(rows: list[dict[str, Any]], notes: dict[str, str]) -> str:
    """The results as Markdown: per scenario, a row per controller."""
    lines = [
        "# Singularity-crossing benchmark",
        "",
        "Closed loop, kinematic plant, each task file's dt, gain and weights; errors in metres, the "
        "recovery time in seconds from the reference's return (`-`: the scenario has none).",
        "",
    ]
    for scenario in dict.fromkeys(row["scenario"] for row in rows):
        lines += [f"## {scenario}", ""]
        if notes.get(scenario):
            lines += [" ".join(notes[scenario].split()), ""]
        lines += [
            "| controller | max error | RMS error | max orient. error | peak speed / limit | speed viol. "
            "| position viol. | min sigma | recovery | step median [us] | step p99 [us] | NaN | statuses |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for row in (r for r in rows if r["scenario"] == scenario):
            statuses = ", ".join(f"{k} {v}" for k, v in row["statuses"].items())
            lines.append(
                f"| {row['controller']} | {_cell(row['max_position_error_m'])} | {_cell(row['rms_position_error_m'])} "
                f"| {_cell(row['max_orientation_error_rad'])} | {_cell(row['peak_joint_speed_ratio'])} "
                f"| {row['velocity_limit_violations']} | {row['position_limit_violations']} "
                f"| {_cell(row['min_singular_value'])} | {_cell(row['recovery_s'])} "
                f"| {row['step_time_us_median']:.1f} | {row['step_time_us_p99']:.1f} | {row['nan_steps']} "
                f"| {statuses} |"
            )
        lines.append("")
    return "\n".join(lines)


def write_plots(records: list[Record], robot: Any, folder: Path, name: str) -> list[Path]:
    """The four overlay figures of one scenario (path, joint speeds, errors, sigma_min)."""
    from . import plots

    return [
        plots.path_figure(records, folder / f"{name}_path.png"),
        plots.joint_speeds_figure(records, folder / f"{name}_joint_speeds.png"),
        plots.errors_figure(records, folder / f"{name}_errors.png"),
        plots.sigma_figure(records, folder / f"{name}_sigma.png"),
    ]


# -- the random sweep -------------------------------------------------------------------------

SWEEP_MOVE_S = 2.0
"""Duration [s] of a sweep run's motion (out and back), followed by SWEEP_HOLD_S of hold."""
SWEEP_HOLD_S = 1.5


def sweep_scenario(seed: int) -> Scenario:
    """Sweep run `seed`: from a random start inside the limits, a straight line out to a point
    next to a singular configuration (reachable within the limits) and back, then a hold.

    The near-singular point is the end effector of a configuration whose position Jacobian's
    smallest singular value is under 0.02 m/rad (over the base axis, or near full stretch or
    a folded elbow), drawn from the seeded generator; the reference returns to the start
    position, so the run must recover by the end of the hold.
    """
    from .lynx import lynx
    from .rollout import ControllerSpec
    from .singularity import singular_values
    from .trajectories import Waypoints

    robot = lynx()
    rng = np.random.default_rng(seed)
    start = robot.random_configurations(1, rng, margin=0.1)[0]
    candidates = robot.random_configurations(2000, rng, margin=0.02)
    sigma = singular_values(robot.jacobian(candidates)[:, :3, :])[:, -1]
    near = candidates[np.argmin(sigma)] if sigma.min() >= 0.02 else candidates[rng.choice(np.flatnonzero(sigma < 0.02))]
    p_start = robot.fk(start)[:3, 3]
    p_near = robot.fk(near)[:3, 3]
    reference = Waypoints(p_start, [p_near, p_start], [SWEEP_MOVE_S / 2, SWEEP_MOVE_S], "smooth")
    return Scenario(
        name=f"sweep_{seed}",
        robot=robot,
        start=start,
        dt=0.01,
        duration=SWEEP_MOVE_S + SWEEP_HOLD_S,
        reference=reference,
        weights=np.array([1.0, 1, 1, 0, 0, 0]),
        controller=ControllerSpec(type="qp", options={"rest": np.zeros(5)}),
    )


def sweep_run(seed: int, controllers: Sequence[str] = CONTROLLERS) -> list[dict[str, Any]]:
    """One sweep run under every controller: the metrics that the sweep's statistics need."""
    from dataclasses import replace

    from .rollout import ControllerSpec

    base = sweep_scenario(seed)
    rows = []
    for name in controllers:
        options = {"rest": np.zeros(5)} if name == "qp" else ({"damping": 0.05} if name == "dls" else {})
        scenario = replace(base, controller=ControllerSpec(type=name, options=options))
        record = rollout(scenario)
        summary = summarize(record)
        rows.append(
            {
                "seed": seed,
                "controller": name,
                "violation": summary["velocity_limit_violations"] + summary["position_limit_violations"] > 0,
                "nan": summary["nan_steps"] > 0,
                "recovery_s": recovery_time(record, SWEEP_MOVE_S),
                "final_error_m": summary["final_position_error_m"],
                "peak_joint_speed_ratio": summary["peak_joint_speed_ratio"],
                "max_position_error_m": summary["max_position_error_m"],
                "min_singular_value": summary["min_singular_value"],
            }
        )
    return rows


def sweep(runs: int, seed: int = 0, n_jobs: int = 2, progress: bool = False) -> list[dict[str, Any]]:
    """`runs` sweep runs (seeds seed .. seed + runs - 1) through joblib (processes by default;
    another joblib backend spreads them elsewhere with no other change)."""
    from joblib import Parallel, delayed

    seeds = range(seed, seed + runs)
    jobs = (delayed(sweep_run)(s) for s in seeds)
    if progress:
        from tqdm import tqdm

        jobs = (job for job in tqdm(list(jobs), desc="sweep", unit="run", leave=False))
    results = Parallel(n_jobs=n_jobs)(jobs)
    return [row for rows in results for row in rows]


def sweep_statistics(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per controller: fractions with a violation, a NaN, no recovery; quantiles of the peak
    joint speed ratio and of the max position error; the runs that never recover."""
    stats = []
    for name in dict.fromkeys(row["controller"] for row in rows):
        mine = [row for row in rows if row["controller"] == name]
        peaks = np.array([row["peak_joint_speed_ratio"] for row in mine], dtype=float)
        errors = np.array(
            [np.nan if row["max_position_error_m"] is None else row["max_position_error_m"] for row in mine]
        )
        stats.append(
            {
                "controller": name,
                "runs": len(mine),
                "violation_fraction": float(np.mean([row["violation"] for row in mine])),
                "nan_fraction": float(np.mean([row["nan"] for row in mine])),
                "never_recovers_fraction": float(np.mean([row["recovery_s"] == "never" for row in mine])),
                "peak_speed_ratio_median": float(np.nanmedian(peaks)),
                "peak_speed_ratio_p95": float(np.nanpercentile(peaks, 95)),
                "peak_speed_ratio_max": float(np.nanmax(peaks)),
                "max_error_median_m": float(np.nanmedian(errors)),
                "max_error_p95_m": float(np.nanpercentile(errors, 95)),
                "never_recovers": [
                    {"seed": row["seed"], "final_error_m": row["final_error_m"]}
                    for row in mine
                    if row["recovery_s"] == "never"
                ],
            }
        )
    return stats
