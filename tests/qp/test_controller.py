"""qp/controller.py: every option and every held term's parameter is live (or refuses assignment)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp.qp import controller as qc

Q0 = np.array([0.1, 0.2, -0.3, 0.4, 0.2])


class _Row(lq.Limit):
    """One row: joint 1 at most 0.01 rad/s."""

    def compute_inequalities(self, state: lq.StepState) -> tuple[np.ndarray, np.ndarray]:
        return np.array([[0.0, 1.0, 0.0, 0.0, 0.0]]), np.array([0.01])


def _elbow_task() -> lq.FrameTask:
    target = lq.lynx().frames(Q0 + 0.2)[3]
    return lq.FrameTask(3, target, orientation_weight=0.0)


# option -> (value to assign, keyword the fresh controller is built with)
CASES: dict[str, tuple[Any, dict[str, Any]]] = {
    "dt": (0.05, {"dt": 0.05}),
    "damping": (0.5, {"damping": 0.5}),
    "solver": ("osqp", {"solver": "osqp"}),
    "weights": ([1, 1, 1, 0, 1, 0], {"weights": [1, 1, 1, 0, 1, 0]}),
    "frame": ("tool", {"frame": "tool"}),
    "position_gain": (0.2, {"position_gain": 0.2}),
    "ddq_max": (3.0, {"ddq_max": 3.0}),
    "posture": (lq.PostureTask(Q0, weight=1.0), {"posture": lq.PostureTask(Q0, weight=1.0)}),
    "tracking_gain": (2.0, {"tracking_gain": 2.0}),
    "try_unconstrained": (False, {"try_unconstrained": False}),
    "tasks": ([_elbow_task()], {"tasks": [_elbow_task()]}),
    "limits": ([_Row()], {"limits": [_Row()]}),
    "rest": (np.zeros(5), {"rest": np.zeros(5)}),
    "guide": (lq.GuideTask(weight=2.0), {"guide": lq.GuideTask(weight=2.0)}),
    "strict": (True, {"strict": True}),
}


def _states(robot: lq.LynxArm, count: int = 8) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(7)
    states = []
    for q in robot.random_configurations(count, rng, margin=0.05):
        target = robot.fk(np.clip(q + rng.normal(scale=0.3, size=5), robot.q_min, robot.q_max))
        states.append((q, rng.normal(scale=0.3, size=3), target))
    return states


def _run(controller: lq.QPController, states: list[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> np.ndarray:
    controller.reset()
    answers = []
    for q, v, target in states:
        answers.append(controller.solve(q, v, np.zeros(3)).dq.copy())
        answers.append(controller.track(q, target).dq.copy())
    return np.array(answers)


def test_every_option_has_a_case() -> None:
    assert set(CASES) == set(qc._OPTIONS)


@pytest.mark.parametrize("name", sorted(CASES))
def test_an_option_assigned_after_construction_acts_as_a_fresh_controller(name: str, robot: lq.LynxArm) -> None:
    value, keywords = CASES[name]
    base = {"guide": False} if name != "guide" else {}
    states = _states(robot)
    changed = lq.QPController(robot, 0.01, **base)
    _run(changed, states)  # used before the change
    setattr(changed, name, value)
    fresh = lq.QPController(robot, **{"dt": 0.01, **base, **keywords})
    np.testing.assert_allclose(_run(changed, states), _run(fresh, states), atol=1e-12, rtol=0)
    if name == "solver":
        assert changed.solve(Q0, np.zeros(3)).solver in ("osqp", "unconstrained")
    if name == "dt":
        assert changed.dt == 0.05


@pytest.mark.parametrize(
    "change",
    [
        lambda c: setattr(c.damping, "floor", 0.05),
        lambda c: setattr(c.damping, "threshold", 0.2),
        lambda c: setattr(c.posture, "weight", 1.0),
        lambda c: setattr(c.posture, "q_rest", np.zeros(5)),
        lambda c: c.tasks.append(_elbow_task()),
        lambda c: c.limits.append(_Row()),
        lambda c: setattr(c.tasks[0], "gain", 1.0) if c.tasks else None,
    ],
)
def test_a_held_terms_parameter_changed_in_place_takes_effect(change: Any, robot: lq.LynxArm) -> None:
    states = _states(robot)

    def build() -> lq.QPController:
        return lq.QPController(robot, 0.01, guide=False, posture=lq.PostureTask(Q0, weight=1e-3), tasks=[_elbow_task()])

    changed = build()
    _run(changed, states)
    before = _run(changed, states)
    change(changed)
    fresh = build()
    change(fresh)  # the same change made before the first step
    after = _run(changed, states)
    np.testing.assert_allclose(after, _run(fresh, states), atol=1e-12, rtol=0)
    assert np.max(np.abs(after - before)) > 1e-6  # the change changed something


def test_what_cannot_change_says_so(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot)
    with pytest.raises(lq.InvalidInputError, match="robot"):
        controller.robot = lq.lynx()
    with pytest.raises(lq.InvalidInputError, match=r"no option 'gain'.*tracking_gain"):
        controller.gain = 3.0  # type: ignore[attr-defined]
    assert controller.guide is not None
    with pytest.raises(lq.InvalidInputError, match=r"GuideTask\.weight"):
        controller.guide.weight = 3.0  # type: ignore[misc]
    with pytest.raises(ValueError, match="read-only"):
        controller.weights[0] = 0.0
    with pytest.raises(lq.InvalidInputError, match="damping"):
        controller.damping = -1.0  # type: ignore[assignment]


def test_weights_per_call_equal_weights_built_in(robot: lq.LynxArm) -> None:
    W = np.array([1.0, 1.0, 1.0, 0.0, 1.0, 0.0])
    per_call = lq.QPController(robot, guide=False)
    built = lq.QPController(robot, guide=False, weights=W)
    for q, v, target in _states(robot):
        np.testing.assert_allclose(
            per_call.solve(q, v, np.zeros(3), weights=W).dq, built.solve(q, v, np.zeros(3)).dq, atol=1e-15
        )
        np.testing.assert_allclose(per_call.track(q, target, weights=W).dq, built.track(q, target).dq, atol=1e-15)


def test_the_guide_keeps_a_free_axis_free(robot: lq.LynxArm) -> None:
    """frame="tool", weight 0 on the tool's z rotation: a target turned 0.4 rad about that axis is
    left turned, with and without the guide."""
    q = np.array([0.2, 0.3, -0.4, 0.5, 0.1])
    T = robot.fk(q)
    turn = np.eye(4)
    turn[:3, :3] = lq.lie.so3_exp(np.array([0.0, 0.0, 0.4]))
    target = T @ turn
    residuals = []
    for guide in (True, False):
        controller = lq.QPController(robot, 0.01, frame="tool", weights=[1, 1, 1, 1, 1, 0], guide=guide)
        x = q.copy()
        for _ in range(400):
            x = x + controller.track(x, target).dq * 0.01
        reached = robot.fk(x)
        residuals.append(np.abs(lq.lie.so3_log(reached[:3, :3].T @ target[:3, :3])[2]))
    assert residuals[0] == pytest.approx(residuals[1], abs=0.02)
    assert residuals[0] > 0.3


def test_terms_added_to_the_live_lists_are_checked(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot)
    with pytest.raises(lq.InvalidInputError, match=r"tasks\[0\] must have a compute_objective"):
        controller.tasks.append("not a task")
    with pytest.raises(lq.InvalidInputError, match=r"limits\[0\] must have compute_constraints"):
        controller.limits.append(lq.FrameTask())
    assert len(controller.tasks) == 0 and len(controller.limits) == 0  # nothing half-added


def test_rest_false_or_none_turns_the_rest_pull_off(robot: lq.LynxArm) -> None:
    assert lq.QPController(robot).rest is None  # off by default in the library
    assert lq.QPController(robot, rest=False).rest is None
    controller = lq.QPController(robot, rest=np.zeros(5))
    assert isinstance(controller.rest, lq.RestPostureTask)
    controller.rest = False
    assert controller.rest is None
