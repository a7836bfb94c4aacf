"""Reference trajectories for the end effector: position [m] and velocity [m/s] at any times t [s].

Every reference is evaluated on a whole array of times at once (the rollout samples it once,
before its loop). These give positions; poses.py adds an orientation along any of them (a
scenario without one holds the start orientation). `JointVelocity` is the course's constant
joint-velocity motion (the spiral): it moves the joints, and its end-effector path is whatever
the forward kinematics make of it.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._checks import as_float_array, check_finite
from .arm import SerialArm
from .exceptions import InvalidInputError

FloatArray = NDArray[np.float64]


def _point(name: str, value: ArrayLike, unit: str = "[m]") -> FloatArray:
    array = as_float_array(name, value)
    if array.shape != (3,):
        raise InvalidInputError(f"{name} must have shape (3,) {unit}; got shape {array.shape}")
    check_finite(name, array)
    return array.copy()


def _positive(name: str, value: float, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise InvalidInputError(f"{name} must be a finite number > 0 {unit}; got {value!r}")
    return float(value)


class Reference:
    """A reference path of the end effector in the base frame."""

    def positions(self, t: FloatArray) -> FloatArray:
        """Positions (N, 3) [m] at times t (N,) [s]."""
        raise NotImplementedError

    def velocities(self, t: FloatArray) -> FloatArray:
        """Velocities (N, 3) [m/s] at times t (N,) [s] (the analytic derivative of `positions`)."""
        raise NotImplementedError


class Hold(Reference):
    """Stay at `position` (3,) [m]."""

    def __init__(self, position: ArrayLike) -> None:
        self.position = _point("position", position)

    def positions(self, t: FloatArray) -> FloatArray:
        return np.broadcast_to(self.position, (len(t), 3)).copy()

    def velocities(self, t: FloatArray) -> FloatArray:
        return np.zeros((len(t), 3))


class Line(Reference):
    """The course's straight line: p(t) = start + velocity t [m], velocity (3,) [m/s].

    `Line.to(start, end, duration)` reaches `end` at constant speed at t = duration [s] and
    stays there after it.
    """

    def __init__(self, start: ArrayLike, velocity: ArrayLike, until: float = math.inf) -> None:
        self.start = _point("start", start)
        self.velocity = _point("velocity", velocity, "[m/s]")
        self.until = float(until)

    @classmethod
    def to(cls, start: ArrayLike, end: ArrayLike, duration: float) -> Line:
        """The line from `start` to `end` [m], reached at t = `duration` [s]."""
        duration = _positive("duration", duration, "[s]")
        return cls(start, (_point("to", end) - _point("start", start)) / duration, until=duration)

    def positions(self, t: FloatArray) -> FloatArray:
        return self.start + np.minimum(t, self.until)[:, None] * self.velocity

    def velocities(self, t: FloatArray) -> FloatArray:
        return np.where((t < self.until)[:, None], self.velocity, 0.0)


class Circle(Reference):
    """A circle of `radius` [m] about `center` (3,) [m], turning right-handed about `normal` (3,)
    once per `period` [s]; it starts at the circle's point nearest `start` (3,) [m].

    p(t) = center + radius (cos(theta) u + sin(theta) (n x u)), theta = 2 pi t / period, u the
    unit direction from the center to `start` projected into the plane (any in-plane direction
    when `start` is on the axis).
    """

    def __init__(self, center: ArrayLike, radius: float, normal: ArrayLike, period: float, start: ArrayLike) -> None:
        self.center = _point("center", center)
        self.radius = _positive("radius", radius, "[m]")
        self.period = _positive("period", period, "[s]")
        n = _point("normal", normal, "(a direction)")
        length = float(np.linalg.norm(n))
        if length < 1e-12:
            raise InvalidInputError(f"normal must be a non-zero vector; got {n}")
        self.normal = n / length
        offset = _point("start", start) - self.center
        in_plane = offset - (offset @ self.normal) * self.normal
        if np.linalg.norm(in_plane) < 1e-12:  # start on the axis: every point is nearest
            in_plane = np.cross(self.normal, np.eye(3)[int(np.argmin(np.abs(self.normal)))])
        self.u = in_plane / np.linalg.norm(in_plane)
        self.w = np.cross(self.normal, self.u)

    @property
    def angular_rate(self) -> float:
        """[rad/s]: d theta / dt = 2 pi / period."""
        return 2 * math.pi / self.period

    def radial(self, t: FloatArray) -> FloatArray:
        """Unit vectors (N, 3) from the center toward the point at t (N,) [s]."""
        theta = self.angular_rate * t
        return np.cos(theta)[:, None] * self.u + np.sin(theta)[:, None] * self.w

    def positions(self, t: FloatArray) -> FloatArray:
        return self.center + self.radius * self.radial(t)

    def velocities(self, t: FloatArray) -> FloatArray:
        rate = self.angular_rate
        theta = rate * t
        return self.radius * rate * (-np.sin(theta)[:, None] * self.u + np.cos(theta)[:, None] * self.w)


INTERPOLATIONS = ("linear", "smooth")


def check_knots(times: ArrayLike, count: int, interpolation: str, what: str = "point") -> tuple[FloatArray, str]:
    """([0, times...] (count + 1,), interpolation): `times` (count,) [s] checked (one per `what`,
    finite, > 0, strictly increasing) and `interpolation` one of INTERPOLATIONS; else
    InvalidInputError saying which."""
    knots = as_float_array("times", times)
    if knots.shape != (count,):
        raise InvalidInputError(f"times must have shape ({count},), one per {what} [s]; got shape {knots.shape}")
    check_finite("times", knots)
    if knots[0] <= 0 or np.any(np.diff(knots) <= 0):
        raise InvalidInputError(f"times must be strictly increasing and > 0 [s]; got {knots}")
    if interpolation not in INTERPOLATIONS:
        raise InvalidInputError(f"interpolation must be one of {list(INTERPOLATIONS)}; got {interpolation!r}")
    return np.concatenate([[0.0], knots]), interpolation


def timing(times: FloatArray, t: FloatArray, interpolation: str) -> tuple[NDArray[np.intp], FloatArray, FloatArray]:
    """The timing law of waypoints at knots `times` (k + 1,) [s] (0 first, increasing): at each
    t (N,) [s], the segment index (N,), the fraction s in [0, 1] of the segment done and its rate
    ds/dt [1/s] (0 before 0 and from the last knot on; at a knot, the next segment's).
    "linear": s = tau, the segment's phase; "smooth": the minimum-jerk s = 10 tau^3 - 15 tau^4
    + 6 tau^5, at rest (and without acceleration) at every knot."""
    if interpolation not in INTERPOLATIONS:
        raise InvalidInputError(f"interpolation must be one of {list(INTERPOLATIONS)}; got {interpolation!r}")
    clipped = np.clip(t, 0.0, times[-1])
    index = np.clip(np.searchsorted(times, clipped, side="right") - 1, 0, len(times) - 2)
    length = times[index + 1] - times[index]
    tau = (clipped - times[index]) / length
    if interpolation == "linear":
        s, rate = tau, np.ones_like(tau)
    else:
        s, rate = tau**3 * (10 - 15 * tau + 6 * tau**2), 30 * tau**2 * (1 - tau) ** 2
    return index, s, np.where((t >= 0.0) & (t < times[-1]), rate / length, 0.0)


class Waypoints(Reference):
    """Through `points` (k, 3) [m] at `times` (k,) [s] (strictly increasing, > 0), from `start`
    (3,) [m] at t = 0; it stays at the last point after the last time.

    interpolation "linear": constant velocity on each segment; "smooth": the minimum-jerk
    profile s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 on each segment, zero velocity (and
    acceleration) at every point.
    """

    def __init__(self, start: ArrayLike, points: ArrayLike, times: ArrayLike, interpolation: str = "linear") -> None:
        pts = as_float_array("points", points)
        if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 1:
            raise InvalidInputError(f"points must have shape (k, 3) with k >= 1 [m]; got shape {pts.shape}")
        check_finite("points", pts)
        self.times, self.interpolation = check_knots(times, len(pts), interpolation)
        self.points = np.vstack([_point("start", start), pts])

    def positions(self, t: FloatArray) -> FloatArray:
        index, s, _ = timing(self.times, t, self.interpolation)
        a, b = self.points[index], self.points[index + 1]
        return a + s[:, None] * (b - a)

    def velocities(self, t: FloatArray) -> FloatArray:
        index, _, rate = timing(self.times, t, self.interpolation)
        return rate[:, None] * (self.points[index + 1] - self.points[index])


class JointVelocity(Reference):
    """The course's constant joint velocity: q(t) = start + dq t [rad], dq (n,) [rad/s]; the
    reference position is the end effector's at q(t), so it is met exactly by construction."""

    def __init__(self, robot: SerialArm, start: ArrayLike, dq: ArrayLike) -> None:
        self.robot = robot
        self.start = as_float_array("start", start)[: robot.n].copy()
        rates = as_float_array("dq", dq)
        if rates.shape != (robot.n,):
            raise InvalidInputError(f"dq must have shape ({robot.n},) [rad/s]; got shape {rates.shape}")
        check_finite("dq", rates)
        self.dq = rates.copy()

    def configurations(self, t: FloatArray) -> FloatArray:
        """Joint configurations (N, n) [rad] at times t (N,) [s]."""
        return self.start + t[:, None] * self.dq

    def positions(self, t: FloatArray) -> FloatArray:
        return np.asarray(self.robot.fk(self.configurations(t))[:, :3, 3])

    def velocities(self, t: FloatArray) -> FloatArray:
        return np.asarray(self.robot.jacobian(self.configurations(t))[:, :3, :] @ self.dq)
