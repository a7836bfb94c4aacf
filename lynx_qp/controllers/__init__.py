"""Controllers behind one step interface (the course's pinv, DLS, the QP and mink), and the
registry that names them.

The registry is the one place a controller type is listed: its name, its factory, the schema
of its task-file keys and a one-line description. The task-file schema, `lynx-qp run
--controller`, the CLI's help and the benchmark all read it, so a new controller is one new
module (a Controller subclass and a ControllerOptions subclass) plus one line below.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from numpy.typing import ArrayLike

from ..arm import SerialArm
from ..exceptions import InvalidInputError
from .base import DEFAULT_GAIN, Controller, ControllerOptions, RowController, rotation
from .dls import DLSController, DLSOptions
from .mink import MinkController, MinkOptions
from .pinv import PinvController, PinvOptions
from .qp import QPOptions, QPStepController


@dataclass(frozen=True)
class ControllerType:
    """One registry entry: `factory(robot, dt, weights, closed_loop, gain, **options)` builds
    the controller; `options` is the schema of its task-file keys (a ControllerOptions
    subclass whose `type` is the entry's name); `description` one line for help texts."""

    factory: Any
    options: type[ControllerOptions]
    description: str


CONTROLLER_TYPES: dict[str, ControllerType] = {
    "pinv": ControllerType(PinvController, PinvOptions, "the course's IK velocity (pseudo-inverse), no limits"),
    "dls": ControllerType(DLSController, DLSOptions, "damped least squares with a constant lambda, no limits"),
    "qp": ControllerType(QPStepController, QPOptions, "lynx-qp's QP (adaptive damping, hard limits, the reach guide)"),
    "mink": ControllerType(MinkController, MinkOptions, "mink's QP IK on the MuJoCo model of the arm (a peer)"),
}
"""Every controller type by name, in the order of tables and plots."""

DEFAULT_CONTROLLER = "qp"
"""The type of a task file's controller when it names none."""

CONTROLLERS = tuple(CONTROLLER_TYPES)
"""The built-in controller names (taken at import; CONTROLLER_TYPES is the live registry, which
make_controller, task files and the benchmark read)."""


def make_controller(
    kind: str,
    robot: SerialArm,
    dt: float,
    weights: ArrayLike,
    *,
    closed_loop: bool = True,
    gain: float = DEFAULT_GAIN,
    options: dict[str, Any] | None = None,
) -> Controller:
    """The controller named `kind` (one of CONTROLLERS) with its factory's keyword options:
    dls: damping; qp: QPController's options (damping, solver, position_gain, ddq_max, posture,
    rest, guide, frame); mink: damping, solver."""
    entry = CONTROLLER_TYPES.get(kind)
    if entry is None:
        raise InvalidInputError(f"controller must be one of {list(CONTROLLER_TYPES)}; got {kind!r}")
    controller: Controller = entry.factory(robot, dt, weights, closed_loop, gain, **(options or {}))
    return controller


__all__ = [
    "CONTROLLERS",
    "CONTROLLER_TYPES",
    "DEFAULT_CONTROLLER",
    "DEFAULT_GAIN",
    "Controller",
    "ControllerOptions",
    "ControllerType",
    "DLSController",
    "MinkController",
    "PinvController",
    "QPStepController",
    "RowController",
    "make_controller",
    "rotation",
]
