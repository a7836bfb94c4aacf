"""The step interface every controller keeps, and the task-file keys every controller type takes.

A controller is built once for a robot, a control period dt [s], 6 per-axis task weights
(vx vy vz wx wy wz, 0 = unconstrained), closed or open loop and a gain [1/s]; then
`step(q, target, twist_ff)` gives the joint velocity dq (n,) [rad/s] and a status string for
configuration q (n,) [rad], reference pose target (4, 4) and feed-forward twist (6,)
[m/s, rad/s], base frame. Closed loop commands xi* = twist_ff + gain [p* - p; log(R* R^T)];
open loop (the course's) commands twist_ff alone. Inputs come from the rollout, already
checked: nothing is validated per step.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, ClassVar, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pydantic import Field

from .._checks import as_bounded, as_weights
from .._fields import FileModel
from ..arm import SerialArm
from ..kinematics import frame_pose_jacobian
from ..lie import pose_error
from ..qp.tasks import MAX_GAIN

FloatArray = NDArray[np.float64]

_NO_OFFSET = np.zeros(3)
_NO_OFFSET.flags.writeable = False
DEFAULT_GAIN = 10.0
"""The loop's gain [1/s] when none is given (make_controller and a task file's controller.gain)."""


class Controller:
    """Common part: weights, the loop closure and the step interface."""

    name = "controller"

    def __init__(self, robot: SerialArm, dt: float, weights: ArrayLike, closed_loop: bool, gain: float) -> None:
        self.robot = robot
        self.dt = float(dt)
        self.weights = as_weights(weights).copy()
        self.closed_loop = bool(closed_loop)
        self.gain = as_bounded("gain", gain, MAX_GAIN, " [1/s]")

    def command(self, T: FloatArray, target: FloatArray, twist_ff: FloatArray) -> FloatArray:
        """The commanded twist xi* (6,) [m/s, rad/s] at end-effector pose T (4, 4)."""
        if self.closed_loop:
            return pose_error(T, target, self.gain) + twist_ff
        return twist_ff

    def step(self, q: FloatArray, target: FloatArray, twist_ff: FloatArray) -> tuple[FloatArray, str]:
        """(dq (n,) [rad/s], status) for configuration q (n,) [rad]."""
        raise NotImplementedError

    def reset(self) -> None:
        """Forget any state kept between steps (called before a rollout)."""


class RowController(Controller):
    """Least squares over the weighted rows: A = W_k J_k, b = W_k xi*_k (k: weight > 0; at least
    one, as_weights refuses all zero)."""

    def __init__(self, robot: SerialArm, dt: float, weights: ArrayLike, closed_loop: bool, gain: float) -> None:
        super().__init__(robot, dt, weights, closed_loop, gain)
        self._rows = np.flatnonzero(self.weights > 0)
        self._row_weights = self.weights[self._rows]

    def step(self, q: FloatArray, target: FloatArray, twist_ff: FloatArray) -> tuple[FloatArray, str]:
        T, J = frame_pose_jacobian(self.robot.chain.table, q, self.robot.n, _NO_OFFSET)
        xi = self.command(T, target, twist_ff)
        A = J[self._rows] * self._row_weights[:, None]
        return self._solve(A, xi[self._rows] * self._row_weights), "ok"

    def _solve(self, A: FloatArray, b: FloatArray) -> FloatArray:
        raise NotImplementedError


def rotation(rotation_vector: FloatArray) -> FloatArray:
    """Rodrigues: the rotation matrix (3, 3) of a rotation vector (3,) [rad]."""
    angle = math.sqrt(float(rotation_vector @ rotation_vector))
    if angle < 1e-12:
        return np.eye(3)
    k = rotation_vector / angle
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


class ControllerOptions(FileModel):
    """A task file's `controller:` mapping: the keys every type takes. A controller type's own
    keys are the fields of its subclass (with `type: Literal[its name]`), and its
    `factory_options` turns them into the factory's keyword options."""

    type: str
    closed_loop: bool = True
    gain: Annotated[float, Field(ge=0, le=MAX_GAIN)] = DEFAULT_GAIN
    feedforward: Literal["secant", "analytic"] = "secant"

    accelerations: ClassVar[bool] = False
    """Whether the type takes limits.ddq_max (its factory's `ddq_max` option) [rad/s^2]."""

    def factory_options(self, robot: SerialArm, source: str) -> dict[str, Any]:
        """The factory's keyword options for `robot`; errors are TaskFileError naming `source`."""
        return {}

    def notes(self) -> list[str]:
        """Lines telling the user how this choice of keys behaves (for example an option that
        switches another off); empty by default."""
        return []
