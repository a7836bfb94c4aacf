"""SerialArm: any serial arm (a DH table, a URDF or an MJCF chain) with its joint limits."""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import kinematics
from ._checks import as_configuration, as_float_array, as_index, as_pose, check_finite
from .exceptions import InvalidInputError
from .kinematics import Chain
from .lie import inverse

FloatArray = NDArray[np.float64]

DEFAULT_DQ_MAX = 2.0
"""Default joint velocity limit [rad/s] (or [m/s] for a prismatic joint) when none is given."""


_NO_OFFSET = np.zeros(3)
_NO_OFFSET.flags.writeable = False
_IDENTITY = np.eye(4)
_IDENTITY.flags.writeable = False


_LIMITS = ("q_min", "q_max", "dq_max")


def _frozen(array: ArrayLike) -> FloatArray:
    frozen = np.array(array, dtype=np.float64)
    frozen.flags.writeable = False
    return frozen


@dataclass(frozen=True)
class ArmSource:
    """Where an arm was read from: the file, its format and the end effector named in it.

    format: "yaml", "urdf" or "mjcf"; end_effector: the link (URDF) or body / site (MJCF)
    name; end_effector_kind: "link", "body" or "site". The MuJoCo plant runs a user's MJCF
    itself through this (mink runs on the model generated from the chain).
    """

    path: Path
    format: str
    end_effector: str | None = None
    end_effector_kind: str | None = None


class SerialArm:
    """A serial arm: a kinematic chain (kinematics.Chain) with joint limits.

    Built from a standard DH table: `SerialArm(dh, q_min, q_max, dq_max)`, dh (n, 4) rows
    [a m, alpha rad, d m, theta offset rad], A_i = Rz(q_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i),
    the end effector the last DH frame; or from any chain with `SerialArm.from_chain` (what
    `load_arm` does for URDF and MJCF files). q_min, q_max: (n,) joint limits [rad] ([m] for a
    prismatic joint; +-inf allowed); dq_max: (n,) or a scalar speed limit [rad/s] ([m/s]),
    default 2.0.

    Joint points (for `joint_positions` and `jacobian(q, joint=k)`) are by default the
    origins of chain frames 0..n (for a file's chain, the base origin first); `points` may
    instead give a list of (frame index, offset (3,) [m] in that frame). A point fixed in
    frame k is moved by joints 0..k-1 only.

    Every method takes q of shape (n,) (or (n + 1,), the course's gripper entry, ignored) and
    returns one result, or q of shape (N, n) and returns N results stacked on a first axis.
    """

    dh: FloatArray | None
    """The DH table (n, 4) the arm was built from (a tool not included: with_tool), or None for a
    URDF / MJCF chain."""
    gripper: bool = False
    """Whether q may carry one more entry than the chain has joints (the course's gripper opening,
    ignored); only the Lynx declares one."""
    source: ArmSource | None
    tool: FloatArray = _IDENTITY
    """(4, 4) the TCP in the arm's own end-effector frame (with_tool); the identity when none."""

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
        source: ArmSource | None = None,
    ) -> None:
        table = as_float_array("dh", dh)
        if table.ndim != 2 or table.shape[1] != 4 or table.shape[0] < 1:
            raise InvalidInputError(
                f"dh must have shape (n, 4) with n >= 1, columns a [m], alpha [rad], d [m], "
                f"theta offset [rad]; got shape {table.shape}"
            )
        check_finite("dh", table)
        self.dh = _frozen(table)
        self.source = source
        self._setup(Chain.from_dh(table), q_min, q_max, dq_max, name, joint_names, points, base_point=False)
        self._sealed = True

    @classmethod
    def from_chain(
        cls,
        chain: Chain,
        q_min: ArrayLike,
        q_max: ArrayLike,
        dq_max: ArrayLike | None = None,
        *,
        name: str = "arm",
        joint_names: Sequence[str] | None = None,
        points: Sequence[tuple[int, ArrayLike]] | None = None,
        source: ArmSource | None = None,
        frames: Mapping[str, tuple[int, ArrayLike]] | None = None,
    ) -> SerialArm:
        """An arm of any chain (limits and points as in the class docstring). frames: the named
        frames on the chain, name -> (chain frame index k in 0..n, X (4, 4) fixed in chain frame
        k); default: "frame0".."frame{n}", the chain frames themselves."""
        arm = cls.__new__(cls)
        arm.dh = None
        arm.source = source
        arm._setup(chain, q_min, q_max, dq_max, name, joint_names, points, base_point=True)
        if frames is not None:
            arm._set_frames(frames)
        arm._sealed = True
        return arm

    def __setattr__(self, name: str, value: object) -> None:
        """The arm's public attributes are frozen once it is built: a controller or Configuration
        built on it keeps what it read, so an assignment would silently not reach them."""
        if not name.startswith("_") and self.__dict__.get("_sealed", False):
            make = (
                "robot.with_limits(q_min=..., q_max=..., dq_max=...)" if name in _LIMITS
                else "robot.with_tool(T)" if name == "tool" else "a new arm"
            )  # fmt: skip
            raise InvalidInputError(
                f"{type(self).__name__}.{name} cannot be assigned: what is built on this arm keeps the value it "
                f"read; make {make} instead"
            )
        super().__setattr__(name, value)

    def _set_frames(self, frames: Mapping[str, tuple[int, ArrayLike]]) -> None:
        names = []
        index = np.empty(len(frames), dtype=np.int64)
        offsets = np.empty((len(frames), 4, 4))
        for k, (frame_name, (chain_frame, X)) in enumerate(frames.items()):
            names.append(str(frame_name))
            index[k] = as_index(f"frames[{frame_name!r}] chain frame", chain_frame, self.n + 1)
            offsets[k] = as_float_array(f"frames[{frame_name!r}] offset", X).reshape(4, 4)
        index.flags.writeable = False
        offsets.flags.writeable = False
        self.frame_names: tuple[str, ...] = tuple(names)
        self._frame_index = index
        self._frame_offsets = offsets
        self._frame_lookup = {name: k for k, name in enumerate(names)}

    def frame_ref(self, frame: str | int | None) -> tuple[int, FloatArray]:
        """(chain frame index k, X (4, 4)) of a frame: None the end effector, a name of
        `frame_names`, or a chain frame index 0..n (X the identity)."""
        if frame is None:
            return self.n, _IDENTITY
        if isinstance(frame, str):
            k = self._frame_lookup.get(frame)
            if k is None:
                raise InvalidInputError(
                    f"frame {frame!r} is not a frame of {self.name}; its frames: {list(self.frame_names)} "
                    f"(or None for the end effector, or a chain frame index 0..{self.n})"
                )
            return int(self._frame_index[k]), self._frame_offsets[k]
        return as_index("frame", frame, self.n + 1), _IDENTITY

    def _setup(
        self,
        chain: Chain,
        q_min: ArrayLike,
        q_max: ArrayLike,
        dq_max: ArrayLike | None,
        name: str,
        joint_names: Sequence[str] | None,
        points: Sequence[tuple[int, ArrayLike]] | None,
        base_point: bool,
    ) -> None:
        n = chain.n
        names = [f"q{i}" for i in range(n)] if joint_names is None else [str(s) for s in joint_names]
        if len(names) != n:
            raise InvalidInputError(f"joint_names must hold {n} names; got {len(names)}")
        if points is None:
            frames = np.arange(n + 1)
            offsets = np.zeros((n + 1, 3))
            first = chain.placements[0]
            if base_point and np.linalg.norm(first[:3, 3]) > 1e-12:  # draw from the base origin
                frames = np.concatenate([[0], frames])
                offsets = np.vstack([-first[:3, :3].T @ first[:3, 3], offsets])
        else:
            frames, offsets = self._point_table(points, n)
        self.name = name
        self.n = n
        self.chain = chain
        self._table = chain.table
        self.prismatic = chain.prismatic
        self.joint_names: tuple[str, ...] = tuple(names)
        self.point_frames = frames.astype(np.intp)
        self.point_frames.flags.writeable = False
        self.point_offsets = _frozen(offsets)
        self.n_points = len(frames)
        self._set_frames({f"frame{k}": (k, _IDENTITY) for k in range(n + 1)})
        self._set_limits(q_min, q_max, DEFAULT_DQ_MAX if dq_max is None else dq_max)

    def _set_limits(self, q_min: ArrayLike, q_max: ArrayLike, dq_max: ArrayLike) -> None:
        n = self.n
        lower = self._limit_vector("q_min", q_min, n)
        upper = self._limit_vector("q_max", q_max, n)
        if np.any(np.isnan(lower)) or np.any(np.isnan(upper)):
            raise InvalidInputError(f"q_min and q_max must not hold NaN; got q_min={lower}, q_max={upper}")
        if not np.all(lower < upper):
            i = int(np.argmin(lower < upper))
            raise InvalidInputError(
                f"q_min must be below q_max for every joint; joint {i} ({self.joint_names[i]}) has "
                f"q_min={lower[i]} >= q_max={upper[i]}"
            )
        speed = self._limit_vector("dq_max", dq_max, n)
        if not np.all(np.isfinite(speed) & (speed > 0)):
            raise InvalidInputError(f"dq_max must be positive and finite [rad/s]; got {speed}")
        self.q_min = _frozen(lower)
        self.q_max = _frozen(upper)
        self.dq_max = _frozen(speed)

    def with_limits(
        self, q_min: ArrayLike | None = None, q_max: ArrayLike | None = None, dq_max: ArrayLike | None = None
    ) -> SerialArm:
        """A copy of this arm (same class, chain and points) with the given limits replaced."""
        arm = copy.copy(self)
        arm._sealed = False
        arm._set_limits(
            self.q_min if q_min is None else q_min,
            self.q_max if q_max is None else q_max,
            self.dq_max if dq_max is None else dq_max,
        )
        arm._sealed = True
        return arm

    def with_tool(self, tool: ArrayLike) -> SerialArm:
        """A copy of this arm whose end effector is the TCP `tool` (4, 4) [m]: its pose in the
        arm's own end-effector frame (a translation and a rotation; it replaces any tool given
        before). fk, jacobian, the controllers and the references then act on the TCP; the
        named frames and joint points stay where they were on the arm, and the TCP becomes the
        last joint point (joint_positions draws the tool as the last segment)."""
        T = as_pose("tool", tool)
        bare = self.__dict__.get("_without_tool", self)  # the arm as built, its limits this arm's
        placements = bare.chain.placements.copy()
        placements[-1] = placements[-1] @ T
        arm = copy.copy(self)
        arm._sealed = False
        arm.chain = Chain.make(placements, bare.chain.axes, bare.chain.prismatic)
        arm._table = arm.chain.table
        change = inverse(T)  # the bare end-effector frame -> the TCP's
        offsets = bare._frame_offsets.copy()
        moved = bare._frame_index == bare.n
        offsets[moved] = change @ offsets[moved]
        offsets.flags.writeable = False
        arm._frame_offsets = offsets
        points = bare.point_offsets.copy()
        frames = bare.point_frames.copy()
        on_end = frames == bare.n
        points[on_end] = points[on_end] @ change[:3, :3].T + change[:3, 3]
        if np.linalg.norm(points[-1]) > 1e-12 or frames[-1] != bare.n:  # the TCP: the last point
            points = np.vstack([points, np.zeros(3)])
            frames = np.append(frames, bare.n)
        frames.flags.writeable = False
        arm.point_frames = frames
        arm.point_offsets = _frozen(points)
        arm.n_points = len(frames)
        arm.tool = _frozen(T)
        arm._without_tool = bare
        arm._sealed = True
        return arm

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

    @property
    def reach(self) -> float:
        """[m]: the sum of the chain's fixed offsets (its placements' lengths), an upper bound of
        the end effector's distance from the first joint: the scale of the defaults that depend
        on the arm's size (0.477575 m for the Lynx, its stretched-up height)."""
        return float(np.sum(np.linalg.norm(self.chain.placements[:, :3, 3], axis=1)))

    # -- boundary helpers -------------------------------------------------------------------

    def _configurations(self, q: ArrayLike) -> tuple[FloatArray, bool]:
        """q as (N, n) and whether the caller gave one configuration."""
        array = as_configuration("q", q, self.n, gripper=self.gripper)
        return (array[None, :], True) if array.ndim == 1 else (array, False)

    def _point_index(self, joint: int | None) -> int:
        return self.n_points - 1 if joint is None else as_index("joint", joint, self.n_points, optional=True)

    # -- kinematics --------------------------------------------------------------------------

    def frames(self, q: ArrayLike) -> FloatArray:
        """Poses of chain frames 0..n in the base frame: (n + 1, 4, 4), or (N, n + 1, 4, 4).

        Frame k < n is joint k's frame before its own motion (for a DH arm, DH frame k);
        frame n is the end effector.
        """
        batch, single = self._configurations(q)
        F = np.empty((batch.shape[0], self.n + 1, 4, 4))
        kinematics.batch_frames(self._table, batch, F)
        return F[0] if single else F

    def fk(self, q: ArrayLike) -> FloatArray:
        """End-effector pose in the base frame [m]: (4, 4), or (N, 4, 4)."""
        batch, single = self._configurations(q)
        if single:
            return self._fk_jacobian_unchecked(batch[0])[0]
        return self._batch_fk_jacobian(batch)[0]

    def joint_positions(self, q: ArrayLike) -> FloatArray:
        """Positions of the joint points in the base frame [m]: (P, 3), or (N, P, 3)."""
        F = self.frames(q)
        at = F[..., self.point_frames, :, :]
        points = np.einsum("...pij,pj->...pi", at[..., :3, :3], self.point_offsets) + at[..., :3, 3]
        return points

    def jacobian(self, q: ArrayLike, joint: int | None = None) -> FloatArray:
        """Geometric Jacobian of joint point `joint` (None = end effector): (6, n) or (N, 6, n).

        Rows vx vy vz [m/s] then wx wy wz [rad/s] in the base frame, per unit speed of each
        joint ([rad/s], or [m/s] for a prismatic joint); the columns of joints that do not
        move the point are zero.
        """
        point = self._point_index(joint)
        batch, single = self._configurations(q)
        frame = int(self.point_frames[point])
        offset = self.point_offsets[point]
        if single:
            return kinematics.frame_pose_jacobian(self._table, batch[0], frame, offset)[1]
        return self._batch_pose_jacobian(batch, frame, offset, poses=False)[1]

    def fk_jacobian(self, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """End-effector pose (4, 4) and Jacobian (6, n) in one call (single configuration)."""
        array = as_configuration("q", q, self.n, allow_batch=False, gripper=self.gripper)
        return self._fk_jacobian_unchecked(array)

    def within_limits(self, q: ArrayLike, tol: float = 0.0) -> bool | NDArray[np.bool_]:
        """Whether q lies within [q_min - tol, q_max + tol] [rad]: bool, or (N,) for a batch."""
        batch, single = self._configurations(q)
        inside = np.all((batch >= self.q_min - tol) & (batch <= self.q_max + tol), axis=1)
        return bool(inside[0]) if single else inside

    def random_configurations(
        self, count: int, rng: np.random.Generator | None = None, margin: float = 0.0
    ) -> FloatArray:
        """(count, n) configurations drawn uniformly inside the limits shrunk by `margin` [rad or
        m] (at most 45 % of a joint's range; unlimited joints: within +-pi)."""
        if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 0:
            raise InvalidInputError(f"count must be an integer >= 0; got {count!r}")
        if not isinstance(rng, np.random.Generator):
            raise InvalidInputError(f"rng must be a numpy.random.Generator (np.random.default_rng(seed)); got {rng!r}")
        if isinstance(margin, bool) or not isinstance(margin, (int, float)) or not 0 <= margin < np.inf:
            raise InvalidInputError(f"margin must be a finite number >= 0 [rad]; got {margin!r}")
        lower = np.maximum(self.q_min, -np.pi)
        upper = np.minimum(self.q_max, np.pi)
        shrink = np.minimum(margin, 0.45 * (upper - lower))
        return rng.uniform(lower + shrink, upper - shrink, size=(int(count), self.n))

    # -- unchecked paths (q already validated, shape (n,) / (N, n)) --------------------------

    def _batch_pose_jacobian(
        self, batch: FloatArray, frame: int, offset: FloatArray, poses: bool = True
    ) -> tuple[FloatArray, FloatArray]:
        """Poses (N, 4, 4) (or one scratch pose (1, 4, 4) if not `poses`) and Jacobians (N, 6, n)."""
        count = batch.shape[0]
        T = np.empty((count if poses else 1, 4, 4))
        J = np.empty((count, 6, self.n))
        kinematics.batch_pose_jacobian(self._table, batch, frame, offset, T, J)
        return T, J

    def _batch_fk_jacobian(self, batch: FloatArray) -> tuple[FloatArray, FloatArray]:
        """End-effector poses (N, 4, 4) and Jacobians (N, 6, n) of validated q (N, n)."""
        return self._batch_pose_jacobian(batch, self.n, _NO_OFFSET)

    def _fk_jacobian_unchecked(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """End-effector pose (4, 4) and Jacobian (6, n) of one validated q (n,): the control
        loop's per-step call, one compiled kernel (kinematics.frame_pose_jacobian)."""
        return kinematics.frame_pose_jacobian(self._table, q, self.n, _NO_OFFSET)
