"""Tests written to kill mutmut's surviving mutants in lynx_qp.kinematics and lynx_qp.velocity.

Each test pins one exact, observable behaviour (a shape, an error message naming the right
argument, a value of the DLS formula) that a mutant of those modules changes.
See benchmarks/results/mutation.md.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp import kinematics
from lynx_qp.exceptions import InvalidInputError

Q = np.array([0.3, -0.4, 0.7, 0.2, -0.5])
NAN3 = [np.nan, np.nan, np.nan]


def _planar_arm() -> lq.SerialArm:
    """Two 1000 m links in a plane: at q2 = 0 the position Jacobian has singular values
    [2236, ~1.6e-13]: the second is rounding, far below the cutoff n eps sigma_1."""
    dh = np.array([[1000.0, 0.0, 0.0, 0.0], [1000.0, 0.0, 0.0, 0.0]])
    return lq.SerialArm(dh, [-3.0, -3.0], [3.0, 3.0], [1.0, 1.0])


# -- kinematics --------------------------------------------------------------------------------


def test_frames_are_n_plus_one_frames_ending_at_the_end_effector(robot: lq.LynxArm) -> None:
    q = np.stack([Q, -Q, 0.5 * Q])
    F = robot.frames(q)
    assert F.shape == (3, 6, 4, 4)
    for k in range(3):
        np.testing.assert_allclose(F[k, -1], robot.fk(q[k]), rtol=0, atol=1e-15)
        np.testing.assert_array_equal(F[k, :, 3], np.tile([0.0, 0.0, 0.0, 1.0], (6, 1)))


# -- velocity: boundary messages name the right argument ---------------------------------------


@pytest.mark.parametrize("function", ["fk", "ik", "dls"])
def test_velocity_functions_refuse_a_batch_of_q(robot: lq.LynxArm, function: str) -> None:
    calls = {
        "fk": lambda q: lq.fk_velocity(robot, q, np.zeros(5)),
        "ik": lambda q: lq.ik_velocity(robot, q, [0.1, 0, 0], NAN3),
        "dls": lambda q: lq.dls_velocity(robot, q, [0.1, 0, 0], NAN3),
    }
    with pytest.raises(InvalidInputError, match=r"^q must have shape \(5,\) or \(6,\); got shape \(2, 5\)$"):
        calls[function](np.zeros((2, 5)))
    with pytest.raises(InvalidInputError, match=r"^q must be an array of numbers"):
        calls[function](["a"] * 5)


def test_fk_velocity_names_dq_in_its_errors(robot: lq.LynxArm) -> None:
    with pytest.raises(InvalidInputError, match=r"^dq must be an array of numbers; got 'ab'$"):
        lq.fk_velocity(robot, Q, "ab")
    with pytest.raises(InvalidInputError, match=r"^dq must be finite; entry 2 is nan"):
        lq.fk_velocity(robot, Q, [0.0, 0.0, np.nan, 0.0, 0.0])


# -- velocity: the DLS formula -----------------------------------------------------------------


def _dls_reference(J: np.ndarray, xi: np.ndarray, damping: float) -> np.ndarray:
    return J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(J.shape[0]), xi)


def test_dls_default_damping_is_0_05(robot: lq.LynxArm) -> None:
    v = np.array([0.05, -0.02, 0.03])
    expected = _dls_reference(robot.jacobian(Q)[:3], v, 0.05)
    np.testing.assert_allclose(lq.dls_velocity(robot, Q, v, NAN3), expected, rtol=1e-10, atol=1e-13)


@pytest.mark.parametrize("damping", [0.1, 0.4])
def test_dls_matches_the_damped_normal_equations(robot: lq.LynxArm, damping: float) -> None:
    v, omega = np.array([0.05, -0.02, 0.03]), np.array([0.1, 0.2, -0.3])
    J = robot.jacobian(Q)
    expected = _dls_reference(J, np.concatenate([v, omega]), damping)
    np.testing.assert_allclose(lq.dls_velocity(robot, Q, v, omega, damping=damping), expected, rtol=1e-10, atol=1e-13)


def test_dls_uses_the_jacobian_of_the_requested_joint(robot: lq.LynxArm) -> None:
    v = np.array([0.05, -0.02, 0.03])
    expected = _dls_reference(robot.jacobian(Q, 3)[:3], v, 0.1)
    got = lq.dls_velocity(robot, Q, v, NAN3, damping=0.1, joint=3)
    np.testing.assert_allclose(got, expected, rtol=1e-10, atol=1e-13)
    assert got[3] == 0.0 and got[4] == 0.0  # joints 3, 4 do not move point 3


def test_dls_drops_rounding_level_singular_values() -> None:
    arm = _planar_arm()
    q = np.array([0.3, 0.0])
    J = arm.jacobian(q)[:3]
    xi = np.array([1.0, 1.0, 0.0])
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    assert s[1] < 1e-12 < s[0]  # the second one is rounding
    expected = Vt[0] * (U[:, 0] @ xi) / s[0]  # only sigma_1 kept (damping 0: pinv)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # e.g. np.finfo(None) warns
        got = lq.dls_velocity(arm, q, xi, NAN3, damping=0.0)
    np.testing.assert_allclose(got, expected, rtol=1e-9)
    assert np.abs(got).max() < 1e-3


def test_dls_of_a_point_no_joint_moves_is_zero_even_undamped(robot: lq.LynxArm) -> None:
    # Point 0 (the base) has a zero Jacobian: sigma = cutoff = 0 must give gain 0, not 0/0.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = lq.dls_velocity(robot, Q, [0.1, 0.0, 0.0], NAN3, damping=0.0, joint=0)
    assert got.tolist() == [0.0] * 5


def test_frame_pose_jacobian_moves_the_point_by_a_general_offset(robot: lq.LynxArm) -> None:
    offset = np.array([0.01, -0.02, 0.03])
    F = robot.frames(Q)
    for frame in (3, 5):
        T, J = kinematics.frame_pose_jacobian(robot.chain.table, Q, frame, offset)
        p = F[frame, :3, :3] @ offset + F[frame, :3, 3]
        np.testing.assert_allclose(T[:3, 3], p, rtol=0, atol=1e-15)
        np.testing.assert_allclose(T[:3, :3], F[frame, :3, :3], rtol=0, atol=1e-15)
        expected = np.zeros((6, 5))
        for i in range(frame):  # revolute about z of frame i
            z = F[i, :3, 2]
            expected[:3, i] = np.cross(z, p - F[i, :3, 3])
            expected[3:, i] = z
        np.testing.assert_allclose(J, expected, rtol=0, atol=1e-15)
