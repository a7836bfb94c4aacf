"""Tasks: the twist task (per-axis weighted), the pose task (closed-loop twist), posture, rest
and the reachability guide; each a Task returning (H, c) from the step's StepState."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_bounded, as_float_array, as_vector, check_finite
from .._jit import R1, R2, f8, njit
from ..exceptions import InvalidInputError
from .base import StepState, Task
from .linalg import kth_singular_value

FloatArray = NDArray[np.float64]
FRAMES = ("base", "tool")
MAX_WEIGHT = 1e6
"""Largest task or posture weight accepted: far beyond any use, far from overflowing the QP."""
MAX_GAIN = 1e6
"""Largest gain [1/s] accepted (a gain above 1 / dt already overshoots)."""


def as_weights(value: ArrayLike) -> FloatArray:
    """6 per-axis weights (vx vy vz wx wy wz), finite, from 0 (unconstrained axis) to MAX_WEIGHT."""
    weights = as_vector("weights", value, 6)
    if np.any(weights < 0):
        raise InvalidInputError(f"weights must be >= 0 (0 = unconstrained); got {weights}")
    if np.any(weights > MAX_WEIGHT):
        raise InvalidInputError(f"weights must be finite, from 0 (unconstrained) to {MAX_WEIGHT:g}; got {weights}")
    if not np.any(weights > 0):
        raise InvalidInputError(
            f"weights: at least one axis must have a weight > 0 (all 0 asks for nothing); got {weights}"
        )
    return weights


class TwistTask(Task):
    """Track a commanded twist: minimise 1/2 ||W (J dq - xi*)||^2 (the course's IK, weighted).

    weights: 6 per-axis weights (vx vy vz wx wy wz) >= 0, default all 1; weight 0 deletes the
    row exactly as the course's NaN does. frame: "base" (xi* and the axes in the base frame) or
    "tool" (xi* and the axes in the end-effector frame). A NaN in xi* gives that axis weight 0.
    The step's command and weights come from the StepState (state.xi, state.weights: the
    controller has set the NaN axes' weight to 0 and their command to 0).
    """

    def __init__(self, weights: ArrayLike | None = None, frame: str = "base") -> None:
        if frame not in FRAMES:
            raise InvalidInputError(f"frame must be one of {list(FRAMES)}; got {frame!r}")
        self.weights = np.ones(6) if weights is None else as_weights(weights).copy()
        self.weights.flags.writeable = False  # the controller derives state from it once
        self.frame = frame

    def compute_objective(self, state: StepState) -> tuple[FloatArray, FloatArray]:
        """H = J'^T W^2 J' (n, n), c = -J'^T W^2 xi* (n,): J' the Jacobian in the task frame,
        xi* = state.xi (6,) in that frame, W = diag(state.weights)."""
        assert state.xi is not None and state.weights is not None
        H, c, _ = _twist_objective(state.J, state.T, state.xi, state.weights, self.frame)
        return H, c

    def singular_value(self, state: StepState) -> float:
        """sigma_min: the min(k, n)-th singular value of W J' (k weighted axes); NaN if k = 0."""
        assert state.weights is not None
        H, _, weighted = _twist_objective(state.J, state.T, np.zeros(6), state.weights, self.frame)
        return kth_singular_value(H, min(weighted, H.shape[0])) if weighted else math.nan


def _twist_objective(
    J: FloatArray, T: FloatArray, xi: FloatArray, weights: FloatArray, frame: str
) -> tuple[FloatArray, FloatArray, int]:
    """(H, c, weighted axes) of 1/2 ||W (J' dq - xi)||^2, J' = J (6, n) in `frame`'s axes."""
    if frame == "tool":
        Rt = T[:3, :3].T
        J = np.vstack([Rt @ J[:3], Rt @ J[3:]])
    return _normal_equations(J, xi, weights)


def _normal_equations(J: FloatArray, xi: FloatArray, w: FloatArray) -> tuple[FloatArray, FloatArray, int]:
    n = J.shape[1]
    H = np.zeros((n, n))
    c = np.zeros(n)
    weighted = 0
    for r in range(J.shape[0]):
        if w[r] == 0.0:
            continue
        weighted += 1
        w2 = w[r] * w[r]
        for i in range(n):
            a = w2 * J[r, i]
            c[i] -= a * xi[r]
            for j in range(i, n):
                H[i, j] += a * J[r, j]
    for i in range(n):
        for j in range(i):
            H[i, j] = H[j, i]
    return H, c, weighted


_normal_equations = njit(R2, R1, R1)(_normal_equations)


def orientation_error(R_target: FloatArray, R: FloatArray) -> FloatArray:
    """Rotation vector (3,) [rad] of R_target R^T in the base frame: the turn from R to R_target.

    Accurate to working precision at every angle, a half turn included (angle by atan2 of the
    skew and symmetric parts; near pi the axis comes from the symmetric part).
    """
    return _rotation_vector(np.ascontiguousarray(R_target) @ np.ascontiguousarray(R).T)


def _rotation_vector(E: FloatArray) -> FloatArray:
    """log(E) as a rotation vector (3,) [rad] of a rotation matrix E (3, 3)."""
    sx = (E[2, 1] - E[1, 2]) / 2.0
    sy = (E[0, 2] - E[2, 0]) / 2.0
    sz = (E[1, 0] - E[0, 1]) / 2.0
    sin_angle = math.sqrt(sx * sx + sy * sy + sz * sz)
    cos_angle = (E[0, 0] + E[1, 1] + E[2, 2] - 1.0) / 2.0
    angle = math.atan2(sin_angle, cos_angle)
    out = np.empty(3)
    if cos_angle > -0.9:  # angle below ~2.69 rad: the skew part fixes the axis well
        factor = 1.0 if sin_angle < 1e-300 else angle / sin_angle
        out[0] = factor * sx
        out[1] = factor * sy
        out[2] = factor * sz
        return out
    # Near a half turn: (E + E^T) / 2 = cos I + (1 - cos) a a^T; the column of the largest
    # diagonal entry of a a^T gives the axis, the skew part (sin a) its sign.
    best = 0
    for i in range(3):
        if E[i, i] > E[best, best]:
            best = i
    scale = 1.0 - cos_angle
    for i in range(3):
        symmetric = (E[i, best] + E[best, i]) / 2.0
        out[i] = (symmetric - (cos_angle if i == best else 0.0)) / scale
    norm = math.sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2])
    sign = 1.0 if out[0] * sx + out[1] * sy + out[2] * sz >= 0.0 else -1.0
    for i in range(3):
        out[i] *= sign * angle / norm
    return out


_rotation_vector = njit(R2)(_rotation_vector)


def _pose_twist(T: FloatArray, T_target: FloatArray, gain: float) -> FloatArray:
    """gain [p* - p; log(R* R^T)] (6,) for poses T, T_target (4, 4)."""
    E = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            E[i, j] = T_target[i, 0] * T[j, 0] + T_target[i, 1] * T[j, 1] + T_target[i, 2] * T[j, 2]
    rotation = _rotation_vector(E)
    twist = np.empty(6)
    for i in range(3):
        twist[i] = gain * (T_target[i, 3] - T[i, 3])
        twist[3 + i] = gain * rotation[i]
    return twist


_pose_twist = njit(R2, R2, f8)(_pose_twist)


class PoseTask(Task):
    """Closed-loop pose tracking: the twist task of xi* = xi_ff + K [p* - p; log(R* R^T)].

    gain K [1/s] (default 10: about 63 % of an error removed in 0.1 s); the feed-forward
    twist xi_ff [m/s, rad/s] is the reference trajectory's own twist, base frame; frame:
    "base" or "tool", the axes the weights (state.weights) apply to. The target and the
    feed-forward come from the StepState (state.target, state.twist_ff).
    """

    def __init__(self, gain: float = 10.0, *, frame: str = "base", argument: str = "gain") -> None:
        self._gain = as_bounded(argument, gain, MAX_GAIN, " [1/s]")
        if frame not in FRAMES:
            raise InvalidInputError(f"frame must be one of {list(FRAMES)}; got {frame!r}")
        self.frame = frame

    @property
    def gain(self) -> float:
        """K [1/s] (read-only: a controller packs it once; build a new one for another gain)."""
        return self._gain

    @gain.setter
    def gain(self, value: float) -> None:
        raise InvalidInputError(
            f"PoseTask.gain is read-only (a controller packs it once); got {value!r}: build a new "
            "QPController(..., tracking_gain=...)"
        )

    def compute_twist(self, T: FloatArray, T_target: FloatArray, twist_ff: FloatArray | None) -> FloatArray:
        """Commanded twist (6,) [m/s, rad/s] from pose T (4, 4) toward T_target (4, 4), base frame."""
        twist = _pose_twist(T, T_target, self.gain)
        return twist if twist_ff is None else twist + twist_ff

    def command(self, state: StepState) -> FloatArray:
        """xi* (6,) [m/s, rad/s] toward state.target, in the task's frame."""
        assert state.target is not None
        return self.command_at(state.T, state.target, state.twist_ff)

    def command_at(self, T: FloatArray, T_target: FloatArray, twist_ff: FloatArray | None) -> FloatArray:
        """xi* (6,) [m/s, rad/s] from pose T (4, 4) toward T_target (4, 4), in the task's frame."""
        xi = self.compute_twist(T, T_target, twist_ff)
        if self.frame == "tool":
            R = T[:3, :3]
            xi = np.concatenate([R.T @ xi[:3], R.T @ xi[3:]])
        return xi

    def compute_objective(self, state: StepState) -> tuple[FloatArray, FloatArray]:
        """The twist task's (H, c) for the command toward state.target."""
        assert state.weights is not None
        H, c, _ = _twist_objective(state.J, state.T, self.command(state), state.weights, self.frame)
        return H, c


class PostureTask(Task):
    """Pull toward a rest configuration: minimise weight/2 ||dq - k (q_rest - q)||^2.

    q_rest: (n,) [rad]; weight >= 0: well below the task's J^T W^2 J (~1e-2 for the Lynx's
    position rows) so it mostly moves the task's null space, well above the damping floor^2
    (1e-6) so damping does not cancel it; the default 1e-4 leaks ~1e-3 of its motion into the
    task; at most 1e6. gain k [1/s], at most 1e6. Adds weight I to H and -weight k (q_rest - q)
    to c.
    """

    def __init__(self, q_rest: ArrayLike, weight: float = 1e-4, gain: float = 1.0) -> None:
        rest = as_float_array("q_rest", q_rest)
        if rest.ndim != 1:
            raise InvalidInputError(f"q_rest must be a 1-D configuration; got shape {rest.shape}")
        check_finite("q_rest", rest)
        self.q_rest = rest.copy()  # its own copy, read-only: a controller packs it once
        self.q_rest.flags.writeable = False
        self.weight = as_bounded("posture weight", weight, MAX_WEIGHT)
        self.gain = as_bounded("posture gain", gain, MAX_GAIN, " [1/s]")

    def compute_objective(self, state: StepState) -> tuple[float, FloatArray]:
        """(diagonal weight added to H, term added to c (n,))."""
        return self.weight, -self.weight * self.gain * (self.q_rest - state.q)


class GuideTask(Task):
    """Pull toward a guide configuration that reaches the target (from `solve_ik`): minimise
    weight/2 ||dq - v_g - k (q_guide - q)||^2 while a guide is set, nothing while none is.

    Unlike PostureTask it is strong (default weight 1, well above the twist task's J^T W^2 J):
    where a straight Cartesian descent runs into a joint limit (a local minimum of
    differential IK), or stalls at a singularity, the arm follows the guide through joint
    space, inside the limits; at the guide both terms vanish, so it costs no accuracy there.
    gain k [1/s] (default 40; a step covers at most half the way, k dt <= 0.5, whatever the
    gain); v_g [rad/s] the guide's own velocity when it moves (else 0).

    QPController.track sets it, judging the error by its largest weighted axis (m; an angle
    counts as 0.1 m per rad). A target held from one call to the next (moved by at most
    `release` since the guide's search began: jitter and slow drift count as held) and more
    than `engage` off is searched by solve_ik's starts, one start a call (every start runs; the
    guide is the answer the joints reach soonest at their speed limits; out of reach, the
    closest point found). Near a singularity (the adaptive damping's threshold), a moving
    target more than `engage` off (follow=True) is followed by one bounded Levenberg-Marquardt
    run a call from the last guide, its velocity fed forward (the way out of a singular start;
    an answer more than 1 s away at the speed limits is another branch and is not taken).
    Within `release` of a held target or `engage` of a moving one, the guide lets go, so
    posture and null-space tasks work there, and a task that is nearly met is never overridden
    by a joint-space pull.

    weight > 0 (default 1), gain > 0 [1/s] (default 40), release [m] (default 1e-4) <= engage
    [m] (default 1e-3, at most 1), follow (default True). The parameters are read-only; each
    QPController keeps its own copy of the task it is given (the guide is per controller).
    """

    def __init__(
        self, weight: float = 1.0, gain: float = 40.0, release: float = 1e-4, engage: float = 1e-3, follow: bool = True
    ) -> None:
        self._weight = as_bounded("guide weight", weight, MAX_WEIGHT)
        self._gain = as_bounded("guide gain", gain, MAX_GAIN, " [1/s]")
        for name, value in (("weight", self._weight), ("gain", self._gain)):
            if value == 0.0:
                raise InvalidInputError(f"guide {name} must be > 0 (QPController(guide=False) turns the guide off)")
        self._release = as_bounded("guide release", release, 1.0, " [m]")
        self._engage = as_bounded("guide engage", engage, 1.0, " [m]")
        if self._release > self._engage:
            raise InvalidInputError(
                f"guide release must be <= engage (let go closer than it takes hold); got release {release!r}, "
                f"engage {engage!r} [m]"
            )
        if not isinstance(follow, bool):
            raise InvalidInputError(f"guide follow must be True or False; got {follow!r}")
        self._follow = follow
        self.q_guide: FloatArray | None = None
        self.velocity: FloatArray | None = None
        self._no_pull = np.zeros(0)
        self._on_change: Callable[[], None] | None = None  # the owning controller's repacking

    weight = property(lambda self: self._weight, doc="Weight of the pull (> 0).")
    gain = property(lambda self: self._gain, doc="Gain of the pull [1/s] (> 0).")
    release = property(lambda self: self._release, doc="Error [m] under which the guide lets go of a held target.")
    engage = property(lambda self: self._engage, doc="Error [m] over which the guide takes hold.")
    follow = property(lambda self: self._follow, doc="Whether a moving target is followed near a singularity.")

    def set_guide(self, q_guide: FloatArray | None, velocity: FloatArray | None = None) -> None:
        """The configuration (n,) [rad] to pull toward, or None to stop pulling; velocity (n,)
        [rad/s]: how fast that configuration moves (a feed-forward), None for a still one."""
        self.q_guide = q_guide
        self.velocity = velocity
        if self._on_change is not None:
            self._on_change()

    def compute_objective(self, state: StepState) -> tuple[float, FloatArray]:
        """(diagonal weight added to H, term added to c (n,)); (0, 0) while no guide is set."""
        if self.q_guide is None:
            if self._no_pull.shape != state.q.shape:  # made once, not per step
                self._no_pull = np.zeros(state.q.shape[0])
            return 0.0, self._no_pull
        gain = min(self.gain, 0.5 / state.dt)
        pull = gain * (self.q_guide - state.q)
        if self.velocity is not None:
            pull += self.velocity
        return self.weight, -self.weight * pull


class RestPostureTask(Task):
    """Near singularities, while the task asks for motion, pull toward a rest configuration:
    minimise s/2 ||dq - k (q_rest - q)||^2 with s = weight p^4 min(1, |v*| / speed)^2, where
    p = state.singular_proximity (0 away from a singularity, 1 at one) and v* is the linear
    part of the task's command.

    Away from singularities s = 0 and the task does nothing, so it costs no accuracy. At one,
    where the damping pulls the lost directions toward dq = 0 and leaves the way out to chance
    (an arm at full stretch may fold its elbow the wrong way and end pressed against its
    limits), it pulls them toward q_rest instead. The fourth power and the speed factor keep
    it out of the way once the reference is followed near a singularity it can reach (a
    steady pull there would hold the arm millimetres off). q_rest: (n,) [rad]; weight: s at
    the singularity (default 2.5e-3); gain k [1/s]; speed [m/s] (default 0.1: 1 cm of error
    at the tracking gain 10 /s).
    """

    def __init__(self, q_rest: ArrayLike, weight: float = 2.5e-3, gain: float = 1.0, speed: float = 0.1) -> None:
        rest = as_float_array("rest", q_rest)
        if rest.ndim != 1:
            raise InvalidInputError(f"rest must be a 1-D configuration [rad]; got shape {rest.shape}")
        check_finite("rest", rest)
        self.q_rest = rest.copy()
        self.q_rest.flags.writeable = False
        self.weight = as_bounded("rest weight", weight, MAX_WEIGHT)
        self.gain = as_bounded("rest gain", gain, MAX_GAIN, " [1/s]")
        self.speed = as_bounded("rest speed", speed, MAX_GAIN, " [m/s]")

    def compute_objective(self, state: StepState) -> tuple[float, FloatArray]:
        """(s on the diagonal, -s k (q_rest - q) added to c (n,))."""
        proximity = state.singular_proximity
        s = self.weight * (proximity * proximity) ** 2
        if s > 0.0 and state.xi is not None:
            v = state.xi
            ratio = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) / self.speed if self.speed > 0 else 1.0
            s *= min(1.0, ratio) ** 2
        return s, -s * self.gain * (self.q_rest - state.q)
