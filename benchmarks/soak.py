"""Soak: a million QP steps over every option mix, checked step by step, memory watched.

Run: python benchmarks/soak.py [--quick] [--steps N] [--out DIR]. Episodes of 500 steps on the
Lynx and on the 7-joint test arm (the kinematic plant, q += dq dt), each with a random option
mix: adaptive or constant damping, base or tool frame, an acceleration limit or none, a
posture task, a rest configuration, the guide on or off, position-only, full or random
weights, solve (a random twist command, some axes NaN) or track (a target held still, a moving
target, or one out of reach, with or without feed-forward), and one episode in 20 on the
daqp or OSQP as the solver. Every step is checked: dq finite, |dq| <= dq_max,
q within its limits, and with an acceleration limit |dq - dq_prev| <= ddq_max dt (all to 1e-9);
the resident memory (VmRSS) is read every 50,000 steps (a tenth of a shorter run) and
compared from the 100,000th step (a fifth of a shorter run) to the end. Results go to
benchmarks/results/soak.json and .md (soak_quick.* with --quick). Exits non-zero on a failed check.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import machine, save

import lynx_qp as lq

EPISODE = 500
DT = 0.01
TOLERANCE = 1e-9
PANDA = Path(__file__).resolve().parent.parent / "examples" / "arms" / "panda.urdf"


def resident_mb() -> float:
    """This process's resident memory [MB] (Linux /proc)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


def option_mix(robot: lq.SerialArm, rng: np.random.Generator) -> dict[str, object]:
    """A random QPController option mix (and how the episode drives it)."""
    n = robot.n
    weights = [np.ones(6), np.array([1.0, 1, 1, 0, 0, 0]), rng.uniform(0.0, 2.0, 6) + 1e-3 * np.eye(6)[0]]
    options: dict[str, object] = {
        "damping": None if rng.random() < 0.7 else float(rng.choice([0.005, 0.02, 0.05])),
        "frame": "base" if rng.random() < 0.7 else "tool",
        "ddq_max": None if rng.random() < 0.6 else float(rng.uniform(5.0, 50.0)),
        "weights": weights[int(rng.integers(3))],
        "guide": bool(rng.random() < 0.8),
    }
    if rng.random() < 0.3:
        options["posture"] = lq.PostureTask(rng.uniform(robot.q_min, robot.q_max), weight=1e-4)
    if rng.random() < 0.4:
        options["rest"] = (robot.q_min + robot.q_max) / 2 + rng.uniform(-0.2, 0.2, n)
    if rng.random() < 0.05:
        options["solver"] = "daqp" if rng.random() < 0.5 else "osqp"
    return options


def episode(
    robot: lq.SerialArm, rng: np.random.Generator, failures: list[str], statuses: Counter[str], index: int
) -> dict[str, object]:
    options = option_mix(robot, rng)
    controller = lq.QPController(robot, DT, **options)  # type: ignore[arg-type]
    n = robot.n
    middle = (robot.q_min + robot.q_max) / 2
    q = middle + 0.95 * (rng.uniform(robot.q_min, robot.q_max) - middle)  # inside the limits
    mode = ["solve", "held", "moving", "out_of_reach"][int(rng.integers(4))]
    target = robot.fk(rng.uniform(robot.q_min, robot.q_max))
    if mode == "out_of_reach":
        target[:3, 3] *= rng.uniform(1.5, 3.0)
    centre, radius = target[:3, 3].copy(), rng.uniform(0.01, 0.1)
    omega_ref = rng.uniform(0.5, 3.0)
    command = rng.uniform(-0.2, 0.2, 6)
    command[rng.random(6) < 0.25] = np.nan
    feedforward = rng.random() < 0.5
    ddq_max = options["ddq_max"]
    dq_prev = np.zeros(n)
    for k in range(EPISODE):
        if mode == "solve":
            if k % 100 == 0:
                command = rng.uniform(-0.2, 0.2, 6)
                command[rng.random(6) < 0.25] = np.nan
            sol = controller.solve(q, command[:3], command[3:])
        else:
            ff = None
            if mode == "moving":
                angle = omega_ref * k * DT
                target[:3, 3] = centre + radius * np.array([np.cos(angle), np.sin(angle), 0.0])
                if feedforward:
                    ff = np.zeros(6)
                    ff[:2] = radius * omega_ref * np.array([-np.sin(angle), np.cos(angle)])
            elif mode == "held" and k == EPISODE // 2:  # a second held target
                target = robot.fk(rng.uniform(robot.q_min, robot.q_max))
            sol = controller.track(q, target, ff)
        dq = sol.dq
        statuses[sol.label] += 1
        if not np.all(np.isfinite(dq)):
            failures.append(f"episode {index} step {k}: dq not finite {dq}")
            break
        if np.any(np.abs(dq) > robot.dq_max + TOLERANCE):
            failures.append(f"episode {index} step {k}: |dq| over dq_max by {np.max(np.abs(dq) - robot.dq_max):.3g}")
        if ddq_max is not None and np.any(np.abs(dq - dq_prev) > float(ddq_max) * DT + TOLERANCE):  # type: ignore[arg-type]
            failures.append(f"episode {index} step {k}: acceleration over ddq_max")
        q = q + dq * DT
        if np.any(q < robot.q_min - TOLERANCE) or np.any(q > robot.q_max + TOLERANCE):
            failures.append(f"episode {index} step {k}: q outside its limits")
        dq_prev = dq
    return {"mode": mode, "solver": options.get("solver", "compiled")}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="20,000 steps (a smoke run)")
    parser.add_argument("--steps", type=int, default=None, help="steps in all (default 1,000,000)")
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--out", type=Path, default=None, help="folder for soak.json/.md (default: results/)")
    args = parser.parse_args()
    steps = args.steps if args.steps is not None else (20_000 if args.quick else 1_000_000)
    if not 0 < steps <= 10**8:
        parser.error(f"--steps must be in 1..1e8; got {steps}")
    rng = np.random.default_rng(args.seed)
    robots = [lq.lynx(), lq.load_arm(PANDA, end_effector="panda_hand_tcp")]
    failures: list[str] = []
    statuses: Counter[str] = Counter()
    modes: Counter[str] = Counter()
    memory: list[tuple[int, float]] = [(0, resident_mb())]
    done = 0
    index = 0
    start = time.perf_counter()
    stride = min(50_000, max(EPISODE, steps // 10))  # memory read 10 times or every 50,000 steps
    warm = min(100_000, max(EPISODE, steps // 5))  # memory compared from here on (caches filled)
    next_mark = stride
    while done < steps:
        info = episode(robots[index % 2], rng, failures, statuses, index)
        modes[f"{info['mode']}{'' if info['solver'] == 'compiled' else ' (' + str(info['solver']) + ')'}"] += 1
        done += EPISODE
        index += 1
        if done >= next_mark or done >= steps:
            memory.append((done, resident_mb()))
            print(f"  {done:,} steps, {len(failures)} failures, RSS {memory[-1][1]:.1f} MB", flush=True)
            next_mark += stride
        if len(failures) > 100:
            break
    elapsed = time.perf_counter() - start
    after_warmup = [mb for count, mb in memory if count >= warm]
    growth = after_warmup[-1] - after_warmup[0] if after_warmup else float("nan")
    info = machine()
    lines = [
        "# Soak: the QP over every option mix",
        "",
        f"Machine: {info['cpus']} CPUs, Python {info['python']}, numpy {info['numpy']}; seed {args.seed}. "
        f"{done:,} steps in {index:,} episodes of {EPISODE} (the Lynx and the Panda alternating), "
        f"{elapsed:.0f} s.",
        "",
        f"- Failed checks (dq finite, |dq| <= dq_max, q within limits, acceleration; to 1e-9): **{len(failures)}**",
        f"- Resident memory: {memory[0][1]:.1f} MB at the start, {memory[-1][1]:.1f} MB at the end; "
        f"from {warm:,} steps on it changed by {growth:+.1f} MB.",
        "- Episodes: " + ", ".join(f"{name} {count}" for name, count in sorted(modes.items())),
        "- Statuses: " + ", ".join(f"{name} {count:,}" for name, count in statuses.most_common()),
    ]
    if failures:
        lines += ["", "First failures:", *(f"- {text}" for text in failures[:10])]
    table = "\n".join(lines)
    payload = {
        "machine": info,
        "steps": done,
        "episodes": index,
        "seconds": elapsed,
        "failures": failures,
        "memory_mb": memory,
        "memory_growth_mb_after_warmup": growth,
        "statuses": dict(statuses),
        "episodes_by_mode": dict(modes),
    }
    folder = save("soak" + ("_quick" if args.quick else ""), payload, table, args.out)
    print()
    print(table)
    print(f"\nsaved to {folder}")
    if failures:
        sys.exit(1)


if __name__ == "__main__":
    main()
