"""Shared helpers of the benchmark scripts: timing by medians, machine facts, saving results."""

from __future__ import annotations

import json
import os
import platform
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

RESULTS = Path(__file__).with_name("results")


def per_call_times(call: Callable[[], object], calls_per_round: int, rounds: int, warm: bool = True) -> np.ndarray:
    """Seconds per call, one sample per round of `calls_per_round` back-to-back calls."""
    for _ in range(min(calls_per_round, 100) if warm else 0):
        call()  # warm caches and allocator
    samples = np.empty(rounds)
    for r in range(rounds):
        start = time.perf_counter()
        for _ in range(calls_per_round):
            call()
        samples[r] = (time.perf_counter() - start) / calls_per_round
    return samples


def machine() -> dict[str, Any]:
    """The facts that make a timing comparable: CPU count, Python, numpy and the BLAS kernel."""
    info: dict[str, Any] = {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "cpus": os.cpu_count(),
        "machine": platform.machine(),
        "processor": platform.processor() or "unknown",
        "date": time.strftime("%Y-%m-%d"),
        "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE"),
    }
    try:
        from threadpoolctl import threadpool_info

        info["blas"] = [
            {k: pool.get(k) for k in ("internal_api", "architecture", "num_threads")} for pool in threadpool_info()
        ]
    except ImportError:
        pass
    return info


def save(name: str, payload: dict[str, Any], table: str, out: Path | None = None) -> Path:
    """Write results/<name>.json and results/<name>.md (or under `out`); return the folder."""
    folder = out or RESULTS
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{name}.json").write_text(json.dumps(payload, indent=2) + "\n")
    (folder / f"{name}.md").write_text(table + "\n")
    return folder


def reach_targets(robot: Any, count: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """The reachable-targets experiment's (start q, target pose) pairs from seed 0."""
    from lynx_qp.bench.targets import reach_targets as targets

    return targets(robot, count)


def guided_track_cost(
    robot: Any, pairs: list[tuple[np.ndarray, np.ndarray]], steps: int, dt: float
) -> dict[str, float]:
    """`track` with the guide (the default) against `solve` of the same closed-loop command
    (position rows, gain 10 /s), on the same states, alternating call by call, along closed loops
    toward each held target of `pairs` for `steps` steps: medians, p99 and the slowest call [us]."""
    import lynx_qp as lq

    position = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
    guided = lq.QPController(robot, dt, weights=position)
    plain = lq.QPController(robot, dt, weights=position)
    track_us, solve_us = [], []
    perf = time.perf_counter
    for start, target in pairs:
        guided.reset()
        q = start.copy()
        for _ in range(steps):
            v = 10.0 * (target[:3, 3] - robot.fk(q)[:3, 3])
            begin = perf()
            plain.solve(q, v)
            middle = perf()
            dq = guided.track(q, target).dq
            end = perf()
            solve_us.append((middle - begin) * 1e6)
            track_us.append((end - middle) * 1e6)
            q = q + dq * dt
    track, solve = np.array(track_us), np.array(solve_us)
    return {
        "calls": float(len(track)),
        "track_guided_us_median": float(np.median(track)),
        "track_guided_us_p99": float(np.percentile(track, 99)),
        "track_guided_us_max": float(track.max()),
        "solve_us_median": float(np.median(solve)),
        "solve_us_p99": float(np.percentile(solve, 99)),
        "track_over_solve_median": float(np.median(track) / np.median(solve)),
    }
