"""Pose references: an orientation along every path, and pose files.

A `PoseReference` pairs a position reference (trajectories.py: Line, Circle, Waypoints, Hold)
with an orientation profile: `FixedOrientation`, `OrientationWaypoints` (SLERP between key
orientations under the waypoints' timing law) or `NormalToCircle` (a tool axis kept along a
circle's normal, turning with the circle). `PoseWaypoints` and `PoseFile` (a CSV of t, x, y,
z, qw, qx, qy, qz) give both at once. Each gives, on an array of times t (N,) [s], the
rotations (N, 3, 3), poses (N, 4, 4) and the feed-forward twist (N, 6) [m/s, rad/s] in the
base frame, its angular part the interpolation's own angular velocity.

Orientations come in one of three named forms (`rotation`): a rotation matrix (3, 3), a unit
quaternion (w, x, y, z), or roll-pitch-yaw (3,) [rad] about the base's fixed x, y, z axes,
R = Rz(yaw) Ry(pitch) Rx(roll) (scipy's Rotation converts them).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._checks import as_float_array, check_finite
from .exceptions import InvalidInputError
from .lie import orientation_error, quaternions, slerp_many
from .trajectories import Circle, Reference, Waypoints, timing

FloatArray = NDArray[np.float64]

FORMS = ("matrix", "quaternion", "rpy")
"""The named forms of an orientation."""
UNIT_TOLERANCE = 1e-6
"""How far a quaternion's norm from 1, or R^T R from I, may be before it is refused (a file's
printed digits are within it); what is accepted is made exactly unit."""
POSE_FILE_COLUMNS = ("t", "x", "y", "z", "qw", "qx", "qy", "qz")
"""The columns of a pose file: time [s], position [m], unit quaternion (w first)."""


def _scipy_rotation() -> Any:
    from scipy.spatial.transform import Rotation  # imported when first needed (~0.5 s)

    return Rotation


def rotation(value: ArrayLike, form: str = "matrix", name: str = "orientation") -> FloatArray:
    """The rotation matrix (3, 3) of `value` in `form`: "matrix" (3, 3), "quaternion" (w, x, y,
    z) of norm 1, or "rpy" (roll, pitch, yaw) [rad]; InvalidInputError naming `name` otherwise."""
    if form not in FORMS:
        raise InvalidInputError(f"{name}: the form must be one of {list(FORMS)}; got {form!r}")
    array = as_float_array(name, value)
    shape = {"matrix": (3, 3), "quaternion": (4,), "rpy": (3,)}[form]
    if array.shape != shape:
        raise InvalidInputError(f"{name} as {form} must have shape {shape}; got shape {array.shape}")
    check_finite(name, array)
    Rotation = _scipy_rotation()
    if form == "quaternion":
        norm = float(np.linalg.norm(array))
        if abs(norm - 1.0) > UNIT_TOLERANCE:
            raise InvalidInputError(f"{name} must be a unit quaternion (w, x, y, z); got norm {norm:.9g}: {array}")
        return np.asarray(Rotation.from_quat(array, scalar_first=True).as_matrix())
    if form == "rpy":
        return np.asarray(Rotation.from_euler("xyz", array).as_matrix())  # lower case: the fixed axes
    defect = float(np.max(np.abs(array.T @ array - np.eye(3))))
    determinant = float(np.linalg.det(array))
    if defect > UNIT_TOLERANCE or determinant < 0:
        raise InvalidInputError(
            f"{name} must be a rotation matrix (R^T R = I, det R = +1); got max |R^T R - I| = {defect:.3g}, "
            f"det R = {determinant:.6g}"
        )
    return np.asarray(Rotation.from_matrix(array).as_matrix())  # the nearest rotation


def quaternion(R: ArrayLike) -> FloatArray:
    """The unit quaternion (w, x, y, z), w >= 0, (4,) of a rotation matrix R (3, 3) (lie.quaternions)."""
    return np.asarray(quaternions(np.asarray(R, dtype=np.float64).reshape(1, 3, 3))[0])


class Orientation:
    """How the tool's orientation goes over time, in the base frame."""

    def rotations(self, t: FloatArray) -> FloatArray:
        """Rotation matrices (N, 3, 3) at times t (N,) [s]."""
        raise NotImplementedError

    def angular_velocities(self, t: FloatArray) -> FloatArray:
        """Angular velocities (N, 3) [rad/s] in the base frame at t (the derivative of `rotations`)."""
        raise NotImplementedError


class FixedOrientation(Orientation):
    """One orientation R (3, 3) at every time."""

    def __init__(self, R: ArrayLike) -> None:
        self.R = rotation(R, "matrix", "orientation")

    def rotations(self, t: FloatArray) -> FloatArray:
        return np.broadcast_to(self.R, (len(t), 3, 3)).copy()

    def angular_velocities(self, t: FloatArray) -> FloatArray:
        return np.zeros((len(t), 3))


class OrientationWaypoints(Orientation):
    """Through rotations (k, 3, 3) at `times` (k,) [s] (strictly increasing, > 0) from `start`
    (3, 3) at t = 0, by SLERP along the shortest arc of each segment under the timing law
    `interpolation` ("linear": a constant angular velocity per segment; "smooth": minimum jerk,
    at rest at every key orientation), as trajectories.Waypoints moves positions; it holds the
    last orientation after the last time."""

    def __init__(self, start: ArrayLike, rotations: ArrayLike, times: ArrayLike, interpolation: str = "linear") -> None:
        keys = as_float_array("rotations", rotations)
        if keys.ndim != 3 or keys.shape[1:] != (3, 3) or len(keys) < 1:
            raise InvalidInputError(f"rotations must have shape (k, 3, 3) with k >= 1; got shape {keys.shape}")
        chain = [rotation(start, "matrix", "start")]
        chain += [rotation(key, "matrix", f"rotations[{i}]") for i, key in enumerate(keys)]
        self.keys = np.array(chain)
        self.times, self.interpolation = _knots(times, len(keys), interpolation)
        # each segment's turn as a base-frame rotation vector: R(s) = exp(s step) R_a
        self.steps = np.array([orientation_error(b, a) for a, b in zip(self.keys[:-1], self.keys[1:], strict=True)])

    def rotations(self, t: FloatArray) -> FloatArray:
        index, s, _ = timing(self.times, t, self.interpolation)
        return slerp_many(self.keys[index], self.steps[index], s)

    def angular_velocities(self, t: FloatArray) -> FloatArray:
        index, _, rate = timing(self.times, t, self.interpolation)
        return rate[:, None] * self.steps[index]


class NormalToCircle(Orientation):
    """The tool's `axis` ("x", "y" or "z" of the end-effector frame) kept along the circle's
    normal (`sign` +1) or against it (-1), and a second tool axis along the radius, from the
    center toward the moving point: the tool turns with the circle, at 2 pi / period rad/s about
    its normal."""

    def __init__(self, circle: Circle, axis: str = "z", sign: float = 1.0) -> None:
        if axis not in ("x", "y", "z"):
            raise InvalidInputError(f"axis must be 'x', 'y' or 'z' (the tool axis along the normal); got {axis!r}")
        if sign not in (1, -1):
            raise InvalidInputError(f"sign must be +1 (along the normal) or -1 (against it); got {sign!r}")
        self.circle, self.axis, self.sign = circle, "xyz".index(axis), float(sign)

    def rotations(self, t: FloatArray) -> FloatArray:
        c = self.circle
        theta = (2 * math.pi / c.period) * np.asarray(t, dtype=np.float64)
        radial = np.cos(theta)[:, None] * c.u + np.sin(theta)[:, None] * c.w
        normal = np.broadcast_to(self.sign * c.normal, radial.shape)
        # a right-handed frame: the normal axis, then the radial one cyclically next to it
        R = np.empty((len(theta), 3, 3))
        a, b, d = self.axis, (self.axis + 1) % 3, (self.axis + 2) % 3
        R[:, :, a] = normal
        R[:, :, b] = radial
        R[:, :, d] = np.cross(normal, radial)
        return R

    def angular_velocities(self, t: FloatArray) -> FloatArray:
        rate = 2 * math.pi / self.circle.period
        return np.broadcast_to(rate * self.circle.normal, (len(t), 3)).copy()


class PoseReference(Reference):
    """A position reference `path` with an `orientation` (an Orientation, or one rotation
    matrix (3, 3) held throughout): poses (N, 4, 4) and twists (N, 6) [m/s, rad/s] at t (N,)."""

    def __init__(self, path: Reference, orientation: Orientation | ArrayLike) -> None:
        if isinstance(path, PoseReference) or not isinstance(path, Reference):
            raise InvalidInputError(f"path must be a position reference (Line, Circle, Waypoints, Hold); got {path!r}")
        self.path = path
        self.orientation = orientation if isinstance(orientation, Orientation) else FixedOrientation(orientation)

    def positions(self, t: FloatArray) -> FloatArray:
        return self.path.positions(t)

    def velocities(self, t: FloatArray) -> FloatArray:
        return self.path.velocities(t)

    def rotations(self, t: FloatArray) -> FloatArray:
        """Rotation matrices (N, 3, 3) at times t (N,) [s]."""
        return self.orientation.rotations(t)

    def angular_velocities(self, t: FloatArray) -> FloatArray:
        """Angular velocities (N, 3) [rad/s], base frame."""
        return self.orientation.angular_velocities(t)

    def poses(self, t: FloatArray) -> FloatArray:
        """Poses (N, 4, 4) at times t (N,) [s]."""
        out = np.zeros((len(t), 4, 4))
        out[:, :3, :3] = self.rotations(t)
        out[:, :3, 3] = self.positions(t)
        out[:, 3, 3] = 1.0
        return out

    def twists(self, t: FloatArray) -> FloatArray:
        """Twists (N, 6): linear [m/s] then angular [rad/s] velocity, base frame."""
        return np.hstack([self.velocities(t), self.angular_velocities(t)])


def _knots(times: ArrayLike, count: int, interpolation: str) -> tuple[FloatArray, str]:
    """([0, times...] (count + 1,), interpolation) checked as Waypoints checks them."""
    check = Waypoints(np.zeros(3), np.zeros((count, 3)), times, interpolation)  # its checks, its messages
    return check.times, check.interpolation


class PoseWaypoints(PoseReference):
    """Through poses (k, 4, 4) at `times` (k,) [s] from `start` (4, 4) at t = 0: positions as
    trajectories.Waypoints, orientations as OrientationWaypoints, both under `interpolation`."""

    def __init__(self, start: ArrayLike, poses: ArrayLike, times: ArrayLike, interpolation: str = "linear") -> None:
        first = as_float_array("start", start)
        keys = as_float_array("poses", poses)
        if first.shape != (4, 4):
            raise InvalidInputError(f"start must be a pose of shape (4, 4); got shape {first.shape}")
        if keys.ndim != 3 or keys.shape[1:] != (4, 4) or len(keys) < 1:
            raise InvalidInputError(f"poses must have shape (k, 4, 4) with k >= 1; got shape {keys.shape}")
        super().__init__(
            Waypoints(first[:3, 3], keys[:, :3, 3], times, interpolation),
            OrientationWaypoints(first[:3, :3], keys[:, :3, :3], times, interpolation),
        )


class PoseFile(PoseReference):
    """Playback of a pose file: a CSV with a header of the columns t, x, y, z, qw, qx, qy, qz (in
    any order; others are ignored), one time-stamped pose a row, times strictly increasing [s],
    positions [m], unit quaternions (w, x, y, z). Time 0 is the first row's; between rows the
    pose moves linearly (positions) and by SLERP (rotations), so any dt resamples it; it holds
    the last pose after the last row. Every fault names the file, the row and the column."""

    def __init__(self, path: str | Path) -> None:
        self.file = Path(path)
        times, positions, rotations = _read_pose_file(self.file)
        self.t0 = float(times[0])
        if len(times) == 1:
            times, positions, rotations = (
                np.array([times[0], times[0] + 1.0]),
                np.repeat(positions, 2, 0),
                np.repeat(rotations, 2, 0),
            )
        knots = times[1:] - self.t0
        super().__init__(
            Waypoints(positions[0], positions[1:], knots),
            OrientationWaypoints(rotations[0], rotations[1:], knots),
        )


def _read_pose_file(file: Path) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(times (k,), positions (k, 3), rotations (k, 3, 3)) of a pose file, checked."""
    try:
        text = file.read_text()
    except OSError as error:
        raise InvalidInputError(f"{file}: cannot read the pose file ({error.strerror or error})") from None
    reader = csv.reader(line for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#"))
    header = [name.strip() for name in next(reader, [])]
    missing = [name for name in POSE_FILE_COLUMNS if name not in header]
    if missing:
        raise InvalidInputError(
            f"{file}: the header must name the columns {', '.join(POSE_FILE_COLUMNS)}; missing {', '.join(missing)} "
            f"(header: {', '.join(header) or 'none'})"
        )
    where = [header.index(name) for name in POSE_FILE_COLUMNS]
    rows: list[list[float]] = []
    for number, row in enumerate(reader, start=2):  # line 1 is the header (comments and blank lines skipped)
        values = []
        for name, column in zip(POSE_FILE_COLUMNS, where, strict=True):
            cell = row[column].strip() if column < len(row) else ""
            try:
                value = float(cell)
            except ValueError:
                raise InvalidInputError(
                    f"{file}: data row {number - 1}, column {name}: not a number: {cell!r}"
                ) from None
            if not math.isfinite(value):
                raise InvalidInputError(f"{file}: data row {number - 1}, column {name}: must be finite; got {cell!r}")
            values.append(value)
        rows.append(values)
    if not rows:
        raise InvalidInputError(f"{file}: the pose file has a header but no rows")
    data = np.array(rows)
    for k in range(1, len(data)):
        if not data[k, 0] > data[k - 1, 0]:
            raise InvalidInputError(
                f"{file}: data row {k + 1}, column t: times must be strictly increasing; got {data[k, 0]:g} after "
                f"{data[k - 1, 0]:g}"
            )
    rotations = np.array(
        [rotation(data[k, 4:8], "quaternion", f"{file}: data row {k + 1}, columns qw..qz") for k in range(len(data))]
    )
    return data[:, 0], data[:, 1:4], rotations
