"""load_task's own checks and conversions: the step budget, a benchmark's return inside the
run (unless --duration overrides it), the course's 6-entry start cut to the arm's joints, null
weights as 0 (unconstrained), the name from the file when none is given."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from lynx_qp.exceptions import TaskFileError
from lynx_qp.taskfile import load_task

HOLD = "reference: {type: hold}\n"


def _load(tmp_path: Path, text: str, **overrides: object) -> tuple[Path, object]:
    path = tmp_path / "my_task.yaml"
    path.write_text(text)
    try:
        return path, load_task(path, **overrides)[0]  # type: ignore[arg-type]
    except TaskFileError as error:
        return path, str(error).replace(f"{path}: ", "")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("duration: 100001\ndt: 0.01\n" + HOLD, "duration: 100001.0 s at dt 0.01 s is 1e+07 steps; at most 10,000,000"),
        ("duration: 1\n" + HOLD + "benchmark: {returns_at: 2}\n",
         "benchmark.returns_at: must be <= the duration (1.0 s); got 2.0"),
        ("start: [0.1, 0.2]\nduration: 1\n" + HOLD, "start: must hold 5 or 6 entries ([rad]); got 2: [0.1, 0.2]"),
    ],
)  # fmt: skip
def test_load_tasks_own_checks(tmp_path: Path, text: str, message: str) -> None:
    assert _load(tmp_path, text)[1] == message


def test_exactly_the_step_budget_is_allowed(tmp_path: Path) -> None:
    scenario = _load(tmp_path, "duration: 100000\ndt: 0.01\n" + HOLD)[1]
    assert scenario.steps == 10_000_000  # type: ignore[attr-defined]


def test_a_duration_override_leaves_the_return_unchecked(tmp_path: Path) -> None:
    text = "duration: 3\n" + HOLD + "benchmark: {returns_at: 2}\n"
    scenario = _load(tmp_path, text, duration=1.5)[1]  # a shorter look at a benchmark scenario
    assert scenario.duration == 1.5 and scenario.benchmark.returns_at == 2.0  # type: ignore[attr-defined]


def test_conversions_of_start_weights_and_name(tmp_path: Path) -> None:
    text = "start: [0.1, 0.2, 0.3, 0.4, 0.5, 9]\nduration: 1\n" + HOLD + "weights: [1, 1, 1, null, null, 0.5]\n"
    scenario = _load(tmp_path, text)[1]
    np.testing.assert_array_equal(scenario.start, [0.1, 0.2, 0.3, 0.4, 0.5])  # type: ignore[attr-defined]
    np.testing.assert_array_equal(scenario.weights, [1, 1, 1, 0, 0, 0.5])  # type: ignore[attr-defined]
    assert scenario.name == "my_task" and scenario.benchmark is None  # type: ignore[attr-defined]
    named = _load(tmp_path, "name: shown\n" + text)[1]
    assert named.name == "shown"  # type: ignore[attr-defined]
