"""Joint limits as box bounds on dq: velocity, position through dt with a gain, acceleration.

`joint_bounds` is the one compiled formula; the compiled step and JointLimits.compute_bounds
both call it.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_float_array
from .._jit import R1, W1, i8, njit
from ..arm import SerialArm
from ..exceptions import InvalidInputError
from .base import Checked, Constraints, Limit, Parameters, StepState

FloatArray = NDArray[np.float64]
TOUCH = 1e-9
"""Gap [rad/s] between the acceleration and position bounds taken as rounding, not a conflict."""
OUTSIDE, RELAXED = 1, 2
"""joint_bounds' flags: q started outside its limits; the acceleration bound was relaxed."""
JOINT_LIMITS = 10
"""Term code of the compiled step's program."""
MAX_DT = 1.0
"""The longest control period accepted [s] (as in task files)."""


def joint_bounds(p: FloatArray, n: int, q: FloatArray, dq_prev: FloatArray, lb: FloatArray, ub: FloatArray) -> int:
    """Bounds lb, ub (n,) [rad/s] at q; returns OUTSIDE | RELAXED flags. p: [k / dt, dt, has
    acceleration, q_min (n), q_max (n), dq_max (n), brake (n), dv_max (n)].

    lb = clip(k (q_min - q) / dt, -dq_max, dq_max), ub = clip(k (q_max - q) / dt, -dq_max,
    dq_max); with an acceleration limit a: the braking bound sqrt(2 a (q_max - q)) - a dt / 2
    (lb alike) replaces the position bound, and |dq - dq_prev| <= a dt is intersected; where the
    two conflict (only after a start outside the limits) the acceleration bound is relaxed.
    """
    k_over_dt, dt = p[0], p[1]
    q_min, q_max, dq_max, brake, dv_max = 3, 3 + n, 3 + 2 * n, 3 + 3 * n, 3 + 4 * n
    flags = 0
    for i in range(n):
        room_up = p[q_max + i] - q[i]
        room_down = q[i] - p[q_min + i]
        if room_up < 0.0 or room_down < 0.0:
            flags |= OUTSIDE
        a = p[brake + i]
        if a > 0.0 and room_up >= 0.0:
            high = math.sqrt(2.0 * a * room_up) - 0.5 * a * dt
        else:
            high = k_over_dt * room_up
        if a > 0.0 and room_down >= 0.0:
            low = 0.5 * a * dt - math.sqrt(2.0 * a * room_down)
        else:
            low = -k_over_dt * room_down
        top = p[dq_max + i]
        lb[i] = min(max(low, -top), top)
        ub[i] = min(max(high, -top), top)
    if p[2] != 0.0:
        for i in range(n):
            low = max(lb[i], dq_prev[i] - p[dv_max + i])
            high = min(ub[i], dq_prev[i] + p[dv_max + i])
            gap = low - high
            if gap > 0.0:
                if gap <= TOUCH:  # on the braking curve the two meet exactly, but for rounding
                    low = high
                else:
                    flags |= RELAXED
                    low, high = lb[i], ub[i]
            lb[i], ub[i] = low, high
    return flags


joint_bounds = njit(R1, i8, R1, R1, W1, W1)(joint_bounds)


def check_dt(dt: float) -> float:
    """dt as a positive finite float [s], at most MAX_DT, or InvalidInputError."""
    if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not math.isfinite(dt) or not 0 < dt <= MAX_DT:
        raise InvalidInputError(f"dt must be a number > 0 and at most {MAX_DT:g} [s]; got {dt!r}")
    return float(dt)


def as_ddq_max(value: ArrayLike | None, n: int) -> FloatArray | None:
    """An acceleration limit (n,) [rad/s^2] from a scalar or (n,), positive, at most 1e6; or None."""
    if value is None:
        return None
    values = as_float_array("ddq_max", value)
    if values.ndim == 0:
        values = np.full(n, float(values))
    if values.shape != (n,) or not np.all(np.isfinite(values) & (values > 0) & (values <= 1e6)):
        raise InvalidInputError(
            f"ddq_max must be a positive finite scalar or ({n},) array, at most 1e6 [rad/s^2]; got {value!r}"
        )
    values.flags.writeable = False
    return values


def as_position_gain(gain: float) -> float:
    """The fraction (0, 1] of the distance to a position limit one step may cover."""
    if not isinstance(gain, (int, float)) or isinstance(gain, bool) or not 0.0 < gain <= 1.0:
        raise InvalidInputError(f"position_gain must be a number in (0, 1]; got {gain!r}")
    return float(gain)


class JointLimits(Checked, Limit):
    """Bounds lb <= dq <= ub [rad/s] from the arm's limits (see joint_bounds).

    robot: its q_min, q_max, dq_max; gain in (0, 1]: the fraction of the distance to a position
    limit one step may cover; ddq_max: optional acceleration limit [rad/s^2] (scalar or (n,)),
    relative to state.dq_prev. `compute_constraints` returns the box with the flags
    "outside_limits" and "acceleration_relaxed" when they apply. gain and ddq_max are live.
    """

    code = JOINT_LIMITS

    def __init__(self, robot: SerialArm, gain: float = 0.5, ddq_max: ArrayLike | None = None) -> None:
        self._robot = robot
        self.gain = gain
        self.ddq_max = ddq_max

    @property
    def robot(self) -> SerialArm:
        """The arm whose limits these are."""
        return self._robot

    @property
    def gain(self) -> float:
        """Fraction (0, 1] of the distance to a position limit one step may cover."""
        return self._gain

    @gain.setter
    def gain(self, value: float) -> None:
        self._gain = as_position_gain(value)
        Parameters.generation += 1

    @property
    def ddq_max(self) -> FloatArray | None:
        """(n,) acceleration limit [rad/s^2] or None."""
        return self._ddq_max

    @ddq_max.setter
    def ddq_max(self, value: ArrayLike | None) -> None:
        self._ddq_max = as_ddq_max(value, self._robot.n)
        Parameters.generation += 1

    def pack(self, robot: SerialArm, dt: float) -> FloatArray:
        """joint_bounds' parameters for period dt [s]."""
        n = self._robot.n
        accel = np.zeros(n) if self._ddq_max is None else self._ddq_max
        head = [self._gain / dt, dt, 0.0 if self._ddq_max is None else 1.0]
        r = self._robot
        return np.concatenate([head, r.q_min, r.q_max, r.dq_max, accel, accel * dt])

    def compute_constraints(self, state: StepState) -> Constraints:
        """The box (n,) [rad/s] at state.q (state.dq_prev the acceleration reference), and its flags."""
        n = self._robot.n
        lb, ub = np.empty(n), np.empty(n)
        flags = joint_bounds(self.pack(self._robot, state.dt), n, state.q, state.dq_prev, lb, ub)
        names = ("outside_limits",) * bool(flags & OUTSIDE) + ("acceleration_relaxed",) * bool(flags & RELAXED)
        return Constraints(lb, ub, flags=names)

    def compute_bounds(self, state: StepState) -> tuple[FloatArray, FloatArray]:
        """(lb, ub) (n,) [rad/s] at state.q."""
        constraints = self.compute_constraints(state)
        assert constraints.lb is not None and constraints.ub is not None
        return constraints.lb, constraints.ub
