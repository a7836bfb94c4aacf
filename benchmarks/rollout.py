"""Rollout-engine speed: steps per second per controller, and a whole `lynx-qp run`.

Run: python benchmarks/rollout.py [--quick] [--out DIR]. Part 1 runs tasks/circle.yaml (the
kinematic plant) under pinv, dls, qp and mink with `lynx_qp.rollout.rollout`, the per-step
record and its batched post-processing (poses, errors, singular values) included, plots
excluded; the controllers take turns round by round and each figure is the median over the
rounds of steps / wall time. Part 2 times the whole command `lynx-qp run tasks/circle.yaml`
(a 10 s task: new process, imports, rollout, summary.json, trajectory.csv, four plots and the
animation) after one untimed run that fills the compiled-kernel cache; median of the runs.
Part 3 runs `lynx-qp run tasks/circle.yaml --duration 1000 --no-plots` (100,000 steps) under qp
and pinv, taking turns: the command's own figure (its last line: steps per second from reading
the task file to the files written, summary and trajectory.csv included) and the whole
process's wall time (the interpreter's start and the imports too); medians.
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


def end_to_end(runs: int, duration: float) -> dict[str, dict[str, float]]:
    """Per controller (qp, pinv): median steps/s of `lynx-qp run --no-plots` as the command
    reports it, and of the whole process (wall time), over `runs` turns (after one untimed)."""
    figures: dict[str, dict[str, list[float]]] = {name: {"command": [], "process": []} for name in ("qp", "pinv")}
    steps = round(duration / 0.01)
    with tempfile.TemporaryDirectory() as folder:
        for k in range(runs + 1):
            for name in figures:
                command = [sys.executable, "-m", "lynx_qp.cli", "run", str(TASK), "--duration", f"{duration:g}"]
                command += ["--no-plots", "--controller", name, "--out", str(Path(folder) / f"{name}{k}")]
                start = time.perf_counter()
                done = subprocess.run(command, check=True, capture_output=True, text=True)
                wall = time.perf_counter() - start
                last = done.stdout.strip().splitlines()[-1]  # "100,000 steps in 1.92 s (52,164 steps/s; ..."
                rate = float(last.split("(")[1].split(" steps/s")[0].replace(",", ""))
                if k:
                    figures[name]["command"].append(rate)
                    figures[name]["process"].append(steps / wall)
    return {
        name: {
            "command_steps_per_s": float(np.median(v["command"])),
            "process_steps_per_s": float(np.median(v["process"])),
        }
        for name, v in figures.items()
    }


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
    long_duration = 20.0 if args.quick else 1000.0
    print(f"lynx-qp run --duration {long_duration:g} --no-plots, qp and pinv:")
    long_runs = end_to_end(1 if args.quick else 5, long_duration)
    qp_long, pinv_long = long_runs["qp"], long_runs["pinv"]
    qp = next(row for row in rows if row["controller"] == "qp")
    summary = {
        "qp_steps_per_s": qp["steps_per_s_median"],
        "run_with_plots_s_median": float(np.median(whole)),
        "run_without_plots_s_median": float(np.median(no_plots)),
        "long_run_duration_s": long_duration,
        "long_run": long_runs,
        "long_run_command_ratio_qp_over_pinv": qp_long["command_steps_per_s"] / pinv_long["command_steps_per_s"],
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
        "",
        f"`lynx-qp run tasks/circle.yaml --duration {long_duration:g} --no-plots` "
        f"({round(long_duration / 0.01):,} steps; median of {1 if args.quick else 5} turns each):",
        "",
        "| controller | steps/s, the command's own figure (task file to files written) "
        "| steps/s, whole process (interpreter start and imports too) |",
        "|---|---|---|",
        *(
            f"| {name} | {row['command_steps_per_s']:,.0f} | {row['process_steps_per_s']:,.0f} |"
            for name, row in long_runs.items()
        ),
        "",
        f"qp / pinv, the command's figure: {summary['long_run_command_ratio_qp_over_pinv']:.2f}x; whole process: "
        f"{qp_long['process_steps_per_s'] / pinv_long['process_steps_per_s']:.2f}x.",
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
