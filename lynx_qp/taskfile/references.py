"""The reference types of a task file (`reference:`): each one's keys and how it becomes a
lynx_qp.trajectories Reference; and the registry that names them.

A new reference type is a Reference subclass (its own module), a ReferenceOptions subclass
(its keys, with `type: Literal[its name]`, and `build`) and one line in REFERENCE_TYPES.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Literal

import numpy as np
from pydantic import Field, ValidationInfo, field_validator, model_validator

from .._fields import MAX_ANGLE, MAX_LENGTH, MAX_TIME, FileModel, Vector3, sized
from ..arm import SerialArm
from ..trajectories import Circle, Hold, JointVelocity, Line, Reference, Waypoints


class ReferenceOptions(FileModel):
    """A task file's `reference:` mapping; each type's keys are its subclass's fields."""

    type: str

    def build(self, robot: SerialArm, start: np.ndarray, duration: float, source: str) -> Reference:
        """The reference for `robot` starting at configuration `start` (n,) [rad] over
        `duration` [s]; errors are TaskFileError naming the file `source`."""
        raise NotImplementedError


def _start_position(robot: SerialArm, start: np.ndarray) -> np.ndarray:
    return robot.fk(start)[:3, 3]


class HoldReference(ReferenceOptions):
    """Stay at the start pose."""

    type: Literal["hold"]

    def build(self, robot: SerialArm, start: np.ndarray, duration: float, source: str) -> Reference:
        return Hold(_start_position(robot, start))


class LineReference(ReferenceOptions):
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
            return Line.to(p0, self.to, duration)
        assert self.velocity is not None  # exactly one of velocity and to (checked on reading)
        return Line(p0, self.velocity)


class CircleReference(ReferenceOptions):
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
        return Circle(self.center, self.radius, self.normal, self.period, _start_position(robot, start))


class WaypointsReference(ReferenceOptions):
    """Through `points` [m] at `times` [s] from the start position."""

    type: Literal["waypoints"]
    points: Annotated[list[Vector3], Field(min_length=1)]
    times: Annotated[list[Annotated[float, Field(gt=0, le=MAX_TIME)]], Field(min_length=1)]
    interpolation: Literal["linear", "smooth"] = "linear"

    @field_validator("times")
    @classmethod
    def _increasing(cls, times: list[float], info: ValidationInfo) -> list[float]:
        points = info.data.get("points")
        if points is not None and len(times) != len(points):
            raise ValueError(f"must hold one time per point ({len(points)} points) [s]")
        for i in range(1, len(times)):
            if times[i] <= times[i - 1]:
                raise ValueError(f"must be strictly increasing [s]; times[{i}] = {times[i]} follows {times[i - 1]}")
        return times

    def build(self, robot: SerialArm, start: np.ndarray, duration: float, source: str) -> Reference:
        return Waypoints(_start_position(robot, start), self.points, self.times, self.interpolation)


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
    "joint_velocity": ReferenceType(JointVelocityReference, "the course's constant joint velocity [rad/s]"),
}
"""Every reference type by name."""
