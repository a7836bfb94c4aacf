"""mink (a peer QP IK library on MuJoCo) behind the controller step interface, and its task-file keys."""

from __future__ import annotations

import warnings
from typing import Annotated, Any, Literal

import numpy as np
from numpy.typing import ArrayLike
from pydantic import Field, field_validator

from .._checks import as_bounded
from ..arm import SerialArm
from ..exceptions import InvalidInputError
from ..qp.damping import MAX_DAMPING
from ..qp.solvers import qpsolvers_names
from .base import Controller, ControllerOptions, FloatArray, rotation


def mink_solvers() -> list[str]:
    """The solver names mink's solve_ik takes here: qpsolvers' (not lynx-qp's own backends)."""
    return qpsolvers_names()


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

        from ..mujoco_model import END_EFFECTOR_SITE, build_model

        self._mink = mink
        from qpsolvers.warnings import SparseConversionWarning

        self._sparse_warning = SparseConversionWarning
        if solver not in mink_solvers():
            raise InvalidInputError(f"mink solver must be one of {mink_solvers()}; got {solver!r}")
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
        goal[:3, :3] = rotation(xi[3:] * self.dt) @ T[:3, :3]
        goal[:3, 3] = T[:3, 3] + xi[:3] * self.dt
        self._task.set_target(mink.SE3.from_matrix(goal))
        try:
            with warnings.catch_warnings():  # mink hands qpsolvers dense matrices; a sparse solver warns each step
                warnings.simplefilter("ignore", self._sparse_warning)
                dq = mink.solve_ik(configuration, [self._task], self.dt, self.solver, self.damping, limits=self._limits)
        except mink.exceptions.MinkError:
            return np.zeros(self.robot.n), "no_solution"
        return np.asarray(dq), "ok"


class MinkOptions(ControllerOptions):
    """mink: `damping` (its Levenberg-Marquardt damping, a number >= 0) and `solver` (a
    qpsolvers name); left out: MinkController's defaults."""

    type: Literal["mink"] = "mink"
    damping: Annotated[float, Field(ge=0, le=MAX_DAMPING)] | None = None
    solver: str | None = None

    @field_validator("solver")
    @classmethod
    def _known_solver(cls, value: str | None) -> str | None:
        if value is not None and value not in mink_solvers():
            raise ValueError(f"must be one of {mink_solvers()}")
        return value

    def factory_options(self, robot: SerialArm, source: str) -> dict[str, Any]:
        return self.model_dump(include={"damping", "solver"}, exclude_none=True)
