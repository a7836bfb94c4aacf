"""The DH core: Jacobians against finite differences and MuJoCo, batching, generic arms."""

from __future__ import annotations

import numpy as np

import lynx_qp as lq
from lynx_qp.mujoco_model import END_EFFECTOR_SITE, build_model, mjcf, point_site, site_jacobian


def _angular_velocity_columns(R_plus: np.ndarray, R_minus: np.ndarray, R: np.ndarray, h: float) -> np.ndarray:
    """omega from dR/dq R^T = skew(omega), by central differences; (..., 3)."""
    W = (R_plus - R_minus) / (2 * h) @ np.swapaxes(R, -1, -2)
    return np.stack([W[..., 2, 1], W[..., 0, 2], W[..., 1, 0]], axis=-1)


def _finite_difference_jacobians(arm: lq.SerialArm, Q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central-difference Jacobians (N, P, 6, n) of every joint point, from positions and frames."""
    N, n = Q.shape
    J = np.zeros((N, arm.n_points, 6, n))
    frames = arm.frames(Q)[:, arm.point_frames, :3, :3]  # (N, P, 3, 3) orientation of each point
    for i in range(n):
        step = np.zeros(n)
        step[i] = h
        dp = (arm.joint_positions(Q + step) - arm.joint_positions(Q - step)) / (2 * h)
        R_plus = arm.frames(Q + step)[:, arm.point_frames, :3, :3]
        R_minus = arm.frames(Q - step)[:, arm.point_frames, :3, :3]
        J[:, :, :3, i] = dp
        J[:, :, 3:, i] = _angular_velocity_columns(R_plus, R_minus, frames, h)
    return J


def test_jacobian_of_every_point_matches_finite_differences(robot: lq.LynxArm, rng: np.random.Generator) -> None:
    Q = robot.random_configurations(120, rng)
    expected = _finite_difference_jacobians(robot, Q)
    for k in range(robot.n_points):
        np.testing.assert_allclose(robot.jacobian(Q, joint=k), expected[:, k], atol=1e-6)
        for q, J_fd in zip(Q[:20], expected[:20, k], strict=True):
            np.testing.assert_allclose(robot.jacobian(q, joint=k), J_fd, atol=1e-6)


def test_columns_of_joints_that_do_not_move_a_point_are_zero(robot: lq.LynxArm, rng: np.random.Generator) -> None:
    Q = robot.random_configurations(10, rng)
    for k in range(robot.n_points):
        J = robot.jacobian(Q, joint=k)
        assert np.all(J[:, :, k:] == 0.0), k  # point k is fixed in frame k: joints k.. don't move it
        if k >= 1:
            assert np.all(np.abs(J[:, 3:, k - 1]).sum(axis=1) > 0.5)


def test_end_effector_is_default_point(robot: lq.LynxArm, rng: np.random.Generator) -> None:
    q = robot.random_configurations(1, rng)[0]
    np.testing.assert_array_equal(robot.jacobian(q), robot.jacobian(q, joint=5))


def test_jacobian_matches_mujoco_site_jacobian(robot: lq.LynxArm, rng: np.random.Generator) -> None:
    import mujoco

    model = build_model(robot)
    data = mujoco.MjData(model)
    assert model.nv == robot.n
    for q in robot.random_configurations(60, rng):
        for k in range(robot.n_points):
            np.testing.assert_allclose(
                robot.jacobian(q, joint=k), site_jacobian(model, data, q, point_site(k)), atol=1e-12
            )
        np.testing.assert_allclose(robot.jacobian(q), site_jacobian(model, data, q, END_EFFECTOR_SITE), atol=1e-12)
        site = model.site(END_EFFECTOR_SITE).id
        T = robot.fk(q)
        np.testing.assert_allclose(data.site_xpos[site], T[:3, 3], atol=1e-12)
        np.testing.assert_allclose(data.site_xmat[site].reshape(3, 3), T[:3, :3], atol=1e-12)


def test_mujoco_model_carries_joint_ranges(robot: lq.LynxArm) -> None:
    model = build_model(robot)
    np.testing.assert_allclose(model.jnt_range, np.column_stack([robot.q_min, robot.q_max]))
    assert 'name="end_effector"' in mjcf(robot)


def test_batched_equals_single(robot: lq.LynxArm, generic_lynx: lq.SerialArm, rng: np.random.Generator) -> None:
    Q = robot.random_configurations(7, rng)
    for arm in (robot, generic_lynx):
        T, J, P = arm.fk(Q), arm.jacobian(Q, joint=3), arm.joint_positions(Q)
        assert T.shape == (7, 4, 4) and J.shape == (7, 6, 5) and P.shape == (7, 6, 3)
        for i, q in enumerate(Q):
            np.testing.assert_allclose(T[i], arm.fk(q), atol=1e-15)
            np.testing.assert_allclose(J[i], arm.jacobian(q, joint=3), atol=1e-15)
            np.testing.assert_allclose(P[i], arm.joint_positions(q), atol=1e-15)


def test_frames_compose_dh_transforms(rng: np.random.Generator) -> None:
    from lynx_qp.kinematics import dh_transform

    dh = rng.uniform(-1, 1, size=(4, 4))
    arm = lq.SerialArm(dh, -np.ones(4), np.ones(4))
    q = rng.uniform(-1, 1, size=4)
    T = np.eye(4)
    frames = arm.frames(q)
    np.testing.assert_allclose(frames[0], np.eye(4))
    for i, (a, alpha, d, offset) in enumerate(dh):
        T = T @ dh_transform(a, alpha, d, q[i] + offset)
        np.testing.assert_allclose(frames[i + 1], T, atol=1e-14)
    np.testing.assert_allclose(arm.fk(q), T, atol=1e-14)


def test_generic_arm_finite_differences_and_mujoco(rng: np.random.Generator) -> None:
    import mujoco

    dh = np.column_stack(
        [rng.uniform(0, 0.3, 6), rng.uniform(-np.pi, np.pi, 6), rng.uniform(0, 0.2, 6), rng.uniform(-1, 1, 6)]
    )
    arm = lq.SerialArm(dh, -2 * np.ones(6), 2 * np.ones(6), name="random6")
    Q = arm.random_configurations(100, rng)
    expected = _finite_difference_jacobians(arm, Q)
    for k in range(arm.n_points):
        np.testing.assert_allclose(arm.jacobian(Q, joint=k), expected[:, k], atol=1e-6)
    model = build_model(arm)
    data = mujoco.MjData(model)
    for q in Q[:50]:
        np.testing.assert_allclose(arm.jacobian(q), site_jacobian(model, data, q, END_EFFECTOR_SITE), atol=1e-12)


def test_within_limits(robot: lq.LynxArm) -> None:
    assert robot.within_limits(np.zeros(5)) is True
    assert robot.within_limits([1.5, 0, 0, 0, 0]) is False
    np.testing.assert_array_equal(robot.within_limits(np.array([[0, 0, 0, 0, 0], [0, 0, 0, 0, 1.6]])), [True, False])


def test_frames_of_a_skew_chain_are_the_product_of_its_placements_and_joint_motions() -> None:
    """Frame k+1 = frame k @ (rotation by q_k about, or translation by q_k along, axis k in frame
    k's own axes) @ placement k+1: a chain of random placements and axes, revolute and prismatic
    joints mixed (one axis along z, which the kernel takes by a shorter route)."""
    from scipy.spatial.transform import Rotation

    from lynx_qp.kinematics import Chain

    rng = np.random.default_rng(7)
    n = 6
    placements = np.tile(np.eye(4), (n + 1, 1, 1))
    placements[:, :3, :3] = Rotation.random(n + 1, random_state=3).as_matrix()
    placements[:, :3, 3] = rng.uniform(-0.3, 0.3, (n + 1, 3))
    axes = rng.normal(size=(n, 3))
    axes[2] = [0.0, 0.0, 1.0]
    prismatic = np.array([True, False, False, True, False, True])
    arm = lq.SerialArm.from_chain(Chain.make(placements, axes, prismatic), -np.full(n, 2.0), np.full(n, 2.0))
    unit = axes / np.linalg.norm(axes, axis=1, keepdims=True)
    for q in rng.uniform(-2.0, 2.0, (5, n)):
        expected = [placements[0]]
        for k in range(n):
            motion = np.eye(4)
            if prismatic[k]:
                motion[:3, 3] = q[k] * unit[k]
            else:
                motion[:3, :3] = Rotation.from_rotvec(q[k] * unit[k]).as_matrix()
            expected.append(expected[-1] @ motion @ placements[k + 1])
        np.testing.assert_allclose(arm.frames(q), np.array(expected), rtol=0, atol=1e-12)


def test_a_chain_refuses_mismatched_sizes_non_finite_values_and_zero_axes_word_for_word() -> None:
    import pytest

    from lynx_qp.kinematics import Chain

    P = np.tile(np.eye(4), (3, 1, 1))
    z = [[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]]
    sizes = "a chain of n >= 1 joints needs placements (n + 1, 4, 4), axes (n, 3), flags (n,); got "
    cases = [
        ((P[:2], z, [False, False]), sizes + "(2, 4, 4), (2, 3), (2,)"),
        ((P, z, [False]), sizes + "(3, 4, 4), (2, 3), (1,)"),
        ((P, z[:1], [False]), sizes + "(3, 4, 4), (1, 3), (1,)"),
        ((P[:1], np.zeros((0, 3)), []), sizes + "(1, 4, 4), (0, 3), (0,)"),
        ((P * np.nan, z, [False, False]), "a chain's placements and axes must be finite"),
        ((P, [[0.0, 0.0, np.inf], [0.0, 0.0, 1.0]], [False, False]), "a chain's placements and axes must be finite"),
        (
            (P, [[0.0, 0.0, 1.0], [0.0, 1e-13, 0.0]], [False, False]),
            "joint axes must be non-zero; axis 1 is [0.0, 1e-13, 0.0]",
        ),
    ]
    for arguments, message in cases:
        with pytest.raises(lq.InvalidInputError) as caught:
            Chain.make(*arguments)
        assert str(caught.value) == message
    chain = Chain.make(P.tolist(), [[0, 0, 2], [3, 0, 0]], [0, 1])  # lists and integers taken as floats and flags
    np.testing.assert_array_equal(chain.axes, [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    assert chain.prismatic.tolist() == [False, True] and chain.placements.dtype == np.float64
