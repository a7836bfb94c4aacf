"""The reachable-targets experiment of `lynx-qp bench`: how often each controller gets there.

N seeded targets on the Lynx: start at a random in-limit configuration, target = the pose of
another (so every target is reachable within the limits, and a straight joint-space move
between the two stays inside them), position only, 3 s at dt 0.01 s, closed loop (gain
10 /s), kinematic plant. Per controller (pinv, DLS, the QP with its guide on, the default,
and off, mink, and pink and Drake's DiffIK when installed): the fraction under 1 mm at 3 s
(and staying), the median and p95 time to get there, runs with a limit violation and the
largest overshoot, the final errors, and the fraction reached against time (a plot).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..arm import SerialArm
from ..controllers import CONTROLLER_TYPES
from .workers import parallel_map

REACH_DT = 0.01
"""Control period [s]."""
REACH_STEPS = 300
"""Steps per target (3 s)."""
REACH_TOLERANCE = 1e-3
"""Position error [m] that counts as reached."""
POSITION = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])


def reach_rows() -> dict[str, tuple[str, dict[str, Any]]]:
    """Row name -> (controller type, its options): every registered type with its own
    defaults, and the QP once more with its guide off."""
    rows: dict[str, tuple[str, dict[str, Any]]] = {}
    for name in CONTROLLER_TYPES:
        rows[name] = (name, {})
        if name == "qp":
            rows["qp, guide off"] = ("qp", {"guide": False})
    return rows


def reach_controllers() -> list[str]:
    """The rows this machine can run: reach_rows(), then the installed peers (pink, drake)."""
    from ..peers import available_peers

    return [*reach_rows(), *available_peers()]


def reach_targets(robot: SerialArm, count: int, seed: int = 0) -> list[tuple[np.ndarray, np.ndarray]]:
    """`count` (start q (n,), target pose (4, 4)) pairs from `seed`: two random in-limit
    configurations each, the target the second one's end-effector pose."""
    rng = np.random.default_rng(seed)
    pairs = []
    for _ in range(count):
        start, goal = robot.random_configurations(2, rng)
        pairs.append((start, robot.fk(goal)))
    return pairs


def reach_run(name: str, count: int, seed: int = 0) -> dict[str, Any]:
    """One row: controller `name` (of reach_controllers()) over `count` seeded Lynx targets."""
    from ..controllers import make_controller
    from ..lynx import lynx
    from ..peers import make_peer

    robot = lynx()
    pairs = reach_targets(robot, count, seed)
    rows = reach_rows()
    if name in rows:
        kind, options = rows[name]
        controller = make_controller(kind, robot, REACH_DT, POSITION, options=options)
    else:
        controller = make_peer(name, robot, REACH_DT, POSITION)
    zero = np.zeros(6)
    errors = np.empty((count, REACH_STEPS + 1))
    violated = np.zeros(count, dtype=bool)
    overshoot = 0.0
    for k, (start, target) in enumerate(pairs):
        controller.reset()
        q = start.copy()
        errors[k, 0] = np.linalg.norm(robot.fk(q)[:3, 3] - target[:3, 3])
        for s in range(REACH_STEPS):
            dq, _ = controller.step(q, target, zero)
            q = q + dq * REACH_DT
            outside = float(np.max(np.maximum(robot.q_min - q, q - robot.q_max)))
            overshoot = max(overshoot, outside)
            violated[k] |= bool(np.any(np.abs(dq) > robot.dq_max + 1e-9) or outside > 1e-9)
            errors[k, s + 1] = np.linalg.norm(robot.fk(q)[:3, 3] - target[:3, 3])
    under = errors < REACH_TOLERANCE
    stays = np.flip(np.logical_and.accumulate(np.flip(under, axis=1), axis=1), axis=1)  # under from here on
    reached = stays[:, -1]
    times = (np.argmax(stays, axis=1) * REACH_DT)[reached]
    return {
        "controller": name,
        "targets": count,
        "seed": seed,
        "fraction_reached": float(reached.mean()),
        "time_to_1mm_median_s": float(np.median(times)) if len(times) else None,
        "time_to_1mm_p95_s": float(np.percentile(times, 95)) if len(times) else None,
        "runs_with_a_violation": int(violated.sum()),
        "max_position_overshoot_rad": overshoot if overshoot > 0 else 0.0,
        "final_error_median_m": float(np.median(errors[:, -1])),
        "final_error_max_m": float(errors[:, -1].max()),
        "not_reached": [int(i) for i in np.flatnonzero(~reached)],
        "reached_by_time": stays.mean(axis=0).tolist(),
    }


def reach_experiment(count: int, seed: int = 0, n_jobs: int = 2) -> list[dict[str, Any]]:
    """Every row of reach_controllers() over the same `count` targets, spread over joblib."""
    names = reach_controllers()
    return list(parallel_map(reach_run, ((name, count, seed) for name in names), min(n_jobs, len(names))))


def _reasons(rows: list[dict[str, Any]]) -> str:
    """Why the rows differ, naming only the controllers that ran."""
    missed = {row["controller"]: set(row["not_reached"]) for row in rows}
    local = [name for name in ("qp, guide off", "mink", "pink") if name in missed]
    shared = set.intersection(*(missed[name] for name in local)) if local else set()
    named = ["the QP with its guide off" if name == "qp, guide off" else name for name in local]
    both = " and ".join(named) if len(named) < 3 else ", ".join(named[:-1]) + " and " + named[-1]
    parts = [
        "Why they differ: pinv and DLS have no joint limits, so they reach by breaking them (the runs "
        "with a violation)."
    ]
    if local:  # the rows that keep the limits without a global search
        parts.append(
            f"{both[0].upper() + both[1:]} {'keeps' if len(local) == 1 else 'keep'} the limits and "
            f"{'descends' if len(local) == 1 else 'descend'} straight in Cartesian space, so "
            f"{'it stops' if len(local) == 1 else 'they stop'} where that descent presses a joint against its "
            "limit (a local minimum of differential "
            f"IK): {len(shared)} {'target is' if len(shared) == 1 else 'targets are'} missed by "
            f"{'it' if len(local) == 1 else 'all of them'}."
        )
    if "drake" in missed:
        parts.append(
            "Drake's DiffIK keeps the commanded direction and scales the speed down, and reports "
            '"stuck" once a limit leaves no speed in that direction, so it stops sooner and more often.'
        )
    parts.append(
        "The QP's guide (on by default) searches the target with solve_ik's starts, one a step, and "
        "pulls the arm through joint space toward the answer its joints reach soonest, inside the "
        "limits, so those local minima do not hold it, and it gets there sooner: the joint-space path "
        "does not wait on the Cartesian one."
    )
    peers = [name for name in ("mink", "pink", "drake") if name in missed]
    if peers:
        parts.append(
            f"The violations of {', '.join(peers)} are position overshoots of about 1e-6 rad (their QP "
            "solvers' tolerances; the largest is in the table), counted at 1e-9."
        )
    if "pink" in missed:
        parts.append("pink finds no solution once a joint is outside its limit, and stops there.")
    skipped = [name for name in ("pink", "drake") if name not in missed]
    if skipped:
        parts.append(f'Not run here (not installed; `pip install -e ".[peers]"`): {", ".join(skipped)}.')
    return " ".join(parts) + "\n"


def reach_markdown(rows: list[dict[str, Any]]) -> str:
    """The experiment's section of results.md."""
    count = rows[0]["targets"] if rows else 0
    lines = [
        "## Reachable targets",
        "",
        f"{count} targets (seed {rows[0]['seed'] if rows else 0}): start and target from two random in-limit "
        f"configurations of the Lynx, position only, {REACH_STEPS * REACH_DT:g} s at dt {REACH_DT} s, closed loop "
        "gain 10 /s, kinematic plant; reached = under 1 mm at the end and from then on. Replay a target with "
        "`lynx_qp.bench.reach_targets(lynx_qp.lynx(), N)[k]`.",
        "",
        "| controller | under 1 mm at 3 s | time to 1 mm: median / p95 [s] | runs with a violation "
        "(largest overshoot [rad]) | final error: median / max [m] |",
        "|---|---|---|---|---|",
    ]
    for row in rows:
        median, p95 = row["time_to_1mm_median_s"], row["time_to_1mm_p95_s"]
        timing = "-" if median is None else f"{median:.2f} / {p95:.2f}"
        broken = row["runs_with_a_violation"]
        violations = f"{broken} ({row['max_position_overshoot_rad']:.1e})" if broken else "0"
        lines.append(
            f"| {row['controller']} | {row['fraction_reached']:.1%} | {timing} | {violations} | "
            f"{row['final_error_median_m']:.2e} / {row['final_error_max_m']:.3g} |"
        )
    return "\n".join([*lines, "", _reasons(rows)])


def reach_plot(rows: list[dict[str, Any]], path: Path) -> Path:
    """Fraction of targets under 1 mm (and staying) against time, one line per controller."""
    from ..plots import _pyplot  # Agg figures without pyplot: the user's backend is left alone

    fig, ax = _pyplot().subplots(figsize=(7, 4))
    for row in rows:
        reached = np.asarray(row["reached_by_time"]) * 100
        broken = row["runs_with_a_violation"]
        label = f"{row['controller']}" + (f" ({broken} runs break a limit)" if broken else " (limits kept)")
        ax.plot(np.arange(len(reached)) * REACH_DT, reached, label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("targets under 1 mm [%]")
    ax.set_title(f"Random reachable Lynx targets ({rows[0]['targets']}), position only")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path
