"""Outside differential-IK peers for the benchmarks: pink (on Pinocchio) and Drake's DiffIK.

Both are optional (`pip install lynx-qp[peers]`); `available_peers()` names those installed.
Each runs on the arm's own chain, written as a URDF (`lynx_qp.robots.export.urdf`: the same
placements, axes, limits and speeds), with the step interface of `lynx_qp.controllers`: the
same weights, loop closure, gain, dt and limits as the other controllers. Nothing in the
package or its tests needs them.
"""

from __future__ import annotations

import importlib.util
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .arm import SerialArm
from .controllers import Controller, rotation
from .exceptions import InvalidInputError

FloatArray = NDArray[np.float64]
PEERS = ("pink", "drake")
"""The peers this module can run (when installed)."""
TIP = "end_effector"
"""The exported URDF's end-effector link (and frame) name."""


def available_peers() -> list[str]:
    """The peers importable here: a subset of ["pink", "drake"]."""
    found = []
    if importlib.util.find_spec("pink") is not None and importlib.util.find_spec("pinocchio") is not None:
        found.append("pink")
    if importlib.util.find_spec("pydrake") is not None:
        found.append("drake")
    return found


class PinkController(Controller):
    """pink's solve_ik (a QP over the joint velocity on Pinocchio's kinematics) on the arm's URDF.

    Like MinkController: each step the commanded twist xi* becomes the frame target one
    period ahead, T(t + dt) = [exp(omega* dt) R, p + v* dt], for a FrameTask of gain 1
    (position cost = weights[:3], orientation cost = weights[3:], on the tool frame's axes);
    limits: pink's ConfigurationLimit (its default gain 0.5) and VelocityLimit (the URDF's
    speeds = dq_max); damping: pink's Levenberg-Marquardt damping (default 1e-6, lynx-qp's
    floor squared); solver daqp. A step with no solution gives dq = 0, "no_solution".
    """

    name = "pink"

    def __init__(
        self, robot: SerialArm, dt: float, weights: ArrayLike, closed_loop: bool, gain: float, damping: float = 1e-6
    ) -> None:
        super().__init__(robot, dt, weights, closed_loop, gain)
        import pink
        import pinocchio
        from pink.limits import ConfigurationLimit, VelocityLimit
        from pink.tasks import FrameTask

        from .robots.export import urdf

        if robot.prismatic.any() or not np.all(np.isfinite(robot.q_min)):
            raise InvalidInputError("pink peer: only arms of limited revolute joints (the exported URDF's)")
        self._pin, self._pink = pinocchio, pink
        self._model = pinocchio.buildModelFromXML(urdf(robot))
        self._data = self._model.createData()
        self._task = FrameTask(TIP, position_cost=self.weights[:3].tolist(), orientation_cost=self.weights[3:].tolist())
        self._limits = [ConfigurationLimit(self._model), VelocityLimit(self._model)]
        self.damping = float(damping)

    def step(self, q: FloatArray, target: FloatArray, twist_ff: FloatArray) -> tuple[FloatArray, str]:
        pin, pink = self._pin, self._pink
        configuration = pink.Configuration(self._model, self._data, q)
        T = configuration.get_transform_frame_to_world(TIP).homogeneous
        xi = self.command(T, target, twist_ff)
        goal = np.eye(4)
        goal[:3, :3] = rotation(xi[3:] * self.dt) @ T[:3, :3]
        goal[:3, 3] = T[:3, 3] + xi[:3] * self.dt
        self._task.set_target(pin.SE3(goal[:3, :3], goal[:3, 3]))
        try:
            dq = pink.solve_ik(configuration, [self._task], self.dt, "daqp", damping=self.damping, limits=self._limits)
        except pink.exceptions.PinkError:
            return np.zeros(self.robot.n), "no_solution"
        return np.asarray(dq, dtype=float), "ok"


class DrakeController(Controller):
    """Drake's DoDifferentialInverseKinematics on a MultibodyPlant of the arm's URDF.

    Each step asks for the end-effector spatial velocity V* = xi* (base frame, about the
    end effector's origin), the axes with weight 0 left free (Drake's end_effector_velocity_flag);
    Drake's joint position limits (reached through dt), velocity limits (dq_max) and timestep
    dt; no nominal-posture cost (Drake's default J_nominal pulls toward zero in the null space:
    its nominal is set to zero, its default). Drake's statuses other than kSolutionFound are
    passed on (kStuck still carries its velocities); a step with no velocities gives dq = 0.
    """

    name = "drake"

    def __init__(self, robot: SerialArm, dt: float, weights: ArrayLike, closed_loop: bool, gain: float) -> None:
        super().__init__(robot, dt, weights, closed_loop, gain)
        from pydrake.multibody.inverse_kinematics import (
            DifferentialInverseKinematicsParameters,
            DifferentialInverseKinematicsStatus,
            DoDifferentialInverseKinematics,
        )
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import MultibodyPlant

        from .robots.export import urdf

        plant: Any = MultibodyPlant(0.0)  # Any: pydrake's stubs type arrays their own way
        Parser(plant).AddModelsFromString(urdf(robot), "urdf")
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base_link"))
        plant.Finalize()
        if plant.num_positions() != robot.n:
            raise InvalidInputError(f"drake peer: the plant has {plant.num_positions()} positions, the arm {robot.n}")
        self._plant: Any = plant
        self._context = plant.CreateDefaultContext()
        self._frame: Any = plant.GetFrameByName(TIP)
        parameters: Any = DifferentialInverseKinematicsParameters(robot.n, robot.n)
        parameters.set_time_step(self.dt)
        parameters.set_joint_position_limits((robot.q_min, robot.q_max))
        parameters.set_joint_velocity_limits((-robot.dq_max, robot.dq_max))
        flags = self.weights > 0  # Drake orders spatial velocities (omega, v)
        parameters.set_end_effector_velocity_flag(np.concatenate([flags[3:], flags[:3]]))
        parameters.set_nominal_joint_position(np.zeros(robot.n))
        self._parameters = parameters
        self._solve: Any = DoDifferentialInverseKinematics
        self._ok = DifferentialInverseKinematicsStatus.kSolutionFound

    def step(self, q: FloatArray, target: FloatArray, twist_ff: FloatArray) -> tuple[FloatArray, str]:
        plant, context = self._plant, self._context
        plant.SetPositions(context, q)
        T = np.asarray(self._frame.CalcPoseInWorld(context).GetAsMatrix4(), dtype=float)
        xi = self.command(T, target, twist_ff)
        result = self._solve(plant, context, np.concatenate([xi[3:], xi[:3]]), self._frame, self._parameters)
        status = "ok" if result.status == self._ok else str(result.status).rsplit(".", 1)[-1]
        if result.joint_velocities is None:  # no solution at all
            return np.zeros(self.robot.n), status
        return np.asarray(result.joint_velocities, dtype=float).reshape(-1), status


def make_peer(kind: str, robot: SerialArm, dt: float, weights: ArrayLike, gain: float = 10.0) -> Controller:
    """The peer named `kind` ("pink" or "drake"), closed loop; InvalidInputError if not installed."""
    if kind not in PEERS:
        raise InvalidInputError(f"peer must be 'pink' or 'drake'; got {kind!r}")
    if kind not in available_peers():
        raise InvalidInputError(f"peer {kind!r} is not installed (pip install 'lynx-qp[peers]')")
    cls: type[Controller] = PinkController if kind == "pink" else DrakeController
    return cls(robot, dt, weights, True, gain)
