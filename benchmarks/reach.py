"""Reachable targets: how often each controller gets there, within the limits, and how fast.

Run: python benchmarks/reach.py [--quick] [--out DIR]. N seeded targets on the Lynx (300; 50
with --quick): start at a random in-limit configuration, target = the pose of another (so
every target is reachable within the limits), position only, 3 s at dt 0.01 s, closed loop
(gain 10 /s), kinematic plant. Per controller (pinv, dls, qp with the guide on (its default)
and off, mink): the fraction under 1 mm at 3 s, the median and p95 time to get under 1 mm and stay, runs with a
limit violation, the final errors; a plot of the fraction reached against time; and the
guided track's step time against `solve` on the same states (the guide's cost per step).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import guided_track_cost, machine, reach_targets, save

import lynx_qp as lq
from lynx_qp.controllers import make_controller

DT = 0.01
STEPS = 300
POSITION = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
CONTROLLERS = {"pinv": ("pinv", {}), "dls": ("dls", {}), "qp": ("qp", {}), "qp, guide off": ("qp", {"guide": False}),
               "mink": ("mink", {})}  # fmt: skip


def run(robot: lq.SerialArm, name: str, pairs: list[tuple[np.ndarray, np.ndarray]]) -> dict[str, object]:
    """One controller over every target: reach fraction, times, violations, errors, step times."""
    kind, options = CONTROLLERS[name]
    controller = make_controller(kind, robot, DT, POSITION, options=options)
    zero = np.zeros(6)
    errors = np.empty((len(pairs), STEPS + 1))
    violated = np.zeros(len(pairs), dtype=bool)
    step_seconds = []
    for k, (start, target) in enumerate(pairs):
        controller.reset()
        q = start.copy()
        errors[k, 0] = np.linalg.norm(robot.fk(q)[:3, 3] - target[:3, 3])
        for s in range(STEPS):
            begin = time.perf_counter()
            dq, _ = controller.step(q, target, zero)
            step_seconds.append(time.perf_counter() - begin)
            q = q + dq * DT
            violated[k] |= bool(np.any(np.abs(dq) > robot.dq_max + 1e-9) or not robot.within_limits(q, tol=1e-9))
            errors[k, s + 1] = np.linalg.norm(robot.fk(q)[:3, 3] - target[:3, 3])
    under = errors < 1e-3
    stays = np.flip(np.logical_and.accumulate(np.flip(under, axis=1), axis=1), axis=1)  # under from here on
    reached = stays[:, -1]
    first = np.argmax(stays, axis=1) * DT
    times = first[reached]
    steps_us = np.array(step_seconds) * 1e6
    return {
        "controller": name,
        "targets": len(pairs),
        "fraction_reached": float(reached.mean()),
        "time_to_1mm_median_s": float(np.median(times)) if len(times) else None,
        "time_to_1mm_p95_s": float(np.percentile(times, 95)) if len(times) else None,
        "runs_with_a_violation": int(violated.sum()),
        "final_error_median_m": float(np.median(errors[:, -1])),
        "final_error_max_m": float(errors[:, -1].max()),
        "step_us_median": float(np.median(steps_us)),
        "step_us_p99": float(np.percentile(steps_us, 99)),
        "step_us_max": float(steps_us.max()),
        "reached_by_time": stays.mean(axis=0).tolist(),
    }


def plot(rows: list[dict[str, object]], path: Path) -> None:
    """Fraction of targets under 1 mm (and staying) against time, one line per controller."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    t = np.arange(STEPS + 1) * DT
    for row in rows:
        broken = int(row["runs_with_a_violation"])  # type: ignore[call-overload]
        label = f"{row['controller']}" + (f" ({broken} runs break a limit)" if broken else " (limits kept)")
        ax.plot(t, np.array(row["reached_by_time"]) * 100, label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("targets under 1 mm [%]")
    ax.set_title(f"Random reachable Lynx targets ({rows[0]['targets']}), position only")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="50 targets (a smoke run)")
    parser.add_argument("--out", type=Path, default=None, help="folder for reach.json/.md/.png (default: results/)")
    args = parser.parse_args()
    robot = lq.lynx()
    pairs = reach_targets(robot, 50 if args.quick else 300)
    rows = []
    for name in CONTROLLERS:
        print(f"  {name} ...", flush=True)
        rows.append(run(robot, name, pairs))
    cost = guided_track_cost(robot, pairs[: 20 if args.quick else 100], STEPS, DT)
    lines = [
        "# Reachable targets",
        "",
        f"Machine: {machine()['cpus']} CPUs, Python {machine()['python']}; "
        f"{'quick run' if args.quick else 'full run'}. "
        f"{len(pairs)} targets (seed 0): start and target from two random in-limit configurations, position only, "
        f"{STEPS * DT:g} s at dt {DT} s, closed loop gain 10 /s, kinematic plant.",
        "",
        "| controller | under 1 mm at 3 s | time to 1 mm: median / p95 [s] | runs with a violation | "
        "final error: median / max [m] | step median / p99 / max [us] |",
        "|---|---|---|---|---|---|",
    ]
    for row in rows:
        median, p95 = row["time_to_1mm_median_s"], row["time_to_1mm_p95_s"]
        timing = "-" if median is None else f"{median:.2f} / {p95:.2f}"
        lines.append(
            f"| {row['controller']} | {float(row['fraction_reached']):.1%} | {timing} | "
            f"{row['runs_with_a_violation']} | "
            f"{float(row['final_error_median_m']):.2e} / {float(row['final_error_max_m']):.3g} | "
            f"{float(row['step_us_median']):.1f} / {float(row['step_us_p99']):.0f} / {float(row['step_us_max']):.0f} |"
        )
    lines += [
        "",
        f"Guided track against solve on the same states ({20 if args.quick else 100} targets): track median "
        f"{cost['track_guided_us_median']:.1f} us ({cost['track_over_solve_median']:.2f}x solve's "
        f"{cost['solve_us_median']:.1f} us), p99 {cost['track_guided_us_p99']:.0f} us, slowest "
        f"{cost['track_guided_us_max']:.0f} us (the step that runs solve_ik).",
        "",
        "pinv and DLS reach by breaking the joint limits (the runs with a violation); the QP and mink keep them and",
        "stop where a straight Cartesian descent meets a limit; the guide (on by default) takes the QP around through",
        "joint space. Its search runs one solve_ik start a step: no step waits for a whole multi-start solve.",
    ]
    table = "\n".join(lines)
    payload = {"machine": machine(), "quick": args.quick, "rows": rows, "guide_cost": cost}
    folder = save("reach" + ("_quick" if args.quick else ""), payload, table, args.out)
    plot(rows, folder / ("reach" + ("_quick" if args.quick else "") + ".png"))
    print()
    print(table)
    print(f"\nsaved to {folder}")


if __name__ == "__main__":
    main()
