"""lynx-qp: QP-based differential inverse kinematics for the Lynx arm and any serial arm (DH, URDF, MJCF)."""

from . import _interrupt  # first: a Ctrl-C while the command starts is one line too  # noqa: F401
from .arm import DEFAULT_DQ_MAX, ArmSource, SerialArm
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

__all__ = [
    "DEFAULT_DQ_MAX",
    "AdaptiveDamping",
    "ArmFileError",
    "ArmSource",
    "Chain",
    "Configuration",
    "ConstantDamping",
    "Constraints",
    "FrameTask",
    "GuideTask",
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
