"""Controllers behind one step interface: the course's pinv, DLS, the QP and mink.

Every controller is built once for a robot, a control period dt [s], 6 per-axis task weights
(vx vy vz wx wy wz, 0 = unconstrained), closed or open loop and a gain [1/s]; then
`step(q, target, twist_ff)` gives the joint velocity dq (n,) [rad/s] and a status string for
configuration q (n,) [rad], reference pose target (4, 4) and feed-forward twist (6,)
[m/s, rad/s], base frame. Closed loop commands xi* = twist_ff + gain [p* - p; log(R* R^T)];
open loop (the course's) commands twist_ff alone. Inputs come from the rollout, already
checked: nothing is validated per step.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._checks import as_bounded
from .arm import SerialArm
from .exceptions import InvalidInputError
from .qp import QPController
from .qp.damping import MAX_DAMPING
from .qp.tasks import MAX_GAIN, PoseTask, as_weights

FloatArray = NDArray[np.float64]

CONTROLLERS = ("pinv", "dls", "qp", "mink")
"""Names accepted by `make_controller` (and a task file's controller.type)."""


class Controller:
    """Common part: weights, the loop closure and the step interface."""

    name = "controller"

    def __init__(self, robot: SerialArm, dt: float, weights: ArrayLike, closed_loop: bool, gain: float) -> None:
        self.robot = robot
        self.dt = float(dt)
        self.weights = as_weights(weights).copy()
        self.closed_loop = bool(closed_loop)
        self.gain = as_bounded("gain", gain, MAX_GAIN, " [1/s]")
        self._pose_task = PoseTask(self.gain)

    def command(self, T: FloatArray, target: FloatArray, twist_ff: FloatArray) -> FloatArray:
        """The commanded twist xi* (6,) [m/s, rad/s] at end-effector pose T (4, 4)."""
        if self.closed_loop:
            return self._pose_task.compute_twist(T, target, twist_ff)
        return twist_ff

    def step(self, q: FloatArray, target: FloatArray, twist_ff: FloatArray) -> tuple[FloatArray, str]:
        """(dq (n,) [rad/s], status) for configuration q (n,) [rad]."""
        raise NotImplementedError

    def reset(self) -> None:
        """Forget any state kept between steps (called before a rollout)."""


class _RowController(Controller):
    """Least squares over the weighted rows: A = W_k J_k, b = W_k xi*_k (k: weight > 0)."""

    def __init__(self, robot: SerialArm, dt: float, weights: ArrayLike, closed_loop: bool, gain: float) -> None:
        super().__init__(robot, dt, weights, closed_loop, gain)
        self._rows = np.flatnonzero(self.weights > 0)
        self._row_weights = self.weights[self._rows]

    def step(self, q: FloatArray, target: FloatArray, twist_ff: FloatArray) -> tuple[FloatArray, str]:
        if len(self._rows) == 0:
            return np.zeros(self.robot.n), "ok"
        T, J = self.robot._fk_jacobian_unchecked(q)
        xi = self.command(T, target, twist_ff)
        A = J[self._rows] * self._row_weights[:, None]
        return self._solve(A, xi[self._rows] * self._row_weights), "ok"

    def _solve(self, A: FloatArray, b: FloatArray) -> FloatArray:
        raise NotImplementedError


class PinvController(_RowController):
    """The course's IK velocity: dq = pinv(W_k J_k) W_k xi*_k; with weights of 0 and 1 it is
    exactly `ik_velocity` with the zero-weight axes NaN. No limits."""

    name = "pinv"

    def _solve(self, A: FloatArray, b: FloatArray) -> FloatArray:
        return np.asarray(np.linalg.pinv(A) @ b)


class DLSController(_RowController):
    """Damped least squares: dq = A^T (A A^T + lambda^2 I)^-1 b, lambda = `damping` (default
    0.05, in the units of J). No limits."""

    name = "dls"

    def __init__(
        self, robot: SerialArm, dt: float, weights: ArrayLike, closed_loop: bool, gain: float, damping: float = 0.05
    ) -> None:
        super().__init__(robot, dt, weights, closed_loop, gain)
        self.damping = as_bounded("damping", damping, MAX_DAMPING)
        self._damping_matrix = self.damping**2 * np.eye(len(self._rows))

    def _solve(self, A: FloatArray, b: FloatArray) -> FloatArray:
        return np.asarray(A.T @ np.linalg.solve(A @ A.T + self._damping_matrix, b))


class QPStepController(Controller):
    """lynx-qp's QPController (damping, hard velocity and position limits) with the same
    weights; closed loop through `track`, open loop through `solve`. Options (damping,
    solver, position_gain, ddq_max, posture) go to QPController."""

    name = "qp"

    def __init__(
        self,
        robot: SerialArm,
        dt: float,
        weights: ArrayLike,
        closed_loop: bool,
        gain: float,
        **options: Any,
    ) -> None:
        super().__init__(robot, dt, weights, closed_loop, gain)
        self.qp = QPController(robot, dt, weights=self.weights, tracking_gain=self.gain, **options)

    def step(self, q: FloatArray, target: FloatArray, twist_ff: FloatArray) -> tuple[FloatArray, str]:
        if self.closed_loop:
            solution = self.qp.track(q, target, twist_ff)
        else:
            solution = self.qp.solve(q, twist_ff[:3], twist_ff[3:])
        return solution.dq, solution.status

    def reset(self) -> None:
        self.qp.reset()


def _rotation(rotation_vector: FloatArray) -> FloatArray:
    """Rodrigues: the rotation matrix (3, 3) of a rotation vector (3,) [rad]."""
    angle = math.sqrt(float(rotation_vector @ rotation_vector))
    if angle < 1e-12:
        return np.eye(3)
    k = rotation_vector / angle
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


class MinkController(Controller):
    """mink's solve_ik on the MuJoCo model of the same arm, with the same limits and dt.

    Each step the commanded twist xi* (the same loop closure as the others) becomes mink's
    frame target T(t + dt) = [exp(omega* dt) R, p + v* dt], so that mink's frame task (gain 1)
    asks for exactly xi*. mink weighs its frame task per axis of the tool frame, not the base
    frame: position costs = weights[:3] (the same when the three are equal), orientation costs
    = weights[3:] applied to the tool axes. Limits: mink's ConfigurationLimit (its default
    gain 0.95) and VelocityLimit at the robot's dq_max. damping: mink's Levenberg-Marquardt
    damping (default 1e-6, the same as lynx-qp's damping floor squared). A step for which mink
    finds no solution gives dq = 0 and status "no_solution".
    """

    name = "mink"

    def __init__(
        self,
        robot: SerialArm,
        dt: float,
        weights: ArrayLike,
        closed_loop: bool,
        gain: float,
        damping: float = 1e-6,
        solver: str = "daqp",
    ) -> None:
        super().__init__(robot, dt, weights, closed_loop, gain)
        import mink

        from .mujoco_model import END_EFFECTOR_SITE, build_model
        from .qp.solvers import available_solvers

        self._mink = mink
        from qpsolvers.warnings import SparseConversionWarning

        self._sparse_warning = SparseConversionWarning
        if solver not in available_solvers():
            raise InvalidInputError(f"mink solver must be one of {available_solvers()}; got {solver!r}")
        self.solver = solver
        self.damping = as_bounded("damping", damping, MAX_DAMPING)
        self._model = build_model(robot)
        self._configuration = mink.Configuration(self._model)
        self._site = END_EFFECTOR_SITE
        self._task = mink.FrameTask(
            END_EFFECTOR_SITE, "site", position_cost=self.weights[:3], orientation_cost=self.weights[3:], gain=1.0
        )
        speeds = {name: float(limit) for name, limit in zip(robot.joint_names, robot.dq_max, strict=True)}
        self._limits = [mink.ConfigurationLimit(self._model), mink.VelocityLimit(self._model, speeds)]

    def step(self, q: FloatArray, target: FloatArray, twist_ff: FloatArray) -> tuple[FloatArray, str]:
        mink = self._mink
        configuration = self._configuration
        configuration.update(q)
        T = configuration.get_transform_frame_to_world(self._site, "site").as_matrix()
        xi = self.command(T, target, twist_ff)
        goal = np.eye(4)
        goal[:3, :3] = _rotation(xi[3:] * self.dt) @ T[:3, :3]
        goal[:3, 3] = T[:3, 3] + xi[:3] * self.dt
        self._task.set_target(mink.SE3.from_matrix(goal))
        try:
            with warnings.catch_warnings():  # mink hands qpsolvers dense matrices; a sparse solver warns each step
                warnings.simplefilter("ignore", self._sparse_warning)
                dq = mink.solve_ik(configuration, [self._task], self.dt, self.solver, self.damping, limits=self._limits)
        except mink.exceptions.MinkError:
            return np.zeros(self.robot.n), "no_solution"
        return np.asarray(dq), "ok"


def make_controller(
    kind: str,
    robot: SerialArm,
    dt: float,
    weights: ArrayLike,
    *,
    closed_loop: bool = True,
    gain: float = 10.0,
    options: dict[str, Any] | None = None,
) -> Controller:
    """The controller named `kind` (one of CONTROLLERS) with its type-specific options:
    dls: damping; qp: damping (float or a damping object), solver, position_gain, ddq_max,
    posture; mink: damping, solver."""
    classes: dict[str, type[Controller]] = {
        "pinv": PinvController,
        "dls": DLSController,
        "qp": QPStepController,
        "mink": MinkController,
    }
    if kind not in classes:
        raise InvalidInputError(f"controller must be one of {list(CONTROLLERS)}; got {kind!r}")
    return classes[kind](robot, dt, weights, closed_loop, gain, **(options or {}))


__all__ = [
    "CONTROLLERS",
    "Controller",
    "DLSController",
    "MinkController",
    "PinvController",
    "QPStepController",
    "make_controller",
]
