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
