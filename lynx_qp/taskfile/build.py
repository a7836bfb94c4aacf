"""A task file read and turned into its scenario: the robot with its limits, the start, the
reference, the controller spec, the plant; notes for the user on choices that change behaviour."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .._fields import show, sized
from .._text import read_file_text
from .._yaml import parse
from ..arm import SerialArm
from ..controllers import CONTROLLER_TYPES, ControllerOptions
from ..exceptions import ArmFileError, LynxQPError, TaskFileError
from ..lynx import lynx
from ..robots import load_arm
from ..rollout import BenchmarkSpec, ControllerSpec, Scenario
from ..trajectories import JointVelocity
from .errors import option_owner_keys, validate
from .schema import MAX_STEPS, RobotFileModel, TaskFileBase, task_file_model


def read_task_data(path: Path) -> dict[str, Any]:
    """The parsed YAML mapping of a task file, or TaskFileError naming the file."""
    text = read_file_text(path, "task file", "a task file is YAML text", TaskFileError)
    data = parse(text, str(path), TaskFileError)
    keys = list(task_file_model().model_fields)
    if data is None:
        raise TaskFileError(f"{path}: the file is empty; a task file is a mapping with keys {keys}")
    if not isinstance(data, dict):
        raise TaskFileError(f"{path}: expected a mapping with keys {keys}; got a {type(data).__name__}: {show(data)}")
    return data


def override_controller(data: dict[str, Any], kind: str) -> list[str]:
    """Set data's controller.type to `kind` in place; drop (and return) the options it lacks."""
    if kind not in CONTROLLER_TYPES:
        raise TaskFileError(f"--controller: must be one of {list(CONTROLLER_TYPES)}; got {kind!r}")
    controller = data.get("controller", {})
    if not isinstance(controller, dict):
        return []  # not a mapping (null, a list, false): the schema reports it
    allowed = set(CONTROLLER_TYPES[kind].options.model_fields)
    dropped = sorted(key for key in controller if key not in allowed and key in option_owner_keys())
    data["controller"] = {**{k: v for k, v in controller.items() if k not in dropped}, "type": kind}
    return dropped


def _robot(model: TaskFileBase, folder: Path, source: str) -> SerialArm:
    arm = _limited_robot(model, folder, source)
    if model.tool is None:
        return arm
    try:
        return arm.with_tool(model.tool.pose())
    except LynxQPError as error:
        raise TaskFileError(f"{source}: tool: {error}") from None


def _limited_robot(model: TaskFileBase, folder: Path, source: str) -> SerialArm:
    """The task file's arm with its `limits` (the tool not yet)."""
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
    q_min = base.q_min if limits.q_min is None else sized(source, "limits.q_min", limits.q_min, (n,), "[rad]")
    q_max = base.q_max if limits.q_max is None else sized(source, "limits.q_max", limits.q_max, (n,), "[rad]")
    dq_max: Any = base.dq_max
    if isinstance(limits.dq_max, list):
        dq_max = sized(source, "limits.dq_max", limits.dq_max, (n,), "[rad/s], one per joint")
    elif limits.dq_max is not None:
        dq_max = limits.dq_max
    try:
        return base.with_limits(q_min, q_max, dq_max)
    except LynxQPError as error:
        raise TaskFileError(f"{source}: limits: {error}") from None


def _ddq_max(model: TaskFileBase, robot: SerialArm, source: str) -> Any:
    """limits.ddq_max as a float or an (n,) array [rad/s^2], or None."""
    value = None if model.limits is None else model.limits.ddq_max
    if isinstance(value, list):
        return sized(source, "limits.ddq_max", value, (robot.n,), "[rad/s^2], one per joint")
    return value


def _controller(options: ControllerOptions, robot: SerialArm, source: str, ddq_max: Any = None) -> ControllerSpec:
    factory_options = options.factory_options(robot, source)
    if options.accelerations and ddq_max is not None:
        factory_options["ddq_max"] = ddq_max
    return ControllerSpec(options.type, options.closed_loop, options.gain, options.feedforward, factory_options)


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


def _notes(model: TaskFileBase, overridden: bool, joint_velocity: bool) -> list[str]:
    options = model.controller
    notes = options.notes()
    if model.limits is not None and model.limits.ddq_max is not None and not options.accelerations:
        takers = [name for name, entry in CONTROLLER_TYPES.items() if entry.options.accelerations]
        notes.append(
            f"note: limits.ddq_max: only the {' and '.join(takers)} controller has an acceleration limit; "
            f"{options.type} runs without it"
        )
    if joint_velocity and overridden:
        notes.append("note: --controller: a joint_velocity reference drives the joints itself; no controller is used")
    return notes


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
    start = np.zeros(n) if model.start is None else sized(source, "start", model.start, (n, n + 1), units)[:n]
    _check_start(source, robot, start, given=model.start is not None)
    steps = model.duration / model.dt
    if steps > MAX_STEPS:
        raise TaskFileError(
            f"{source}: duration: {model.duration} s at dt {model.dt} s is {steps:.3g} steps; at most {MAX_STEPS:,}"
        )
    weights = np.array([0.0 if w is None else w for w in model.weights])
    weighted = int(np.count_nonzero(weights))
    if getattr(model.controller, "scaling", None) == "direction" and weighted > n:
        raise TaskFileError(
            f"{source}: controller.scaling: 'direction' meets the weighted axes exactly, and the {n} joints of "
            f"{robot.name} meet at most {n} at once; weights {model.weights} weight {weighted}: weight at most {n} "
            "(0 or null leaves an axis free)"
        )
    reference = model.reference.build(robot, start, model.duration, source)
    notes.extend(_notes(model, controller is not None, isinstance(reference, JointVelocity)))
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
