"""SerialArm: any serial arm given by a standard DH table, with its joint limits; arm files."""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import kinematics
from ._checks import as_configuration, as_float_array, as_index, check_finite
from .exceptions import ArmFileError, InvalidInputError

FloatArray = NDArray[np.float64]

DEFAULT_DQ_MAX = 2.0
"""Default joint velocity limit [rad/s] for every joint when none is given."""


_NO_OFFSET = np.zeros(3)


def _frozen(array: FloatArray) -> FloatArray:
    array = np.array(array, dtype=np.float64)
    array.flags.writeable = False
    return array


class SerialArm:
    """A serial arm of revolute joints described by a standard DH table.

    dh: (n, 4) rows [a m, alpha rad, d m, theta offset rad], A_i = Rz(q_i + offset_i) Tz(d_i)
    Tx(a_i) Rx(alpha_i). q_min, q_max: (n,) joint limits [rad] (+-inf allowed); dq_max: (n,)
    or a scalar joint speed limit [rad/s], default 2.0. The end effector is the last DH frame.

    Joint points (for `joint_positions` and `jacobian(q, joint=k)`) are by default the origins
    of frames 0..n; `points` may instead give a list of (frame index, offset (3,) [m] in that
    frame). A point fixed in frame k is moved by joints 0..k-1 only.

    Every method takes q of shape (n,) (or (n + 1,), the course's gripper entry, ignored) and
    returns one result, or q of shape (N, n) and returns N results stacked on a first axis.
    """

    def __init__(
        self,
        dh: ArrayLike,
        q_min: ArrayLike,
        q_max: ArrayLike,
        dq_max: ArrayLike | None = None,
        *,
        name: str = "arm",
        joint_names: Sequence[str] | None = None,
        points: Sequence[tuple[int, ArrayLike]] | None = None,
    ) -> None:
        table = as_float_array("dh", dh)
        if table.ndim != 2 or table.shape[1] != 4 or table.shape[0] < 1:
            raise InvalidInputError(
                f"dh must have shape (n, 4) with n >= 1, columns a [m], alpha [rad], d [m], "
                f"theta offset [rad]; got shape {table.shape}"
            )
        check_finite("dh", table)
        n = table.shape[0]
        lower = self._limit_vector("q_min", q_min, n)
        upper = self._limit_vector("q_max", q_max, n)
        if np.any(np.isnan(lower)) or np.any(np.isnan(upper)):
            raise InvalidInputError(f"q_min and q_max must not hold NaN; got q_min={lower}, q_max={upper}")
        if not np.all(lower < upper):
            i = int(np.argmin(lower < upper))
            raise InvalidInputError(
                f"q_min must be below q_max for every joint; joint {i} has q_min={lower[i]} >= q_max={upper[i]}"
            )
        speed = self._limit_vector("dq_max", DEFAULT_DQ_MAX if dq_max is None else dq_max, n)
        if not np.all(np.isfinite(speed) & (speed > 0)):
            raise InvalidInputError(f"dq_max must be positive and finite [rad/s]; got {speed}")
        names = [f"q{i}" for i in range(n)] if joint_names is None else [str(s) for s in joint_names]
        if len(names) != n:
            raise InvalidInputError(f"joint_names must hold {n} names; got {len(names)}")
        if points is None:
            frames = np.arange(n + 1)
            offsets = np.zeros((n + 1, 3))
        else:
            frames, offsets = self._point_table(points, n)

        self.name = name
        self.n = n
        self.dh = _frozen(table)
        self.q_min = _frozen(lower)
        self.q_max = _frozen(upper)
        self.dq_max = _frozen(speed)
        self.joint_names: tuple[str, ...] = tuple(names)
        self.point_frames = frames
        self.point_frames.flags.writeable = False
        self.point_offsets = _frozen(offsets)
        self.n_points = len(frames)
        self._end_effector_points = {k for k in range(self.n_points) if frames[k] == n and not offsets[k].any()}

    @staticmethod
    def _limit_vector(name: str, value: ArrayLike, n: int) -> FloatArray:
        array = as_float_array(name, value)
        if array.ndim == 0:
            array = np.full(n, float(array))
        if array.shape != (n,):
            raise InvalidInputError(f"{name} must be a scalar or have shape ({n},); got shape {array.shape}")
        return array

    @staticmethod
    def _point_table(points: Sequence[tuple[int, ArrayLike]], n: int) -> tuple[NDArray[np.intp], FloatArray]:
        frames = np.empty(len(points), dtype=np.intp)
        offsets = np.empty((len(points), 3))
        for k, entry in enumerate(points):
            try:
                frame, offset = entry
            except (TypeError, ValueError):
                raise InvalidInputError(f"points[{k}] must be (frame index, offset (3,)); got {entry!r}") from None
            frames[k] = as_index(f"points[{k}] frame", frame, n + 1)
            vector = as_float_array(f"points[{k}] offset", offset)
            if vector.shape != (3,):
                raise InvalidInputError(f"points[{k}] offset must have shape (3,); got shape {vector.shape}")
            check_finite(f"points[{k}] offset", vector)
            offsets[k] = vector
        if len(points) == 0:
            raise InvalidInputError("points must hold at least one point")
        return frames, offsets

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, n={self.n})"

    # -- boundary helpers -------------------------------------------------------------------

    def _configurations(self, q: ArrayLike) -> tuple[FloatArray, bool]:
        """q as (N, n) and whether the caller gave one configuration."""
        array = as_configuration("q", q, self.n)
        return (array[None, :], True) if array.ndim == 1 else (array, False)

    def _point_index(self, joint: int | None) -> int:
        return self.n_points - 1 if joint is None else as_index("joint", joint, self.n_points)

    # -- kinematics --------------------------------------------------------------------------

    def frames(self, q: ArrayLike) -> FloatArray:
        """Poses of DH frames 0..n in the base frame: (n + 1, 4, 4), or (N, n + 1, 4, 4)."""
        batch, single = self._configurations(q)
        R, o = kinematics.chain_frames(self.dh, batch)
        T = np.stack([kinematics.poses(R, o, k) for k in range(self.n + 1)], axis=1)
        return T[0] if single else T

    def fk(self, q: ArrayLike) -> FloatArray:
        """End-effector pose in the base frame [m]: (4, 4), or (N, 4, 4)."""
        batch, single = self._configurations(q)
        if single:
            return self._fk_jacobian_unchecked(batch[0])[0]
        return self._batch_fk_jacobian(batch)[0]

    def joint_positions(self, q: ArrayLike) -> FloatArray:
        """Positions of the joint points in the base frame [m]: (P, 3), or (N, P, 3)."""
        batch, single = self._configurations(q)
        R, o = kinematics.chain_frames(self.dh, batch)
        points = kinematics.point_positions(R, o, self.point_frames, self.point_offsets)
        points = np.moveaxis(points, 2, 0)
        return points[0] if single else points

    def jacobian(self, q: ArrayLike, joint: int | None = None) -> FloatArray:
        """Geometric Jacobian of joint point `joint` (None = end effector): (6, n) or (N, 6, n).

        Rows vx vy vz [m/s] then wx wy wz [rad/s] in the base frame, per rad/s of each joint;
        the columns of joints that do not move the point are zero.
        """
        point = self._point_index(joint)
        batch, single = self._configurations(q)
        if single:
            frame = int(self.point_frames[point])
            return kinematics.point_pose_jacobian(self.dh, batch[0], frame, self.point_offsets[point])[1]
        return self._batch_jacobian(batch, point)

    def fk_jacobian(self, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """End-effector pose (4, 4) and Jacobian (6, n) in one call (single configuration)."""
        array = as_configuration("q", q, self.n, allow_batch=False)
        return self._fk_jacobian_unchecked(array)

    def within_limits(self, q: ArrayLike, tol: float = 0.0) -> bool | NDArray[np.bool_]:
        """Whether q lies within [q_min - tol, q_max + tol] [rad]: bool, or (N,) for a batch."""
        batch, single = self._configurations(q)
        inside = np.all((batch >= self.q_min - tol) & (batch <= self.q_max + tol), axis=1)
        return bool(inside[0]) if single else inside

    def random_configurations(self, count: int, rng: np.random.Generator, margin: float = 0.0) -> FloatArray:
        """(count, n) configurations drawn uniformly inside the limits shrunk by `margin` [rad]."""
        lower = np.maximum(self.q_min, -np.pi) + margin
        upper = np.minimum(self.q_max, np.pi) - margin
        return rng.uniform(lower, upper, size=(count, self.n))

    # -- unchecked paths (q already validated, shape (n,) / (N, n)) --------------------------

    def _batch_jacobian(self, batch: FloatArray, point: int) -> FloatArray:
        if self._is_end_effector_point(point):
            return self._batch_fk_jacobian(batch)[1]
        R, o = kinematics.chain_frames(self.dh, batch)
        frame = int(self.point_frames[point])
        rows = slice(point, point + 1)
        p = kinematics.point_positions(R, o, self.point_frames[rows], self.point_offsets[rows])[0]
        return kinematics.point_jacobian(R, o, frame, p)

    def _is_end_effector_point(self, point: int) -> bool:
        return point in self._end_effector_points

    def _batch_fk_jacobian(self, batch: FloatArray) -> tuple[FloatArray, FloatArray]:
        """End-effector poses (N, 4, 4) and Jacobians (N, 6, n) of validated q (N, n)."""
        count = batch.shape[0]
        T = np.empty((count, 4, 4))
        J = np.empty((count, 6, self.n))
        for start in range(0, count, kinematics.BATCH_CHUNK):
            rows = slice(start, start + kinematics.BATCH_CHUNK)
            R, o = kinematics.chain_frames(self.dh, batch[rows])
            T[rows] = kinematics.poses(R, o, self.n)
            J[rows] = kinematics.point_jacobian(R, o, self.n, o[self.n])
        return T, J

    def _fk_jacobian_unchecked(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """End-effector pose (4, 4) and Jacobian (6, n) of one validated q (n,).

        The control loop's per-step call: the compiled DH chain (kinematics.point_pose_jacobian).
        """
        return kinematics.point_pose_jacobian(self.dh, q, self.n, _NO_OFFSET)


# -- arm files -------------------------------------------------------------------------------

_PI_EXPRESSION = re.compile(r"^\s*([+-])?\s*(\d+(?:\.\d*)?|\.\d+)?\s*\*?\s*pi\s*(?:/\s*(\d+(?:\.\d*)?))?\s*$")
_JOINT_KEYS = {"name", "a", "alpha", "d", "offset", "q_min", "q_max", "dq_max"}
_REQUIRED_JOINT_KEYS = ("a", "alpha", "d", "q_min", "q_max")
_ARM_KEYS = {"name", "joints", "points"}


def _number(where: str, value: Any, angle: bool) -> float:
    """A float from a YAML scalar; angles may also be written like 'pi/2' or '-0.5*pi'."""
    if isinstance(value, bool):
        value = None  # refuse below: YAML true/false is not a number
    elif isinstance(value, (int, float)):
        return float(value)
    elif angle and isinstance(value, str):
        match = _PI_EXPRESSION.match(value)
        if match:
            sign = -1.0 if match.group(1) == "-" else 1.0
            factor = float(match.group(2)) if match.group(2) else 1.0
            divisor = float(match.group(3)) if match.group(3) else 1.0
            if divisor != 0.0:
                return sign * factor * math.pi / divisor
    allowed = "a number or an expression like 'pi/2', '-pi/2', '0.5*pi'" if angle else "a number"
    raise ArmFileError(f"{where}: expected {allowed}; got {value!r}")


def arm_from_dict(data: Any, source: str = "arm") -> SerialArm:
    """Build a SerialArm from an arm description (the parsed contents of an arm file).

    Format: {name: str, joints: [{name, a [m], alpha [rad], d [m], offset [rad], q_min [rad],
    q_max [rad], dq_max [rad/s]}, ...], points: [{frame: int, offset: [x, y, z] [m]}, ...]};
    name, offset (0), dq_max (2.0) and points (frame origins) are optional.
    """
    if not isinstance(data, dict):
        raise ArmFileError(f"{source}: expected a mapping with keys {sorted(_ARM_KEYS)}; got {type(data).__name__}")
    unknown = sorted(set(map(str, data)) - _ARM_KEYS)
    if unknown:
        raise ArmFileError(f"{source}: unknown key {unknown[0]!r}; allowed keys: {sorted(_ARM_KEYS)}")
    joints = data.get("joints")
    if not isinstance(joints, list) or not joints:
        raise ArmFileError(f"{source}: joints: expected a non-empty list of joints; got {joints!r}")
    rows, lower, upper, speed, names = [], [], [], [], []
    for i, joint in enumerate(joints):
        where = f"{source}: joints[{i}]"
        if not isinstance(joint, dict):
            raise ArmFileError(f"{where}: expected a mapping with keys {sorted(_JOINT_KEYS)}; got {joint!r}")
        unknown = sorted(set(map(str, joint)) - _JOINT_KEYS)
        if unknown:
            raise ArmFileError(f"{where}: unknown key {unknown[0]!r}; allowed keys: {sorted(_JOINT_KEYS)}")
        for key in _REQUIRED_JOINT_KEYS:
            if key not in joint:
                raise ArmFileError(f"{where}: missing key {key!r}; required keys: {list(_REQUIRED_JOINT_KEYS)}")
        rows.append(
            [
                _number(f"{where}.a", joint["a"], angle=False),
                _number(f"{where}.alpha", joint["alpha"], angle=True),
                _number(f"{where}.d", joint["d"], angle=False),
                _number(f"{where}.offset", joint.get("offset", 0.0), angle=True),
            ]
        )
        lower.append(_number(f"{where}.q_min", joint["q_min"], angle=True))
        upper.append(_number(f"{where}.q_max", joint["q_max"], angle=True))
        speed.append(_number(f"{where}.dq_max", joint.get("dq_max", DEFAULT_DQ_MAX), angle=False))
        names.append(str(joint.get("name", f"q{i}")))
    points = None
    if data.get("points") is not None:
        entries = data["points"]
        if not isinstance(entries, list) or not entries:
            raise ArmFileError(f"{source}: points: expected a non-empty list of {{frame, offset}}; got {entries!r}")
        points = []
        for k, entry in enumerate(entries):
            where = f"{source}: points[{k}]"
            if not isinstance(entry, dict) or set(map(str, entry)) - {"frame", "offset"} or "frame" not in entry:
                raise ArmFileError(f"{where}: expected a mapping with keys 'frame' and 'offset'; got {entry!r}")
            frame = entry["frame"]
            if isinstance(frame, bool) or not isinstance(frame, int) or not 0 <= frame <= len(rows):
                raise ArmFileError(f"{where}.frame: expected an integer from 0 to {len(rows)}; got {frame!r}")
            offset = entry.get("offset", [0.0, 0.0, 0.0])
            if not isinstance(offset, list) or len(offset) != 3:
                raise ArmFileError(f"{where}.offset: expected a list of 3 numbers [m]; got {offset!r}")
            points.append((frame, [_number(f"{where}.offset[{j}]", x, angle=False) for j, x in enumerate(offset)]))
    try:
        return SerialArm(rows, lower, upper, speed, name=str(data.get("name", "arm")), joint_names=names, points=points)
    except InvalidInputError as error:
        raise ArmFileError(f"{source}: {error}") from None


def load_arm(path: str | Path) -> SerialArm:
    """Read an arm file (YAML, see `arm_from_dict` for the format) into a SerialArm."""
    from ._yaml import parse

    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8")
    except OSError as error:
        raise ArmFileError(f"{path}: cannot read arm file ({error.strerror or error})") from None
    except UnicodeDecodeError:
        raise ArmFileError(f"{path}: not a text file (invalid UTF-8); an arm file is YAML text") from None
    return arm_from_dict(parse(text, str(path), ArmFileError), source=str(path))
