"""The Lynx against every reference value of LYNX.md, and its closed form against the DH chain."""

from __future__ import annotations

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp.lynx import ARM_FILE

SINGULAR_Q = np.array([0.0, 0.0, -np.pi / 2, 0.0, 0.0])


def test_shape_and_limits(robot: lq.LynxArm) -> None:
    assert robot.n == 5
    np.testing.assert_array_equal(robot.q_min, [-1.4, -1.2, -1.8, -1.9, -2.0])
    np.testing.assert_array_equal(robot.q_max, [1.4, 1.4, 1.7, 1.7, 1.5])
    np.testing.assert_array_equal(robot.dq_max, np.full(5, 2.0))
    np.testing.assert_array_equal(lq.lynx(dq_max=1.5).dq_max, np.full(5, 1.5))
    np.testing.assert_array_equal(lq.lynx(dq_max=[1, 2, 3, 4, 5]).dq_max, [1, 2, 3, 4, 5])


def test_exposed_arrays_are_frozen(robot: lq.LynxArm) -> None:
    with pytest.raises(ValueError, match="read-only"):
        robot.q_min[0] = 0.0


def test_home_pose(robot: lq.LynxArm) -> None:
    T = robot.fk(np.zeros(5))
    np.testing.assert_allclose(T[:3, 3], [0.255325, 0.0, 0.22225], atol=1e-9)
    np.testing.assert_allclose(T[:3, :3], [[0, 0, 1], [0, -1, 0], [1, 0, 0]], atol=1e-9)
    np.testing.assert_array_equal(T[3], [0, 0, 0, 1])


def test_reference_configuration(robot: lq.LynxArm) -> None:
    # LYNX.md quotes 6 digits: the tolerance is that of the quoted value.
    np.testing.assert_allclose(robot.fk([0.3, -0.4, 0.5, -0.6, 0.7])[:3, 3], [0.18074, 0.05591, 0.224621], atol=5e-6)


def test_fk_velocity_reference(robot: lq.LynxArm) -> None:
    v, omega = lq.fk_velocity(robot, [np.pi / 4, 0, 0, 0, 0], [2, 0, 0, 0, 0])
    np.testing.assert_allclose(v, [-0.361084, 0.361084, 0.0], atol=5e-7)
    np.testing.assert_allclose(omega, [0, 0, 2], atol=1e-9)
    # Exact value: 2 * 0.255325 / sqrt(2) along (-1, 1, 0).
    np.testing.assert_allclose(v, 2 * 0.255325 / np.sqrt(2) * np.array([-1, 1, 0]), atol=1e-12)


def test_arm_vertical_singularity(robot: lq.LynxArm) -> None:
    np.testing.assert_allclose(robot.fk(SINGULAR_Q)[:3, 3], [0, 0, 0.477575], atol=1e-9)
    J = robot.jacobian(SINGULAR_Q)
    assert lq.numerical_rank(J) == 3
    assert lq.numerical_rank(J, "position") == 1


def test_singular_values_at_home(robot: lq.LynxArm) -> None:
    sigma = lq.singular_values(robot.jacobian(np.zeros(5)))
    np.testing.assert_allclose(sigma, [1.766286, 1.032081, 1.0, 0.16734, 0.092563], atol=5e-6)


def test_joint_positions_layout(robot: lq.LynxArm) -> None:
    points = robot.joint_positions(np.zeros(5))
    L1, L2, L3, L4, L5 = 0.0762, 0.14605, 0.187325, 0.034, 0.034
    expected = [
        [0, 0, 0],
        [0, 0, L1],
        [0, 0, L1 + L2],
        [L3, 0, L1 + L2],
        [L3 + L4, 0, L1 + L2],
        [L3 + L4 + L5, 0, L1 + L2],
    ]
    np.testing.assert_allclose(points, expected, atol=1e-12)
    np.testing.assert_allclose(points[-1], robot.fk(np.zeros(5))[:3, 3], atol=1e-15)


def test_gripper_entry_is_ignored(robot: lq.LynxArm) -> None:
    q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])
    np.testing.assert_array_equal(robot.fk(np.append(q, 25.0)), robot.fk(q))
    np.testing.assert_array_equal(robot.jacobian(np.append(q, -15.0)), robot.jacobian(q))


def test_lynx_is_the_product_of_its_dh_transforms(robot: lq.LynxArm, rng: np.random.Generator) -> None:
    from lynx_qp.kinematics import dh_transform
    from lynx_qp.lynx import LYNX_DH

    Q = robot.random_configurations(50, rng)
    poses = robot.fk(Q)
    for q, batched in zip(Q, poses, strict=True):
        T = np.eye(4)
        for (a, alpha, d, offset), angle in zip(LYNX_DH, q, strict=True):
            T = T @ dh_transform(a, alpha, d, angle + offset)
        np.testing.assert_allclose(robot.fk(q), T, rtol=0, atol=1e-15)
        np.testing.assert_allclose(batched, T, rtol=0, atol=1e-15)


def test_arm_file_is_the_lynx(robot: lq.LynxArm) -> None:
    arm = lq.load_arm(ARM_FILE)
    np.testing.assert_allclose(arm.dh, robot.dh, atol=1e-15)
    np.testing.assert_array_equal(arm.q_min, robot.q_min)
    np.testing.assert_array_equal(arm.q_max, robot.q_max)
    np.testing.assert_array_equal(arm.dq_max, robot.dq_max)
    np.testing.assert_array_equal(arm.point_frames, robot.point_frames)
    np.testing.assert_array_equal(arm.point_offsets, robot.point_offsets)
    assert arm.joint_names == robot.joint_names
