"""Reference trajectories: positions where they say, velocities the derivative of positions."""

from __future__ import annotations

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp.trajectories import Circle, Hold, JointVelocity, Line, Reference, Waypoints

START = np.array([0.255325, 0.0, 0.22225])


def references(robot: lq.LynxArm) -> dict[str, Reference]:
    return {
        "hold": Hold(START),
        "line": Line(START, [-0.01, 0.02, 0.005]),
        "line_to": Line.to(START, [0.2, 0.1, 0.3], 4.0),
        "circle": Circle([0.25, 0.01, 0.2], 0.03, [1.0, 0.5, 0.2], 5.0, START),
        "linear": Waypoints(START, [[0.2, 0.1, 0.15], [0.2, -0.1, 0.12]], [2.0, 5.0], "linear"),
        "smooth": Waypoints(START, [[0.2, 0.1, 0.15], [0.2, -0.1, 0.12]], [2.0, 5.0], "smooth"),
        "joint_velocity": JointVelocity(robot, np.zeros(5), [0.1, -0.2, 0.3, 0.1, 0.5]),
    }


@pytest.mark.parametrize("kind", ["hold", "line", "line_to", "circle", "linear", "smooth", "joint_velocity"])
def test_velocity_is_the_derivative_of_position(kind: str, robot: lq.LynxArm) -> None:
    reference = references(robot)[kind]
    t = np.linspace(0.013, 6.0, 157)  # avoids the knots, where linear interpolation has a kink
    t = t[np.min(np.abs(t[:, None] - np.array([2.0, 4.0, 5.0])), axis=1) > 1e-3]
    h = 1e-6
    numeric = (reference.positions(t + h) - reference.positions(t - h)) / (2 * h)
    np.testing.assert_allclose(reference.velocities(t), numeric, atol=1e-8)


def test_circle_starts_nearest_the_start_turns_right_handed_and_keeps_its_radius() -> None:
    center, normal = np.array([0.25, 0.01, 0.2]), np.array([1.0, 0.5, 0.2])
    circle = Circle(center, 0.03, normal, 5.0, START)
    t = np.linspace(0, 10, 401)
    p, v = circle.positions(t), circle.velocities(t)
    np.testing.assert_allclose(np.linalg.norm(p - center, axis=1), 0.03, atol=1e-15)
    np.testing.assert_allclose((p - center) @ normal, 0.0, atol=1e-15)
    n = normal / np.linalg.norm(normal)
    offset = START - center
    nearest = center + 0.03 * (offset - (offset @ n) * n) / np.linalg.norm(offset - (offset @ n) * n)
    np.testing.assert_allclose(p[0], nearest, atol=1e-15)
    np.testing.assert_allclose(np.cross(p - center, v) @ n, 0.03**2 * 2 * np.pi / 5.0, rtol=1e-12)
    np.testing.assert_allclose(p[200], p[0], atol=1e-15)  # one turn per period: back at t = 5 s


def test_waypoints_meet_every_point_at_its_time_and_smooth_stops_there() -> None:
    points = [[0.2, 0.1, 0.15], [0.2, -0.1, 0.12]]
    for interpolation in ("linear", "smooth"):
        reference = Waypoints(START, points, [2.0, 5.0], interpolation)
        np.testing.assert_allclose(reference.positions(np.array([0.0, 2.0, 5.0, 7.0])), [START, *points, points[1]])
    smooth = Waypoints(START, points, [2.0, 5.0], "smooth")
    np.testing.assert_allclose(smooth.velocities(np.array([0.0, 2.0, 5.0, 6.0])), 0.0, atol=1e-15)
    linear = Waypoints(START, points, [2.0, 5.0], "linear")
    np.testing.assert_allclose(linear.velocities(np.array([1.0])), [(np.array(points[0]) - START) / 2.0])


def test_line_to_reaches_its_end_at_the_duration_then_holds() -> None:
    line = Line.to(START, [0.2, 0.1, 0.3], 4.0)
    np.testing.assert_allclose(
        line.positions(np.array([2.0, 4.0, 6.0])),
        [(START + np.array([0.2, 0.1, 0.3])) / 2, [0.2, 0.1, 0.3], [0.2, 0.1, 0.3]],
    )
    np.testing.assert_array_equal(line.velocities(np.array([4.5])), [[0, 0, 0]])


def test_joint_velocity_positions_are_the_fk_of_the_moving_joints(robot: lq.LynxArm) -> None:
    reference = JointVelocity(robot, np.zeros(5), [0.1, -0.2, 0.3, 0.1, 0.5])
    t = np.array([0.0, 1.5, 3.0])
    for k, tk in enumerate(t):
        np.testing.assert_allclose(
            reference.positions(t)[k], robot.fk(np.array([0.1, -0.2, 0.3, 0.1, 0.5]) * tk)[:3, 3], atol=1e-15
        )


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: Circle([0, 0, 0], -0.03, [1, 0, 0], 5, START), "radius must be a finite number > 0 [m]; got -0.03"),
        (lambda: Circle([0, 0, 0], 0.03, [0, 0, 0], 5, START), "normal must be a non-zero vector; got [0. 0. 0.]"),
        (
            lambda: Waypoints(START, [[0, 0, 0], [1, 0, 0]], [2, 2], "linear"),
            "times must be strictly increasing and > 0 [s]; got [2. 2.]",
        ),
        (
            lambda: Waypoints(START, [[0, 0, 0]], [1], "cubic"),
            "interpolation must be one of ['linear', 'smooth']; got 'cubic'",
        ),
        (lambda: Line(START, [0, 0]), "velocity must have shape (3,) [m/s]; got shape (2,)"),
    ],
)
def test_bad_reference_arguments_are_named(build: object, message: str) -> None:
    with pytest.raises(lq.InvalidInputError) as caught:
        build()  # type: ignore[operator]
    assert str(caught.value) == message
