"""The schema of a task file (pydantic models): its top-level keys, limits, benchmark and robot
mappings; the controller and reference mappings come from their registries."""

from __future__ import annotations

import functools
import re
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal, Union

import numpy as np
from pydantic import Discriminator, Field, Tag, ValidationInfo, create_model, field_validator

from .._checks import MAX_WEIGHT
from .._fields import MAX_ANGLE, MAX_TIME, Angle, FileModel, Vector3, show
from ..controllers import CONTROLLER_TYPES, DEFAULT_CONTROLLER, ControllerOptions
from ..robots import SUFFIXES as ARM_SUFFIXES
from .references import REFERENCE_TYPES, ReferenceOptions, RotationSpec

MAX_STEPS = 10_000_000
"""Most control steps (duration / dt) a task file may ask for."""


def _controller_type(value: Any) -> str | None:
    """The registry name a `controller:` mapping selects (its type, else the default); None
    when it is not a mapping or its type is not a name."""
    if isinstance(value, ControllerOptions):
        return value.type
    if not isinstance(value, dict):
        return None
    kind = value.get("type", DEFAULT_CONTROLLER)
    return kind if isinstance(kind, str) else None


def _controller_union(entries: tuple[tuple[str, type[ControllerOptions]], ...]) -> Any:
    members = tuple(Annotated[options, Tag(name)] for name, options in entries)
    return Annotated[Union[members], Discriminator(_controller_type)]  # noqa: UP007


def _reference_union(entries: tuple[type[ReferenceOptions], ...]) -> Any:
    return Annotated[Union[entries], Field(discriminator="type")]  # noqa: UP007


def _positive_numbers(value: Any, limit: float, bound: str) -> Any:
    """None, or one number or a list of numbers each in (0, limit] as floats; else ValueError
    saying which entry and what is allowed (`bound`: the limit with its unit)."""
    if value is None:
        return None
    entries = value if isinstance(value, list) else [value]
    for i, entry in enumerate(entries):
        where = f"entry {i} " if isinstance(value, list) else ""
        if isinstance(entry, bool) or not isinstance(entry, (int, float)) or not 0 < entry <= limit:
            raise ValueError(f"{where}must be a number > 0 and <= {bound} (one, or one per joint); got {entry!r}")
    return [float(x) for x in value] if isinstance(value, list) else float(value)


class LimitsModel(FileModel):
    """Overrides of the robot's limits: dq_max [rad/s] (one or per joint), q_min, q_max [rad];
    and the QP's acceleration limit ddq_max [rad/s^2] (one or per joint)."""

    dq_max: Any = None
    q_min: list[Angle] | None = None
    q_max: list[Angle] | None = None
    ddq_max: Any = None

    @field_validator("ddq_max", mode="before")
    @classmethod
    def _accelerations(cls, value: Any) -> Any:
        """One number or a list of numbers, each in (0, 1e6] [rad/s^2]."""
        return _positive_numbers(value, 1e6, "1e6 [rad/s^2]")

    @field_validator("dq_max", mode="before")
    @classmethod
    def _speeds(cls, value: Any) -> Any:
        """One number or a list of numbers, each in (0, MAX_ANGLE] [rad/s]."""
        return _positive_numbers(value, MAX_ANGLE, f"{MAX_ANGLE:g} [rad/s]")


Weight = Annotated[float, Field(ge=0, le=MAX_WEIGHT)] | None


class BenchmarkModel(FileModel):
    """Marks a task file as a scenario of `lynx-qp bench`."""

    singular: bool = True
    returns_at: Annotated[float, Field(gt=0, le=MAX_TIME)] | None = None
    note: str = ""


class RobotFileModel(FileModel):
    """An arm file (relative to the task file) and its end effector (URDF link, MJCF body or site)."""

    file: str
    end_effector: str | None = None


class ToolModel(RotationSpec):
    """The TCP in the arm's end-effector frame: `position` [m] and its rotation in at most one
    of RotationSpec's forms (rpy [rad], quaternion (w, x, y, z), matrix; left out: none)."""

    position: Vector3 = [0.0, 0.0, 0.0]  # noqa: RUF012  (pydantic copies defaults)
    OPTIONAL: ClassVar[bool] = True

    def pose(self) -> np.ndarray:
        """The tool's pose (4, 4)."""
        T = np.eye(4)
        T[:3, 3] = self.position
        if self.given():
            T[:3, :3] = self.value()
        return T


def _default_controller() -> Any:
    return CONTROLLER_TYPES[DEFAULT_CONTROLLER].options(type=DEFAULT_CONTROLLER)


class TaskFileBase(FileModel):
    """A whole task file; `reference` and `controller` take their types from the registries
    (task_file_model())."""

    name: str | None = None
    robot: Any = "lynx"
    tool: ToolModel | None = None
    start: list[Angle] | None = None
    dt: Annotated[float, Field(gt=0, le=1.0)] = 0.01
    duration: Annotated[float, Field(gt=0, le=MAX_TIME)]
    reference: Any
    weights: Annotated[list[Weight], Field(min_length=6, max_length=6)] = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]  # noqa: RUF012
    controller: Any = Field(default_factory=_default_controller)
    limits: LimitsModel | None = None
    plant: Literal["kinematic", "mujoco"] = "kinematic"
    benchmark: BenchmarkModel | None = None

    @field_validator("name")
    @classmethod
    def _folder_name(cls, name: str | None) -> str | None:
        if name is not None and (name in (".", "..") or not re.fullmatch(r"[A-Za-z0-9_.-]+", name)):
            raise ValueError(
                f"must be a plain folder name (letters, digits, '_', '-', '.'; not '.' or '..'); got {name!r}"
            )
        return name

    @field_validator("robot", mode="before")
    @classmethod
    def _robot_spec(cls, value: Any) -> str | RobotFileModel:
        """'lynx', an arm file's path, or {file: PATH, end_effector: NAME}."""
        if isinstance(value, str):
            if value != "lynx" and Path(value).suffix.lower() not in ARM_SUFFIXES:
                raise ValueError(
                    f"must be 'lynx' (the built-in arm) or an arm file's path ending in {list(ARM_SUFFIXES)}; "
                    f"got {show(value)}"
                )
            return value
        if not isinstance(value, dict):
            raise ValueError(
                f"must be 'lynx', an arm file's path or a mapping {{file, end_effector}}; got {show(value)}"
            )
        accepted = list(RobotFileModel.model_fields)
        for key, entry in value.items():
            if key not in accepted:
                raise ValueError(f"unknown key {key!r}; accepted keys: {accepted}")
            if not isinstance(entry, str) and not (key == "end_effector" and entry is None):
                raise ValueError(f"{key}: must be a string (a path or a name); got {show(entry)}")
        if isinstance(value.get("file"), str) and Path(value["file"]).suffix.lower() not in ARM_SUFFIXES:
            raise ValueError(
                f"file: must be an arm file's path ending in {list(ARM_SUFFIXES)}; got {show(value['file'])}"
            )
        if "file" not in value:
            raise ValueError(f"missing key 'file' (the arm file: .yaml, .urdf or .xml); accepted keys: {accepted}")
        return RobotFileModel(**value)

    @field_validator("duration")
    @classmethod
    def _at_least_one_step(cls, duration: float, info: ValidationInfo) -> float:
        dt = info.data.get("dt")
        if dt is not None and duration < dt:
            raise ValueError(f"must be at least dt ({dt} s), one control step")
        return duration

    @field_validator("weights")
    @classmethod
    def _something_weighted(cls, weights: list[float | None]) -> list[float | None]:
        if not any(w for w in weights):
            raise ValueError("at least one axis must have a weight > 0 (all 0 or null tracks nothing)")
        return weights


@functools.cache
def _task_file_model(
    controllers: tuple[tuple[str, type[ControllerOptions]], ...], references: tuple[type[ReferenceOptions], ...]
) -> type[TaskFileBase]:
    return create_model(
        "TaskFileModel",
        __base__=TaskFileBase,
        __doc__="A whole task file.",
        reference=(_reference_union(references), ...),
        controller=(_controller_union(controllers), Field(default_factory=_default_controller)),
    )


def task_file_model() -> type[TaskFileBase]:
    """The schema of a whole task file for the controller and reference types registered now
    (CONTROLLER_TYPES, REFERENCE_TYPES); built once per set of types."""
    controllers = tuple((name, entry.options) for name, entry in CONTROLLER_TYPES.items())
    return _task_file_model(controllers, tuple(entry.options for entry in REFERENCE_TYPES.values()))


TaskFileModel = task_file_model()
"""The schema of a task file for the built-in controller and reference types."""
