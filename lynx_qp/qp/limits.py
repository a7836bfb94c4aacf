"""Joint limits as box bounds on dq: velocity, position through dt with a gain, acceleration."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_float_array
from .._jit import njit
from ..arm import SerialArm
from ..exceptions import InvalidInputError

FloatArray = NDArray[np.float64]


class JointLimits:
    """Bounds lb <= dq <= ub [rad/s] from the arm's limits, for control period dt [s].

    Velocity and position: lb = clip(k (q_min - q) / dt, -dq_max, dq_max),
    ub = clip(k (q_max - q) / dt, -dq_max, dq_max), with gain k in (0, 1] the fraction of the
    distance to a position limit that one step may cover. Clipping the position bound into the
    velocity box keeps lb <= ub even when q starts outside its limits: then both bounds point
    back inside, at up to dq_max.
    Acceleration (optional): |dq - dq_prev| <= ddq_max dt [rad/s^2]; where it conflicts with the
    bounds above (after a start outside the limits) it is relaxed for that joint.
    """

    def __init__(self, robot: SerialArm, dt: float, gain: float = 0.5, ddq_max: ArrayLike | None = None) -> None:
        if not isinstance(gain, (int, float)) or isinstance(gain, bool) or not 0.0 < gain <= 1.0:
            raise InvalidInputError(f"position_gain must be a number in (0, 1]; got {gain!r}")
        self.q_min = robot.q_min
        self.q_max = robot.q_max
        self.dq_max = robot.dq_max
        self._k_over_dt = gain / dt
        self._k_limits = np.vstack([robot.q_min, robot.q_max]) * self._k_over_dt
        self.gain = float(gain)
        self.ddq_max: FloatArray | None = None
        self._dv_max: FloatArray | None = None
        if ddq_max is not None:
            values = as_float_array("ddq_max", ddq_max)
            if values.ndim == 0:
                values = np.full(robot.n, float(values))
            if values.shape != (robot.n,) or not np.all(np.isfinite(values) & (values > 0)):
                raise InvalidInputError(
                    f"ddq_max must be a positive finite scalar or ({robot.n},) array [rad/s^2]; got {ddq_max!r}"
                )
            self.ddq_max = values
            self._dv_max = values * dt

    def compute_bounds(self, q: FloatArray, dq_prev: FloatArray | None) -> tuple[FloatArray, FloatArray, bool, bool]:
        """(lb, ub, started outside the position limits, acceleration limit relaxed)."""
        lb, ub, outside = _box_bounds(self._k_limits, self._k_over_dt, q, self.dq_max)
        relaxed = False
        if self._dv_max is not None and dq_prev is not None:
            lb_acc = np.maximum(lb, dq_prev - self._dv_max)
            ub_acc = np.minimum(ub, dq_prev + self._dv_max)
            conflict = lb_acc > ub_acc
            if conflict.any():
                relaxed = True
                lb_acc[conflict] = lb[conflict]
                ub_acc[conflict] = ub[conflict]
            lb, ub = lb_acc, ub_acc
        return lb, ub, outside, relaxed


@njit
def _box_bounds(
    k_limits: FloatArray, k_over_dt: float, q: FloatArray, dq_max: FloatArray
) -> tuple[FloatArray, FloatArray, bool]:
    n = q.shape[0]
    lb = np.empty(n)
    ub = np.empty(n)
    outside = False
    for i in range(n):
        low = k_limits[0, i] - k_over_dt * q[i]
        high = k_limits[1, i] - k_over_dt * q[i]
        outside = outside or low > 0.0 or high < 0.0  # inside the limits: low <= 0 <= high
        lb[i] = min(max(low, -dq_max[i]), dq_max[i])
        ub[i] = min(max(high, -dq_max[i]), dq_max[i])
    return lb, ub, outside


def check_dt(dt: float) -> float:
    """dt as a positive finite float [s], or InvalidInputError."""
    if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not math.isfinite(dt) or dt <= 0:
        raise InvalidInputError(f"dt must be a positive finite number [s]; got {dt!r}")
    return float(dt)
