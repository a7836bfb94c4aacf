"""RestPostureTask and the step state it reads, pinned exactly (mutation-testing survivors)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp.qp import RestPostureTask

Q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])


def state(proximity: float, xi: np.ndarray | None) -> lq.StepState:
    return lq.StepState(Q, np.eye(4), np.zeros((6, 5)), 0.01, np.zeros(5), 0.01, 0.02, proximity, xi)


def test_rest_objective_is_weight_p4_speed_factor_and_gain() -> None:
    rest = np.array([0.1, 0.2, 0.0, -0.1, 0.0])
    task = RestPostureTask(rest, weight=2e-3, gain=3.0, speed=0.1)
    xi = np.array([0.0, 0.03, 0.04, 9.0, 9.0, 9.0])  # |v| = 0.05: half the speed; the angular part is ignored
    s, c = task.compute_objective(state(0.5, xi))
    expected = 2e-3 * 0.5**4 * 0.5**2
    assert s == pytest.approx(expected, rel=1e-15)
    np.testing.assert_allclose(c, -expected * 3.0 * (rest - Q), rtol=1e-15)
    s_x, _ = task.compute_objective(state(0.5, np.array([0.05, 0.0, 0.0, 0.0, 0.0, 0.0])))
    s_y, _ = task.compute_objective(state(0.5, np.array([0.0, 0.0, 0.05, 0.0, 0.0, 0.0])))
    assert s_x == s_y == pytest.approx(expected, rel=1e-15)
    fast, _ = task.compute_objective(state(0.5, np.array([0.3, 0.0, 0.0, 0.0, 0.0, 0.0])))
    assert fast == pytest.approx(2e-3 * 0.5**4, rel=1e-15)  # capped at 1
    unknown, _ = task.compute_objective(state(0.5, None))
    assert unknown == pytest.approx(2e-3 * 0.5**4, rel=1e-15)  # no command known: not scaled
    far, c_far = task.compute_objective(state(0.0, xi))
    assert far == 0.0 and np.all(c_far == 0.0)
    always = RestPostureTask(rest, weight=2e-3, speed=0.0)
    assert always.compute_objective(state(1.0, np.zeros(6)))[0] == pytest.approx(2e-3, rel=1e-15)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"q_rest": np.zeros((2, 5))}, "rest must be a 1-D configuration [rad]; got shape (2, 5)"),
        ({"q_rest": [0, np.nan, 0, 0, 0]}, "rest must be finite; entry 1 is nan"),
        ({"q_rest": "a"}, "rest must be an array of numbers; got 'a'"),
        ({"q_rest": np.zeros(5), "weight": -1.0}, "rest weight must be a finite number from 0 to 1e+06; got -1.0"),
        (
            {"q_rest": np.zeros(5), "gain": 1e9},
            "rest gain must be a finite number from 0 to 1e+06 [1/s]; got 1000000000.0",
        ),
        ({"q_rest": np.zeros(5), "speed": -1.0}, "rest speed must be a finite number from 0 to 1e+06 [m/s]; got -1.0"),
    ],
)
def test_rest_arguments_are_checked(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(lq.InvalidInputError) as caught:
        RestPostureTask(**kwargs)  # type: ignore[arg-type]
    assert str(caught.value).startswith(message)


def test_rest_of_the_wrong_length_is_refused(robot: lq.LynxArm) -> None:
    with pytest.raises(lq.InvalidInputError) as caught:
        lq.QPController(robot, rest=np.zeros(3))
    assert str(caught.value) == "rest must have shape (5,) [rad]; got (3,)"


class Spy(lq.Task):
    def __init__(self) -> None:
        self.states: list[lq.StepState] = []

    def compute_objective(self, state: lq.StepState) -> tuple[float, np.ndarray]:
        self.states.append(state)
        return 0.0, np.zeros(5)


def test_the_step_state_carries_sigma_damping_proximity_and_command(robot: lq.LynxArm) -> None:
    near = np.array([0.0, 0.1, -np.pi / 2 + 0.02, 0.1, 0.0])
    spy = Spy()
    controller = lq.QPController(robot, 0.01, tasks=[spy])
    sol = controller.solve(near, [0.01, 0.02, 0.03])
    (seen,) = spy.states
    assert seen.sigma_min == sol.sigma_min and seen.damping == sol.damping
    threshold = controller.damping.threshold  # type: ignore[union-attr]
    assert 0.0 < sol.sigma_min < threshold
    assert seen.singular_proximity == pytest.approx(1.0 - sol.sigma_min / threshold, rel=1e-15)
    assert seen.xi is not None
    np.testing.assert_array_equal(seen.xi, [0.01, 0.02, 0.03, 0.0, 0.0, 0.0])
    constant = Spy()
    lq.QPController(robot, 0.01, damping=0.01, tasks=[constant]).solve(near, [0.01, 0.0, 0.0])
    assert constant.states[0].singular_proximity == 0.0  # constant damping: no threshold, no proximity
    far = Spy()
    lq.QPController(robot, 0.01, tasks=[far]).solve(Q, [0.01, 0.0, 0.0])
    assert far.states[0].singular_proximity == 0.0 and math.isfinite(far.states[0].sigma_min)
