"""The benchmark's scenarios: every benchmark task file under every registered controller (and
the installed peers: pink, drake).

A task file takes part when it has a `benchmark:` section (see tasks/). Each (scenario,
controller) runs closed loop on the kinematic plant with the file's settings and the
controller's own options; the summary metrics of `lynx-qp run` are kept, plus the recovery
time: from the moment the reference is back in the reachable, non-singular region
(`benchmark.returns_at`) until the position error stays under 1 mm to the end, or "never".
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..controllers import CONTROLLER_TYPES
from ..exceptions import TaskFileError
from ..rollout import Record, Scenario, rollout, summarize
from ..taskfile import load_task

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
        raise TaskFileError(f"--tasks: {folder} holds no task file with a 'benchmark:' section")
    return files


def scenario_controllers() -> list[str]:
    """Who runs each scenario: every registered controller type, then the installed peers
    (lynx_qp.peers: pink, drake)."""
    from ..peers import available_peers

    return [*CONTROLLER_TYPES, *available_peers()]


def run_scenario(path: Path, controllers: Sequence[str] | None = None) -> tuple[list[dict[str, Any]], list[Record]]:
    """Rows of results.json and the records of one task file under each of `controllers`
    (default: scenario_controllers()); a peer runs with the file's dt, weights and gain."""
    from ..peers import PEERS, make_peer

    rows, records = [], []
    for name in scenario_controllers() if controllers is None else controllers:
        peer = name in PEERS
        scenario, _ = load_task(path, controller=None if peer else name)
        scenario.plant = "kinematic"
        scenario = _closed_loop(scenario)
        given = (
            make_peer(name, scenario.robot, scenario.dt, scenario.weights, scenario.controller.gain) if peer else None
        )
        record = rollout(scenario, controller=given)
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


def write_scenario_plots(records: list[Record], robot: Any, folder: Path, name: str) -> list[Path]:
    """The four overlay figures of one scenario (path, joint speeds, errors, sigma_min)."""
    from .. import plots

    return [
        plots.path_figure(records, folder / f"{name}_path.png"),
        plots.joint_speeds_figure(records, folder / f"{name}_joint_speeds.png"),
        plots.errors_figure(records, folder / f"{name}_errors.png"),
        plots.sigma_figure(records, folder / f"{name}_sigma.png"),
    ]
