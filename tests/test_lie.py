"""lie.py: SO(3) log and exp, the pose error and interpolation against scipy's Rotation and Slerp."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from lynx_qp import lie


def _rotations(count: int, seed: int) -> list[Rotation]:
    rng = np.random.default_rng(seed)
    rotations = list(Rotation.random(count, random_state=seed))
    for angle in (0.0, 1e-9, 1e-5, np.pi - 1e-6, np.pi - 1e-12, np.pi):  # the branches' edges
        axis = rng.normal(size=3)
        rotations.append(Rotation.from_rotvec(angle * axis / np.linalg.norm(axis)))
    return rotations


def test_log_equals_scipy_rotation_vector() -> None:
    for rotation in _rotations(500, 1):
        expected = rotation.as_rotvec()
        got = lie.so3_log(rotation.as_matrix())
        if np.linalg.norm(expected) > np.pi - 1e-6:  # at a half turn r and -r are the same rotation
            got = got if got @ expected >= 0 else -got
        np.testing.assert_allclose(got, expected, atol=1e-9)


def test_exp_equals_scipy_and_inverts_log() -> None:
    for rotation in _rotations(500, 2):
        r = rotation.as_rotvec()
        np.testing.assert_allclose(lie.so3_exp(r), rotation.as_matrix(), atol=1e-12)
        np.testing.assert_allclose(lie.so3_exp(lie.so3_log(rotation.as_matrix())), rotation.as_matrix(), atol=1e-12)


def test_pose_error_is_the_motion_from_one_pose_to_the_other() -> None:
    rng = np.random.default_rng(3)
    for _ in range(100):
        a, b = np.eye(4), np.eye(4)
        a[:3, :3], b[:3, :3] = Rotation.random(2, random_state=rng.integers(1 << 30)).as_matrix()
        a[:3, 3], b[:3, 3] = rng.normal(size=(2, 3))
        error = lie.pose_error(a, b, 2.0)
        np.testing.assert_allclose(error[:3], 2.0 * (b[:3, 3] - a[:3, 3]), atol=1e-15)
        np.testing.assert_allclose(lie.so3_exp(error[3:] / 2.0) @ a[:3, :3], b[:3, :3], atol=1e-12)


@pytest.mark.parametrize("s", [0.0, 0.1, 0.5, 0.77, 1.0])
def test_slerp_equals_scipy_slerp(s: float) -> None:
    for seed in range(50):
        pair = Rotation.random(2, random_state=seed)
        expected = Slerp([0.0, 1.0], pair)([s]).as_matrix()[0]
        np.testing.assert_allclose(lie.slerp(pair[0].as_matrix(), pair[1].as_matrix(), s), expected, atol=1e-12)


def test_interpolate_and_inverse() -> None:
    a, b = np.eye(4), np.eye(4)
    b[:3, :3] = Rotation.from_rotvec([0.0, 0.0, 1.0]).as_matrix()
    b[:3, 3] = [1.0, 2.0, 3.0]
    half = lie.interpolate(a, b, 0.5)
    np.testing.assert_allclose(half[:3, 3], [0.5, 1.0, 1.5])
    np.testing.assert_allclose(half[:3, :3], Rotation.from_rotvec([0.0, 0.0, 0.5]).as_matrix(), atol=1e-15)
    np.testing.assert_allclose(lie.compose(b, lie.inverse(b)), np.eye(4), atol=1e-15)


def test_quaternions_equal_scipy_on_every_branch() -> None:
    """lie.quaternions (Shepperd's four branches: the trace or one diagonal entry largest) against
    scipy, w >= 0, on random rotations and on half turns about x, y, z (w = 0) and near them."""
    rotations = [Rotation.random(200, random_state=7)]
    for axis in np.eye(3):
        for angle in (np.pi, np.pi - 1e-9, 3.0, 1e-12):
            rotations.append(Rotation.from_rotvec([angle * axis]))
    R = np.concatenate([r.as_matrix() for r in rotations])
    expected = Rotation.from_matrix(R).as_quat(canonical=True, scalar_first=True)
    got = lie.quaternions(R)
    same = np.minimum(np.abs(got - expected).max(axis=1), np.abs(got + expected).max(axis=1))  # w = 0: either sign
    assert same.max() < 1e-12
    assert (got[:, 0] >= 0).all()
    np.testing.assert_allclose(Rotation.from_quat(got, scalar_first=True).as_matrix(), R, atol=1e-12)


def test_rotation_steps_are_the_turns_between_neighbours() -> None:
    R = Rotation.random(6, random_state=8).as_matrix()
    steps = lie.rotation_steps(R)
    assert steps.shape == (5, 3)
    for k in range(5):
        np.testing.assert_allclose(lie.so3_exp(steps[k]) @ R[k], R[k + 1], atol=1e-12)
    assert lie.rotation_steps(R[:1]).shape == (0, 3)
