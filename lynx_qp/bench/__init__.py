"""The benchmark of `lynx-qp bench` and `lynx-qp map`.

scenarios: every benchmark task file under every registered controller, recovery times;
random_sweep: seeded runs to a near-singular point and back, their statistics; targets: the
reachable-targets experiment; workspace_map: the singularity map; run: all of it written as
results.json, results.md and plots.
"""

from __future__ import annotations

from .random_sweep import SWEEP_HOLD_S, SWEEP_MOVE_S, sweep, sweep_markdown, sweep_run, sweep_scenario, sweep_statistics
from .run import GENERAL_NOTES, REACH_FULL, REACH_QUICK, run_all, run_all_into
from .scenarios import (
    RECOVERY_TOLERANCE,
    benchmark_files,
    markdown,
    recovery_time,
    run_scenario,
    write_scenario_plots,
)
from .targets import reach_controllers, reach_experiment, reach_markdown, reach_plot, reach_run, reach_targets
from .workspace_map import singularity_map, write_map

__all__ = [
    "GENERAL_NOTES",
    "REACH_FULL",
    "REACH_QUICK",
    "RECOVERY_TOLERANCE",
    "SWEEP_HOLD_S",
    "SWEEP_MOVE_S",
    "benchmark_files",
    "markdown",
    "reach_controllers",
    "reach_experiment",
    "reach_markdown",
    "reach_plot",
    "reach_run",
    "reach_targets",
    "recovery_time",
    "run_all",
    "run_all_into",
    "run_scenario",
    "singularity_map",
    "sweep",
    "sweep_markdown",
    "sweep_run",
    "sweep_scenario",
    "sweep_statistics",
    "write_map",
    "write_scenario_plots",
]
