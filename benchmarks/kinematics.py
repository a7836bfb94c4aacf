"""Kinematics speed: single-configuration FK + Jacobian, pinv for scale, batched Jacobians.

Run: python benchmarks/kinematics.py [--quick] [--out DIR]. Every number is a median; the
ratios are between rows measured in this same run. Results go to benchmarks/results/.
One configuration goes through the compiled DH chain (any arm); a batch of the Lynx through
its closed form, of any other arm through the numpy DH chain (both rows below).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import machine, per_call_times, save

import lynx_qp as lq
from lynx_qp.lynx import LYNX_POINTS


def _median_seconds(call, repeats: int) -> float:  # type: ignore[no-untyped-def]
    call()
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        samples.append(time.perf_counter() - start)
    return float(np.median(samples))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="fewer repeats and N = 10,000 (a smoke run)")
    parser.add_argument("--out", type=Path, default=None, help="folder for kinematics.json/.md (default: results/)")
    args = parser.parse_args()
    rounds, calls = (20, 200) if args.quick else (200, 1000)
    batch_size = 10_000 if args.quick else 100_000
    loop_size = 2_000 if args.quick else 20_000
    repeats = 3 if args.quick else 9

    robot = lq.lynx()
    generic = lq.SerialArm(robot.dh, robot.q_min, robot.q_max, robot.dq_max, points=LYNX_POINTS)
    rng = np.random.default_rng(0)
    q = robot.random_configurations(1, rng)[0]
    J = robot.jacobian(q)
    rows: list[dict[str, object]] = []

    singles = {
        "lynx fk_jacobian(q) (pose + Jacobian, input checked)": lambda: robot.fk_jacobian(q),
        "lynx jacobian(q)": lambda: robot.jacobian(q),
        "lynx fk(q)": lambda: robot.fk(q),
        "lynx jacobian(q, joint=3) (the wrist point)": lambda: robot.jacobian(q, joint=3),
        "np.linalg.pinv(J) (6 x 5)": lambda: np.linalg.pinv(J),
    }
    print("single configuration (median of per-call means over rounds; methods take turns)")
    means: dict[str, list[float]] = {name: [] for name in singles}
    for r in range(rounds):
        for name, call in singles.items():
            means[name].extend(per_call_times(call, calls, 1, warm=r == 0))
    medians = {name: float(np.median(values)) for name, values in means.items()}
    for name, median in medians.items():
        rows.append({"name": name, "kind": "single", "median_us": median * 1e6})
    fk_jac = medians["lynx fk_jacobian(q) (pose + Jacobian, input checked)"]
    pinv = medians["np.linalg.pinv(J) (6 x 5)"]

    print(f"batched Jacobians, N = {batch_size}")
    Q = robot.random_configurations(batch_size, rng)
    batch: dict[str, float] = {}
    for name, arm in (
        ("lynx jacobian(Q) batched (closed form)", robot),
        ("generic DH chain jacobian(Q) batched", generic),
    ):
        print(f"  timing {name} ...", flush=True)
        seconds = _median_seconds(lambda arm=arm: arm.jacobian(Q), repeats)
        batch[name] = seconds
        rows.append(
            {"name": name, "kind": "batch", "N": batch_size, "median_s": seconds, "per_second": batch_size / seconds}
        )
    print(f"  timing Python loop over lynx jacobian(q), {loop_size} configurations ...", flush=True)
    Q_loop = Q[:loop_size]
    loop_seconds = _median_seconds(lambda: [robot.jacobian(x) for x in Q_loop], max(3, repeats // 3))
    rows.append(
        {
            "name": "Python loop over lynx jacobian(q)",
            "kind": "batch",
            "N": loop_size,
            "median_s": loop_seconds,
            "per_second": loop_size / loop_seconds,
        }
    )

    lynx_batch_rate = batch_size / batch["lynx jacobian(Q) batched (closed form)"]
    summary = {
        "fk_jacobian_median_us": fk_jac * 1e6,
        "fk_jacobian_target_us": 5.0,
        "pinv_over_fk_jacobian": pinv / fk_jac,
        "batched_jacobians_per_second": lynx_batch_rate,
        "batched_target_per_second": 2e6,
        "batched_over_python_loop": lynx_batch_rate / (loop_size / loop_seconds),
    }
    lines = [
        "# Kinematics benchmark",
        "",
        f"Machine: {machine()['cpus']} CPUs, Python {machine()['python']}, numpy {machine()['numpy']}; "
        f"{'quick run' if args.quick else 'full run'}; medians.",
        "",
        "| what | median | rate |",
        "|---|---|---|",
    ]
    for row in rows:
        name = row["name"]
        if row["kind"] == "single":
            median_us = float(row["median_us"])  # type: ignore[arg-type]
            lines.append(f"| {name} | {median_us:.2f} us | {1e6 / median_us:,.0f} /s |")
        else:
            median_ms = float(row["median_s"]) * 1e3  # type: ignore[arg-type]
            lines.append(f"| {name} (N = {row['N']:,}) | {median_ms:.1f} ms | {row['per_second']:,.0f} /s |")
    lines += [
        "",
        f"- FK + Jacobian: {summary['fk_jacobian_median_us']:.2f} us (target < 5 us); pinv of the same Jacobian "
        f"costs {summary['pinv_over_fk_jacobian']:.1f}x as much.",
        f"- Batched: {lynx_batch_rate / 1e6:.2f} million Jacobians/s (target >= 2), "
        f"{summary['batched_over_python_loop']:.0f}x the Python loop.",
    ]
    table = "\n".join(lines)
    folder = save(
        "kinematics" + ("_quick" if args.quick else ""),
        {"machine": machine(), "quick": args.quick, "rows": rows, "summary": summary},
        table,
        args.out,
    )
    print()
    print(table)
    print(f"\nsaved to {folder}")


if __name__ == "__main__":
    main()
