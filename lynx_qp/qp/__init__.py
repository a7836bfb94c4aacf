"""The QP step: tasks emit objective terms, limits emit bounds and rows, solvers see only matrices.

The pure step is `lynx_qp.qp.step.step` (lq.step); the module keeps its name here.
"""

from ..lie import orientation_error
from .base import Constraints, Limit, Parameters, StackedQP, StepState, Task, stack
from .controller import QPController
from .damping import AdaptiveDamping, ConstantDamping
from .limits import JointLimits
from .solution import Solution, Status
from .solvers import available_solvers
from .tasks import FrameTask, GuideTask, PostureTask, RestPostureTask

__all__ = [
    "AdaptiveDamping",
    "ConstantDamping",
    "Constraints",
    "FrameTask",
    "GuideTask",
    "JointLimits",
    "Limit",
    "Parameters",
    "PostureTask",
    "QPController",
    "RestPostureTask",
    "Solution",
    "StackedQP",
    "Status",
    "StepState",
    "Task",
    "available_solvers",
    "orientation_error",
    "stack",
]
