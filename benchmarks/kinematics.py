"""Kinematics speed: single-configuration FK + Jacobian, pinv for scale, batched Jacobians.

Run: python benchmarks/kinematics.py [--quick] [--out DIR]. Every number is a median; the
ratios are between rows measured in this same run. Results go to benchmarks/results/.
Every arm goes through the same compiled chain kernels: the Lynx (DH table), and the shipped
test arms read from files (examples/arms/: a 7-joint URDF, a 5-joint URDF, a 6-joint MJCF).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import machine, per_call_times, save
from _dh_kernel_previous import point_pose_jacobian as baseline_dh_kernel

import lynx_qp as lq

ARMS = Path(__file__).resolve().parents[1] / "examples" / "arms"
FILE_ARMS = {
    "panda.urdf": "panda_hand_tcp",
    "so_arm.urdf": "gripper_tip",
    "gantry.urdf": "tool",
    "mixed_arm.xml": "tool",
}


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
    arms = {name: lq.load_arm(ARMS / name, end_effector=tip) for name, tip in FILE_ARMS.items()}
    panda = arms["panda.urdf"]
    rng = np.random.default_rng(0)
    q = robot.random_configurations(1, rng)[0]
    J = robot.jacobian(q)
    rows: list[dict[str, object]] = []

    no_offset = np.zeros(3)
    baseline_dh_kernel(robot.dh, q, robot.n, no_offset)  # compile before timing
    singles = {
        "lynx fk_jacobian(q) (pose + Jacobian, input checked)": lambda: robot.fk_jacobian(q),
        "lynx chain kernel, unchecked (the control loop's call)": lambda: robot._fk_jacobian_unchecked(q),
        "lynx previous DH kernel, unchecked (the baseline it replaced)": lambda: baseline_dh_kernel(
            robot.dh, q, robot.n, no_offset
        ),
        "lynx jacobian(q)": lambda: robot.jacobian(q),
        "lynx fk(q)": lambda: robot.fk(q),
        "lynx jacobian(q, joint=3) (the wrist point)": lambda: robot.jacobian(q, joint=3),
        "np.linalg.pinv(J) (6 x 5)": lambda: np.linalg.pinv(J),
    }
    for name, arm in arms.items():
        q_arm = arm.random_configurations(1, rng)[0]
        singles[f"{name} (n = {arm.n}) fk_jacobian(q)"] = lambda arm=arm, q_arm=q_arm: arm.fk_jacobian(q_arm)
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
    batches = {"lynx jacobian(Q) batched": (robot, Q)}
    for name, arm in arms.items():
        batches[f"{name} (n = {arm.n}) jacobian(Q) batched"] = (arm, arm.random_configurations(batch_size, rng))
    for name, (arm, Q_arm) in batches.items():
        print(f"  timing {name} ...", flush=True)
        seconds = _median_seconds(lambda arm=arm, Q_arm=Q_arm: arm.jacobian(Q_arm), repeats)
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

    print("solve_ik on random reachable targets (position only; start: another random configuration)")
    ik_rows: dict[str, dict[str, float]] = {}
    for name, arm in (("lynx", robot), ("panda.urdf", panda)):
        ik_rng = np.random.default_rng(1)
        lq.solve_ik(arm, arm.fk(arm.random_configurations(1, ik_rng)[0]))  # warm
        seconds, reached = [], 0
        for _ in range(50 if args.quick else 200):
            goal, start = arm.random_configurations(2, ik_rng)
            result = lq.solve_ik(arm, arm.fk(goal), q0=start)
            seconds.append(result.seconds)
            reached += bool(result.success and result.error_m <= 1e-9 and arm.within_limits(result.q))
        ik_rows[name] = {
            "targets": len(seconds),
            "reached": reached,
            "median_ms": float(np.median(seconds)) * 1e3,
            "p99_ms": float(np.percentile(seconds, 99)) * 1e3,
            "max_ms": float(np.max(seconds)) * 1e3,
        }
        rows.append({"name": f"{name} solve_ik", "kind": "ik", **ik_rows[name]})

    lynx_batch_rate = batch_size / batch["lynx jacobian(Q) batched"]
    panda_single = medians[f"panda.urdf (n = {panda.n}) fk_jacobian(q)"]
    chain_kernel = medians["lynx chain kernel, unchecked (the control loop's call)"]
    baseline_kernel = medians["lynx previous DH kernel, unchecked (the baseline it replaced)"]
    panda_batch_rate = batch_size / batch[f"panda.urdf (n = {panda.n}) jacobian(Q) batched"]
    summary = {
        "fk_jacobian_median_us": fk_jac * 1e6,
        "fk_jacobian_target_us": 5.0,
        "pinv_over_fk_jacobian": pinv / fk_jac,
        "batched_jacobians_per_second": lynx_batch_rate,
        "batched_target_per_second": 2e6,
        "batched_over_python_loop": lynx_batch_rate / (loop_size / loop_seconds),
        "chain_kernel_over_baseline_dh_kernel": chain_kernel / baseline_kernel,
        "seven_joint_fk_jacobian_median_us": panda_single * 1e6,
        "seven_joint_over_lynx_fk_jacobian": panda_single / fk_jac,
        "seven_joint_over_lynx_target": 2.0,
        "seven_joint_batched_jacobians_per_second": panda_batch_rate,
        "seven_joint_batched_target_per_second": 1.5e6,
        "solve_ik_lynx": ik_rows["lynx"],
        "solve_ik_target_ms": 20.0,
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
        elif row["kind"] == "ik":
            lines.append(
                f"| {name}: {row['reached']} of {row['targets']} random reachable targets to 1e-9 m | "
                f"{row['median_ms']:.2f} ms (p99 {row['p99_ms']:.2f}, max {row['max_ms']:.2f}) | |"
            )
        else:
            median_ms = float(row["median_s"]) * 1e3  # type: ignore[arg-type]
            lines.append(f"| {name} (N = {row['N']:,}) | {median_ms:.1f} ms | {row['per_second']:,.0f} /s |")
    lines += [
        "",
        f"- FK + Jacobian: {summary['fk_jacobian_median_us']:.2f} us (target < 5 us); pinv of the same Jacobian "
        f"costs {summary['pinv_over_fk_jacobian']:.1f}x as much.",
        f"- Batched: {lynx_batch_rate / 1e6:.2f} million Jacobians/s (target >= 2), "
        f"{summary['batched_over_python_loop']:.0f}x the Python loop.",
        f"- The Lynx through the chain kernel: {chain_kernel * 1e6:.2f} us against {baseline_kernel * 1e6:.2f} us for "
        f"the previous DH kernel it replaced ({summary['chain_kernel_over_baseline_dh_kernel']:.2f}x; target <= 1).",
        f"- 7-joint URDF arm (panda.urdf): FK + Jacobian {panda_single * 1e6:.2f} us, "
        f"{summary['seven_joint_over_lynx_fk_jacobian']:.2f}x the Lynx's (target <= 2x); batched "
        f"{panda_batch_rate / 1e6:.2f} million Jacobians/s (target >= 1.5).",
        f"- solve_ik on the Lynx: {ik_rows['lynx']['reached']} of {ik_rows['lynx']['targets']} reachable targets "
        f"to 1e-9 m within the limits; the slowest call {ik_rows['lynx']['max_ms']:.2f} ms (target <= 20 ms).",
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
