"""The whole benchmark of `lynx-qp bench`: the scenarios, the random sweep and the reachable
targets, written as results.json, results.md and plots."""

from __future__ import annotations

import contextlib
import json
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from .._outputs import check_owned, replace_folder
from ..exceptions import LynxQPError
from ..taskfile import load_task
from .random_sweep import sweep, sweep_markdown, sweep_statistics
from .scenarios import benchmark_files, markdown, run_scenario, write_scenario_plots
from .targets import reach_experiment, reach_markdown, reach_plot

REACH_FULL, REACH_QUICK = 300, 50
"""Targets of the reachable-targets experiment (lynx_qp.bench.targets) in a full and a --quick run."""

GENERAL_NOTES = """\
How to read it: pinv and DLS have no limits, so their violations and peak speed ratios are what
the course's method asks of the arm; the QP and mink both bound the joint speeds and positions
(mink's position limit is its own linearised one, with gain 0.95; it overshoots a position
limit by up to 1e-6 rad, which the counts, at a tolerance of 1e-9, record as violations). Differences between the QP
and mink have four sources, the same in every scenario: (1) damping: the QP's is adaptive
(1e-3 away from singularities, up to 0.02 at one) plus a pull toward the rest configuration
q = 0 at a singularity; mink's is a constant 1e-6, so near a singularity mink follows the
reference harder (smaller error where the arm can still reach, more erratic joint speeds);
(2) the position limit: the QP lets a joint cover half its remaining range per step, mink 95 %;
(3) step time: mink updates MuJoCo's kinematics and builds its QP in Python on every step;
(4) the QP's reachability guide (on by default): a held target is searched with solve_ik's
starts and the arm pulled through joint space toward the answer its joints reach soonest, and
near a singularity a target the arm lags by more than 1 mm is followed the same way (so the
QP leaves a singular start about as soon as mink, and ends no sweep run pressed against a
limit); the joint-space moves can take the end effector farther off on the way (the sweep's
max-error median), never outside the limits.
A "never" recovery next to position-limit violations of pinv means the reference is
reachable only outside the joint limits: no controller that keeps them can follow it.
"""


def run_all(
    tasks: Path,
    out: Path,
    *,
    quick: bool = False,
    runs: int = 300,
    seed: int = 0,
    n_jobs: int = 2,
    plots: bool = True,
    progress: bool = False,
    targets: int | None = None,
) -> dict[str, Any]:
    """Every benchmark task file under every controller, then the random sweep and the
    reachable-targets experiment (`targets` of them; default REACH_FULL, REACH_QUICK if
    `quick`); writes results.json, results.md and (if `plots`) plots/<scenario>_*.png and
    plots/reach.png into `out`.

    Everything is written into a staging folder beside `out` first and moved into place at the
    end (plots/ replaced whole; other files in `out` kept), so an interrupted or failed run
    leaves `out` as it was.
    """
    import shutil
    import tempfile

    out.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.bench-partial-", dir=out.parent))
    try:
        payload = run_all_into(tasks, staging, quick, runs, seed, n_jobs, plots, progress, targets)
        out.mkdir(exist_ok=True)
        for name in ("results.json", "results.md"):
            (staging / name).replace(out / name)
        if plots:
            old = out / ".plots-old"
            shutil.rmtree(old, ignore_errors=True)
            if (out / "plots").exists():
                (out / "plots").rename(old)
            (staging / "plots").rename(out / "plots")
            shutil.rmtree(old, ignore_errors=True)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return payload


def _run_all_into(
    files: list[Path],
    folder: Path,
    quick: bool,
    runs: int,
    seed: int,
    n_jobs: int,
    plots: bool,
    progress: bool,
    targets: int,
) -> dict[str, Any]:
    rows, notes = [], {}
    plot_folder = folder / "plots"
    if plots:
        plot_folder.mkdir()
    iterator: Any = files
    if progress and sys.stderr.isatty():
        from tqdm import tqdm

        iterator = tqdm(files, desc="scenarios", unit="scenario", leave=False)
    for path in iterator:
        scenario_rows, records = run_scenario(path)
        rows += scenario_rows
        scenario, _ = load_task(path)
        notes[scenario.name] = scenario.benchmark.note if scenario.benchmark else ""
        if plots:
            write_scenario_plots(records, scenario.robot, plot_folder, scenario.name)
    sweep_rows = sweep(min(runs, 24) if quick else runs, seed=seed, n_jobs=n_jobs, progress=progress)
    statistics = sweep_statistics(sweep_rows)
    if progress and sys.stderr.isatty():  # like the bars: a terminal's, not a log's
        print("reachable targets ...", file=sys.stderr, flush=True)
    reach_rows = reach_experiment(targets, seed=seed, n_jobs=n_jobs)
    if plots:
        reach_plot(reach_rows, plot_folder / "reach.png")
    payload = {
        "results": rows,
        "sweep": {"runs": sweep_rows, "statistics": statistics, "seed": seed},
        "reach": reach_rows,
    }
    (folder / "results.json").write_text(json.dumps(payload, indent=2) + "\n")
    text = "\n".join(
        [markdown(rows, notes), sweep_markdown(statistics, seed), reach_markdown(reach_rows), GENERAL_NOTES]
    )
    (folder / "results.md").write_text(text)
    return payload


def run_all_into(
    tasks: Path,
    folder: Path,
    quick: bool = False,
    runs: int = 300,
    seed: int = 0,
    n_jobs: int = 2,
    plots: bool = True,
    progress: bool = False,
    targets: int | None = None,
) -> dict[str, Any]:
    """run_all's work written straight into `folder` (which must exist): results.json,
    results.md and (if `plots`) plots/. The command line stages and marks it (lynx_qp._outputs)."""
    count = targets if targets is not None else (REACH_QUICK if quick else REACH_FULL)
    return _run_all_into(benchmark_files(tasks), folder, quick, runs, seed, n_jobs, plots, progress, count)


@contextlib.contextmanager
def dask_scheduler(address: str) -> Iterator[None]:
    """joblib's work (the sweep, the reach runs) sent to the Dask scheduler at `address` while
    inside; LynxQPError if dask.distributed is missing or the scheduler cannot be reached."""
    import logging

    try:
        import joblib
        from distributed import Client
    except ImportError:
        raise LynxQPError("--scheduler: needs dask.distributed; pip install 'lynx-qp[cluster]'") from None
    logging.getLogger("distributed").setLevel(logging.ERROR)  # its connection chatter is not the user's
    try:
        client = Client(address, timeout="10s")
    except (OSError, TimeoutError, ValueError) as error:
        detail = " ".join(str(error).split())
        raise LynxQPError(f"--scheduler: cannot reach a Dask scheduler at {address!r} ({detail})") from None
    with client, joblib.parallel_config(backend="dask"):
        yield


def run_bench(
    tasks: Path,
    out: Path,
    *,
    quick: bool = False,
    runs: int = 300,
    seed: int = 0,
    n_jobs: int = 2,
    plots: bool = True,
    targets: int | None = None,
    scheduler: str | None = None,
    progress: bool = False,
) -> dict[str, Any]:
    """`lynx-qp bench`: run_all_into a staging folder that replaces `out` at the end (only if
    lynx-qp wrote `out`; lynx_qp._outputs), on the Dask scheduler at `scheduler` if given.
    Returns results.json's mapping."""
    folder = check_owned(out, "bench")
    payload: dict[str, Any] = {}

    def write(staging: Path) -> None:
        payload.update(
            run_all_into(
                tasks, staging, quick=quick, runs=runs, seed=seed, n_jobs=min(n_jobs, runs), plots=plots,
                progress=progress, targets=targets,
            )
        )  # fmt: skip

    with dask_scheduler(scheduler) if scheduler is not None else contextlib.nullcontext():
        replace_folder(folder, "bench", write)
    return payload
