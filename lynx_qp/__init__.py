"""lynx-qp: QP-based differential inverse kinematics for the Lynx arm and any serial arm (DH, URDF, MJCF)."""

from __future__ import annotations

import importlib
import importlib.util
import sys
import types
from typing import TYPE_CHECKING, Any

from . import _interrupt  # first: a Ctrl-C while the command starts is one line too  # noqa: F401

if TYPE_CHECKING:  # the names, for type checkers (at run time: __getattr__ below)
    from .arm import DEFAULT_DQ_MAX, ArmSource, SerialArm
    from .collision import Box, Capsule, Cylinder, HalfSpace, Sphere
    from .configuration import Configuration
    from .exceptions import (
        ArmFileError,
        InfeasibleError,
        InvalidInputError,
        LynxQPError,
        SolverNotFoundError,
        TaskFileError,
    )
    from .ik import IKResult, solve_ik
    from .kinematics import Chain
    from .lynx import LynxArm, lynx
    from .qp import (
        AdaptiveDamping,
        ConstantDamping,
        Constraints,
        FrameTask,
        GuideTask,
        JointLimits,
        Limit,
        PostureTask,
        QPController,
        RestPostureTask,
        Solution,
        StackedQP,
        Status,
        StepState,
        Task,
        available_solvers,
        stack,
    )
    from .qp.step import step
    from .robots import arm_from_dict, load_arm
    from .singularity import condition_number, manipulability, numerical_rank, select_rows, singular_values
    from .velocity import dls_velocity, fk_velocity, ik_velocity

__version__ = "0.1.0"

_HOMES = {
    "AdaptiveDamping": ".qp",
    "ArmFileError": ".exceptions",
    "ArmSource": ".arm",
    "Box": ".collision",
    "Capsule": ".collision",
    "Chain": ".kinematics",
    "Configuration": ".configuration",
    "ConstantDamping": ".qp",
    "Constraints": ".qp",
    "Cylinder": ".collision",
    "DEFAULT_DQ_MAX": ".arm",
    "FrameTask": ".qp",
    "GuideTask": ".qp",
    "HalfSpace": ".collision",
    "IKResult": ".ik",
    "InfeasibleError": ".exceptions",
    "InvalidInputError": ".exceptions",
    "JointLimits": ".qp",
    "Limit": ".qp",
    "LynxArm": ".lynx",
    "LynxQPError": ".exceptions",
    "PostureTask": ".qp",
    "QPController": ".qp",
    "RestPostureTask": ".qp",
    "SerialArm": ".arm",
    "Solution": ".qp",
    "SolverNotFoundError": ".exceptions",
    "Sphere": ".collision",
    "StackedQP": ".qp",
    "Status": ".qp",
    "StepState": ".qp",
    "Task": ".qp",
    "TaskFileError": ".exceptions",
    "arm_from_dict": ".robots",
    "available_solvers": ".qp",
    "condition_number": ".singularity",
    "dls_velocity": ".velocity",
    "fk_velocity": ".velocity",
    "ik_velocity": ".velocity",
    "load_arm": ".robots",
    "lynx": ".lynx",
    "manipulability": ".singularity",
    "numerical_rank": ".singularity",
    "select_rows": ".singularity",
    "singular_values": ".singularity",
    "solve_ik": ".ik",
    "stack": ".qp",
    "step": ".qp.step",
}
"""Where each public name lives: it is imported when first used, so `import lynx_qp` (and the
command line's --help) stays light while numba and the kernels load on demand."""


def __getattr__(name: str) -> Any:
    home = _HOMES.get(name)
    if home is None:  # a submodule (lq.lie, lq.qp, ...), imported on first use as well
        if name.startswith("_") or importlib.util.find_spec(f"{__name__}.{name}") is None:
            raise AttributeError(f"module 'lynx_qp' has no attribute {name!r}")
        return importlib.import_module(f".{name}", __name__)
    value = getattr(importlib.import_module(home, __name__), name)
    globals()[name] = value  # the next look-up is a plain module attribute
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_HOMES])


class _Package(types.ModuleType):
    """The package's module type: importing the submodule lynx_qp.lynx must not replace the
    function lq.lynx (Python sets a submodule as its parent's attribute once loaded)."""

    def __setattr__(self, name: str, value: Any) -> None:
        if name in _HOMES and isinstance(value, types.ModuleType):
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


__all__ = [
    "DEFAULT_DQ_MAX",
    "AdaptiveDamping",
    "ArmFileError",
    "ArmSource",
    "Box",
    "Capsule",
    "Chain",
    "Configuration",
    "ConstantDamping",
    "Constraints",
    "Cylinder",
    "FrameTask",
    "GuideTask",
    "HalfSpace",
    "IKResult",
    "InfeasibleError",
    "InvalidInputError",
    "JointLimits",
    "Limit",
    "LynxArm",
    "LynxQPError",
    "PostureTask",
    "QPController",
    "RestPostureTask",
    "SerialArm",
    "Solution",
    "SolverNotFoundError",
    "Sphere",
    "StackedQP",
    "Status",
    "StepState",
    "Task",
    "TaskFileError",
    "arm_from_dict",
    "available_solvers",
    "condition_number",
    "dls_velocity",
    "fk_velocity",
    "ik_velocity",
    "load_arm",
    "lynx",
    "manipulability",
    "numerical_rank",
    "select_rows",
    "singular_values",
    "solve_ik",
    "stack",
    "step",
]
