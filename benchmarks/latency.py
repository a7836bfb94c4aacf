"""Control-step latency: the QP step per installed solver, pinv for scale, and a mink step.

Run: python benchmarks/latency.py [--quick] [--out DIR]. Every method steps through the same
sequence of (q, commanded v) states; the methods take turns round by round, so that machine
noise falls on all of them alike, and each call is timed on its own (median and p99).
Results go to benchmarks/results/latency.json and .md.
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import machine, save

import lynx_qp as lq

DT = 0.01
STATES = 200


def make_states(robot: lq.LynxArm, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """STATES configurations inside the limits and commanded linear velocities [m/s]: most
    0.05 m/s (bounds inactive), one in five 1 m/s (the velocity bounds become active)."""
    Q = robot.random_configurations(STATES, rng, margin=0.05)
    V = rng.normal(size=(STATES, 3))
    V *= (np.where(rng.random(STATES) < 0.2, 1.0, 0.05) / np.linalg.norm(V, axis=1))[:, None]
    return Q, V


def mink_step_factory(robot: lq.LynxArm, Q: np.ndarray, V: np.ndarray) -> Callable[[int], object]:
    """A full mink step at state k: update(q), target = pose + v dt, solve_ik(daqp), integrate."""
    import mink

    from lynx_qp.mujoco_model import END_EFFECTOR_SITE, build_model

    model = build_model(robot)
    configuration = mink.Configuration(model)
    task = mink.FrameTask(END_EFFECTOR_SITE, "site", position_cost=1.0, orientation_cost=0.0)
    velocities = {name: float(limit) for name, limit in zip(robot.joint_names, robot.dq_max, strict=True)}
    limits = [mink.ConfigurationLimit(model), mink.VelocityLimit(model, velocities)]
    targets = []
    for q, v in zip(Q, V, strict=True):
        T = robot.fk(q)
        T[:3, 3] += v * DT
        targets.append(mink.SE3.from_matrix(T))

    def step(k: int) -> object:
        configuration.update(Q[k])
        task.set_target(targets[k])
        velocity = mink.solve_ik(configuration, [task], DT, "daqp", damping=1e-6, limits=limits)
        configuration.integrate_inplace(velocity, DT)
        return velocity

    return step


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="a few rounds only (a smoke run)")
    parser.add_argument("--out", type=Path, default=None, help="folder for latency.json/.md (default: results/)")
    args = parser.parse_args()
    rounds = 6 if args.quick else 60
    warnings.simplefilter("ignore")  # qpsolvers' dense-to-sparse conversion notes

    robot = lq.lynx()
    Q, V = make_states(robot, np.random.default_rng(0))
    J_all = [robot.jacobian(q) for q in Q]
    xi_all = [np.concatenate([v, np.zeros(3)]) for v in V]
    nan3 = np.full(3, np.nan)

    methods: dict[str, Callable[[int], object]] = {}
    default = lq.QPController(robot, DT)
    methods[f"QP step, default ({default.solver}, unconstrained minimiser tried first)"] = lambda k: default.solve(
        Q[k], V[k]
    )
    for name in lq.available_solvers():
        controller = lq.QPController(robot, DT, solver=name, try_unconstrained=False)
        methods[f"QP step, {name}, solver on every step"] = lambda k, c=controller: c.solve(Q[k], V[k])
    methods["np.linalg.pinv(J) @ v (J given)"] = lambda k: np.linalg.pinv(J_all[k]) @ xi_all[k]
    methods["course ik_velocity (Jacobian + pinv)"] = lambda k: lq.ik_velocity(robot, Q[k], V[k], nan3)
    methods["mink step (update, solve_ik daqp, integrate)"] = mink_step_factory(robot, Q, V)

    samples: dict[str, list[float]] = {name: [] for name in methods}
    for method in methods.values():  # warm-up
        for k in range(STATES):
            method(k)
    perf = time.perf_counter
    for r in range(rounds):
        if r % max(1, rounds // 6) == 0:
            print(f"  round {r + 1}/{rounds}", flush=True)
        for name, method in methods.items():
            times = samples[name]
            for k in range(STATES):
                start = perf()
                method(k)
                times.append(perf() - start)

    rows = []
    for name, times in samples.items():
        values = np.array(times) * 1e6
        rows.append(
            {
                "name": name,
                "calls": len(values),
                "median_us": float(np.median(values)),
                "p99_us": float(np.percentile(values, 99)),
            }
        )
    by_name = {row["name"]: row for row in rows}
    default_name = next(iter(methods))
    pinv_us = by_name["np.linalg.pinv(J) @ v (J given)"]["median_us"]
    mink_us = by_name["mink step (update, solve_ik daqp, integrate)"]["median_us"]
    default_us = by_name[default_name]["median_us"]
    daqp_every = by_name.get("QP step, daqp, solver on every step", {}).get("median_us", float("nan"))
    unconstrained_share = float(np.mean([default.solve(Q[k], V[k]).solver == "unconstrained" for k in range(STATES)]))
    summary = {
        "default_step_over_pinv": default_us / pinv_us,
        "daqp_every_step_over_pinv": daqp_every / pinv_us,
        "mink_over_default_step": mink_us / default_us,
        "share_of_states_solved_unconstrained": unconstrained_share,
        "targets": {"default_step_over_pinv_at_most": 1.0, "mink_over_default_step_at_least": 4.0},
    }
    info = machine()
    lines = [
        "# Control-step latency",
        "",
        f"Machine: {info['cpus']} CPUs, Python {info['python']}, numpy {info['numpy']}; "
        f"{'quick run' if args.quick else 'full run'}; {STATES} states x {rounds} interleaved rounds, "
        "each call timed alone.",
        "",
        "| method | median [us] | p99 [us] |",
        "|---|---|---|",
        *(f"| {row['name']} | {row['median_us']:.1f} | {row['p99_us']:.1f} |" for row in rows),
        "",
        f"- Default QP step / pinv: {summary['default_step_over_pinv']:.2f} (target <= 1.0); with daqp called on "
        f"every step: {summary['daqp_every_step_over_pinv']:.2f}.",
        f"- mink step / default QP step: {summary['mink_over_default_step']:.1f} (target >= 4).",
        f"- {unconstrained_share:.0%} of the states needed no solver call (no bound active).",
    ]
    table = "\n".join(lines)
    name = "latency" + ("_quick" if args.quick else "")
    folder = save(name, {"machine": info, "quick": args.quick, "rows": rows, "summary": summary}, table, args.out)
    print()
    print(table)
    print(f"\nsaved to {folder}")


if __name__ == "__main__":
    main()
