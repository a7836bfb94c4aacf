"""The random sweep's parts: one run's row on a fixed seed (every key, its final state), the
seeds and jobs the sweep hands to joblib, and its progress bar on a terminal only."""

from __future__ import annotations

import io
from typing import Any

import pytest

from lynx_qp.bench import random_sweep

ROW_KEYS = [
    "seed", "final_limit_gap_rad", "final_sigma_min", "controller", "violation", "nan", "recovery_s",
    "final_error_m", "peak_joint_speed_ratio", "max_position_error_m", "min_singular_value",
]  # fmt: skip

# Measured on this tree (seed 1): pinv leaves the limits on the way (a violation) and recovers at
# once; the QP keeps them, takes 0.33 s, and ends farther from any limit.
SEED_1 = {
    "pinv": {"final_limit_gap_rad": 0.12785930008544444, "final_sigma_min": 0.07671908351556307,
             "violation": True, "recovery_s": 0.0, "peak_joint_speed_ratio": 10.925810321329703},
    "qp": {"final_limit_gap_rad": 0.5883839845379024, "final_sigma_min": 0.0902318097650032,
           "violation": False, "recovery_s": 0.33, "peak_joint_speed_ratio": 1.0},
}  # fmt: skip


def test_a_sweep_runs_rows_on_a_fixed_seed() -> None:
    rows = random_sweep.sweep_run(1, ["pinv", "qp"])
    assert [list(row) for row in rows] == [ROW_KEYS, ROW_KEYS]
    for row in rows:
        expected = SEED_1[row["controller"]]
        assert row["seed"] == 1 and row["nan"] is False
        for key, value in expected.items():
            assert row[key] == pytest.approx(value, rel=1e-4, abs=1e-9), (row["controller"], key)


class _Map:
    """Stands in for parallel_map: records the work and returns one row per seed."""

    def __init__(self) -> None:
        self.calls: list[tuple[Any, list[tuple[int, ...]], int]] = []

    def __call__(self, function: Any, arguments: Any, n_jobs: int) -> list[list[dict[str, int]]]:
        arguments = list(arguments)
        self.calls.append((function, arguments, n_jobs))
        return [[{"seed": seed}] for (seed,) in arguments]


@pytest.fixture
def work(monkeypatch: pytest.MonkeyPatch) -> _Map:
    stand_in = _Map()
    monkeypatch.setattr(random_sweep, "parallel_map", stand_in)
    return stand_in


def test_the_sweep_hands_its_seeds_to_joblib(work: _Map) -> None:
    assert random_sweep.sweep(3) == [{"seed": 0}, {"seed": 1}, {"seed": 2}]
    assert work.calls == [(random_sweep.sweep_run, [(0,), (1,), (2,)], 2)]
    random_sweep.sweep(2, seed=5, n_jobs=1)
    assert work.calls[1][1:] == ([(5,), (6,)], 1)
    random_sweep.sweep(1)  # one run is a sweep
    assert work.calls[2][1] == [(0,)]


@pytest.mark.parametrize("runs", [0, -3, 2.0, True])
def test_a_sweep_of_no_runs_or_of_a_non_integer_count_is_refused(runs: object, work: _Map) -> None:
    import lynx_qp as lq

    with pytest.raises(lq.InvalidInputError) as caught:
        random_sweep.sweep(runs)  # type: ignore[arg-type]
    assert str(caught.value) == f"runs must be an integer >= 1; got {runs!r}"
    assert work.calls == []


@pytest.mark.parametrize(
    ("progress", "terminal", "bar"), [(True, True, True), (True, False, False), (False, True, False)]
)
def test_the_sweep_shows_a_bar_on_a_terminal_only(
    work: _Map,
    monkeypatch: pytest.MonkeyPatch,
    progress: bool,
    terminal: bool,
    bar: bool,
    terminal_stream: type[io.StringIO],
) -> None:
    import tqdm

    bars: list[dict[str, Any]] = []

    def recorder(results: Any, **options: Any) -> Any:
        bars.append(options)
        return results

    monkeypatch.setattr(tqdm, "tqdm", recorder)
    monkeypatch.setattr(random_sweep.sys, "stderr", terminal_stream() if terminal else io.StringIO())
    assert random_sweep.sweep(2, progress=progress) == [{"seed": 0}, {"seed": 1}]
    assert bars == ([{"total": 2, "desc": "sweep", "unit": "run", "leave": False}] if bar else [])


def test_the_reach_experiment_hands_every_row_to_joblib(monkeypatch: pytest.MonkeyPatch) -> None:
    from lynx_qp.bench import targets

    monkeypatch.setattr(targets, "parallel_map", lambda function, arguments, n_jobs: [
        (function, list(arguments), n_jobs)])  # fmt: skip
    monkeypatch.setattr(targets, "reach_controllers", lambda: ["pinv", "qp", "qp, guide off"])
    [(function, arguments, n_jobs)] = targets.reach_experiment(4)
    assert function is targets.reach_run and n_jobs == 2  # the default
    assert arguments == [("pinv", 4, 0), ("qp", 4, 0), ("qp, guide off", 4, 0)]
    assert targets.reach_experiment(2, seed=5, n_jobs=8)[0][1:] == (
        [("pinv", 2, 5), ("qp", 2, 5), ("qp, guide off", 2, 5)],
        3,
    )


def test_reach_targets_default_to_seed_0() -> None:
    import numpy as np

    import lynx_qp
    from lynx_qp.bench.targets import reach_targets

    robot = lynx_qp.lynx()
    for (start, target), (start0, target0) in zip(
        reach_targets(robot, 2), reach_targets(robot, 2, seed=0), strict=True
    ):
        np.testing.assert_array_equal(start, start0)
        np.testing.assert_array_equal(target, target0)
    assert not np.array_equal(reach_targets(robot, 1)[0][0], reach_targets(robot, 1, seed=1)[0][0])
