"""Control-step latency on the same work: the QP step against pinv, DLS and mink.

Run: python benchmarks/latency.py [--quick] [--out DIR]. The states are taken from
trajectories, not drawn at random: the default QP runs every task file of tasks/ that has a
controller (closed loop, kinematic plant), and each recorded step gives a state (q, v*), v*
the position twist it commanded there [m/s]. Every method then computes dq for the same
states and the same rows, the position rows vx vy vz (orientation free):

- the QP step (`QPController.solve(q, v)`: checks, FK and Jacobian, the QP, the limits), by
  default (the compiled step: the unconstrained minimiser first, else the exact box QP), with
  the weights passed per call, with a user's Limit of 3 rows (evaluated in Python, solved in
  the compiled step by its dual active-set QP), with scaling="direction" (the command met
  exactly along its direction, scaled to the limits), with daqp on every step, and with OSQP;
- pinv: `np.linalg.pinv(J_p) @ v` with the Jacobian computed in the call, and the course's
  `ik_velocity` (its checks, its Jacobian, NaN rows deleted);
- DLS: plain numpy `J_p^T (J_p J_p^T + lambda^2 I)^-1 v` (lambda 0.05, Jacobian in the call),
  and `dls_velocity` (checks, SVD);
- mink: update the configuration, set the frame target one period ahead (pose + v* dt), solve
  with daqp; the same limits (ConfigurationLimit at the QP's position gain 0.5, VelocityLimit at
  dq_max), the same dt, damping 1e-6 (the QP's floor squared).

States are split by what the default QP met there: "easy" (no bound active: the unconstrained
minimiser was the answer) and "bound-active" (a velocity or position bound is active). The
methods take turns round by round; each call is timed alone; medians and p99 per class.
No pass/fail targets: the figures are reported as measured.

`track(q, target)` is timed apart (as built, with the weights per call, and with the user's
Limit of 3 rows), replayed along each trajectory in order (target = pose + v / 10: the command
v at the gain 10 /s; the guide on, its default), each call followed by
numpy DLS on the same state: the guide's rules look at consecutive calls (is the target the
one held, was the last step near a singularity), so shuffled states would time a guide that
jumps between unrelated targets, following each near a singularity, which no loop does.

Then the guide's cost: `track` (the reachability guide on, its default) against `solve` of the
same closed-loop command on the same states, along closed loops toward 100 held random
reachable targets (20 with --quick), 300 steps each: the steps that run a solve_ik start are
among them, so the p99 and the slowest call show what the guide adds.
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
from _common import guided_track_cost, machine, reach_targets, save

import lynx_qp as lq
from lynx_qp.rollout import rollout
from lynx_qp.taskfile import load_task
from lynx_qp.trajectories import JointVelocity

TASKS = Path(__file__).resolve().parent.parent / "tasks"
DT = 0.01
NAN3 = np.full(3, np.nan)


def trajectory_sequences() -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Per Lynx task file of tasks/ with a controller (kinematic plant; files of other arms are
    left out: the rows are the Lynx's), its default QP rollout in order: (Q (N, 5) the states,
    V (N, 3) the position twist commanded there [m/s], easy (N,) whether no bound was active
    there: the unconstrained minimiser was the default QP step's answer)."""
    robot = lq.lynx()
    controller = lq.QPController(robot, DT)
    sequences = []
    for path in sorted(TASKS.glob("*.yaml")):
        scenario, _ = load_task(path, controller="qp")
        if isinstance(scenario.reference, JointVelocity) or scenario.plant != "kinematic":
            continue
        if scenario.robot.name != "lynx" or scenario.robot.source is not None:
            continue
        record = rollout(scenario)
        p_ref, p = record.p_ref[:-1], record.p[:-1]
        feedforward = np.diff(record.p_ref, axis=0) / scenario.dt
        V = feedforward + scenario.controller.gain * (p_ref - p)
        Q = record.q[:-1]
        controller.reset()
        easy = np.array([controller.solve(q, v).solver == "unconstrained" for q, v in zip(Q, V, strict=True)])
        sequences.append((Q, V, easy))
    return sequences


def trajectory_states(
    sequences: list[tuple[np.ndarray, np.ndarray, np.ndarray]], per_class: int, rng: np.random.Generator
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Up to `per_class` states (Q (N, 5), V (N, 3)) per class, drawn from the sequences."""
    Q = np.vstack([sequence[0] for sequence in sequences])
    V = np.vstack([sequence[1] for sequence in sequences])
    easy = np.concatenate([sequence[2] for sequence in sequences])
    classes = {}
    for name, mask in (("easy", easy), ("bound-active", ~easy)):
        index = np.flatnonzero(mask)
        chosen = np.sort(rng.choice(index, size=min(per_class, len(index)), replace=False))
        classes[name] = (Q[chosen], V[chosen])
    return classes


def track_along(
    robot: lq.LynxArm, sequences: list[tuple[np.ndarray, np.ndarray, np.ndarray]], rounds: int
) -> dict[str, dict[str, np.ndarray]]:
    """`track` replayed along each trajectory in order (the controller reset at each one's
    start, so the guide sees what it sees in a closed loop), each call followed by numpy DLS
    on the same state; per class, every call's time [us] of each."""
    position = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
    tracker = lq.QPController(robot, DT, weights=position)
    per_call = lq.QPController(robot, DT)  # the same weights given with each call
    with_rows = lq.QPController(robot, DT, weights=position, limits=[ThreeRows()])
    damping2 = np.eye(3) * 0.05**2
    times: dict[str, dict[str, list[float]]] = {
        c: {"track": [], "track_weights": [], "track_rows": [], "dls": []} for c in ("easy", "bound-active")
    }
    perf = time.perf_counter
    prepared = []
    for Q, V, easy in sequences:
        targets = robot.fk(Q)
        targets[:, :3, 3] += V / 10.0  # the pose a gain of 10 /s turns into the command v
        prepared.append((Q, V, easy, targets))
    for r in range(rounds + 1):  # round 0 warms up
        for Q, V, easy, targets in prepared:
            tracker.reset()
            per_call.reset()
            with_rows.reset()
            for k in range(len(Q)):
                q, target, v = Q[k], targets[k], V[k]
                start = perf()
                tracker.track(q, target)
                t_track = perf() - start
                start = perf()
                per_call.track(q, target, weights=position)
                t_weights = perf() - start
                start = perf()
                with_rows.track(q, target)
                t_rows = perf() - start
                start = perf()
                J = robot.jacobian(q)[:3]
                J.T @ np.linalg.solve(J @ J.T + damping2, v)
                t_dls = perf() - start
                if r:
                    bucket = times["easy" if easy[k] else "bound-active"]
                    bucket["track"].append(t_track)
                    bucket["track_weights"].append(t_weights)
                    bucket["track_rows"].append(t_rows)
                    bucket["dls"].append(t_dls)
    return {c: {m: np.array(v) * 1e6 for m, v in bucket.items()} for c, bucket in times.items()}


def mink_step_factory(robot: lq.LynxArm, Q: np.ndarray, V: np.ndarray) -> Callable[[int], object]:
    """A mink step at state k: update(q), target = pose + v dt, solve_ik (daqp); no integration."""
    import mink

    from lynx_qp.mujoco_model import END_EFFECTOR_SITE, build_model

    model = build_model(robot)
    configuration = mink.Configuration(model)
    task = mink.FrameTask(END_EFFECTOR_SITE, "site", position_cost=1.0, orientation_cost=0.0, gain=1.0)
    velocities = {name: float(limit) for name, limit in zip(robot.joint_names, robot.dq_max, strict=True)}
    limits = [mink.ConfigurationLimit(model, gain=0.5), mink.VelocityLimit(model, velocities)]

    def step(k: int) -> object:
        configuration.update(Q[k])
        T = configuration.get_transform_frame_to_world(END_EFFECTOR_SITE, "site").as_matrix()
        T[:3, 3] += V[k] * DT
        task.set_target(mink.SE3.from_matrix(T))
        return mink.solve_ik(configuration, [task], DT, "daqp", damping=1e-6, limits=limits)

    return step


class ThreeRows(lq.Limit):
    """A user's Limit of 3 rows (|dq_0 + dq_1| and dq_2 below 1.5 rad/s): loose, so it changes
    no answer, but its rows go through the compiled solve on every step."""

    G = np.array([[1.0, 1.0, 0.0, 0.0, 0.0], [-1.0, -1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0, 0.0]])
    h = np.full(3, 1.5)

    def compute_inequalities(self, state: lq.StepState) -> tuple[np.ndarray, np.ndarray]:
        return self.G, self.h


def methods_for(robot: lq.LynxArm, Q: np.ndarray, V: np.ndarray) -> dict[str, Callable[[int], object]]:
    default = lq.QPController(robot, DT)
    weights = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
    with_rows = lq.QPController(robot, DT, limits=[ThreeRows()])
    every = lq.QPController(robot, DT, solver="daqp", try_unconstrained=False)
    direction = lq.QPController(robot, DT, scaling="direction")
    osqp = lq.QPController(robot, DT, solver="osqp", try_unconstrained=False)
    damping2 = np.eye(3) * 0.05**2

    def pinv(k: int) -> object:
        J = robot.jacobian(Q[k])[:3]
        return np.linalg.pinv(J) @ V[k]

    def dls(k: int) -> object:
        J = robot.jacobian(Q[k])[:3]
        return J.T @ np.linalg.solve(J @ J.T + damping2, V[k])

    return {
        "QP step, default (solve: the compiled step; unconstrained minimiser first)": lambda k: default.solve(
            Q[k], V[k]
        ),
        "QP step, weights per call (solve(q, v, weights=W))": lambda k: default.solve(Q[k], V[k], weights=weights),
        "QP step, a user Limit of 3 rows (compiled dual active set)": lambda k: with_rows.solve(Q[k], V[k]),
        "QP step, scaling=direction (alpha, then the rest: two dual QPs)": lambda k: direction.solve(Q[k], V[k]),
        "QP step, daqp on every step": lambda k: every.solve(Q[k], V[k]),
        "QP step, OSQP (persistent, refined)": lambda k: osqp.solve(Q[k], V[k]),
        "pinv(J_p) @ v (robot.jacobian in the call)": pinv,
        "course ik_velocity (checks, Jacobian, pinv)": lambda k: lq.ik_velocity(robot, Q[k], V[k], NAN3),
        "DLS, plain numpy solve (robot.jacobian in the call)": dls,
        "dls_velocity (checks, Jacobian, SVD)": lambda k: lq.dls_velocity(robot, Q[k], V[k], NAN3, damping=0.05),
        "mink step (update, target, solve_ik daqp)": mink_step_factory(robot, Q, V),
    }


def time_methods(methods: dict[str, Callable[[int], object]], count: int, rounds: int) -> dict[str, np.ndarray]:
    """Per method, every call's time [us] over `rounds` interleaved passes through the states."""
    samples: dict[str, list[float]] = {name: [] for name in methods}
    for method in methods.values():  # warm-up
        for k in range(count):
            method(k)
    perf = time.perf_counter
    for _ in range(rounds):
        for name, method in methods.items():
            times = samples[name]
            for k in range(count):
                start = perf()
                method(k)
                times.append(perf() - start)
    return {name: np.array(times) * 1e6 for name, times in samples.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="few states and rounds (a smoke run)")
    parser.add_argument("--out", type=Path, default=None, help="folder for latency.json/.md (default: results/)")
    args = parser.parse_args()
    per_class, rounds = (40, 3) if args.quick else (300, 60)
    warnings.simplefilter("ignore")  # qpsolvers' dense-to-sparse conversion notes

    robot = lq.lynx()
    print("collecting states from the task files' trajectories...", flush=True)
    sequences = trajectory_sequences()
    classes = trajectory_states(sequences, per_class, np.random.default_rng(0))
    rows = []
    for label, (Q, V) in classes.items():
        print(f"timing {len(Q)} {label} states x {rounds} rounds...", flush=True)
        for name, times in time_methods(methods_for(robot, Q, V), len(Q), rounds).items():
            rows.append(
                {
                    "class": label,
                    "states": len(Q),
                    "name": name,
                    "calls": len(times),
                    "median_us": float(np.median(times)),
                    "p99_us": float(np.percentile(times, 99)),
                }
            )

    def median(label: str, prefix: str) -> float:
        return next(row["median_us"] for row in rows if row["class"] == label and row["name"].startswith(prefix))

    ratios = {
        label: {
            "qp_default_over_pinv": median(label, "QP step, default") / median(label, "pinv(J_p)"),
            "qp_default_over_numpy_dls": median(label, "QP step, default") / median(label, "DLS, plain"),
            "qp_weights_per_call_over_numpy_dls": median(label, "QP step, weights per call")
            / median(label, "DLS, plain"),
            "qp_three_rows_over_numpy_dls": median(label, "QP step, a user Limit") / median(label, "DLS, plain"),
            "mink_over_qp_default": median(label, "mink step") / median(label, "QP step, default"),
        }
        for label in classes
    }
    print("timing track along the trajectories...", flush=True)
    along = track_along(robot, sequences, 2 if args.quick else 20)
    for label, values in along.items():
        ratios[label]["qp_track_over_numpy_dls"] = float(np.median(values["track"]) / np.median(values["dls"]))
        ratios[label]["qp_track_weights_per_call_over_numpy_dls"] = float(
            np.median(values["track_weights"]) / np.median(values["dls"])
        )
        ratios[label]["qp_track_three_rows_over_numpy_dls"] = float(
            np.median(values["track_rows"]) / np.median(values["dls"])
        )
    print("timing guided track against solve on closed loops to held targets...", flush=True)
    guide = guided_track_cost(robot, reach_targets(robot, 20 if args.quick else 100), 300, DT)
    info = machine()
    lines = [
        "# Control-step latency (position rows, states from trajectories)",
        "",
        f"Machine: {info['cpus']} CPUs, Python {info['python']}, numpy {info['numpy']}; "
        f"{'quick run' if args.quick else 'full run'}; {rounds} interleaved rounds, each call timed alone. "
        "States: the default QP's closed-loop rollouts of tasks/ (kinematic plant), split by whether a bound "
        "was active there.",
        "",
        "| method | easy: median [us] | easy: p99 [us] | bound-active: median [us] | bound-active: p99 [us] |",
        "|---|---|---|---|---|",
    ]
    for name in dict.fromkeys(row["name"] for row in rows):
        cells = []
        for label in classes:
            row = next(r for r in rows if r["name"] == name and r["class"] == label)
            cells += [f"{row['median_us']:.1f}", f"{row['p99_us']:.1f}"]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines.append("")
    for label, values in ratios.items():
        lines.append(
            f"- {label} ({len(classes[label][0])} states): default QP step / pinv "
            f"{values['qp_default_over_pinv']:.2f}, / numpy DLS {values['qp_default_over_numpy_dls']:.2f}; "
            f"weights per call / numpy DLS {values['qp_weights_per_call_over_numpy_dls']:.2f}; "
            f"a user Limit of 3 rows / numpy DLS {values['qp_three_rows_over_numpy_dls']:.2f}; "
            f"mink step / default QP step {values['mink_over_qp_default']:.1f}."
        )
    steps = sum(len(sequence[0]) for sequence in sequences)
    lines += [
        "",
        f"`track` along the trajectories ({steps:,} steps of {len(sequences)} task files replayed in order, "
        f"{2 if args.quick else 20} rounds; the target = pose + v / 10, position weights, the guide on; each call "
        "followed by numpy DLS on the same state):",
        "",
        "| class | steps | track median [us] | track p99 [us] | track, weights per call, median [us] "
        "| track, a user Limit of 3 rows, median [us] | numpy DLS median [us] | track / numpy DLS "
        "| track, weights per call / numpy DLS | track, a user Limit of 3 rows / numpy DLS |",
        "|---|---|---|---|---|---|---|---|---|---|",
        *(
            f"| {label} | {len(values['track'])} | {np.median(values['track']):.1f} | "
            f"{np.percentile(values['track'], 99):.1f} | {np.median(values['track_weights']):.1f} | "
            f"{np.median(values['track_rows']):.1f} | "
            f"{np.median(values['dls']):.1f} | {ratios[label]['qp_track_over_numpy_dls']:.2f} | "
            f"{ratios[label]['qp_track_weights_per_call_over_numpy_dls']:.2f} | "
            f"{ratios[label]['qp_track_three_rows_over_numpy_dls']:.2f} |"
            for label, values in along.items()
        ),
        "",
        f"Guided track (closed loops to {20 if args.quick else 100} held random reachable targets, "
        f"{int(guide['calls'])} calls, alternating with solve of the same command on the same states): "
        f"track median {guide['track_guided_us_median']:.1f} us = {guide['track_over_solve_median']:.2f}x "
        f"solve's {guide['solve_us_median']:.1f} us; track p99 {guide['track_guided_us_p99']:.0f} us "
        f"(solve {guide['solve_us_p99']:.0f}); slowest track call {guide['track_guided_us_max']:.0f} us "
        "(the guide's search runs one solve_ik start a call).",
    ]
    table = "\n".join(lines)
    payload = {"machine": info, "quick": args.quick, "rows": rows, "ratios": ratios, "guided_track": guide}
    name = "latency" + ("_quick" if args.quick else "")
    folder = save(name, payload, table, args.out)
    print()
    print(table)
    print(f"\nsaved to {folder}")


if __name__ == "__main__":
    main()
