"""The course's velocity kinematics: FK velocity, pinv IK velocity with NaN rows deleted, DLS."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import lynx_qp as lq

SINGULAR_Q = np.array([0.0, 0.0, -np.pi / 2, 0.0, 0.0])
ALL_NAN_PATTERNS = list(itertools.product([False, True], repeat=6))


def test_fk_velocity_is_jacobian_times_dq(robot: lq.LynxArm, rng: np.random.Generator) -> None:
    for q in robot.random_configurations(20, rng):
        dq = rng.normal(size=5)
        for joint in (None, 2, 4):
            v, omega = lq.fk_velocity(robot, q, dq, joint=joint)
            xi = robot.jacobian(q, joint) @ dq
            np.testing.assert_array_equal(np.concatenate([v, omega]), xi)


@pytest.mark.parametrize("pattern", ALL_NAN_PATTERNS, ids=lambda p: "".join("N" if x else "k" for x in p))
def test_ik_velocity_equals_row_deleted_pinv(robot: lq.LynxArm, pattern: tuple[bool, ...]) -> None:
    rng = np.random.default_rng(sum(1 << i for i, x in enumerate(pattern)))
    nan_axes = np.array(pattern)
    for q in robot.random_configurations(5, rng):
        xi = rng.normal(size=6)
        xi[nan_axes] = np.nan
        dq = lq.ik_velocity(robot, q, xi[:3], xi[3:])
        J = robot.jacobian(q)
        expected = (
            np.zeros(5)
            if nan_axes.all()
            else np.linalg.pinv(np.delete(J, np.flatnonzero(nan_axes), axis=0)) @ xi[~nan_axes]
        )
        np.testing.assert_allclose(dq, expected, atol=1e-12)
        assert dq.shape == (5,)


def test_ik_velocity_inverts_fk_velocity(robot: lq.LynxArm, rng: np.random.Generator) -> None:
    checked = 0
    for q in robot.random_configurations(100, rng):
        if lq.singular_values(robot.jacobian(q))[-1] < 1e-2:
            continue
        dq = rng.uniform(-2, 2, size=5)
        v, omega = lq.fk_velocity(robot, q, dq)
        np.testing.assert_allclose(lq.ik_velocity(robot, q, v, omega), dq, atol=1e-9)
        # Position only (3 rows) is under-determined; pinv gives the minimum-norm solution, which
        # reproduces v exactly.
        dq_position = lq.ik_velocity(robot, q, v, [np.nan] * 3)
        np.testing.assert_allclose(robot.jacobian(q)[:3] @ dq_position, v, atol=1e-12)
        assert np.linalg.norm(dq_position) <= np.linalg.norm(dq) + 1e-12
        checked += 1
    assert checked >= 80


def test_ik_velocity_of_a_point(robot: lq.LynxArm, rng: np.random.Generator) -> None:
    q = robot.random_configurations(1, rng)[0]
    dq = np.array([0.5, -0.3, 0.2, 0.0, 0.0])  # point 3 (wrist) is moved by joints 0..2 only
    v, _ = lq.fk_velocity(robot, q, dq, joint=3)
    dq_back = lq.ik_velocity(robot, q, v, [np.nan] * 3, joint=3)
    np.testing.assert_allclose(dq_back, dq, atol=1e-10)


def test_pinv_blows_up_at_the_singularity(robot: lq.LynxArm) -> None:
    # Near the vertical arm, a small sideways velocity asks base yaw for a huge rate.
    q = SINGULAR_Q + np.array([0.0, 1e-4, 0.0, 0.0, 0.0])
    dq = lq.ik_velocity(robot, q, [0.0, 0.05, 0.0], [np.nan] * 3)
    assert np.abs(dq).max() > 100.0


def test_dls_is_bounded_and_tends_to_pinv(robot: lq.LynxArm, rng: np.random.Generator) -> None:
    q = SINGULAR_Q + np.array([0.0, 1e-4, 0.0, 0.0, 0.0])
    dq = lq.dls_velocity(robot, q, [0.0, 0.05, 0.0], [np.nan] * 3, damping=0.05)
    # ||dq|| <= ||xi|| / (2 lambda) for DLS
    assert np.linalg.norm(dq) <= 0.05 / (2 * 0.05) + 1e-12
    q = robot.random_configurations(1, rng)[0]
    v, omega = rng.normal(size=3), [np.nan, 0.0, np.nan]
    np.testing.assert_allclose(
        lq.dls_velocity(robot, q, v, omega, damping=1e-7), lq.ik_velocity(robot, q, v, omega), atol=1e-6
    )
    np.testing.assert_array_equal(lq.dls_velocity(robot, q, [np.nan] * 3, [np.nan] * 3), np.zeros(5))


def test_gripper_entries_are_ignored(robot: lq.LynxArm) -> None:
    q = np.array([0.1, 0.2, 0.3, 0.4, 0.5])
    dq = np.array([1.0, 0.5, -0.5, 0.2, 0.1])
    v5, w5 = lq.fk_velocity(robot, q, dq)
    v6, w6 = lq.fk_velocity(robot, np.append(q, 10.0), np.append(dq, 3.0))
    np.testing.assert_array_equal(v5, v6)
    np.testing.assert_array_equal(w5, w6)
