"""Joint limits as box bounds on dq: velocity, position through dt with a gain, acceleration."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_float_array
from .._jit import R1, f8, njit
from ..arm import SerialArm
from ..exceptions import InvalidInputError
from .base import Constraints, Limit, StepState

FloatArray = NDArray[np.float64]
_TOUCH = 1e-9
"""Gap [rad/s] between the acceleration and position bounds taken as rounding, not a conflict."""


class JointLimits(Limit):
    """Bounds lb <= dq <= ub [rad/s] from the arm's limits, for control period dt [s].

    Velocity and position: lb = clip(k (q_min - q) / dt, -dq_max, dq_max),
    ub = clip(k (q_max - q) / dt, -dq_max, dq_max), with gain k in (0, 1] the fraction of the
    distance to a position limit that one step may cover. Clipping the position bound into the
    velocity box keeps lb <= ub even when q starts outside its limits: then both bounds point
    back inside, at up to dq_max.
    Acceleration (optional, ddq_max = a [rad/s^2]): |dq - dq_prev| <= a dt, and the position
    bound becomes the braking bound, ub = sqrt(2 a (q_max - q)) - a dt / 2 (lb alike): the
    fastest dq from which the joint, decelerating at a one step at a time, still stops before
    its limit. Step after step the two never conflict from a start inside the limits (the
    braking bound of the next step is never below dq - a dt), so the acceleration limit holds
    exactly; only after a start outside the limits can they conflict, and then the
    acceleration limit is relaxed for that joint and `relaxed` says so.
    `compute_constraints` returns the bounds with the flags "outside_limits" and
    "acceleration_relaxed" when they apply; after each step `outside` and `relaxed` also
    tell what happened.
    """

    def __init__(self, robot: SerialArm, dt: float, gain: float = 0.5, ddq_max: ArrayLike | None = None) -> None:
        if not isinstance(gain, (int, float)) or isinstance(gain, bool) or not 0.0 < gain <= 1.0:
            raise InvalidInputError(f"position_gain must be a number in (0, 1]; got {gain!r}")
        self.q_min = robot.q_min
        self.q_max = robot.q_max
        self.dq_max = robot.dq_max
        self.dt = dt
        self.gain = float(gain)
        self._k_over_dt = gain / dt
        self.ddq_max: FloatArray | None = None
        self._brake = np.zeros(robot.n)
        self._dv_max: FloatArray | None = None
        if ddq_max is not None:
            values = as_float_array("ddq_max", ddq_max)
            if values.ndim == 0:
                values = np.full(robot.n, float(values))
            if values.shape != (robot.n,) or not np.all(np.isfinite(values) & (values > 0) & (values <= 1e6)):
                raise InvalidInputError(
                    f"ddq_max must be a positive finite scalar or ({robot.n},) array, at most 1e6 [rad/s^2]; "
                    f"got {ddq_max!r}"
                )
            self.ddq_max = values
            self._brake = values.copy()
            self._dv_max = values * dt
        self.outside = False
        self.relaxed = False

    def compute_constraints(self, state: StepState) -> Constraints:
        """The box (n,) [rad/s] at state.q, and its flags."""
        lb, ub = self.compute_bounds(state)
        flags = ("outside_limits",) * self.outside + ("acceleration_relaxed",) * self.relaxed
        return Constraints(lb, ub, flags=flags)

    def compute_bounds(self, state: StepState) -> tuple[FloatArray, FloatArray]:
        """(lb, ub) (n,) [rad/s] at state.q, with state.dq_prev the acceleration reference."""
        lb, ub, outside = _box_bounds(
            self.q_min, self.q_max, self._k_over_dt, state.q, self.dq_max, self._brake, self.dt
        )
        self.outside = bool(outside)  # numpy's bool when the kernels run as plain Python
        self.relaxed = False
        if self._dv_max is not None:
            lb_acc = np.maximum(lb, state.dq_prev - self._dv_max)
            ub_acc = np.minimum(ub, state.dq_prev + self._dv_max)
            gap = lb_acc - ub_acc
            if (gap > 0.0).any():
                # On the braking curve the two meet exactly; rounding (amplified by the square root near
                # a limit) may open a gap of up to ~1e-11.
                touching = (gap > 0.0) & (gap <= _TOUCH)
                lb_acc[touching] = ub_acc[touching]
                conflict = gap > _TOUCH
                if conflict.any():
                    self.relaxed = True
                    lb_acc[conflict] = lb[conflict]
                    ub_acc[conflict] = ub[conflict]
            lb, ub = lb_acc, ub_acc
        return lb, ub


def _box_bounds(
    q_min: FloatArray,
    q_max: FloatArray,
    k_over_dt: float,
    q: FloatArray,
    dq_max: FloatArray,
    brake: FloatArray,
    dt: float,
) -> tuple[FloatArray, FloatArray, bool]:
    n = q.shape[0]
    lb = np.empty(n)
    ub = np.empty(n)
    outside = False
    for i in range(n):
        room_up = q_max[i] - q[i]
        room_down = q[i] - q_min[i]
        outside = outside or room_up < 0.0 or room_down < 0.0
        a = brake[i]
        if a > 0.0 and room_up >= 0.0:
            high = math.sqrt(2.0 * a * room_up) - 0.5 * a * dt
        else:
            high = k_over_dt * room_up
        if a > 0.0 and room_down >= 0.0:
            low = 0.5 * a * dt - math.sqrt(2.0 * a * room_down)
        else:
            low = -k_over_dt * room_down
        lb[i] = min(max(low, -dq_max[i]), dq_max[i])
        ub[i] = min(max(high, -dq_max[i]), dq_max[i])
    return lb, ub, outside


_box_bounds = njit(R1, R1, f8, R1, R1, R1, f8)(_box_bounds)


MAX_DT = 1.0
"""The longest control period accepted [s] (as in task files)."""


def check_dt(dt: float) -> float:
    """dt as a positive finite float [s], at most MAX_DT, or InvalidInputError."""
    if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not math.isfinite(dt) or not 0 < dt <= MAX_DT:
        raise InvalidInputError(f"dt must be a number > 0 and at most {MAX_DT:g} [s]; got {dt!r}")
    return float(dt)
