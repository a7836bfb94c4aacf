"""The random sweep's parts: one run's row on a fixed seed (every key, its final state), the
seeds and jobs the sweep hands to joblib, and its progress bar on a terminal only."""

from __future__ import annotations

import io
from typing import Any

import numpy as np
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
    "qp": {"final_limit_gap_rad": 0.591890972294282, "final_sigma_min": 0.0900456721644801,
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
    random_sweep.sweep(2)  # no bar unless asked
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


class _Scripted:
    """A controller stand-in: per target, the joint velocities of a script (rad/s) in turn."""

    def __init__(self, scripts: list[list[np.ndarray]]) -> None:
        self.scripts = scripts
        self.run = -1
        self.calls: list[tuple[np.ndarray, Any]] = []

    def reset(self) -> None:
        self.run += 1
        self.step_index = 0

    def step(self, q: np.ndarray, target: np.ndarray, twist_ff: Any) -> tuple[np.ndarray, str]:
        self.calls.append((target, twist_ff))
        script = self.scripts[self.run]
        dq = script[self.step_index] if self.step_index < len(script) else np.zeros(5)
        self.step_index += 1
        return dq, "ok"


def test_one_reach_row_from_scripted_motions_is_computed_as_defined(monkeypatch: pytest.MonkeyPatch) -> None:
    """Four targets: reached at 0.1 s; never (after a step 1e-6 rad/s over a speed limit and
    back); reached in one step that ends 0.002 rad past a position limit; reached only by the
    last step."""
    import inspect

    import lynx_qp.controllers
    from lynx_qp.bench import targets
    from lynx_qp.lynx import lynx

    robot = lynx()
    q0 = np.array([0.1, -0.2, 0.3, 0.1, 0.0])
    q1 = q0 + np.array([0.0, 0.05, 0.0, 0.0, 0.0])
    edge = robot.q_max - np.array([0.0, 0.0, 0.0, 0.0, 0.001])
    crossed = edge + np.array([0.0, 0.0, 0.0, 0.0, 0.003])
    late = q0 + np.array([0.0, 0.008, 0.0, 0.0, 0.0])  # about 1.5 mm away
    pairs = [(q0, robot.fk(q1)), (q0, robot.fk(q1)), (edge, robot.fk(crossed)), (q0, robot.fk(late))]
    asked: list[tuple[Any, ...]] = []
    monkeypatch.setattr(targets, "reach_targets", lambda arm, count, seed: asked.append((count, seed)) or pairs)
    toward = np.array([0.0, 0.5, 0.0, 0.0, 0.0])  # 0.05 rad in 10 steps
    too_fast = np.array([robot.dq_max[0] + 1e-6, 0.0, 0.0, 0.0, 0.0])
    across = np.array([0.0, 0.0, 0.0, 0.0, 0.3])  # 0.003 rad in one step
    last = [np.zeros(5)] * (targets.REACH_STEPS - 1) + [(late - q0) / targets.REACH_DT]
    scripted = _Scripted([[toward] * 10, [too_fast, -too_fast], [across], last])
    monkeypatch.setattr(lynx_qp.controllers, "make_controller", lambda *args, **kwargs: scripted)
    assert inspect.signature(targets.reach_run).parameters["seed"].default == 0
    row = targets.reach_run("qp", 4, seed=7)
    assert asked == [(4, 7)]
    assert (row["controller"], row["targets"], row["seed"]) == ("qp", 4, 7)
    assert row["not_reached"] == [1] and row["fraction_reached"] == pytest.approx(3 / 4)
    assert row["runs_with_a_violation"] == 2
    assert row["max_position_overshoot_rad"] == pytest.approx(0.002, abs=1e-12)
    stuck = float(np.linalg.norm(robot.fk(q0)[:3, 3] - robot.fk(q1)[:3, 3]))
    assert row["final_error_max_m"] == pytest.approx(stuck, abs=1e-9)
    assert row["final_error_median_m"] < 1e-9  # three of four at 0
    errors = [np.linalg.norm(robot.fk(q0 + toward * 0.01 * min(k, 10))[:3, 3] - robot.fk(q1)[:3, 3]) for k in range(11)]
    first = next(k for k in range(11) if all(e < 1e-3 for e in errors[k:]))  # under 1 mm from here on
    third = 0 if np.linalg.norm(robot.fk(edge)[:3, 3] - robot.fk(crossed)[:3, 3]) < 1e-3 else 1  # a wrist roll
    times = np.array([first, third, targets.REACH_STEPS]) * 0.01
    assert row["time_to_1mm_median_s"] == pytest.approx(float(np.median(times)))
    assert row["time_to_1mm_p95_s"] == pytest.approx(float(np.percentile(times, 95)))
    by_time = row["reached_by_time"]
    assert len(by_time) == targets.REACH_STEPS + 1 and by_time[-1] == pytest.approx(3 / 4)
    assert by_time[-2] == pytest.approx(2 / 4) and by_time[0] == pytest.approx(
        third == 0 and 1 / 4
    )  # the wrist roll's target is under 1 mm at once
    assert all(np.array_equal(twist_ff, np.zeros(6)) for _, twist_ff in scripted.calls)
    assert len(scripted.calls) == 4 * targets.REACH_STEPS


def test_a_sweep_runs_rows_from_its_records_with_each_types_task_file_options(monkeypatch: pytest.MonkeyPatch) -> None:
    """sweep_run's own arithmetic, its rollouts and summaries stood in for: each type runs with
    the options a task file gives it (the QP's rest posture included), the final row of q and
    sigma_min is read, one violation of either kind or one NaN step counts."""
    from types import SimpleNamespace

    from lynx_qp.controllers import CONTROLLER_TYPES

    ran: list[Any] = []
    summaries = {"pinv": (0, 1, 0), "dls": (1, 1, 0), "qp": (0, 0, 1), "mink": (0, 0, 0)}

    def rollout(scenario: Any) -> Any:
        ran.append(scenario.controller)
        q = np.zeros((3, 5))
        q[-1] = scenario.robot.q_max - 0.25  # 0.25 rad from the upper limits at the end
        return SimpleNamespace(name=scenario.controller.type, q=q, q_min=scenario.robot.q_min,
                               q_max=scenario.robot.q_max, sigma_min=np.array([0.5, 0.4, 0.03]))  # fmt: skip

    def summarize(record: Any) -> dict[str, Any]:
        velocity, position, nan = summaries[record.name]
        return {"velocity_limit_violations": velocity, "position_limit_violations": position, "nan_steps": nan,
                "final_position_error_m": 0.001, "peak_joint_speed_ratio": 0.5, "max_position_error_m": 0.002,
                "min_singular_value": 0.03}  # fmt: skip

    monkeypatch.setattr(random_sweep, "rollout", rollout)
    monkeypatch.setattr(random_sweep, "summarize", summarize)
    monkeypatch.setattr(random_sweep, "recovery_time", lambda record, returns_at: 0.5)
    rows = random_sweep.sweep_run(3)
    robot = random_sweep.lynx()
    assert [spec.type for spec in ran] == list(CONTROLLER_TYPES)
    for spec in ran:
        expected = random_sweep.sweep_options(spec.type, robot)
        assert sorted(spec.options) == sorted(expected)
        for key, value in expected.items():
            np.testing.assert_array_equal(spec.options[key], value)
    assert "rest" in ran[list(CONTROLLER_TYPES).index("qp")].options
    assert [(row["violation"], row["nan"]) for row in rows] == [
        (bool(sum(summaries[name][:2])), bool(summaries[name][2])) for name in CONTROLLER_TYPES
    ]
    assert all(row["final_limit_gap_rad"] == pytest.approx(0.25) and row["final_sigma_min"] == 0.03 for row in rows)
    assert all(row["seed"] == 3 and row["recovery_s"] == 0.5 for row in rows)
