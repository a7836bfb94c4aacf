"""Pose references: an orientation along every path, and pose files.

A `PoseReference` pairs a position reference (trajectories.py: Line, Circle, Waypoints, Hold)
with an orientation profile: `FixedOrientation`, `OrientationWaypoints` (SLERP between key
orientations under the waypoints' timing law), `NormalToCircle` (a tool axis kept along a
circle's normal, turning with the circle) or `TurningWithAzimuth` (another profile turned
about the base axis with the path: what a 5-joint arm can reach). `PoseWaypoints` and `PoseFile` (a CSV of t, x, y,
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

from ._checks import as_float_array, as_pose, check_finite
from .exceptions import InvalidInputError
from .lie import quaternions, rotation_steps, slerp_many
from .trajectories import Circle, JointVelocity, Reference, Waypoints, check_knots, timing

FloatArray = NDArray[np.float64]

FORMS = ("matrix", "quaternion", "rpy")
"""The named forms of an orientation."""
QUATERNION_TOLERANCE = 1e-3
"""How far a quaternion's norm may be from 1 before it is refused (four printed digits are
within it: [0.7071, 0, 0, 0.7071]); what is accepted is normalised. A matrix is checked as a
pose's rotation is (_checks.as_pose: 1e-6) and made the nearest rotation."""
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
        if abs(norm - 1.0) > QUATERNION_TOLERANCE:
            raise InvalidInputError(
                f"{name} must be a unit quaternion (w, x, y, z), its norm within {QUATERNION_TOLERANCE:g} of 1; "
                f"got norm {norm:.9g}: {array}"
            )
        return np.asarray(Rotation.from_quat(array, scalar_first=True).as_matrix())
    if form == "rpy":
        return np.asarray(Rotation.from_euler("xyz", array).as_matrix())  # lower case: the fixed axes
    pose = np.eye(4)
    pose[:3, :3] = array
    as_pose(name, pose)  # a pose's rotation check, its message
    return np.asarray(Rotation.from_matrix(array).as_matrix())  # the nearest rotation


def quaternion(R: ArrayLike) -> FloatArray:
    """The unit quaternion (w, x, y, z), w >= 0, (4,) of a rotation matrix R (3, 3) (lie.quaternions)."""
    return np.asarray(quaternions(np.asarray(R, dtype=np.float64).reshape(1, 3, 3))[0])


class _BuiltOnce:
    """An object whose parts derive from each other (a profile's segment turns from its keys):
    built once, its attributes cannot be assigned afterwards (make a new one)."""

    _sealed = False

    def __setattr__(self, name: str, value: object) -> None:
        if self._sealed:
            kind = type(self).__name__
            raise InvalidInputError(f"{kind}.{name} cannot be assigned: a {kind} is built once; make a new one")
        super().__setattr__(name, value)

    def _seal(self) -> None:
        for value in vars(self).values():
            if isinstance(value, np.ndarray):
                value.flags.writeable = False
        object.__setattr__(self, "_sealed", True)


class Orientation(_BuiltOnce):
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
        self._seal()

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
        self.times, self.interpolation = check_knots(times, len(keys), interpolation, "rotation")
        self.steps = rotation_steps(self.keys)  # each segment's base-frame turn: R(s) = exp(s step) R_a
        self._seal()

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
        if not isinstance(circle, Circle):
            raise InvalidInputError(f"circle must be a trajectories.Circle; got {type(circle).__name__}")
        if axis not in ("x", "y", "z"):
            raise InvalidInputError(f"axis must be 'x', 'y' or 'z' (the tool axis along the normal); got {axis!r}")
        if isinstance(sign, bool) or sign not in (1, -1):
            raise InvalidInputError(f"sign must be +1 (along the normal) or -1 (against it); got {sign!r}")
        self.circle, self.axis, self.sign = circle, "xyz".index(axis), float(sign)
        self._seal()

    def rotations(self, t: FloatArray) -> FloatArray:
        radial = self.circle.radial(np.asarray(t, dtype=np.float64))
        normal = np.broadcast_to(self.sign * self.circle.normal, radial.shape)
        # a right-handed frame: the normal axis, then the radial one cyclically next to it
        R = np.empty((len(radial), 3, 3))
        a, b, d = self.axis, (self.axis + 1) % 3, (self.axis + 2) % 3
        R[:, :, a] = normal
        R[:, :, b] = radial
        R[:, :, d] = np.cross(normal, radial)
        return R

    def angular_velocities(self, t: FloatArray) -> FloatArray:
        return np.broadcast_to(self.circle.angular_rate * self.circle.normal, (len(t), 3)).copy()


class TurningWithAzimuth(Orientation):
    """`inner`'s orientation turned about the base z axis by the path's azimuth since t = 0 (the
    angle of its position about that axis): R(t) = Rz(theta(t) - theta(0)) R_inner(t). A 5-joint
    arm on a base joint (the Lynx) reaches the orientations whose tool axis lies in the plane
    through the base axis and its TCP; one such orientation at the start stays reachable as the
    path turns about the base. The path must keep off the base axis (1 mm)."""

    MIN_RADIUS = 1e-3
    """[m]: the closest the path may come to the base z axis (the azimuth is undefined on it)."""

    def __init__(self, inner: Orientation, path: Reference) -> None:
        if not isinstance(inner, Orientation):
            raise InvalidInputError(f"inner must be an Orientation; got {type(inner).__name__}")
        if not isinstance(path, Reference) or isinstance(path, JointVelocity):
            raise InvalidInputError(f"path must be a position reference; got {type(path).__name__}")
        self.inner, self.path = inner, path
        self._start = self._azimuth(np.zeros(1))[0][0]  # (cos, sin) of theta(0)
        self._seal()

    def _azimuth(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """((N, 2) cos and sin of the path's azimuth, (N,) its rate [rad/s]) at t."""
        p = self.path.positions(t)
        rho2 = p[:, 0] ** 2 + p[:, 1] ** 2
        if np.any(rho2 < self.MIN_RADIUS**2):
            k = int(np.argmin(rho2))
            raise InvalidInputError(
                f"the path passes {math.sqrt(rho2[k]):.3g} m from the base z axis at t = {t[k]:g} s, where its "
                f"azimuth is undefined (an orientation turning with it needs at least {self.MIN_RADIUS:g} m)"
            )
        rho = np.sqrt(rho2)
        v = self.path.velocities(t)
        rate = (p[:, 0] * v[:, 1] - p[:, 1] * v[:, 0]) / rho2
        return np.stack([p[:, 0] / rho, p[:, 1] / rho], axis=1), rate

    def _turns(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(Rz(theta(t) - theta(0)) (N, 3, 3), the azimuth's rate (N,))."""
        direction, rate = self._azimuth(np.asarray(t, dtype=np.float64))
        c0, s0 = self._start
        c = direction[:, 0] * c0 + direction[:, 1] * s0  # cos(theta - theta0)
        s = direction[:, 1] * c0 - direction[:, 0] * s0
        turn = np.zeros((len(c), 3, 3))
        turn[:, 0, 0], turn[:, 0, 1], turn[:, 1, 0], turn[:, 1, 1], turn[:, 2, 2] = c, -s, s, c, 1.0
        return turn, rate

    def rotations(self, t: FloatArray) -> FloatArray:
        turn, _ = self._turns(t)
        return turn @ self.inner.rotations(t)

    def angular_velocities(self, t: FloatArray) -> FloatArray:
        turn, rate = self._turns(t)
        omega = np.einsum("nij,nj->ni", turn, self.inner.angular_velocities(t))
        omega[:, 2] += rate
        return omega


class PoseReference(_BuiltOnce, Reference):
    """A position reference `path` with an `orientation` (an Orientation, or one rotation
    matrix (3, 3) held throughout): poses (N, 4, 4) and twists (N, 6) [m/s, rad/s] at t (N,)."""

    def __init__(self, path: Reference, orientation: Orientation | ArrayLike) -> None:
        if isinstance(path, (PoseReference, JointVelocity)) or not isinstance(path, Reference):
            raise InvalidInputError(f"path must be a position reference (Line, Circle, Waypoints, Hold); got {path!r}")
        self.path = path
        self.orientation = orientation if isinstance(orientation, Orientation) else FixedOrientation(orientation)
        self._seal()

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


class PoseWaypoints(PoseReference):
    """Through poses (k, 4, 4) at `times` (k,) [s] from `start` (4, 4) at t = 0: positions as
    trajectories.Waypoints, orientations as OrientationWaypoints, both under `interpolation`."""

    def __init__(self, start: ArrayLike, poses: ArrayLike, times: ArrayLike, interpolation: str = "linear") -> None:
        first = as_pose("start", start)
        keys = as_float_array("poses", poses)
        if keys.ndim != 3 or keys.shape[1:] != (4, 4) or len(keys) < 1:
            raise InvalidInputError(f"poses must have shape (k, 4, 4) with k >= 1; got shape {keys.shape}")
        for k, pose in enumerate(keys):
            as_pose(f"poses[{k}]", pose)
        check_knots(times, len(keys), interpolation, "pose")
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
    """(times (k,), positions (k, 3), rotations (k, 3, 3)) of a pose file, checked; a fault names
    the file, its line and the column."""
    try:
        text = file.read_text(encoding="utf-8-sig")  # a byte-order mark is no part of the header
    except OSError as error:
        raise InvalidInputError(f"{file}: cannot read the pose file ({error.strerror or error})") from None
    except UnicodeDecodeError as error:
        raise InvalidInputError(
            f"{file}: not a text file in UTF-8 (byte {error.start}); a pose file is a CSV"
        ) from None
    lines = [(number, line) for number, line in enumerate(text.splitlines(), start=1)]
    lines = [(number, line) for number, line in lines if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise InvalidInputError(f"{file}: the pose file is empty; its first line must name the columns")
    header = [name.strip() for name in next(csv.reader([lines[0][1]]))]
    missing = [name for name in POSE_FILE_COLUMNS if name not in header]
    if missing:
        raise InvalidInputError(
            f"{file}: line {lines[0][0]}: the header must name the columns {', '.join(POSE_FILE_COLUMNS)}; missing "
            f"{', '.join(missing)} (header: {', '.join(header) or 'none'})"
        )
    where = [header.index(name) for name in POSE_FILE_COLUMNS]
    data = np.empty((len(lines) - 1, len(POSE_FILE_COLUMNS)))
    for k, (number, row) in enumerate(
        zip([n for n, _ in lines[1:]], csv.reader(line for _, line in lines[1:]), strict=True)
    ):
        for j, (name, column) in enumerate(zip(POSE_FILE_COLUMNS, where, strict=True)):
            if column >= len(row) or not row[column].strip():
                raise InvalidInputError(f"{file}: line {number}, column {name}: missing")
            cell = row[column].strip()
            try:
                data[k, j] = float(cell)
            except ValueError:
                raise InvalidInputError(f"{file}: line {number}, column {name}: not a number: {cell!r}") from None
            if not math.isfinite(data[k, j]):
                raise InvalidInputError(f"{file}: line {number}, column {name}: must be finite; got {cell!r}")
    if not len(data):
        raise InvalidInputError(f"{file}: the pose file has a header but no rows")
    numbers = [n for n, _ in lines[1:]]
    for k in range(1, len(data)):
        if not data[k, 0] > data[k - 1, 0]:
            raise InvalidInputError(
                f"{file}: line {numbers[k]}, column t: times must be strictly increasing; got {data[k, 0]:g} after "
                f"{data[k - 1, 0]:g}"
            )
    norms = np.linalg.norm(data[:, 4:8], axis=1)
    bad = np.flatnonzero(np.abs(norms - 1.0) > QUATERNION_TOLERANCE)
    if len(bad):
        k = int(bad[0])
        raise InvalidInputError(
            f"{file}: line {numbers[k]}, columns qw..qz must be a unit quaternion (w, x, y, z), its norm within "
            f"{QUATERNION_TOLERANCE:g} of 1; got norm {norms[k]:.9g}"
        )
    rotations = np.asarray(_scipy_rotation().from_quat(data[:, 4:8], scalar_first=True).as_matrix())
    return data[:, 0], data[:, 1:4], rotations
