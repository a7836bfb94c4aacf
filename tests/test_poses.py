"""Pose references (lynx_qp/poses.py): SLERP against scipy, angular velocities against finite
differences, the orientation forms, and a pose file's faults."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from lynx_qp import lie, poses
from lynx_qp.exceptions import InvalidInputError
from lynx_qp.trajectories import Circle, Line


def _finite_difference_omega(
    reference: poses.Orientation | poses.PoseReference, t: np.ndarray, h: float = 1e-6
) -> np.ndarray:
    """log(R(t + h) R(t - h)^T) / 2h (N, 3): the base-frame angular velocity, second order."""
    ahead, behind = reference.rotations(t + h), reference.rotations(t - h)
    return np.array([lie.orientation_error(a, b) for a, b in zip(ahead, behind, strict=True)]) / (2 * h)


def _keys(seed: int, count: int) -> np.ndarray:
    return Rotation.random(count, random_state=seed).as_matrix()


@pytest.mark.parametrize("seed", range(5))
def test_orientation_waypoints_equal_scipy_slerp(seed: int) -> None:
    keys = _keys(seed, 4)
    times = np.array([0.7, 1.5, 3.0])
    profile = poses.OrientationWaypoints(keys[0], keys[1:], times)
    t = np.linspace(0.0, 3.0, 301)
    expected = Slerp(np.concatenate([[0.0], times]), Rotation.from_matrix(keys))(t).as_matrix()
    np.testing.assert_allclose(profile.rotations(t), expected, atol=1e-12)
    np.testing.assert_allclose(profile.rotations(np.array([5.0]))[0], keys[-1], atol=1e-12)  # held after the last


@pytest.mark.parametrize("interpolation", ["linear", "smooth"])
def test_orientation_waypoints_angular_velocity_is_the_derivative(interpolation: str) -> None:
    keys = _keys(11, 4)
    profile = poses.OrientationWaypoints(keys[0], keys[1:], [1.0, 2.5, 3.0], interpolation)
    t = np.array([0.2, 0.5, 0.93, 1.4, 2.0, 2.77, 2.99])  # inside segments (the rate jumps at a key when linear)
    np.testing.assert_allclose(profile.angular_velocities(t), _finite_difference_omega(profile, t), atol=1e-6)
    assert np.max(np.abs(profile.angular_velocities(t))) > 0.1  # it turns


def test_smooth_timing_rests_at_every_key() -> None:
    keys = _keys(3, 3)
    profile = poses.OrientationWaypoints(keys[0], keys[1:], [1.0, 2.0], "smooth")
    np.testing.assert_allclose(profile.angular_velocities(np.array([0.0, 1.0, 2.0, 4.0])), 0.0, atol=1e-12)


def test_normal_to_circle_keeps_the_axis_on_the_normal_and_turns_with_the_circle() -> None:
    circle = Circle(center=[0.3, 0.0, 0.2], radius=0.04, normal=[0.0, 0.3, 1.0], period=4.0, start=[0.4, 0.0, 0.2])
    normal = circle.normal
    for axis, index in (("z", 2), ("x", 0)):
        profile = poses.NormalToCircle(circle, axis=axis, sign=-1)
        t = np.linspace(0.1, 3.9, 17)
        R = profile.rotations(t)
        np.testing.assert_allclose(R[:, :, index], np.broadcast_to(-normal, (len(t), 3)), atol=1e-12)
        radial = circle.positions(t) - circle.center
        np.testing.assert_allclose(R[:, :, (index + 1) % 3], radial / circle.radius, atol=1e-12)
        np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
        np.testing.assert_allclose(profile.angular_velocities(t), _finite_difference_omega(profile, t), atol=1e-6)


def test_pose_reference_twists_and_poses_agree_with_their_parts() -> None:
    line = Line.to([0.2, 0.0, 0.1], [0.3, 0.1, 0.1], 2.0)
    keys = _keys(5, 2)
    reference = poses.PoseReference(line, poses.OrientationWaypoints(keys[0], keys[1:], [2.0], "smooth"))
    t = np.linspace(0.05, 1.95, 9)
    T = reference.poses(t)
    np.testing.assert_allclose(T[:, :3, 3], line.positions(t))
    np.testing.assert_allclose(T[:, 3], np.broadcast_to([0.0, 0.0, 0.0, 1.0], (len(t), 4)))
    twist = reference.twists(t)
    np.testing.assert_allclose(twist[:, :3], line.velocities(t))
    np.testing.assert_allclose(twist[:, 3:], _finite_difference_omega(reference, t), atol=1e-6)
    held = poses.PoseReference(line, keys[0])  # one rotation: held
    np.testing.assert_allclose(held.rotations(t), np.broadcast_to(keys[0], (len(t), 3, 3)), atol=1e-12)
    np.testing.assert_allclose(held.angular_velocities(t), 0.0)


def test_pose_waypoints_move_position_and_orientation_together() -> None:
    start, end = np.eye(4), np.eye(4)
    end[:3, :3] = Rotation.from_rotvec([0.0, 0.0, 1.2]).as_matrix()
    end[:3, 3] = [0.1, 0.2, 0.3]
    reference = poses.PoseWaypoints(start, end[None], [2.0])
    half = reference.poses(np.array([1.0]))[0]
    np.testing.assert_allclose(half[:3, 3], [0.05, 0.1, 0.15], atol=1e-15)
    np.testing.assert_allclose(half[:3, :3], Rotation.from_rotvec([0.0, 0.0, 0.6]).as_matrix(), atol=1e-12)
    np.testing.assert_allclose(reference.twists(np.array([1.0]))[0], [0.05, 0.1, 0.15, 0.0, 0.0, 0.6], atol=1e-12)


def test_orientation_forms_equal_scipy() -> None:
    rng = np.random.default_rng(2)
    for _ in range(20):
        r = Rotation.random(random_state=rng.integers(1 << 30))
        x, y, z, w = r.as_quat()
        np.testing.assert_allclose(poses.rotation([w, x, y, z], "quaternion"), r.as_matrix(), atol=1e-12)
        roll, pitch, yaw = rng.uniform(-np.pi, np.pi, 3)
        Rz, Ry, Rx = (
            Rotation.from_rotvec(a * e).as_matrix()
            for a, e in ((yaw, np.eye(3)[2]), (pitch, np.eye(3)[1]), (roll, np.eye(3)[0]))
        )
        np.testing.assert_allclose(poses.rotation([roll, pitch, yaw], "rpy"), Rz @ Ry @ Rx, atol=1e-12)
        np.testing.assert_allclose(poses.rotation(r.as_matrix()), r.as_matrix(), atol=1e-12)
        q = poses.quaternion(r.as_matrix())
        assert q[0] >= 0 and np.allclose(poses.rotation(q, "quaternion"), r.as_matrix(), atol=1e-12)


@pytest.mark.parametrize(
    ("value", "form", "message"),
    [
        ([1.0, 0.1, 0.0, 0.0], "quaternion", "unit quaternion"),
        ([1.0, np.nan, 0.0, 0.0], "quaternion", "finite"),
        ([0.0, 0.0], "rpy", "shape (3,)"),
        (np.diag([1.0, 1.0, -1.0]), "matrix", "max |R^T R - I| = 0, det R = -1"),
        (2 * np.eye(3), "matrix", "max |R^T R - I| = 3, det R = 8"),
        ([1.0015, 0.0, 0.0, 0.0], "quaternion", "norm within 0.001 of 1; got norm 1.0015"),
        (np.eye(3), "euler", "one of"),
    ],
)
def test_bad_orientations_are_refused_by_name(value: object, form: str, message: str) -> None:
    with pytest.raises(InvalidInputError, match="tool") as caught:
        poses.rotation(value, form, name="tool")
    assert message in str(caught.value)


def _write(folder: Path, text: str) -> Path:
    path = folder / "poses.csv"
    path.write_text(text)
    return path


def test_pose_file_plays_back_resampled(tmp_path: Path) -> None:
    turn = Rotation.from_rotvec([0.0, 0.0, 0.8])
    x, y, z, w = turn.as_quat()
    path = _write(
        tmp_path,
        "# a recorded path\nt,x,y,z,qw,qx,qy,qz\n"
        f"10.0,0.3,0.0,0.2,1,0,0,0\n11.0,0.3,0.1,0.2,{w},{x},{y},{z}\n13.0,0.3,0.1,0.4,{w},{x},{y},{z}\n",
    )
    reference = poses.PoseFile(path)
    t = np.array([0.0, 0.5, 1.0, 2.0, 3.0, 9.0])  # from the first row's time
    T = reference.poses(t)
    np.testing.assert_allclose(
        T[:, :3, 3],
        [[0.3, 0, 0.2], [0.3, 0.05, 0.2], [0.3, 0.1, 0.2], [0.3, 0.1, 0.3], [0.3, 0.1, 0.4], [0.3, 0.1, 0.4]],
        atol=1e-12,
    )
    np.testing.assert_allclose(T[1, :3, :3], Rotation.from_rotvec([0.0, 0.0, 0.4]).as_matrix(), atol=1e-12)
    np.testing.assert_allclose(
        reference.twists(np.array([0.5, 2.0, 9.0])), [[0, 0.1, 0, 0, 0, 0.8], [0, 0, 0.1, 0, 0, 0], [0] * 6], atol=1e-12
    )


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "t,x,y,z,qw,qx,qy\n0,0,0,0,1,0,0\n",
            "line 1: the header must name the columns t, x, y, z, qw, qx, qy, qz; missing qz",
        ),
        (
            "t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n# a comment\n0.0,0,0,0,1,0,0,0\n",
            "line 4, column t: times must be strictly increasing",
        ),
        ("t,x,y,z,qw,qx,qy,qz\n0,0,nan,0,1,0,0,0\n", "line 2, column y: must be finite"),
        (
            "t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n1,0,0,0,0.9,0,0,0\n",
            "line 3, columns qw..qz must be a unit quaternion",
        ),
        ("t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,zero,0\n", "line 2, column qy: not a number"),
        ("t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0\n", "line 2, column qy: missing"),
        ("t,x,y,z,qw,qx,qy,qz\n", "no rows"),
        ("", "the pose file is empty"),
    ],
)
def test_pose_file_faults_name_the_file_row_and_column(tmp_path: Path, text: str, message: str) -> None:
    path = _write(tmp_path, text)
    with pytest.raises(InvalidInputError) as caught:
        poses.PoseFile(path)
    assert str(path) in str(caught.value) and message in str(caught.value)


def test_a_missing_pose_file_is_named(tmp_path: Path) -> None:
    with pytest.raises(InvalidInputError, match=r"nowhere\.csv: cannot read"):
        poses.PoseFile(tmp_path / "nowhere.csv")


def test_a_pose_file_that_is_not_utf8_text_is_named(tmp_path: Path) -> None:
    path = tmp_path / "poses.csv"
    path.write_bytes(b"t,x,y,z,qw,qx,qy,qz\n0,0,0,0,\xff,0,0,0\n")
    with pytest.raises(InvalidInputError, match="not a text file in UTF-8"):
        poses.PoseFile(path)


def test_a_pose_file_in_any_column_order_with_a_bom_negative_quaternions_and_one_row(tmp_path: Path) -> None:
    """Columns are found by name (extra ones ignored), a byte-order mark is no part of the
    header, q and -q are the same rotation, and one row holds its pose."""
    turn = Rotation.from_rotvec([0.0, -0.5, 0.0])
    x, y, z, w = -turn.as_quat()  # the negated quaternion
    path = tmp_path / "poses.csv"
    path.write_text(f"\ufeffqz,extra,t,qy,qx,qw,z,y,x\n{z},7,2.0,{y},{x},{w},0.3,0.2,0.1\n", encoding="utf-8")
    reference = poses.PoseFile(path)
    T = reference.poses(np.array([0.0, 5.0]))
    np.testing.assert_allclose(T[:, :3, 3], [[0.1, 0.2, 0.3]] * 2, atol=1e-15)
    np.testing.assert_allclose(T[0, :3, :3], turn.as_matrix(), atol=1e-12)
    np.testing.assert_allclose(reference.twists(np.array([0.0, 5.0])), 0.0)


def test_the_rate_at_a_knot_is_the_next_segments_and_zero_outside_the_path() -> None:
    """Sampled at t = k dt a rollout lands on knots: there the rate is the segment that starts
    (right-continuous), 0 from the last knot on and before 0, as the orientation holds there."""
    keys = _keys(21, 3)
    for interpolation in ("linear", "smooth"):
        profile = poses.OrientationWaypoints(keys[0], keys[1:], [1.0, 3.0], interpolation)
        omega = profile.angular_velocities(np.array([-0.5, 1.0, 3.0, 4.0]))
        np.testing.assert_allclose(omega[[0, 2, 3]], 0.0)
        expected = profile.steps[1] / 2.0 if interpolation == "linear" else np.zeros(3)
        np.testing.assert_allclose(omega[1], expected, atol=1e-15)
        np.testing.assert_allclose(profile.rotations(np.array([-0.5]))[0], keys[0], atol=1e-15)
    with pytest.raises(InvalidInputError, match="interpolation must be one of"):
        poses.OrientationWaypoints(keys[0], keys[1:], [1.0, 3.0], "linera")


@pytest.mark.parametrize("axis", ["x", "y", "z"])
@pytest.mark.parametrize("sign", [1, -1])
def test_normal_to_circle_is_a_right_handed_frame_for_every_axis_and_sign(axis: str, sign: int) -> None:
    circle = Circle(center=[0.3, 0.0, 0.2], radius=0.04, normal=[0.2, -0.3, 1.0], period=4.0, start=[0.4, 0.0, 0.2])
    R = poses.NormalToCircle(circle, axis=axis, sign=sign).rotations(np.linspace(0.0, 4.0, 9))
    index = "xyz".index(axis)
    np.testing.assert_allclose(R[:, :, index], np.broadcast_to(sign * circle.normal, (9, 3)), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.einsum("nij,nik->njk", R, R), np.broadcast_to(np.eye(3), (9, 3, 3)), atol=1e-12)


def test_bad_profile_arguments_are_named() -> None:
    circle = Circle(center=[0.3, 0.0, 0.2], radius=0.04, normal=[0.0, 0.0, 1.0], period=4.0, start=[0.4, 0.0, 0.2])
    with pytest.raises(InvalidInputError, match="sign must be"):
        poses.NormalToCircle(circle, sign=True)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match=r"circle must be a trajectories\.Circle"):
        poses.NormalToCircle(Line([0, 0, 0], [1, 0, 0]))  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="path must be a position reference"):
        poses.PoseReference(poses.PoseReference(circle, np.eye(3)), np.eye(3))
    bad = np.eye(4)
    bad[3] = [5.0, 5.0, 5.0, 7.0]
    with pytest.raises(InvalidInputError, match=r"poses\[1\]'s last row"):
        poses.PoseWaypoints(np.eye(4), [np.eye(4), bad], [1.0, 2.0])
    with pytest.raises(InvalidInputError, match="one per pose"):
        poses.PoseWaypoints(np.eye(4), [np.eye(4)], [1.0, 2.0])
    with pytest.raises(InvalidInputError, match="one per rotation"):
        poses.OrientationWaypoints(np.eye(3), [np.eye(3)], [1.0, 2.0])
    with pytest.raises(InvalidInputError, match=r"slerp_many takes R_a \(N, 3, 3\)"):
        lie.slerp_many(np.eye(3)[None], np.zeros((1, 3)), np.zeros(4))


def test_a_profile_or_pose_reference_cannot_be_changed_after_it_is_built() -> None:
    """Its parts derive from each other (the segment turns from the keys): an assignment, or an
    edit of its arrays in place, is refused and the object answers as it was built."""
    keys = _keys(31, 3)
    profile = poses.OrientationWaypoints(keys[0], keys[1:], [1.0, 2.0])
    before = profile.rotations(np.array([0.5, 1.5]))
    circle = Circle(center=[0.3, 0.0, 0.2], radius=0.04, normal=[0.0, 0.0, 1.0], period=4.0, start=[0.4, 0.0, 0.2])
    built = [
        (profile, "keys", keys),
        (poses.FixedOrientation(keys[0]), "R", keys[1]),
        (poses.NormalToCircle(circle), "axis", 0),
        (poses.PoseReference(circle, profile), "orientation", poses.FixedOrientation(keys[0])),
    ]
    for thing, name, value in built:
        with pytest.raises(InvalidInputError, match=rf"{type(thing).__name__}\.{name} cannot be assigned"):
            setattr(thing, name, value)
    with pytest.raises(ValueError, match="read-only"):
        profile.keys[1] = keys[0]
    np.testing.assert_array_equal(profile.rotations(np.array([0.5, 1.5])), before)


def test_turning_with_azimuth_turns_the_inner_profile_about_the_base_axis_with_the_path() -> None:
    circle = Circle(
        center=[0.15, 0.02, 0.06], radius=0.04, normal=[0.0, 0.0, 1.0], period=6.0, start=[0.19, 0.02, 0.06]
    )
    inner = poses.OrientationWaypoints(_keys(5, 1)[0], _keys(6, 2), [2.0, 5.0], "smooth")
    profile = poses.TurningWithAzimuth(inner, circle)
    t = np.linspace(0.05, 5.95, 23)
    p, p0 = circle.positions(t), circle.positions(np.zeros(1))[0]
    turn = Rotation.from_rotvec(
        np.outer(np.arctan2(p[:, 1], p[:, 0]) - np.arctan2(p0[1], p0[0]), [0.0, 0.0, 1.0])
    ).as_matrix()  # Rz(theta - theta0), theta the azimuth of the path's position
    np.testing.assert_allclose(profile.rotations(t), turn @ inner.rotations(t), rtol=0, atol=1e-12)
    np.testing.assert_allclose(profile.rotations(np.zeros(1))[0], inner.rotations(np.zeros(1))[0], atol=1e-15)
    np.testing.assert_allclose(profile.angular_velocities(t), _finite_difference_omega(profile, t), atol=1e-6)
    assert np.ptp(np.arctan2(p[:, 1], p[:, 0])) > 0.3  # the path really turns about the base


def test_turning_with_azimuth_refuses_a_path_on_the_base_axis_and_what_is_not_a_profile() -> None:
    through = Line.to([0.1, 0.0, 0.2], [-0.1, 0.0, 0.2], 2.0)  # crosses the base z axis at t = 1 s
    profile = poses.TurningWithAzimuth(poses.FixedOrientation(np.eye(3)), through)
    with pytest.raises(InvalidInputError, match=r"passes 0 m from the base z axis at t = 1 s"):
        profile.rotations(np.array([0.0, 1.0]))
    with pytest.raises(InvalidInputError, match="inner must be an Orientation; got ndarray"):
        poses.TurningWithAzimuth(np.eye(3), through)  # type: ignore[arg-type]
