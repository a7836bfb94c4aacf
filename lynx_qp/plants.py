"""Plants: what a commanded joint velocity does to the arm over one control period.

`KinematicPlant` integrates q += dq dt and clips nothing, so a controller that breaks a limit
shows it. `MujocoPlant` drives a MuJoCo model of the arm (masses, gravity, one velocity
actuator per joint) with the command, steps it at its own timestep within the period and
reads q back: the tracking error it adds is the dynamics the kinematic plant leaves out. The
model is the user's own MJCF when the arm was read from one, else one generated from the chain.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .arm import SerialArm
from .exceptions import InvalidInputError
from .sim_kernels import advance

FloatArray = NDArray[np.float64]

PLANTS = ("kinematic", "mujoco")


class KinematicPlant:
    """q_next = q + dq dt [rad], dt the control period [s]."""

    name = "kinematic"
    unstable = False
    """Never: the integrator cannot blow up on finite input."""

    def __init__(self, robot: SerialArm, dt: float) -> None:
        self.dt = float(dt)

    def reset(self, q: FloatArray) -> FloatArray:
        """Start at q (n,) [rad]; returns it."""
        return np.array(q, dtype=np.float64)

    def step(self, q: FloatArray, dq: FloatArray) -> FloatArray:
        """Configuration (n,) [rad] one period after q (n,) under joint velocity dq (n,) [rad/s]."""
        return q + dq * self.dt

    def advance(self, Q: FloatArray, DQ: FloatArray, row: int, dq: FloatArray) -> bool:
        """A rollout's step into its record: DQ[row] = dq and Q[row] = Q[row - 1] + dq dt (Q
        (N+1, n), DQ (N+1, n)), in one compiled call; a dq that is not finite is recorded and
        the arm does not move. Whether dq was finite."""
        return advance(Q, DQ, row, dq, self.dt)


class MujocoPlant:
    """The MuJoCo model of `robot` with velocity actuators: torque = kv (dq_cmd - qvel).

    kv: actuator gain [N m s/rad] (default 5); gravity on (-9.81 m/s^2 along base z); the
    physics timestep is the largest at most `max_timestep` [s] (default 0.002) that divides
    the control period dt [s]. Joint ranges are the model's (MuJoCo's soft limits), so a
    command past a limit is resisted rather than followed. When MuJoCo finds the simulation
    unstable (a huge command: it warns and resets its state), `unstable` is True after that step.
    """

    name = "mujoco"

    def __init__(self, robot: SerialArm, dt: float, kv: float = 5.0, max_timestep: float = 0.002) -> None:
        import mujoco

        from .mujoco_model import build_model, user_model

        self._mujoco = mujoco
        self.substeps = max(1, math.ceil(dt / max_timestep - 1e-9))
        timestep = dt / self.substeps
        if robot.source is not None and robot.source.format == "mjcf":
            self.model = user_model(robot, velocity_gain=kv, timestep=timestep)
        else:
            self.model = build_model(robot, velocity_gain=kv, gravity=True, timestep=timestep)
        self.data = mujoco.MjData(self.model)
        self._qpos = np.array([self.model.joint(name).qposadr[0] for name in robot.joint_names])
        self._ctrl = np.array([self.model.actuator(f"lynx_qp_{name}").id for name in robot.joint_names])
        self._warnings = [int(w) for w in (mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADCTRL,
                          mujoco.mjtWarning.mjWARN_BADQVEL, mujoco.mjtWarning.mjWARN_BADQPOS)]  # fmt: skip
        self.unstable = False
        self.last_warning: str | None = None
        """MuJoCo's last warning text (it goes here, not to a MUJOCO_LOG.TXT file); the rollout
        flags the step "plant_unstable"."""

    def _keep_warning(self, message: str) -> None:
        self.last_warning = message

    def reset(self, q: FloatArray) -> FloatArray:
        """Start at rest at q (n,) [rad]; returns it."""
        self._mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self._qpos] = q
        self._mujoco.mj_forward(self.model, self.data)
        return np.array(self.data.qpos[self._qpos])

    def advance(self, Q: FloatArray, DQ: FloatArray, row: int, dq: FloatArray) -> bool:
        """As KinematicPlant.advance, through `step` (a dq that is not finite: no command)."""
        DQ[row] = dq
        finite = math.isfinite(float(dq.sum()))
        Q[row] = self.step(Q[row - 1], dq if finite else np.zeros(len(dq)))
        return finite

    def step(self, q: FloatArray, dq: FloatArray) -> FloatArray:
        """Apply dq (n,) [rad/s] as the actuators' setpoint for one period; q read back (n,) [rad].

        `q` is ignored: the simulation keeps its own state.
        """
        warnings = self.data.warning
        before = sum(warnings[w].number for w in self._warnings)
        self.data.ctrl[self._ctrl] = dq
        mujoco = self._mujoco
        previous = mujoco.get_mju_user_warning()
        mujoco.set_mju_user_warning(self._keep_warning)  # not MUJOCO_LOG.TXT in the user's folder
        try:
            mujoco.mj_step(self.model, self.data, nstep=self.substeps)
        finally:
            mujoco.set_mju_user_warning(previous)
        self.unstable = sum(warnings[w].number for w in self._warnings) > before
        return np.array(self.data.qpos[self._qpos])


def make_plant(kind: str, robot: SerialArm, dt: float) -> KinematicPlant | MujocoPlant:
    """The plant named `kind` (one of PLANTS)."""
    if kind == "mujoco":
        return MujocoPlant(robot, dt)
    if kind == "kinematic":
        return KinematicPlant(robot, dt)
    raise InvalidInputError(f"plant must be one of {list(PLANTS)}; got {kind!r}")
