"""The reference types of a task file (`reference:`): each one's keys and how it becomes a
lynx_qp.trajectories Reference (a poses.PoseReference when it says how the tool turns: an
`orientation:` key, or a pose type); and the registry that names them.

A new reference type is a Reference subclass (its own module), a ReferenceOptions subclass
(its keys, with `type: Literal[its name]`, and `build`) and one line in REFERENCE_TYPES.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, ClassVar, Literal, Union

import numpy as np
from pydantic import Field, ValidationInfo, field_validator, model_validator

from .._fields import MAX_ANGLE, MAX_LENGTH, MAX_TIME, Angle, FileModel, Vector3, sized
from ..arm import SerialArm
from ..exceptions import InvalidInputError, TaskFileError
from ..poses import (
    FixedOrientation,
    NormalToCircle,
    Orientation,
    OrientationWaypoints,
    PoseFile,
    PoseReference,
    TurningWithAzimuth,
)
from ..poses import PoseWaypoints as PoseWaypointsPath
from ..poses import rotation as as_rotation
from ..trajectories import Circle, Hold, JointVelocity, Line, Reference, Waypoints

Number = Annotated[float, Field(allow_inf_nan=False)]
Times = Annotated[list[Annotated[float, Field(gt=0, le=MAX_TIME)]], Field(min_length=1)]


def _increasing(times: list[float], count: int | None, what: str) -> list[float]:
    """`times` if they hold one per entry (`count`, unless None) and strictly increase [s]."""
    if count is not None and len(times) != count:
        raise ValueError(f"must hold one time per {what} ({count} {what}s) [s]")
    for i in range(1, len(times)):
        if times[i] <= times[i - 1]:
            raise ValueError(f"must be strictly increasing [s]; times[{i}] = {times[i]} follows {times[i - 1]}")
    return times


class RotationSpec(FileModel):
    """One orientation in exactly one form: `rpy` [rad] (roll, pitch, yaw about the fixed x, y,
    z axes: R = Rz(yaw) Ry(pitch) Rx(roll); expressions like pi/2 allowed), `quaternion` (w, x,
    y, z; unit) or `matrix` (three rows)."""

    rpy: Annotated[list[Angle], Field(min_length=3, max_length=3)] | None = None
    quaternion: Annotated[list[Number], Field(min_length=4, max_length=4)] | None = None
    matrix: (
        Annotated[list[Annotated[list[Number], Field(min_length=3, max_length=3)]], Field(min_length=3, max_length=3)]
        | None
    ) = None

    OPTIONAL: ClassVar[bool] = False
    """Whether the rotation may be left out (a subclass's: the tool's)."""

    def given(self) -> list[str]:
        """The forms written."""
        return [name for name in ("rpy", "quaternion", "matrix") if getattr(self, name) is not None]

    @model_validator(mode="after")
    def _one_form(self) -> RotationSpec:
        given = self.given()
        if len(given) > 1 or (not given and not self.OPTIONAL):
            how = "at most" if self.OPTIONAL else "exactly"
            raise ValueError(f"give {how} one of rpy [rad], quaternion (w, x, y, z) or matrix; got {given or 'none'}")
        if not given:
            return self
        try:
            self.value()
        except InvalidInputError as error:
            raise ValueError(str(error)) from None
        return self

    def value(self) -> np.ndarray:
        """The rotation matrix (3, 3)."""
        form = "rpy" if self.rpy is not None else "quaternion" if self.quaternion is not None else "matrix"
        return as_rotation(getattr(self, form), form, form)


Frame = Literal["start", "base"]
"""How a task file's rotations are meant: "start" (the default) relative to the start
orientation, in the tool's own axes (R = R_start R_given); "base" as they are, in the base frame."""


def _in_frame(frame: str, start: np.ndarray, R: np.ndarray) -> np.ndarray:
    return start @ R if frame == "start" else R


AZIMUTH_SAMPLES = 10_001
"""Times over the run at which a task file's follow_azimuth path is checked to keep off the base axis."""


def _followed(orientation: Orientation, follow: bool, path: Reference, duration: float, source: str) -> Orientation:
    """`orientation`, turned with the path's azimuth about the base z axis when `follow`
    (checked over the run's `duration` [s], so that a path over the base axis is named here)."""
    if not follow:
        return orientation
    try:
        turning = TurningWithAzimuth(orientation, path)
        turning.rotations(np.linspace(0.0, duration, AZIMUTH_SAMPLES))
    except InvalidInputError as error:
        raise TaskFileError(f"{source}: reference.orientation.follow_azimuth: {error}") from None
    return turning


class FixedOrientationOptions(FileModel):
    """One orientation held along the whole path (follow_azimuth: turned about the base z axis
    with the path's azimuth, as waypoints')."""

    type: Literal["fixed"]
    rotation: RotationSpec
    frame: Frame = "start"
    follow_azimuth: bool = False

    def build(self, start: np.ndarray, path: Reference, duration: float, source: str) -> Orientation:
        fixed = FixedOrientation(_in_frame(self.frame, start, self.rotation.value()))
        return _followed(fixed, self.follow_azimuth, path, duration, source)


class WaypointsOrientationOptions(FileModel):
    """Through `rotations` at `times` [s] from the start orientation, by SLERP; interpolation
    linear (constant angular velocity per segment) or smooth (minimum jerk, at rest at each);
    follow_azimuth: the whole turned about the base z axis with the path's azimuth since the
    start (poses.TurningWithAzimuth: what a 5-joint arm such as the Lynx can reach)."""

    type: Literal["waypoints"]
    rotations: Annotated[list[RotationSpec], Field(min_length=1)]
    times: Times
    interpolation: Literal["linear", "smooth"] = "linear"
    frame: Frame = "start"
    follow_azimuth: bool = False

    @field_validator("times")
    @classmethod
    def _times(cls, times: list[float], info: ValidationInfo) -> list[float]:
        rotations = info.data.get("rotations")
        return _increasing(times, None if rotations is None else len(rotations), "rotation")

    def build(self, start: np.ndarray, path: Reference, duration: float, source: str) -> Orientation:
        keys = [_in_frame(self.frame, start, spec.value()) for spec in self.rotations]
        waypoints = OrientationWaypoints(start, keys, self.times, self.interpolation)
        return _followed(waypoints, self.follow_azimuth, path, duration, source)


class NormalOrientationOptions(FileModel):
    """A circle's only: the tool `axis` kept along the circle's normal (`sign` 1) or against it
    (-1), the next tool axis along the radius: the tool turns with the circle."""

    type: Literal["normal"]
    axis: Literal["x", "y", "z"] = "z"
    sign: Literal[1, -1] = 1

    def build(self, start: np.ndarray, path: Reference, duration: float, source: str) -> Orientation:
        if not isinstance(path, Circle):
            raise TaskFileError(f"{source}: reference.orientation: type 'normal' is a circle's only")
        return NormalToCircle(path, self.axis, self.sign)


OrientationOptions = Annotated[
    Union[FixedOrientationOptions, WaypointsOrientationOptions, NormalOrientationOptions],  # noqa: UP007
    Field(discriminator="type"),
]


class ReferenceOptions(FileModel):
    """A task file's `reference:` mapping; each type's keys are its subclass's fields."""

    type: str

    def build(self, robot: SerialArm, start: np.ndarray, duration: float, source: str) -> Reference:
        """The reference for `robot` starting at configuration `start` (n,) [rad] over
        `duration` [s]; errors are TaskFileError naming the file `source`."""
        raise NotImplementedError


def _start_position(robot: SerialArm, start: np.ndarray) -> np.ndarray:
    return robot.fk(start)[:3, 3]


class OrientedReference(ReferenceOptions):
    """A position reference that may say how the tool turns along it (`orientation:`; left out,
    the start orientation is held)."""

    orientation: OrientationOptions | None = None

    def oriented(self, path: Reference, robot: SerialArm, start: np.ndarray, duration: float, source: str) -> Reference:
        """`path`, with the orientation when one is given (a poses.PoseReference)."""
        if self.orientation is None:
            return path
        return PoseReference(path, self.orientation.build(robot.fk(start)[:3, :3], path, duration, source))


class HoldReference(OrientedReference):
    """Stay at the start pose."""

    type: Literal["hold"]

    def build(self, robot: SerialArm, start: np.ndarray, duration: float, source: str) -> Reference:
        return self.oriented(Hold(_start_position(robot, start)), robot, start, duration, source)


class LineReference(OrientedReference):
    """A straight line from the start position: `velocity` [m/s] or `to` [m] (reached at the end)."""

    type: Literal["line"]
    velocity: Vector3 | None = None
    to: Vector3 | None = None

    @model_validator(mode="after")
    def _one_of(self) -> LineReference:
        if (self.velocity is None) == (self.to is None):
            raise ValueError("give exactly one of 'velocity' [m/s] or 'to' [m]")
        return self

    def build(self, robot: SerialArm, start: np.ndarray, duration: float, source: str) -> Reference:
        p0 = _start_position(robot, start)
        if self.to is not None:
            return self.oriented(Line.to(p0, self.to, duration), robot, start, duration, source)
        assert self.velocity is not None  # exactly one of velocity and to (checked on reading)
        return self.oriented(Line(p0, self.velocity), robot, start, duration, source)


class CircleReference(OrientedReference):
    """A circle from the point nearest the start, right-handed about `normal`."""

    type: Literal["circle"]
    center: Vector3
    radius: Annotated[float, Field(gt=0, le=MAX_LENGTH)]
    normal: Vector3 = [0.0, 0.0, 1.0]  # noqa: RUF012  (pydantic copies defaults)
    period: Annotated[float, Field(gt=0, le=MAX_TIME)]

    @field_validator("normal")
    @classmethod
    def _non_zero(cls, value: list[float]) -> list[float]:
        if max(abs(x) for x in value) < 1e-9:
            raise ValueError("must be a non-zero vector")
        return value

    def build(self, robot: SerialArm, start: np.ndarray, duration: float, source: str) -> Reference:
        circle = Circle(self.center, self.radius, self.normal, self.period, _start_position(robot, start))
        return self.oriented(circle, robot, start, duration, source)


class WaypointsReference(OrientedReference):
    """Through `points` [m] at `times` [s] from the start position; `orientations` (optional,
    one per point, as RotationSpec; `frame` as orientation's, start by default): the tool's
    orientation at each point, by SLERP under the same timing law (or `orientation:` instead)."""

    type: Literal["waypoints"]
    points: Annotated[list[Vector3], Field(min_length=1)]
    times: Times
    interpolation: Literal["linear", "smooth"] = "linear"
    orientations: list[RotationSpec] | None = None
    frame: Frame = "start"

    @field_validator("times")
    @classmethod
    def _times(cls, times: list[float], info: ValidationInfo) -> list[float]:
        points = info.data.get("points")
        return _increasing(times, None if points is None else len(points), "point")

    @model_validator(mode="after")
    def _one_orientation(self) -> WaypointsReference:
        if self.orientations is not None:
            if self.orientation is not None:
                raise ValueError("give orientations (one per point) or orientation, not both")
            if len(self.orientations) != len(self.points):
                raise ValueError(
                    f"orientations: must hold one orientation per point ({len(self.points)} points); "
                    f"got {len(self.orientations)}"
                )
        return self

    def build(self, robot: SerialArm, start: np.ndarray, duration: float, source: str) -> Reference:
        path = Waypoints(_start_position(robot, start), self.points, self.times, self.interpolation)
        if self.orientations is None:
            return self.oriented(path, robot, start, duration, source)
        first = robot.fk(start)[:3, :3]
        keys = [_in_frame(self.frame, first, spec.value()) for spec in self.orientations]
        return PoseReference(path, OrientationWaypoints(first, keys, self.times, self.interpolation))


class PoseSpec(RotationSpec):
    """One pose: `position` [m] (base frame) and its orientation in one form (as RotationSpec)."""

    position: Vector3


class PoseWaypointsReference(ReferenceOptions):
    """Through `poses` (each a position [m] and an orientation) at `times` [s] from the start
    pose, positions as waypoints, orientations by SLERP, under one interpolation; `frame`: how
    the orientations are meant (start: relative to the start orientation, in the tool's axes)."""

    type: Literal["pose_waypoints"]
    poses: Annotated[list[PoseSpec], Field(min_length=1)]
    times: Times
    interpolation: Literal["linear", "smooth"] = "linear"
    frame: Frame = "start"

    @field_validator("times")
    @classmethod
    def _times(cls, times: list[float], info: ValidationInfo) -> list[float]:
        poses = info.data.get("poses")
        return _increasing(times, None if poses is None else len(poses), "pose")

    def build(self, robot: SerialArm, start: np.ndarray, duration: float, source: str) -> Reference:
        first = robot.fk(start)
        keys = np.tile(np.eye(4), (len(self.poses), 1, 1))
        for k, pose in enumerate(self.poses):
            keys[k, :3, :3] = _in_frame(self.frame, first[:3, :3], pose.value())
            keys[k, :3, 3] = pose.position
        return PoseWaypointsPath(first, keys, self.times, self.interpolation)


class PoseFileReference(ReferenceOptions):
    """Playback of a pose file (`file`, relative to the task file): a CSV of t, x, y, z, qw, qx,
    qy, qz, time-stamped [s, m], resampled to dt (linear positions, SLERP rotations); time 0 is
    its first row's."""

    type: Literal["pose_file"]
    file: str

    def build(self, robot: SerialArm, start: np.ndarray, duration: float, source: str) -> Reference:
        path = Path(self.file) if Path(self.file).is_absolute() else Path(source).parent / self.file
        try:
            return PoseFile(path)
        except InvalidInputError as error:
            raise TaskFileError(f"{source}: reference.file: {error}") from None


class JointVelocityReference(ReferenceOptions):
    """The course's constant joint velocity `dq` [rad/s]; no controller."""

    type: Literal["joint_velocity"]
    dq: list[Annotated[float, Field(allow_inf_nan=False, ge=-MAX_ANGLE, le=MAX_ANGLE)]]

    def build(self, robot: SerialArm, start: np.ndarray, duration: float, source: str) -> Reference:
        dq = sized(source, "reference.dq", self.dq, (robot.n,), "[rad/s], one per joint")
        return JointVelocity(robot, start, dq)


@dataclass(frozen=True)
class ReferenceType:
    """One registry entry: `options`, the schema of the type's keys (with its `build`), and
    `description`, one line for help texts."""

    options: type[ReferenceOptions]
    description: str


REFERENCE_TYPES: dict[str, ReferenceType] = {
    "hold": ReferenceType(HoldReference, "stay at the start pose"),
    "line": ReferenceType(LineReference, "a straight line at a velocity [m/s], or to a point [m] at the end"),
    "circle": ReferenceType(CircleReference, "a circle of a center, radius [m], normal and period [s]"),
    "waypoints": ReferenceType(WaypointsReference, "through points [m] at times [s], linear or smooth"),
    "pose_waypoints": ReferenceType(PoseWaypointsReference, "through poses (position [m], orientation) at times [s]"),
    "pose_file": ReferenceType(PoseFileReference, "playback of a CSV of t, x, y, z, qw, qx, qy, qz [s, m]"),
    "joint_velocity": ReferenceType(JointVelocityReference, "the course's constant joint velocity [rad/s]"),
}
"""Every reference type by name."""
