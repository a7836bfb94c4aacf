"""References' constructors refuse bad input word for word; the MuJoCo plant's substeps and
timestep, its refusal to pass a non-finite command on, and MuJoCo's warning handler put back."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp.exceptions import InvalidInputError
from lynx_qp.plants import MujocoPlant
from lynx_qp.trajectories import Circle, Hold, JointVelocity, Line, Waypoints

ROBOT = lq.lynx()
CENTER, UP, START = [0.2, 0.0, 0.2], [0.0, 0.0, 1.0], [0.25, 0.0, 0.2]

CASES: list[tuple[Callable[[], object], str]] = [
    (lambda: Hold("ab"), "position must be an array of numbers; got 'ab'"),
    (lambda: Hold([1, 2]), "position must have shape (3,) [m]; got shape (2,)"),
    (lambda: Line.to([0, 0, 0], [1, 2, 3], 0), "duration must be a finite number > 0 [s]; got 0"),
    (lambda: Line.to([0, 0, 0], [1, 2, 3], True), "duration must be a finite number > 0 [s]; got True"),
    (lambda: Line.to([0, 0, 0], [1, 2, 3], "1"), "duration must be a finite number > 0 [s]; got '1'"),
    (lambda: Line.to([0, 0, 0], [1, 2], 1.0), "to must have shape (3,) [m]; got shape (2,)"),
    (lambda: Line.to([0, 0], [1, 2, 3], 1.0), "start must have shape (3,) [m]; got shape (2,)"),
    (lambda: Line([0, 0], [1, 2, 3]), "start must have shape (3,) [m]; got shape (2,)"),
    (lambda: JointVelocity(ROBOT, "x", np.zeros(5)), "start must be an array of numbers; got 'x'"),
    (lambda: JointVelocity(ROBOT, np.zeros(5), "x"), "dq must be an array of numbers; got 'x'"),
    (lambda: JointVelocity(ROBOT, np.zeros(5), np.zeros(4)), "dq must have shape (5,) [rad/s]; got shape (4,)"),
    (
        lambda: JointVelocity(ROBOT, np.zeros(5), [0, 0, np.nan, 0, 0]),
        "dq must be finite; entry 2 is nan (in [ 0. 0. nan 0. 0.])",
    ),
    (lambda: Circle([0, 0], 0.05, UP, 2.0, START), "center must have shape (3,) [m]; got shape (2,)"),
    (lambda: Circle(CENTER, 0.05, UP, 0, START), "period must be a finite number > 0 [s]; got 0"),
    (lambda: Circle(CENTER, 0.05, [0, 0], 2.0, START), "normal must have shape (3,) (a direction); got shape (2,)"),
    (lambda: Circle(CENTER, 0.05, [0, 0, 0], 2.0, START), "normal must be a non-zero vector; got [0. 0. 0.]"),
    (lambda: Circle(CENTER, 0.05, UP, 2.0, [1, 2]), "start must have shape (3,) [m]; got shape (2,)"),
    (
        lambda: Waypoints(START, [[0, 0, 0, 1]], [1.0]),
        "points must have shape (k, 3) with k >= 1 [m]; got shape (1, 4)",
    ),
    (lambda: Waypoints(START, np.zeros((0, 3)), []), "points must have shape (k, 3) with k >= 1 [m]; got shape (0, 3)"),
    (lambda: Waypoints(START, [0, 0, 0], [1.0]), "points must have shape (k, 3) with k >= 1 [m]; got shape (3,)"),
    (lambda: Waypoints(START, "ab", [1.0]), "points must be an array of numbers; got 'ab'"),
    (
        lambda: Waypoints(START, [[0, 0, np.nan]], [1.0]),
        "points must be finite; entry (0, 2) is nan (in [[ 0. 0. nan]])",
    ),
    (lambda: Waypoints(START, [[0, 0, 0]], "t"), "times must be an array of numbers; got 't'"),
    (
        lambda: Waypoints(START, [[0, 0, 0]], [1.0, 2.0]),
        "times must have shape (1,), one per point [s]; got shape (2,)",
    ),
    (lambda: Waypoints(START, [[0, 0, 0]], [np.inf]), "times must be finite; entry 0 is inf (in [inf])"),
    (lambda: Waypoints(START, [[0, 0, 0]], [0.0]), "times must be strictly increasing and > 0 [s]; got [0.]"),
    (lambda: Waypoints([1, 2], [[0, 0, 0]], [1.0]), "start must have shape (3,) [m]; got shape (2,)"),
]


@pytest.mark.parametrize(("make", "message"), CASES)
def test_a_reference_refuses_bad_input_in_its_own_words(make: Callable[[], object], message: str) -> None:
    with pytest.raises(InvalidInputError) as raised:
        make()
    assert str(raised.value) == message


def test_a_circle_started_on_its_axis_still_has_its_radius_and_plane() -> None:
    """A start on the axis leaves the in-plane direction open: one is taken across the axis."""
    for normal in ([0.0, 0.0, 1.0], [0.3, -0.5, 0.8], [1.0, 0.0, 0.0]):
        axis = np.array(normal) / np.linalg.norm(normal)
        circle = Circle(CENTER, 0.05, normal, 2.0, np.array(CENTER) + 0.1 * axis)
        points = circle.positions(np.linspace(0.0, 2.0, 9))
        np.testing.assert_allclose(np.linalg.norm(points - CENTER, axis=1), 0.05, atol=1e-12)
        np.testing.assert_allclose((points - CENTER) @ axis, 0.0, atol=1e-12)


def test_waypoints_are_linear_by_default_and_sit_at_the_ends_outside_their_times() -> None:
    path = Waypoints(START, [[0.3, 0.0, 0.2], [0.3, 0.1, 0.2]], [1.0, 3.0])
    assert path.interpolation == "linear"
    np.testing.assert_allclose(path.positions(np.array([0.5, 2.0])), [[0.275, 0.0, 0.2], [0.3, 0.05, 0.2]], atol=1e-12)
    np.testing.assert_allclose(path.positions(np.array([-1.0, 5.0])), [START, [0.3, 0.1, 0.2]], atol=1e-12)


@pytest.mark.parametrize(("dt", "substeps"), [(0.001, 1), (0.002, 1), (0.01, 5), (0.005, 3)])
def test_the_mujoco_plant_divides_the_period_into_timesteps(dt: float, substeps: int) -> None:
    plant = MujocoPlant(ROBOT, dt)
    assert plant.substeps == substeps
    assert plant.model.opt.timestep == pytest.approx(dt / substeps, rel=1e-12)
    assert plant.unstable is False


def test_a_non_finite_command_leaves_the_simulated_arm_where_it_is(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    plant = MujocoPlant(ROBOT, 0.01)
    Q, DQ = np.zeros((3, 5)), np.zeros((3, 5))
    Q[0] = plant.reset(np.array([0.1, 0.2, 0.3, 0.4, 0.5]))
    assert plant.advance(Q, DQ, 1, np.full(5, 0.1)) is True
    command = np.array([0.0, np.nan, 0.0, 0.0, 0.0])
    assert plant.advance(Q, DQ, 2, command) is False
    np.testing.assert_array_equal(DQ[2], command)  # recorded as given
    assert not plant.unstable and plant.last_warning is None  # MuJoCo never saw the NaN
    np.testing.assert_allclose(Q[2], Q[1], atol=5e-3)  # it coasts to rest, nowhere near a blow-up
    assert list(tmp_path.iterdir()) == []


def test_the_plant_puts_the_users_mujoco_warning_handler_back() -> None:
    import mujoco

    def handler(message: str) -> None:
        raise AssertionError(f"not expected here: {message}")

    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(handler)
    try:
        plant = MujocoPlant(ROBOT, 0.01)
        plant.step(plant.reset(np.zeros(5)), np.zeros(5))
        assert mujoco.get_mju_user_warning() is handler
    finally:
        mujoco.set_mju_user_warning(previous)


def test_the_model_of_an_arm_with_points_on_few_bodies_has_exactly_their_sites() -> None:
    """Points on the world body (two), none on the middle bodies, one at the tool: the model
    compiles, its point sites sit where the arm's points are, and bodies without points have
    no sites."""
    import mujoco

    from lynx_qp.mujoco_model import build_model, point_site

    base = lq.lynx()
    arm = lq.SerialArm(
        base.dh, base.q_min, base.q_max, points=[(0, [0.0, 0.0, 0.0]), (0, [0.0, 0.0, 0.02]), (5, [0.0, 0.0, 0.01])]
    )
    model = build_model(arm)
    data = mujoco.MjData(model)
    q = np.array([0.3, -0.2, 0.4, 0.1, -0.5])
    data.qpos[:] = q
    mujoco.mj_forward(model, data)
    for k, expected in enumerate(arm.joint_positions(q)):
        np.testing.assert_allclose(data.site(point_site(k)).xpos, expected, atol=1e-12)
    bodies_with_sites = {int(model.site_bodyid[s]) for s in range(model.nsite)}
    assert bodies_with_sites == {0, model.nbody - 1}  # the world and the last body only
    middle = lq.SerialArm(base.dh, base.q_min, base.q_max, points=[(2, [0.0, 0.01, 0.0])])  # body 2 only
    model = build_model(middle)
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(data.site(point_site(0)).xpos, middle.joint_positions(q)[0], atol=1e-12)
    assert {int(model.site_bodyid[s]) for s in range(model.nsite)} == {2, model.nbody - 1}  # and the tool's site
