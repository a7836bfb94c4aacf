"""Compile time: what a fresh install waits for on the first call of each kind.

Run: python benchmarks/compile.py [--quick] [--out DIR]. Each measurement is a new Python
process with an empty numba cache (NUMBA_CACHE_DIR set to a new temporary folder) that imports
lynx_qp, builds a Lynx controller and times, in order, its first calls:

- `solve(q, v)` (the default call form: it compiles what the step uses),
- then `track(q, T)` (what track adds: its checks, the guide's per-call test),
- then 30 `track` calls toward a target held from call to call (the guide's first search:
  solve_ik's kernels and the ranking of its answers),
- then `solve` with a user's Limit of 3 rows (what the compiled rows solver adds);

then a second process on the same, now filled, cache times the same calls (loading the kernels
from disk). The targets (robot.fk) and lq.step's Configuration are made before the clock
starts. `import lynx_qp` is timed in each process too. Four more fresh processes show a first
use that comes alone: `lq.step(cfg, [FrameTask], dt)` first, a track loop toward a held
target first (the first track, then the guide's first search), `solve` with the 3-row Limit
first, and `solve` with scaling="direction" first. Medians over the rounds (3, 1 with
--quick); every round's figures are kept in the JSON. No pass/fail targets.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import machine, save

ROOT = Path(__file__).resolve().parent.parent

PROBE = r"""
import json, sys, time
start = time.perf_counter()
import numpy as np
import lynx_qp as lq
imported = time.perf_counter() - start


class Rows(lq.Limit):  # a user's Limit of 3 rows: dq_j <= 0.5 rad/s for the first three joints
    def compute_inequalities(self, state):
        G = np.zeros((3, state.q.shape[0]))
        G[0, 0] = G[1, 1] = G[2, 2] = 1.0
        return G, np.full(3, 0.5)


robot = lq.lynx()
q = np.array([0.1, 0.2, -0.3, 0.1, 0.0])
plain = lq.QPController(robot, dt=0.01)
rows = lq.QPController(robot, dt=0.01, limits=[Rows()])
direct = lq.QPController(robot, dt=0.01, scaling="direction")
near, far = robot.fk(q + 0.05), robot.fk(q + 0.8)  # (fk compiles here, before the clock)
configuration = lq.Configuration(robot, q)
tasks = [lq.FrameTask(None, near)]


def guided():  # a target held from call to call: the guide searches it with solve_ik's starts
    for _ in range(30):
        plain.track(q, far)


calls = {
    "solve": lambda: plain.solve(q, np.array([0.01, 0.0, 0.0])),
    "track": lambda: plain.track(q, near),
    "track toward a held target (the guide's first search)": guided,
    "solve with a 3-row Limit": lambda: rows.solve(q, np.array([0.01, 0.0, 0.0])),
    "lq.step": lambda: lq.step(configuration, tasks, 0.01),
    "solve with scaling=direction": lambda: direct.solve(q, np.array([0.01, 0.0, 0.0])),
}
times = {"import": imported}
for name in sys.argv[1:]:
    start = time.perf_counter()
    calls[name]()
    times[name] = time.perf_counter() - start
print(json.dumps(times))
"""
GUIDED = "track toward a held target (the guide's first search)"
CALLS = ("import", "solve", "track", GUIDED, "solve with a 3-row Limit")
ALONE = {  # a first use that comes alone: its label, the calls it makes (their times summed)
    "lq.step": ("lq.step",),
    "a track loop toward a held target (first track, then the guide's first search)": ("track", GUIDED),
    "solve with a 3-row Limit": ("solve with a 3-row Limit",),
    "solve with scaling=direction": ("solve with scaling=direction",),
}


def probe(cache: Path, calls: tuple[str, ...]) -> dict[str, float]:
    """One process's timings [s] of `calls` (in order) with numba's cache in `cache`."""
    environment = dict(os.environ, NUMBA_CACHE_DIR=str(cache), PYTHONPATH=str(ROOT))
    result = subprocess.run(
        [sys.executable, "-c", PROBE, *calls], env=environment, capture_output=True, text=True, check=False, cwd=ROOT
    )
    if result.returncode != 0:
        raise SystemExit(f"the probe failed:\n{result.stderr[-3000:]}")
    times: dict[str, float] = json.loads(result.stdout.strip().splitlines()[-1])
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one round instead of three")
    parser.add_argument("--out", type=Path, default=None, help="results folder (default benchmarks/results)")
    args = parser.parse_args()
    rounds = 1 if args.quick else 3
    fresh: list[dict[str, float]] = []
    cached: list[dict[str, float]] = []
    alone: dict[str, list[dict[str, float]]] = {label: [] for label in ALONE}
    for r in range(rounds):
        folder = Path(tempfile.mkdtemp(prefix="lynx-qp-compile-"))
        try:
            fresh.append(probe(folder, CALLS[1:]))
            cached.append(probe(folder, CALLS[1:]))
        finally:
            shutil.rmtree(folder, ignore_errors=True)
        for label, calls in ALONE.items():
            folder = Path(tempfile.mkdtemp(prefix="lynx-qp-compile-"))
            try:
                alone[label].append(probe(folder, calls))
            finally:
                shutil.rmtree(folder, ignore_errors=True)
        print(f"round {r + 1}/{rounds}: first solve {fresh[-1]['solve']:.1f} s", file=sys.stderr, flush=True)

    def median(runs: list[dict[str, float]], key: str) -> float:
        return float(np.median([run[key] for run in runs]))

    lines = [
        "# Compile time (a fresh numba cache, then the same cache again)",
        "",
        f"Machine: {machine()['cpus']} CPUs, Python {machine()['python']}; {rounds} round(s), medians; "
        "each column a new process, calls in the order of the rows (each compiles only what the ones "
        "before it did not).",
        "",
        "| call | fresh cache [s] | cache filled [s] |",
        "|---|---:|---:|",
    ]
    for key in CALLS:
        label = "`import lynx_qp`" if key == "import" else f"first `{key}`"
        lines.append(f"| {label} | {median(fresh, key):.2f} | {median(cached, key):.3f} |")
    total = [sum(run[k] for k in CALLS) for run in fresh]
    lines += ["", f"- all of them in a fresh cache: {float(np.median(total)):.1f} s (median)."]
    for label, calls in ALONE.items():
        seconds = float(np.median([sum(run[call] for call in calls) for run in alone[label]]))
        lines.append(f"- first use alone, a fresh cache: {label} {seconds:.2f} s.")
    payload = {"machine": machine(), "rounds": rounds, "fresh": fresh, "cached": cached, "alone": alone}
    folder = save("compile", payload, "\n".join(lines), args.out)
    print("\n".join(lines))
    print(f"saved to {folder}", file=sys.stderr)


if __name__ == "__main__":
    main()
