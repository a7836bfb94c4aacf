"""The benchmark's random sweep: seeded runs out to a near-singular point and back, under every
registered controller, spread over joblib; their statistics and table."""

from __future__ import annotations

import sys
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from ..arm import SerialArm
from ..controllers import CONTROLLER_TYPES
from ..exceptions import InvalidInputError
from ..lynx import lynx
from ..rollout import ControllerSpec, Scenario, rollout, summarize
from ..singularity import singular_values
from ..trajectories import Waypoints
from .scenarios import _cell, recovery_time
from .workers import parallel_map

SWEEP_MOVE_S = 2.0
"""Duration [s] of a sweep run's motion (out and back), followed by SWEEP_HOLD_S of hold."""
SWEEP_HOLD_S = 1.5


def sweep_options(name: str, robot: SerialArm) -> dict[str, Any]:
    """Controller type `name`'s options in the sweep: those a task file gives it by default."""
    return CONTROLLER_TYPES[name].options(type=name).factory_options(robot, "the sweep")


def sweep_scenario(seed: int) -> Scenario:
    """Sweep run `seed`: from a random start inside the limits, a straight line out to a point
    next to a singular configuration (reachable within the limits) and back, then a hold.

    The near-singular point is the end effector of a configuration whose position Jacobian's
    smallest singular value is under 0.02 m/rad (over the base axis, or near full stretch or
    a folded elbow), drawn from the seeded generator; the reference returns to the start
    position, so the run must recover by the end of the hold.
    """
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
        controller=ControllerSpec(type="qp", options=sweep_options("qp", robot)),
    )


def sweep_run(seed: int, controllers: Sequence[str] | None = None) -> list[dict[str, Any]]:
    """One sweep run under each of `controllers` (default: every registered controller type):
    the metrics that the sweep's statistics need."""
    base = sweep_scenario(seed)
    rows = []
    for name in list(CONTROLLER_TYPES) if controllers is None else controllers:
        options = sweep_options(name, base.robot)
        scenario = replace(base, controller=ControllerSpec(type=name, options=options))
        record = rollout(scenario)
        summary = summarize(record)
        q_end = record.q[-1]
        gap = float(np.min(np.minimum(q_end - record.q_min, record.q_max - q_end)))
        rows.append(
            {
                "seed": seed,
                "final_limit_gap_rad": gap,
                "final_sigma_min": float(record.sigma_min[-1]),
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
    another joblib backend spreads them elsewhere with no other change). runs >= 1."""
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise InvalidInputError(f"runs must be an integer >= 1; got {runs!r}")
    seeds = range(seed, seed + runs)
    results: Any = parallel_map(sweep_run, ((s,) for s in seeds), n_jobs)
    if progress and sys.stderr.isatty():
        from tqdm import tqdm

        results = tqdm(results, total=runs, desc="sweep", unit="run", leave=False)
    return [row for rows in results for row in rows]


def _reason(row: dict[str, Any]) -> str:
    """Why a sweep run ended more than 1 mm off, from its final state."""
    if row.get("final_limit_gap_rad", 1.0) < 1e-3:
        return "ends pressed against a joint limit"
    if row.get("final_sigma_min", 1.0) < 0.02:
        return f"still converging at a near-singular pose (sigma_min {row['final_sigma_min']:.3g} m/rad)"
    return "other"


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
                    {"seed": row["seed"], "final_error_m": row["final_error_m"], "reason": _reason(row)}
                    for row in mine
                    if row["recovery_s"] == "never"
                ],
            }
        )
    return stats


def sweep_markdown(statistics: list[dict[str, Any]], seed: int) -> str:
    """The sweep's table and its never-recovering runs (statistics: sweep_statistics of a sweep,
    which has at least one run)."""
    runs = statistics[0]["runs"]
    lines = [
        "## Random sweep",
        "",
        f"{runs} runs (seeds {seed} to {seed + runs - 1}): from a random start inside the limits, a straight "
        "minimum-jerk line to a point next to a singular configuration (the end effector of one whose "
        "position Jacobian has sigma_min < 0.02 m/rad) and back in 2 s, then 1.5 s of hold; recovered when "
        "the error is under 1 mm at the end of the hold. Replay one with "
        "`lynx_qp.bench.sweep_run(seed)`.",
        "",
        "| controller | runs with a limit violation | with a NaN | never recover "
        "| peak speed / limit: median, p95, max | max error: median, p95 [m] |",
        "|---|---|---|---|---|---|",
    ]
    for row in statistics:
        lines.append(
            f"| {row['controller']} | {row['violation_fraction']:.1%} | {row['nan_fraction']:.1%} "
            f"| {row['never_recovers_fraction']:.1%} | {row['peak_speed_ratio_median']:.3g}, "
            f"{row['peak_speed_ratio_p95']:.3g}, {row['peak_speed_ratio_max']:.3g} "
            f"| {row['max_error_median_m']:.3g}, {row['max_error_p95_m']:.3g} |"
        )
    lines.append("")
    for row in statistics:
        if row["never_recovers"]:
            listed = "; ".join(
                f"{r['seed']} ({_cell(r['final_error_m'])} m: {r['reason']})" for r in row["never_recovers"]
            )
            lines.append(f"- {row['controller']} never recovers in runs (seed, final error, why): {listed}.")
    return "\n".join(lines) + "\n"
