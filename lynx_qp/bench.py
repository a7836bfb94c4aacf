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
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .exceptions import TaskFileError
from .reach import reach_experiment, reach_markdown, reach_plot
from .rollout import Record, Scenario, rollout, summarize
from .taskfile import load_task

CONTROLLERS = ("pinv", "dls", "qp", "mink")
REACH_FULL, REACH_QUICK = 300, 50
"""Targets of the reachable-targets experiment (lynx_qp.reach) in a full and a --quick run."""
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
SWEEP_OPTIONS: dict[str, dict[str, Any]] = {"qp": {"rest": np.zeros(5)}, "dls": {"damping": 0.05}}
"""Each controller's options in the sweep: those a task file gives it by default."""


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
        controller=ControllerSpec(type="qp", options=SWEEP_OPTIONS["qp"]),
    )


def sweep_run(seed: int, controllers: Sequence[str] = CONTROLLERS) -> list[dict[str, Any]]:
    """One sweep run under every controller: the metrics that the sweep's statistics need."""
    from dataclasses import replace

    from .rollout import ControllerSpec

    base = sweep_scenario(seed)
    rows = []
    for name in controllers:
        scenario = replace(base, controller=ControllerSpec(type=name, options=SWEEP_OPTIONS.get(name, {})))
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
    another joblib backend spreads them elsewhere with no other change)."""
    import sys

    from joblib import Parallel, delayed

    seeds = range(seed, seed + runs)
    results: Any = Parallel(n_jobs=n_jobs, return_as="generator")(delayed(sweep_run)(s) for s in seeds)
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


# -- the workspace singularity map ------------------------------------------------------------


def singularity_map(resolution: int = 120, samples: int = 60) -> dict[str, np.ndarray]:
    """The best smallest singular value of the position Jacobian over the vertical slice y = 0.

    Grids the pitch joints q1, q2, q3 (`samples` values each, within the limits; base and roll
    at 0), computes every configuration's end-effector position and the smallest singular value
    of its 3 x 5 position Jacobian (batched), and keeps per pixel of a `resolution` x
    `resolution` grid of (x, z) [m] the largest value reached there (the best conditioning any
    configuration offers at that point; NaN where no configuration reaches). Returns x (R,),
    z (R,) pixel centres [m] and sigma (R, R) [m/rad], rows z, columns x.
    """
    from .lynx import lynx
    from .singularity import singular_values

    robot = lynx()
    axes = [np.linspace(robot.q_min[j], robot.q_max[j], samples) for j in (1, 2, 3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    Q = np.zeros((len(grid), robot.n))
    Q[:, 1:4] = grid
    sigma = np.empty(len(Q))
    points = np.empty((len(Q), 3))
    for start in range(0, len(Q), 20_000):  # batched, in chunks that stay in cache
        rows = slice(start, start + 20_000)
        T = robot.fk(Q[rows])
        points[rows] = T[:, :3, 3]
        sigma[rows] = singular_values(robot.jacobian(Q[rows])[:, :3, :])[:, -1]
    reach = 0.0762 + 0.14605 + 0.187325 + 0.068
    x = np.linspace(-reach, reach, resolution)
    z = np.linspace(0.0762 - reach, 0.0762 + reach, resolution)
    ix = np.clip(np.round((points[:, 0] - x[0]) / (x[1] - x[0])).astype(int), 0, resolution - 1)
    iz = np.clip(np.round((points[:, 2] - z[0]) / (z[1] - z[0])).astype(int), 0, resolution - 1)
    best = np.full((resolution, resolution), -np.inf)
    np.maximum.at(best, (iz, ix), sigma)
    best[np.isinf(best)] = np.nan
    return {"x": x, "z": z, "sigma": best}


def write_map(data: dict[str, np.ndarray], folder: Path) -> list[Path]:
    """singularity_map.png (heat map, singular families marked) and singularity_map.npz/.csv."""
    from matplotlib.figure import Figure

    x, z, sigma = data["x"], data["z"], data["sigma"]
    npz = folder / "singularity_map.npz"
    np.savez_compressed(npz, x=x, z=z, sigma=sigma)
    csv = folder / "singularity_map.csv"
    X, Z = np.meshgrid(x, z)
    table = np.column_stack([X.ravel(), Z.ravel(), sigma.ravel()])
    np.savetxt(csv, table, fmt="%.6g", delimiter=",", header="x_m,z_m,sigma_min_m_per_rad", comments="")
    fig = Figure(figsize=(7, 6), dpi=110)
    ax = fig.subplots()
    image = ax.pcolormesh(x, z, sigma, shading="nearest", cmap="viridis")
    fig.colorbar(image, ax=ax, label="best smallest singular value of J_p [m/rad]")
    shoulder, reach = 0.0762, 0.14605 + 0.187325 + 0.068
    angle = np.linspace(0, 2 * np.pi, 200)
    ax.plot(reach * np.cos(angle), shoulder + reach * np.sin(angle), "k--", lw=1, label="full stretch (elbow)")
    ax.axvline(0.0, color="r", ls=":", lw=1.5, label="over the base axis (shoulder)")
    ax.plot([0.0], [0.477575], "r*", ms=10, label="straight up: q = [0, 0, -pi/2, 0, 0]")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m] (y = 0)")
    ax.set_ylabel("z [m]")
    ax.set_title("Lynx, vertical slice y = 0: best sigma_min of the position Jacobian", fontsize=10)
    ax.legend(loc="lower left", fontsize=7)
    png = folder / "singularity_map.png"
    fig.savefig(png)
    return [png, npz, csv]


# -- the whole benchmark ----------------------------------------------------------------------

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
            write_plots(records, scenario.robot, plot_folder, scenario.name)
    sweep_rows = sweep(min(runs, 24) if quick else runs, seed=seed, n_jobs=n_jobs, progress=progress)
    statistics = sweep_statistics(sweep_rows)
    if progress:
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


def sweep_markdown(statistics: list[dict[str, Any]], seed: int) -> str:
    """The sweep's table and its never-recovering runs."""
    runs = statistics[0]["runs"] if statistics else 0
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
