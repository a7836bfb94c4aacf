"""`lynx-qp run` as one call: a task file run and its results written to a folder
(summary.json, trajectory.csv, plots), the folder replaced only if lynx-qp wrote it."""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ._outputs import check_owned, replace_folder
from .rollout import Scenario, rollout, summarize, write_record
from .taskfile import load_task


@dataclass
class TaskRun:
    """What `run_task_file` did: the scenario, its summary (summary.json's mapping), the folder
    written and the notes said to the user."""

    scenario: Scenario
    summary: dict[str, Any]
    out: Path
    notes: list[str] = field(default_factory=list)


def run_task_file(
    taskfile: str | Path,
    out: Path | None = None,
    *,
    controller: str | None = None,
    duration: float | None = None,
    plots: bool = True,
    animation: bool = True,
    progress: bool = False,
    say: Callable[[str], None] | None = None,
) -> TaskRun:
    """Run task file `taskfile` and write its results into `out` (default runs/<task name>).

    controller / duration override the file's (see load_task); plots: the PNG figures (and,
    with `animation`, the GIF); progress: a progress bar on a terminal; say: called with each
    line for the user (the notes on the task file, then what is being written) before the
    work it announces. An existing `out` is replaced only if lynx-qp wrote it (its marker).
    """
    scenario, notes = load_task(taskfile, controller, duration)
    for note in notes:
        if say is not None:
            say(note)
    folder = check_owned(out if out is not None else Path("runs") / scenario.name, "run")
    record = rollout(scenario, progress=progress)
    summary = summarize(record)

    def write(staging: Path) -> None:
        write_record(record, summary, staging)
        if plots:
            from .plots import write_plots

            write_plots(record, scenario.robot, staging, animation=animation)

    if say is not None and progress and sys.stderr.isatty():  # after the bar: what the next seconds are for
        what = "summary.json, trajectory.csv and the plots" if plots else "summary.json and trajectory.csv"
        say(f"writing {what} ({summary['steps']:,} steps)...")
    replace_folder(folder, "run", write)
    return TaskRun(scenario, summary, folder, notes)
