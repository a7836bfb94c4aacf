"""Task files (YAML): their schema (pydantic models) and the scenario each one describes.

One scenario a file: robot, start q, dt, duration, reference, weights, controller, limits,
plant (the README's "Task files" lists every key). Every error is a TaskFileError whose
message names the file, the key path, the value received and what is allowed.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)

from ._text import read_file_text
from ._yaml import parse
from .arm import SerialArm
from .controllers import CONTROLLERS
from .exceptions import ArmFileError, LynxQPError, TaskFileError
from .lynx import lynx
from .qp import AdaptiveDamping, GuideTask, PostureTask
from .qp.damping import MAX_DAMPING
from .qp.solvers import available_solvers
from .qp.tasks import MAX_GAIN, MAX_WEIGHT
from .robots import SUFFIXES as ARM_SUFFIXES
from .robots import load_arm
from .robots.dh import _number
from .rollout import BenchmarkSpec, ControllerSpec, Scenario
from .trajectories import Circle, Hold, JointVelocity, Line, Reference, Waypoints

MAX_STEPS = 10_000_000
"""Most control steps (duration / dt) a task file may ask for."""

OPTIONS = {
    "pinv": (),
    "dls": ("damping",),
    "qp": ("damping", "solver", "position_gain", "rest", "guide", "frame", "posture"),
    "mink": ("damping", "solver"),
}
"""Controller keys beyond type, closed_loop, gain and feedforward, per controller type."""
COMMON_CONTROLLER_KEYS = ("type", "closed_loop", "gain", "feedforward")


def _angle(value: Any) -> Any:
    """Numbers pass; strings like 'pi/2' or '-0.5*pi' become floats [rad]."""
    if isinstance(value, str):
        try:
            return _number("", value, angle=True)
        except ArmFileError:
            raise ValueError("must be a number or an expression like 'pi/2'") from None
    return value


# Ranges far beyond any arm of this kind, so that no accepted value can overflow the maths.
MAX_LENGTH = 1e3  # [m], and [m/s] for speeds
MAX_ANGLE = 1e3  # [rad], and [rad/s] for joint speeds
MAX_TIME = 1e7  # [s]
Angle = Annotated[float, BeforeValidator(_angle), Field(allow_inf_nan=False, ge=-MAX_ANGLE, le=MAX_ANGLE)]
Length = Annotated[float, Field(allow_inf_nan=False, ge=-MAX_LENGTH, le=MAX_LENGTH)]
Vector3 = Annotated[list[Length], Field(min_length=3, max_length=3)]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


class HoldReference(_Model):
    """Stay at the start pose."""

    type: Literal["hold"]


class LineReference(_Model):
    """A straight line from the start position: `velocity` [m/s] or `to` [m] (reached at the end)."""

    type: Literal["line"]
    velocity: Vector3 | None = None
    to: Vector3 | None = None

    @model_validator(mode="after")
    def _one_of(self) -> LineReference:
        if (self.velocity is None) == (self.to is None):
            raise ValueError("give exactly one of 'velocity' [m/s] or 'to' [m]")
        return self


class CircleReference(_Model):
    """A circle from the point nearest the start, right-handed about `normal`."""

    type: Literal["circle"]
    center: Vector3
    radius: Annotated[float, Field(gt=0, le=MAX_LENGTH)]
    normal: Vector3 = [0.0, 0.0, 1.0]
    period: Annotated[float, Field(gt=0, le=MAX_TIME)]

    @field_validator("normal")
    @classmethod
    def _non_zero(cls, value: list[float]) -> list[float]:
        if max(abs(x) for x in value) < 1e-9:
            raise ValueError("must be a non-zero vector")
        return value


class WaypointsReference(_Model):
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


class JointVelocityReference(_Model):
    """The course's constant joint velocity `dq` [rad/s]; no controller."""

    type: Literal["joint_velocity"]
    dq: list[Annotated[float, Field(allow_inf_nan=False, ge=-MAX_ANGLE, le=MAX_ANGLE)]]


ReferenceModel = Annotated[
    HoldReference | LineReference | CircleReference | WaypointsReference | JointVelocityReference,
    Field(discriminator="type"),
]
REFERENCE_MODELS: dict[str, type[_Model]] = {
    "hold": HoldReference,
    "line": LineReference,
    "circle": CircleReference,
    "waypoints": WaypointsReference,
    "joint_velocity": JointVelocityReference,
}


class AdaptiveDampingModel(_Model):
    """lambda rising from `floor` to `lambda_max` as sigma_min falls below `threshold`; a key
    left out takes AdaptiveDamping's own default (the one definition)."""

    threshold: Annotated[float, Field(ge=0, le=MAX_DAMPING)] | None = None
    lambda_max: Annotated[float, Field(ge=0, le=MAX_DAMPING)] | None = None
    floor: Annotated[float, Field(ge=0, le=MAX_DAMPING)] | None = None


class PostureModel(_Model):
    """A PostureTask: pull toward `q` [rad] with `weight` and `gain` [1/s] (left out: its defaults)."""

    q: list[Angle]
    weight: Annotated[float, Field(ge=0, le=MAX_WEIGHT)] | None = None
    gain: Annotated[float, Field(ge=0, le=MAX_GAIN)] | None = None


class GuideModel(_Model):
    """A GuideTask's parameters (left out: its defaults): weight, gain [1/s] > 0, release <=
    engage [m], follow."""

    weight: Annotated[float, Field(gt=0, le=MAX_WEIGHT)] | None = None
    gain: Annotated[float, Field(gt=0, le=MAX_GAIN)] | None = None
    release: Annotated[float, Field(ge=0, le=1.0)] | None = None
    engage: Annotated[float, Field(ge=0, le=1.0)] | None = None
    follow: bool | None = None


class ControllerModel(_Model):
    """The controller: type, loop, gain [1/s], feed-forward and type-specific options."""

    type: Literal["pinv", "dls", "qp", "mink"] = "qp"
    closed_loop: bool = True
    gain: Annotated[float, Field(ge=0, le=MAX_GAIN)] = 10.0
    feedforward: Literal["secant", "analytic"] = "secant"
    damping: Any = None
    solver: str | None = None
    position_gain: Annotated[float, Field(gt=0, le=1)] | None = None
    rest: list[Angle] | Literal[False] | None = None
    guide: bool | GuideModel | None = None  # None: the library's default (on)
    frame: Literal["base", "tool"] | None = None
    posture: PostureModel | None = None

    @field_validator("guide", mode="before")
    @classmethod
    def _guide_given(cls, value: Any) -> Any:
        """Absent means the library's default; written, it must be true, false or a mapping of
        GuideModel's keys (not null)."""
        if isinstance(value, dict):
            accepted = list(GuideModel.model_fields)
            for key in value:
                if key not in accepted:
                    raise ValueError(f"unknown key {key!r}; accepted keys: {accepted}")
            return GuideModel(**value)
        if not isinstance(value, bool):
            raise ValueError(
                f"must be true, false or a mapping with keys {list(GuideModel.model_fields)}; got {_show(value)}"
            )
        return value

    @field_validator("solver")
    @classmethod
    def _known_solver(cls, value: str | None) -> str | None:
        if value is not None and value not in available_solvers():
            raise ValueError(f"must be one of {available_solvers()}")
        return value

    @field_validator("damping", mode="before")
    @classmethod
    def _damping(cls, value: Any) -> Any:
        """A number >= 0 (constant lambda), 'adaptive', or a mapping of AdaptiveDampingModel's keys."""
        if value is None or value == "adaptive":
            return value
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if not (math.isfinite(value) and 0 <= value <= MAX_DAMPING):
                raise ValueError(f"must be a finite number from 0 to {MAX_DAMPING:g}; got {value!r}")
            return float(value)
        if isinstance(value, dict):
            accepted = list(AdaptiveDampingModel.model_fields)
            for key, entry in value.items():
                if key not in accepted:
                    raise ValueError(f"unknown key {key!r}; accepted keys: {accepted}")
                if isinstance(entry, bool) or not isinstance(entry, (int, float)) or not 0 <= entry <= MAX_DAMPING:
                    raise ValueError(f"{key}: must be a finite number from 0 to {MAX_DAMPING:g}; got {entry!r}")
            return AdaptiveDampingModel(**value)
        raise ValueError(
            f"must be a number >= 0 (constant lambda), 'adaptive' or a mapping with keys "
            f"{list(AdaptiveDampingModel.model_fields)}; got {_show(value)}"
        )

    @model_validator(mode="after")
    def _damping_of_type(self) -> ControllerModel:
        if self.type in ("dls", "mink") and isinstance(self.damping, (str, AdaptiveDampingModel)):
            raise ValueError(f"damping of {self.type} must be a number >= 0")
        return self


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


class LimitsModel(_Model):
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


class BenchmarkModel(_Model):
    """Marks a task file as a scenario of `lynx-qp bench`."""

    singular: bool = True
    returns_at: Annotated[float, Field(gt=0, le=MAX_TIME)] | None = None
    note: str = ""


class RobotFileModel(_Model):
    """An arm file (relative to the task file) and its end effector (URDF link, MJCF body or site)."""

    file: str
    end_effector: str | None = None


class TaskFileModel(_Model):
    """A whole task file."""

    name: str | None = None
    robot: Any = "lynx"
    start: list[Angle] | None = None
    dt: Annotated[float, Field(gt=0, le=1.0)] = 0.01
    duration: Annotated[float, Field(gt=0, le=MAX_TIME)]
    reference: ReferenceModel
    weights: Annotated[list[Weight], Field(min_length=6, max_length=6)] = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]
    controller: ControllerModel = ControllerModel()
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
                    f"got {_show(value)}"
                )
            return value
        if not isinstance(value, dict):
            raise ValueError(
                f"must be 'lynx', an arm file's path or a mapping {{file, end_effector}}; got {_show(value)}"
            )
        accepted = list(RobotFileModel.model_fields)
        for key, entry in value.items():
            if key not in accepted:
                raise ValueError(f"unknown key {key!r}; accepted keys: {accepted}")
            if not isinstance(entry, str) and not (key == "end_effector" and entry is None):
                raise ValueError(f"{key}: must be a string (a path or a name); got {_show(entry)}")
        if isinstance(value.get("file"), str) and Path(value["file"]).suffix.lower() not in ARM_SUFFIXES:
            raise ValueError(
                f"file: must be an arm file's path ending in {list(ARM_SUFFIXES)}; got {_show(value['file'])}"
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


# -- loading ---------------------------------------------------------------------------------


def read_task_data(path: Path) -> dict[str, Any]:
    """The parsed YAML mapping of a task file, or TaskFileError naming the file."""
    text = read_file_text(path, "task file", "a task file is YAML text", TaskFileError)
    data = parse(text, str(path), TaskFileError)
    if data is None:
        raise TaskFileError(f"{path}: the file is empty; a task file is a mapping with keys {_keys(TaskFileModel)}")
    if not isinstance(data, dict):
        raise TaskFileError(
            f"{path}: expected a mapping with keys {_keys(TaskFileModel)}; got a {type(data).__name__}: {_show(data)}"
        )
    return data


def _keys(model: type[BaseModel]) -> list[str]:
    return list(model.model_fields)


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def override_controller(data: dict[str, Any], kind: str) -> list[str]:
    """Set data's controller.type to `kind` in place; drop (and return) the options it lacks."""
    if kind not in CONTROLLERS:
        raise TaskFileError(f"--controller: must be one of {list(CONTROLLERS)}; got {kind!r}")
    controller = data.get("controller") or {}
    if not isinstance(controller, dict):
        return []  # not a mapping: the schema reports it
    allowed = set(COMMON_CONTROLLER_KEYS) | set(OPTIONS[kind])
    dropped = sorted(key for key in controller if key not in allowed and key in ControllerModel.model_fields)
    data["controller"] = {**{k: v for k, v in controller.items() if k not in dropped}, "type": kind}
    return dropped


def _path_text(loc: tuple[Any, ...]) -> str:
    text = ""
    for part in loc:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text or "(top level)"


def _accepted_keys(loc: tuple[Any, ...], data: dict[str, Any]) -> list[str]:
    """The keys accepted in the mapping at `loc` (a path of the input data)."""
    if not loc:
        return _keys(TaskFileModel)
    head = loc[0]
    if head == "controller":
        if len(loc) == 1:
            return _keys(ControllerModel)
        return _keys(PostureModel) if loc[1] == "posture" else _keys(AdaptiveDampingModel)
    if head == "limits":
        return _keys(LimitsModel)
    if head == "benchmark":
        return _keys(BenchmarkModel)
    if head == "reference":
        reference = data.get("reference")
        kind = reference.get("type") if isinstance(reference, dict) else None
        model = REFERENCE_MODELS.get(kind) if isinstance(kind, str) else None
        return _keys(model) if model else ["type"]
    return []


_VECTOR_KEYS = ("center", "normal", "velocity", "to")
_KIND_WORDS = {
    "float_type": "a number",
    "float_parsing": "a number",
    "int_type": "an integer",
    "bool_type": "true or false",
    "string_type": "a string",
    "list_type": "a list",
    "model_type": "a mapping",
    "model_attributes_type": "a mapping",
    "dict_type": "a mapping",
    "finite_number": "a finite number",
}


def _message(error: Any, data: dict[str, Any]) -> tuple[tuple[Any, ...], str]:
    """(key path, message) of one pydantic error, in the task file's own words."""
    loc = tuple(error["loc"])
    if len(loc) >= 2 and loc[0] == "reference" and loc[1] in REFERENCE_MODELS:
        loc = (loc[0], *loc[2:])  # the union's tag is not a key of the file
    if len(loc) >= 2 and loc[0] == "controller" and loc[1] == "damping" and len(loc) >= 3:
        loc = loc[:2] + tuple(part for part in loc[2:] if part in AdaptiveDampingModel.model_fields)
    kind = error["type"]
    given = error.get("input")
    context = error.get("ctx") or {}
    if kind == "extra_forbidden":
        return loc, f"unknown key; accepted keys: {_accepted_keys(loc[:-1], data)}"
    if kind == "missing":
        return loc, f"missing required key; required keys here: {_required(loc[:-1], data)}"
    if kind in ("union_tag_invalid", "union_tag_not_found"):
        tag = given.get("type") if isinstance(given, dict) else given
        return (*loc, "type"), f"must be one of {list(REFERENCE_MODELS)}; got {_show(tag)}"
    if kind == "greater_than":
        text = f"must be > {context['gt']:g}"
    elif kind == "greater_than_equal":
        text = f"must be >= {context['ge']:g}"
    elif kind == "less_than_equal":
        text = f"must be <= {context['le']:g}"
    elif kind in ("too_short", "too_long"):
        exact = 6 if loc[-1] == "weights" else 3 if loc[-1] in _VECTOR_KEYS or loc[-2:-1] == ("points",) else None
        if exact is not None:
            count = f"exactly {exact}"
        else:
            count = (
                f"at least {context.get('min_length')}"
                if kind == "too_short"
                else f"at most {context.get('max_length')}"
            )
        text = f"must hold {count} entries"
    elif kind == "literal_error":
        text = f"must be one of [{str(context.get('expected', '')).replace(' or ', ', ')}]"
    elif kind == "value_error":
        text = str(context.get("error", error["msg"]))
        if isinstance(given, dict) or "got" in text:
            return loc, text
    elif kind in _KIND_WORDS:
        text = f"must be {_KIND_WORDS[kind]}"
    else:
        text = str(error["msg"]).replace("Input should be", "must be")
    return loc, f"{text}; got {_show(given)}"


def _required(loc: tuple[Any, ...], data: dict[str, Any]) -> list[str]:
    model: type[BaseModel] | None = None
    if not loc:
        model = TaskFileModel
    elif loc[:2] == ("controller", "posture"):
        model = PostureModel
    elif loc[0] == "reference":
        reference = data.get("reference")
        kind = reference.get("type") if isinstance(reference, dict) else None
        model = REFERENCE_MODELS.get(kind) if isinstance(kind, str) else None
    if model is None:
        return []
    return [name for name, field in model.model_fields.items() if field.is_required()]


def _check_options(data: dict[str, Any], source: str) -> None:
    """Keys of `controller` that its type does not take (e.g. damping for pinv) are errors."""
    controller = data.get("controller")
    if not isinstance(controller, dict):
        return
    kind = controller.get("type", "qp")
    if kind not in OPTIONS:
        return  # the schema reports the type
    allowed = [*COMMON_CONTROLLER_KEYS, *OPTIONS[kind]]
    for key in controller:
        if key in ControllerModel.model_fields and key not in allowed:
            raise TaskFileError(
                f"{source}: controller.{key}: not an option of controller type {kind!r}; its keys: {allowed}"
            )


def validate(data: dict[str, Any], source: str) -> TaskFileModel:
    """The task file's mapping checked against the schema, or TaskFileError (the first problem)."""
    _check_options(data, source)
    try:
        return TaskFileModel.model_validate(data)
    except ValidationError as failure:
        errors = failure.errors()
        loc, text = _message(errors[0], data)
        more = f" (and {len(errors) - 1} more problem{'s' if len(errors) > 2 else ''})" if len(errors) > 1 else ""
        raise TaskFileError(f"{source}: {_path_text(loc)}: {text}{more}") from None


def _length(source: str, key: str, values: list[float], allowed: tuple[int, ...], what: str) -> np.ndarray:
    if len(values) not in allowed:
        wanted = " or ".join(str(a) for a in allowed)
        raise TaskFileError(f"{source}: {key}: must hold {wanted} entries ({what}); got {len(values)}: {_show(values)}")
    return np.array(values, dtype=np.float64)


def _robot(model: TaskFileModel, folder: Path, source: str) -> SerialArm:
    if model.robot == "lynx":
        base: SerialArm = lynx()
    else:
        spec = model.robot if isinstance(model.robot, RobotFileModel) else RobotFileModel(file=model.robot)
        try:  # the path as written (not resolved): a link's own ending names the format
            base = load_arm(folder / spec.file, spec.end_effector)
        except ArmFileError as error:
            raise TaskFileError(f"{source}: robot: {error}") from None
    limits = model.limits
    if limits is None:
        return base
    n = base.n
    q_min = base.q_min if limits.q_min is None else _length(source, "limits.q_min", limits.q_min, (n,), "[rad]")
    q_max = base.q_max if limits.q_max is None else _length(source, "limits.q_max", limits.q_max, (n,), "[rad]")
    dq_max: Any = base.dq_max
    if isinstance(limits.dq_max, list):
        dq_max = _length(source, "limits.dq_max", limits.dq_max, (n,), "[rad/s], one per joint")
    elif limits.dq_max is not None:
        dq_max = limits.dq_max
    try:
        return base.with_limits(q_min, q_max, dq_max)
    except LynxQPError as error:
        raise TaskFileError(f"{source}: limits: {error}") from None


def _reference(model: TaskFileModel, robot: SerialArm, start: np.ndarray, source: str) -> Reference:
    spec = model.reference
    p0 = robot.fk(start)[:3, 3]
    if isinstance(spec, HoldReference):
        return Hold(p0)
    if isinstance(spec, LineReference):
        if spec.to is not None:
            return Line.to(p0, spec.to, model.duration)
        return Line(p0, spec.velocity or [0.0, 0.0, 0.0])
    if isinstance(spec, CircleReference):
        return Circle(spec.center, spec.radius, spec.normal, spec.period, p0)
    if isinstance(spec, WaypointsReference):
        return Waypoints(p0, spec.points, spec.times, spec.interpolation)
    dq = _length(source, "reference.dq", spec.dq, (robot.n,), "[rad/s], one per joint")
    return JointVelocity(robot, start, dq)


def _controller(model: ControllerModel, robot: SerialArm, source: str, ddq_max: Any = None) -> ControllerSpec:
    options: dict[str, Any] = {}
    if model.type == "qp" and model.rest is not False:
        if model.rest is None:  # the zero configuration, clipped into the limits
            options["rest"] = np.clip(np.zeros(robot.n), robot.q_min, robot.q_max)
        else:
            options["rest"] = _length(source, "controller.rest", model.rest, (robot.n,), "[rad]")
    if isinstance(model.damping, AdaptiveDampingModel):
        options["damping"] = AdaptiveDamping(**model.damping.model_dump(exclude_none=True))
    elif isinstance(model.damping, (int, float)):
        options["damping"] = float(model.damping)
    elif model.damping is None and model.type == "dls":
        options["damping"] = 0.05
    if model.solver is not None:
        options["solver"] = model.solver
    if model.position_gain is not None:
        options["position_gain"] = model.position_gain
    if isinstance(model.guide, GuideModel):
        try:
            options["guide"] = GuideTask(**model.guide.model_dump(exclude_none=True))
        except LynxQPError as error:
            raise TaskFileError(f"{source}: controller.guide: {error}") from None
    elif model.guide is not None:
        options["guide"] = model.guide
    if model.frame is not None:
        options["frame"] = model.frame
    if model.posture is not None:
        q_rest = _length(source, "controller.posture.q", model.posture.q, (robot.n,), "[rad]")
        options["posture"] = PostureTask(q_rest, **model.posture.model_dump(exclude_none=True, exclude={"q"}))
    if model.type == "qp" and ddq_max is not None:
        options["ddq_max"] = ddq_max
    return ControllerSpec(model.type, model.closed_loop, model.gain, model.feedforward, options)


def _ddq_max(model: TaskFileModel, robot: SerialArm, source: str) -> Any:
    """limits.ddq_max as a float or an (n,) array [rad/s^2], or None."""
    value = None if model.limits is None else model.limits.ddq_max
    if isinstance(value, list):
        return _length(source, "limits.ddq_max", value, (robot.n,), "[rad/s^2], one per joint")
    return value


def _check_start(source: str, robot: SerialArm, start: np.ndarray, given: bool) -> None:
    """A start outside the joint limits is an error naming the joint, the value and the limits."""
    outside = np.flatnonzero((start < robot.q_min) | (start > robot.q_max))
    if len(outside) == 0:
        return
    i = int(outside[0])
    unit = "m" if robot.prismatic[i] else "rad"
    where = f"start[{i}]" if given else "start"
    value = f"{start[i]:g}" if given else f"not given, and the default 0 of joint {i}"
    raise TaskFileError(
        f"{source}: {where}: {value} is outside joint {i} ({robot.joint_names[i]})'s limits "
        f"[{robot.q_min[i]:g}, {robot.q_max[i]:g}] [{unit}]; give a start inside them"
    )


def load_task(
    path: str | Path, controller: str | None = None, duration: float | None = None
) -> tuple[Scenario, list[str]]:
    """The scenario of task file `path`, and notes for the user (options dropped by `controller`).

    controller: overrides the file's controller type (its options that the new type does
    not take are dropped and named in the notes). duration: overrides the file's duration [s]
    (checked like it; a line's `to` is then reached at the new duration).
    """
    path = Path(path)
    source = str(path)
    data = read_task_data(path)
    notes: list[str] = []
    if duration is not None:
        data["duration"] = duration
    if controller is not None:
        dropped = override_controller(data, controller)
        if dropped:
            notes.append(f"note: --controller {controller}: ignoring the file's controller options {dropped}")
    model = validate(data, source)
    robot = _robot(model, path.parent, source)
    n = robot.n
    units = "[rad], [m] for a prismatic joint" if robot.prismatic.any() else "[rad]"
    start = np.zeros(n) if model.start is None else _length(source, "start", model.start, (n, n + 1), units)[:n]
    _check_start(source, robot, start, given=model.start is not None)
    steps = model.duration / model.dt
    if steps > MAX_STEPS:
        raise TaskFileError(
            f"{source}: duration: {model.duration} s at dt {model.dt} s is {steps:.3g} steps; at most {MAX_STEPS:,}"
        )
    weights = np.array([0.0 if w is None else w for w in model.weights])
    reference = _reference(model, robot, start, source)
    kind = model.controller.type
    if model.limits is not None and model.limits.ddq_max is not None and kind != "qp":
        notes.append(f"note: limits.ddq_max: only the qp controller has an acceleration limit; {kind} runs without it")
    if kind == "qp" and isinstance(model.controller.damping, float) and model.controller.rest is not False:
        notes.append(
            "note: controller.damping: with a constant damping the rest pull is off (it acts near singularities, "
            "which only the adaptive damping measures); write damping: adaptive to keep it, or rest: false"
        )
    if isinstance(reference, JointVelocity) and controller is not None:
        notes.append("note: --controller: a joint_velocity reference drives the joints itself; no controller is used")
    scenario = Scenario(
        name=model.name or path.stem,
        robot=robot,
        start=start,
        dt=model.dt,
        duration=model.duration,
        reference=reference,
        weights=weights,
        controller=_controller(model.controller, robot, source, _ddq_max(model, robot, source)),
        plant=model.plant,
        benchmark=None if model.benchmark is None else BenchmarkSpec(**model.benchmark.model_dump()),
    )
    returns_at = model.benchmark.returns_at if model.benchmark is not None else None
    if duration is None and returns_at is not None and returns_at > model.duration:
        raise TaskFileError(
            f"{source}: benchmark.returns_at: must be <= the duration ({model.duration} s); got {returns_at}"
        )
    return scenario, notes
