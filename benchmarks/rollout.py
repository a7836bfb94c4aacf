"""Rollout-engine speed: steps per second per controller, and a whole `lynx-qp run`.

Run: python benchmarks/rollout.py [--quick] [--out DIR]. Part 1 runs tasks/circle.yaml (the
kinematic plant) under pinv, dls, qp and mink with `lynx_qp.rollout.rollout`, the per-step
record and its batched post-processing (poses, errors, singular values) included, plots
excluded; the controllers take turns round by round and each figure is the median over the
rounds of steps / wall time. Part 2 times the whole command `lynx-qp run tasks/circle.yaml`
(a 10 s task: new process, imports, rollout, summary.json, trajectory.csv, four plots and the
animation) after one untimed run that fills the compiled-kernel cache; median of the runs.
Results go to benchmarks/results/rollout.json and .md.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import machine, save

from lynx_qp.rollout import rollout, summarize
from lynx_qp.taskfile import load_task

TASK = Path(__file__).resolve().parent.parent / "tasks" / "circle.yaml"
CONTROLLERS = ("qp", "pinv", "dls", "mink")


def engine_rates(rounds: int, duration: float) -> list[dict[str, object]]:
    """Per controller: median steps/s over `rounds` interleaved rollouts of `duration` [s]."""
    scenarios = {}
    for name in CONTROLLERS:
        scenario, _ = load_task(TASK, controller=name)
        scenario.duration = duration
        scenarios[name] = scenario
        rollout(scenario)  # warm-up: compiled kernels, MuJoCo model
    rates: dict[str, list[float]] = {name: [] for name in CONTROLLERS}
    last = {}
    for r in range(rounds):
        print(f"  round {r + 1}/{rounds}", flush=True)
        for name, scenario in scenarios.items():
            start = time.perf_counter()
            record = rollout(scenario)
            elapsed = time.perf_counter() - start
            rates[name].append(scenario.steps / elapsed)
            last[name] = summarize(record)
    return [
        {
            "controller": name,
            "steps": scenarios[name].steps,
            "rounds": rounds,
            "steps_per_s_median": float(np.median(rates[name])),
            "steps_per_s_min": float(np.min(rates[name])),
            "controller_step_us_median": last[name]["step_time_us_median"],
            "max_position_error_m": last[name]["max_position_error_m"],
        }
        for name in CONTROLLERS
    ]


def command_times(runs: int, extra: list[str]) -> list[float]:
    """Wall times [s] of `lynx-qp run tasks/circle.yaml`, after one untimed run."""
    command = [sys.executable, "-m", "lynx_qp.cli", "run", str(TASK), *extra]
    times = []
    with tempfile.TemporaryDirectory() as folder:
        for k in range(runs + 1):
            start = time.perf_counter()
            subprocess.run([*command, "--out", str(Path(folder) / f"run{k}")], check=True, capture_output=True)
            if k:
                times.append(time.perf_counter() - start)
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="a short smoke run")
    parser.add_argument("--out", type=Path, default=None, help="folder for rollout.json/.md (default: results/)")
    args = parser.parse_args()
    rounds, duration, runs = (2, 1.0, 1) if args.quick else (7, 10.0, 5)

    print("rollout engine:")
    rows = engine_rates(rounds, duration)
    print("whole lynx-qp run (plots and animation):")
    whole = command_times(runs, [])
    no_plots = command_times(runs, ["--no-plots"])
    qp = next(row for row in rows if row["controller"] == "qp")
    summary = {
        "qp_steps_per_s": qp["steps_per_s_median"],
        "run_with_plots_s_median": float(np.median(whole)),
        "run_without_plots_s_median": float(np.median(no_plots)),
    }
    info = machine()
    lines = [
        "# Rollout engine and `lynx-qp run`",
        "",
        f"Machine: {info['cpus']} CPUs, Python {info['python']}, numpy {info['numpy']}; "
        f"{'quick run' if args.quick else 'full run'}. Task: tasks/circle.yaml ({duration:g} s at dt 0.01 s), "
        "kinematic plant; the record and its post-processing included, plots excluded; "
        f"medians over {rounds} interleaved rounds.",
        "",
        "| controller | steps/s (median) | steps/s (slowest round) | controller step [us] (median) "
        "| max position error [m] |",
        "|---|---|---|---|---|",
        *(
            f"| {row['controller']} | {row['steps_per_s_median']:,.0f} | {row['steps_per_s_min']:,.0f} | "
            f"{row['controller_step_us_median']:.1f} | {row['max_position_error_m']:.2e} |"
            for row in rows
        ),
        "",
        f"Whole `lynx-qp run tasks/circle.yaml` (new process; 10 s task; median of {runs} after one untimed run): "
        f"{summary['run_with_plots_s_median']:.2f} s with the plots and the animation, "
        f"{summary['run_without_plots_s_median']:.2f} s with `--no-plots`.",
    ]
    table = "\n".join(lines)
    name = "rollout" + ("_quick" if args.quick else "")
    payload = {"machine": info, "quick": args.quick, "rows": rows, "run_with_plots_s": whole}
    payload["run_without_plots_s"] = no_plots
    payload["summary"] = summary
    folder = save(name, payload, table, args.out)
    print()
    print(table)
    print(f"\nsaved to {folder}")


if __name__ == "__main__":
    main()
