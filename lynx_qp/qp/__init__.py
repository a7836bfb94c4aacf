"""The QP controller: tasks emit objective terms, limits emit bounds, solvers see only matrices."""

from .base import Constraints, Limit, StackedQP, StepState, Task, stack
from .controller import QPController, Solution
from .damping import AdaptiveDamping, ConstantDamping
from .limits import JointLimits
from .solvers import available_solvers
from .tasks import GuideTask, PoseTask, PostureTask, RestPostureTask, TwistTask, orientation_error

__all__ = [
    "AdaptiveDamping",
    "ConstantDamping",
    "Constraints",
    "GuideTask",
    "JointLimits",
    "Limit",
    "PoseTask",
    "PostureTask",
    "QPController",
    "RestPostureTask",
    "Solution",
    "StackedQP",
    "StepState",
    "Task",
    "TwistTask",
    "available_solvers",
    "orientation_error",
    "stack",
]
