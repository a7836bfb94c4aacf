"""lynx-qp: QP-based differential inverse kinematics for the Lynx arm and any serial arm (DH, URDF, MJCF)."""

from . import _interrupt  # first: a Ctrl-C while the command starts is one line too  # noqa: F401
from .arm import DEFAULT_DQ_MAX, ArmSource, SerialArm
from .exceptions import (
    ArmFileError,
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
    GuideTask,
    Limit,
    PostureTask,
    QPController,
    Solution,
    StackedQP,
    StepState,
    Task,
    available_solvers,
    stack,
)
from .robots import arm_from_dict, load_arm
from .singularity import condition_number, manipulability, numerical_rank, select_rows, singular_values
from .velocity import dls_velocity, fk_velocity, ik_velocity

__version__ = "0.1.0"

__all__ = [
    "DEFAULT_DQ_MAX",
    "AdaptiveDamping",
    "ArmFileError",
    "ArmSource",
    "Chain",
    "ConstantDamping",
    "Constraints",
    "GuideTask",
    "IKResult",
    "InvalidInputError",
    "Limit",
    "LynxArm",
    "LynxQPError",
    "PostureTask",
    "QPController",
    "SerialArm",
    "Solution",
    "SolverNotFoundError",
    "StackedQP",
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
]
