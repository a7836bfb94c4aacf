"""Direction-preserving scaling (QPController(..., scaling="direction")) against the default QP.

Run: python benchmarks/scaling.py [--out DIR]. Three parts, each on both modes in one run:

1. Per step, on the Panda: at 200 configurations inside the limits (margin 0.2 rad, seed 11),
   a twist (all six axes) scaled so that its pinv answer is 3x the joint speed limits; the
   achieved twist J dq split into its part along the command and the part off it. Reported:
   off-axis / along (median and largest), alpha and the statuses; alpha is checked against
   scipy's LP (max alpha with J dq = alpha xi within the step's bounds).
2. Closed loop: tasks/panda_fast_line.yaml (0.39 m along +y in 0.1 s, three times what the
   joints allow, then held; orientation held; the kinematic plant) under both modes, at the
   file's dt 0.01 s and at 0.002 s: the TCP's largest distance from the line, where it is at
   0.6 s, when it first comes within 1 mm of the end point, the statuses.
3. A singular start: the Lynx at q = [0, 0, -pi/2, 0, 0] (the course's singular example),
   position axes weighted, commanded 0.05 m/s along the direction it has lost.

Results go to benchmarks/results/scaling.json and .md.
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path

import numpy as np
from scipy.optimize import linprog

sys.path.insert(0, str(Path(__file__).parent))
from _common import machine, save

import lynx_qp as lq
from lynx_qp.rollout import rollout
from lynx_qp.taskfile import load_task

ROOT = Path(__file__).resolve().parent.parent
PANDA = ROOT / "examples" / "arms" / "panda.urdf"
LINE_TASK = ROOT / "tasks" / "panda_fast_line.yaml"
MODES = {"default": "least_squares", "direction": "direction"}


def off_axis(achieved: np.ndarray, command: np.ndarray) -> float:
    """|achieved's part off the command's axis| / |its part along it| (inf when none is along)."""
    axis = command / np.linalg.norm(command)
    along = float(achieved @ axis)
    off = float(np.linalg.norm(achieved - along * axis))
    return off / abs(along) if along != 0.0 else np.inf


def largest_alpha(J: np.ndarray, xi: np.ndarray, lb: np.ndarray, ub: np.ndarray) -> float:
    """max alpha in [0, 1] with J dq = alpha xi, lb <= dq <= ub (scipy's HiGHS LP)."""
    n = J.shape[1]
    got = linprog(
        np.r_[np.zeros(n), -1.0], A_eq=np.hstack([J, -xi[:, None]]), b_eq=np.zeros(J.shape[0]),
        bounds=[*zip(lb, ub, strict=True), (0.0, 1.0)], method="highs",
    )  # fmt: skip
    return float(-got.fun) if got.status == 0 else float("nan")


def per_step(count: int, factor: float) -> dict[str, dict[str, object]]:
    panda = lq.load_arm(PANDA, "panda_hand_tcp")
    rng = np.random.default_rng(11)
    cases = []
    for q in panda.random_configurations(count, rng, margin=0.2):
        xi = rng.normal(size=6)
        xi *= factor / np.max(np.abs(np.linalg.pinv(panda.jacobian(q)) @ xi) / panda.dq_max)
        cases.append((q, xi))
    results: dict[str, dict[str, object]] = {}
    for mode, scaling in MODES.items():
        controller = lq.QPController(panda, 0.01, scaling=scaling, guide=False)
        ratios, alphas, lp_gaps, statuses = [], [], [], Counter()
        for q, xi in cases:
            s = controller.solve(q, xi[:3], xi[3:])
            J = panda.jacobian(q)
            ratios.append(off_axis(J @ s.dq, xi))
            statuses[str(s.status)] += 1
            if scaling == "direction":
                alphas.append(s.scale)
                lp_gaps.append(abs(s.scale - largest_alpha(J, xi, s.lb, s.ub)))
        entry: dict[str, object] = {
            "cases": count,
            "off_axis_over_along_median": float(np.median(ratios)),
            "off_axis_over_along_max": float(np.max(ratios)),
            "statuses": dict(statuses),
        }
        if alphas:
            entry |= {
                "alpha_min": float(np.min(alphas)),
                "alpha_median": float(np.median(alphas)),
                "alpha_max": float(np.max(alphas)),
                "alpha_vs_lp_max_gap": float(np.max(lp_gaps)),
            }
        results[mode] = entry
    return results


def closed_loop(dt: float) -> dict[str, dict[str, object]]:
    results: dict[str, dict[str, object]] = {}
    for mode, scaling in MODES.items():
        scenario, _ = load_task(LINE_TASK)
        scenario.dt = dt
        scenario.controller.options["scaling"] = scaling
        record = rollout(scenario)
        start, end = record.p[0], record.p_ref[-1]
        axis = (end - start) / np.linalg.norm(end - start)
        rel = record.p - start
        deviation = np.linalg.norm(rel - np.outer(rel @ axis, axis), axis=1)
        to_end = np.linalg.norm(record.p - end, axis=1)
        near = np.flatnonzero(to_end < 1e-3)
        results[mode] = {
            "steps": len(record.t) - 1,
            "max_deviation_from_line_m": float(deviation.max()),
            "final_distance_to_end_m": float(to_end[-1]),
            "first_within_1mm_of_end_s": float(record.t[near[0]]) if near.size else None,
            "max_orientation_error_rad": float(np.nanmax(record.orientation_error)),
            "statuses": dict(Counter(record.status[1:])),
        }
    return results


def singular_start() -> dict[str, object]:
    robot = lq.lynx()
    q = np.array([0.0, 0.0, -np.pi / 2, 0.0, 0.0])
    J_v = robot.jacobian(q)[:3]
    lost = np.linalg.svd(J_v)[0][:, -1]
    results: dict[str, object] = {"sigma_min_position": float(np.linalg.svd(J_v, compute_uv=False)[-1])}
    for mode, scaling in MODES.items():
        controller = lq.QPController(robot, 0.01, scaling=scaling, guide=False, weights=[1, 1, 1, 0, 0, 0])
        s = controller.solve(q, 0.05 * lost)
        results[mode] = {
            "status": str(s.status),
            "alpha": s.scale,
            "max_abs_dq_rad_s": float(np.abs(s.dq).max()),
            "achieved_speed_m_s": float(np.linalg.norm(J_v @ s.dq)),
        }
    return results


def table(steps: dict, loops: dict, singular: dict, count: int, factor: float) -> str:
    d, s = steps["default"], steps["direction"]
    lines = [
        "# Direction-preserving scaling",
        "",
        '`python benchmarks/scaling.py`: `QPController(..., scaling="direction")` against the default QP, one run.',
        "",
        f"## Per step (Panda, {count} configurations, each twist {factor:g}x what the joints allow)",
        "",
        "| mode | off-axis / along, median | off-axis / along, largest | alpha (min / median / max) | statuses |",
        "|---|---:|---:|---|---|",
        f"| default | {d['off_axis_over_along_median']:.3g} | {d['off_axis_over_along_max']:.3g} | - | "
        f"{_statuses(d['statuses'])} |",
        f"| direction | {s['off_axis_over_along_median']:.2e} | {s['off_axis_over_along_max']:.2e} | "
        f"{s['alpha_min']:.3f} / {s['alpha_median']:.3f} / {s['alpha_max']:.3f} | {_statuses(s['statuses'])} |",
        "",
        f"alpha against scipy's LP (max alpha with J dq = alpha xi within the same bounds): largest gap "
        f"{s['alpha_vs_lp_max_gap']:.1e}.",
        "",
        "## Closed loop: tasks/panda_fast_line.yaml (0.39 m along +y in 0.1 s, 3x the joints' speed, then held)",
        "",
        "| dt | mode | largest distance from the line | at 0.6 s: distance to the end point "
        "| first within 1 mm of it | largest orientation error | statuses |",
        "|---:|---|---:|---:|---:|---:|---|",
    ]
    for dt, loop in loops.items():
        for mode in MODES:
            r = loop[mode]
            first = r["first_within_1mm_of_end_s"]
            within = "not by 0.6 s" if first is None else f"{first:.2f} s"
            lines.append(
                f"| {dt} s | {mode} | {r['max_deviation_from_line_m'] * 1e3:.3f} mm "
                f"| {r['final_distance_to_end_m'] * 1e3:.3f} mm | {within} | {r['max_orientation_error_rad']:.2e} rad "
                f"| {_statuses(r['statuses'])} |"
            )
    lines += [
        "",
        "With scaling every step's achieved twist is along its command; what remains off the line is the "
        "period's curvature (the joints turn through dq dt in one period), which the next step's pose error "
        "corrects: it shrinks with dt. Without scaling the least-squares answer gives up position and "
        "orientation where the joints saturate.",
        "",
        "## Singular start (the Lynx at q = [0, 0, -pi/2, 0, 0], 0.05 m/s along the lost direction)",
        "",
        f"sigma_min of the position Jacobian: {singular['sigma_min_position']:.1e}.",
        "",
        "| mode | status | alpha | largest abs(dq) | achieved speed |",
        "|---|---|---:|---:|---:|",
    ]
    for mode in MODES:
        r = singular[mode]
        lines.append(
            f"| {mode} | {r['status']} | {r['alpha']:.3g} | {r['max_abs_dq_rad_s']:.3g} rad/s "
            f"| {r['achieved_speed_m_s']:.3g} m/s |"
        )
    return "\n".join(lines)


def _statuses(counts: dict) -> str:
    return ", ".join(f"{name} {value}" for name, value in sorted(counts.items(), key=lambda item: -item[1]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=None, help="results folder (default benchmarks/results)")
    parser.add_argument("--cases", type=int, default=200, help="configurations of the per-step part")
    args = parser.parse_args()
    factor = 3.0
    print("per step ...", flush=True)
    steps = per_step(args.cases, factor)
    print("closed loop ...", flush=True)
    loops = {str(dt): closed_loop(dt) for dt in (0.01, 0.002)}
    singular = singular_start()
    text = table(steps, loops, singular, args.cases, factor)
    folder = save(
        "scaling",
        {"machine": machine(), "factor": factor, "per_step": steps, "closed_loop": loops, "singular_start": singular},
        text,
        args.out,
    )
    print(text)
    print(f"written to {folder}/scaling.md")


if __name__ == "__main__":
    main()
