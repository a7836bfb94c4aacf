"""Tasks: a frame task on any frame, posture, rest and the reachability guide's pull.

Each task's formula is one compiled kernel here; the compiled step (step.py) and the task's own
`compute_objective` (the Task interface, for a user's inspection or the general path) both call
it. A task's parameters are live: every setter checks its value, stores it and counts a change
(base.Parameters), so a controller holding the task repacks before its next step; arrays it
exposes are read-only copies.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import MAX_WEIGHT, as_bounded, as_float_array, as_pose, as_vector, check_finite
from .._jit import R1, R2, W1, W2, f8, i8, njit
from ..exceptions import InvalidInputError
from ..lie import pose_error_into
from .base import LYNX_REACH, Checked, Parameters, StepState, Task, reach_scale

FloatArray = NDArray[np.float64]
AXES = ("base", "local")
DEFAULT_POSTURE_WEIGHT = 1e-4
"""PostureTask's weight for the Lynx when none is given (scaled with (reach / LYNX_REACH)^2)."""
MAX_GAIN = 1e6
"""Largest gain [1/s] accepted (a gain above 1 / dt already overshoots)."""

# layout of a frame task's packed parameters
F_K, F_X, F_HAS_TARGET, F_TARGET, F_FF, F_W, F_GAIN, F_LOCAL, F_FF_TASK_AXES = 0, 1, 17, 18, 34, 40, 46, 47, 48
FRAME_SIZE = 49
FRAME, POSTURE, REST, GUIDE = 1, 2, 3, 4
"""Term codes of the compiled step's program."""


def frame_objective(
    T: FloatArray, J: FloatArray, p: FloatArray, H: FloatArray, c: FloatArray, xi: FloatArray, rows: FloatArray,
    start: int,
) -> int:  # fmt: skip
    """Add a frame task's 1/2 ||W (J' dq - xi)||^2 to H (n, n) and c (n,); its weighted rows
    w_r J'_r (whose singular values are the task's) into rows[start:]; return how many (the
    weighted axes). xi (6,) receives the command in the task's axes:

        xi = ff + gain [p* - p; log(R* R^T)]   (a target set; else xi = ff),

    base-frame, then rotated into the frame's own axes (R^T) when `local`, as is J' (J (6, n)
    the frame's base-frame Jacobian, T (4, 4) its pose); with F_FF_TASK_AXES, ff is already in
    the task's axes and is added after the rotation. W = diag(w), w (6,) >= 0; weight 0 drops
    the axis exactly (the course's row deletion). p: the packed parameters (FRAME_SIZE,).
    """
    n = J.shape[1]
    ff_in_task_axes = p[F_FF_TASK_AXES] != 0.0
    local = p[F_LOCAL] != 0.0
    if p[F_HAS_TARGET] != 0.0:
        target = np.empty((4, 4))
        for i in range(4):
            for j in range(4):
                target[i, j] = p[F_TARGET + 4 * i + j]
        pose_error_into(T, target, p[F_GAIN], xi)
        if not ff_in_task_axes:
            for i in range(6):
                xi[i] += p[F_FF + i]
    else:
        for i in range(6):
            xi[i] = 0.0 if ff_in_task_axes else p[F_FF + i]
    if local:
        x0, x1, x2, x3, x4, x5 = xi[0], xi[1], xi[2], xi[3], xi[4], xi[5]
        for r in range(3):
            xi[r] = T[0, r] * x0 + T[1, r] * x1 + T[2, r] * x2
            xi[3 + r] = T[0, r] * x3 + T[1, r] * x4 + T[2, r] * x5
    if ff_in_task_axes:
        for i in range(6):
            xi[i] += p[F_FF + i]
    count = start
    for r in range(6):
        w = p[F_W + r]
        if w == 0.0:
            continue
        if local:
            base = 0 if r < 3 else 3
            axis = r - base
            for j in range(n):
                rows[count, j] = w * (
                    T[0, axis] * J[base, j] + T[1, axis] * J[base + 1, j] + T[2, axis] * J[base + 2, j]
                )
        else:
            for j in range(n):
                rows[count, j] = w * J[r, j]
        wx = w * xi[r]
        for i in range(n):
            a = rows[count, i]
            c[i] -= a * wx
            for j in range(i, n):
                H[i, j] += a * rows[count, j]
        count += 1
    for i in range(n):
        for j in range(i):
            H[i, j] = H[j, i]
    return count - start


frame_objective = njit(R2, R2, R1, W2, W1, W1, W2, i8)(frame_objective)


def pull_objective(
    weight: float, gain: float, q_goal: FloatArray, q: FloatArray, velocity: FloatArray, c: FloatArray
) -> None:
    """Add the linear part of weight/2 ||dq - v - gain (q_goal - q)||^2 to c (n,) (its H is weight I)."""
    for i in range(q.shape[0]):
        c[i] -= weight * (gain * (q_goal[i] - q[i]) + velocity[i])


pull_objective = njit(f8, f8, R1, R1, R1, W1)(pull_objective)


def rest_scale(weight: float, proximity: float, xi: FloatArray, speed: float) -> float:
    """RestPostureTask's s = weight p^4 min(1, |v*| / speed)^2 (p the singular proximity, v* = xi[:3])."""
    s = weight * (proximity * proximity) ** 2
    if s > 0.0:
        ratio = math.sqrt(xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]) / speed if speed > 0 else 1.0
        s *= min(1.0, ratio) ** 2
    return s


rest_scale = njit(f8, f8, R1, f8)(rest_scale)


def _touch() -> None:
    Parameters.generation += 1


def _frozen(array: FloatArray) -> FloatArray:
    out = np.array(array, dtype=np.float64)
    out.flags.writeable = False
    return out


def _axis_weights(name: str, value: ArrayLike) -> FloatArray:
    """A weight for 3 axes: a float (all three) or (3,), finite, 0..MAX_WEIGHT."""
    array = as_float_array(name, value)
    if array.ndim == 0:
        array = np.full(3, float(array))
    if array.shape != (3,) or not np.all(np.isfinite(array)) or np.any(array < 0) or np.any(array > MAX_WEIGHT):
        raise InvalidInputError(
            f"{name} must be a number or 3 numbers from 0 to {MAX_WEIGHT:g} (0: that axis free); got {value!r}"
        )
    return array


class FrameTask(Checked, Task):
    """Drive a frame of the arm toward a target pose: minimise 1/2 ||W (J' dq - xi*)||^2 with

        xi* = twist_ff + gain [p* - p; log(R* R^T)]   (base frame; rotated into the frame's own
                                                        axes when axes="local"),

    J' the frame's geometric Jacobian in those axes, W = diag(position_weight (3),
    orientation_weight (3)); a weight 0 leaves that axis free (the course's row deletion).
    Without a target (None) the task commands twist_ff alone: velocity tracking.

    frame: a name of robot.frame_names, a chain frame index, or None (the end effector);
    target: (4, 4) pose in the base frame [m] or None; position_weight, orientation_weight: a
    float or (3,), >= 0; gain [1/s] (default 10: about 63 % of an error removed in 0.1 s);
    axes: "base" or "local" (the frame's own axes); twist_ff: (6,) [m/s, rad/s] feed-forward.
    Every attribute is live.
    """

    code = FRAME

    def __init__(
        self,
        frame: str | int | None = None,
        target: ArrayLike | None = None,
        position_weight: ArrayLike = 1.0,
        orientation_weight: ArrayLike = 1.0,
        gain: float = 10.0,
        axes: str = "base",
        twist_ff: ArrayLike | None = None,
    ) -> None:
        self.frame = frame
        self.target = target
        self.position_weight = position_weight
        self.orientation_weight = orientation_weight
        self.gain = gain
        self.axes = axes
        self.twist_ff = twist_ff

    @property
    def frame(self) -> str | int | None:
        """The frame driven: a name, a chain frame index or None (the end effector)."""
        return self._frame

    @frame.setter
    def frame(self, value: str | int | None) -> None:
        if not (
            value is None
            or isinstance(value, str)
            or (isinstance(value, (int, np.integer)) and not isinstance(value, bool))
        ):
            raise InvalidInputError(f"frame must be a frame name, a chain frame index or None; got {value!r}")
        self._frame = value
        _touch()

    @property
    def target(self) -> FloatArray | None:
        """(4, 4) target pose [m] in the base frame, or None (velocity tracking)."""
        return self._target

    @target.setter
    def target(self, value: ArrayLike | None) -> None:
        self._target = None if value is None else _frozen(as_pose("target", value))
        _touch()

    def set_target(self, target: ArrayLike | None) -> None:
        """Set the target pose (4, 4) [m] (None: none)."""
        self.target = target

    @property
    def position_weight(self) -> FloatArray:
        """(3,) weights of the vx vy vz axes."""
        return self._position_weight

    @position_weight.setter
    def position_weight(self, value: ArrayLike) -> None:
        self._position_weight = _frozen(_axis_weights("position_weight", value))
        _touch()

    @property
    def orientation_weight(self) -> FloatArray:
        """(3,) weights of the wx wy wz axes."""
        return self._orientation_weight

    @orientation_weight.setter
    def orientation_weight(self, value: ArrayLike) -> None:
        self._orientation_weight = _frozen(_axis_weights("orientation_weight", value))
        _touch()

    @property
    def weights(self) -> FloatArray:
        """(6,) the per-axis weights, position then orientation (read-only)."""
        return np.concatenate([self._position_weight, self._orientation_weight])

    @property
    def gain(self) -> float:
        """Gain on the pose error [1/s]."""
        return self._gain

    @gain.setter
    def gain(self, value: float) -> None:
        self._gain = as_bounded("gain", value, MAX_GAIN, " [1/s]")
        _touch()

    @property
    def axes(self) -> str:
        """ "base" or "local": the axes the weights and the command apply to."""
        return self._axes

    @axes.setter
    def axes(self, value: str) -> None:
        if value not in AXES:
            raise InvalidInputError(f"axes must be one of {list(AXES)}; got {value!r}")
        self._axes = value
        _touch()

    @property
    def twist_ff(self) -> FloatArray:
        """(6,) feed-forward twist [m/s, rad/s] in the base frame."""
        return self._twist_ff

    @twist_ff.setter
    def twist_ff(self, value: ArrayLike | None) -> None:
        self._twist_ff = _frozen(np.zeros(6) if value is None else as_vector("twist_ff", value, 6))
        _touch()

    def pack(self, robot: object, dt: float) -> FloatArray:
        """The compiled step's parameters (FRAME_SIZE,) for `robot` (the frame resolved)."""
        k, X = robot.frame_ref(self._frame)  # type: ignore[attr-defined]
        p = np.zeros(FRAME_SIZE)
        p[F_K] = k
        p[F_X : F_X + 16] = X.reshape(16)
        if self._target is not None:
            p[F_HAS_TARGET] = 1.0
            p[F_TARGET : F_TARGET + 16] = self._target.reshape(16)
        p[F_FF : F_FF + 6] = self._twist_ff
        p[F_W : F_W + 3] = self._position_weight
        p[F_W + 3 : F_W + 6] = self._orientation_weight
        p[F_GAIN] = self._gain
        p[F_LOCAL] = 1.0 if self._axes == "local" else 0.0
        return p

    def compute_objective(self, state: StepState) -> tuple[FloatArray, FloatArray]:
        """(H (n, n), c (n,)) at state.configuration (frame_objective)."""
        configuration = state.configuration
        if configuration is None:
            raise InvalidInputError("FrameTask needs the step's configuration (state.configuration)")
        T, J = configuration.pose_jacobian(self._frame)
        n = J.shape[1]
        H, c = np.zeros((n, n)), np.zeros(n)
        frame_objective(T, J, self.pack(configuration.robot, state.dt), H, c, np.empty(6), np.empty((6, n)), 0)
        return H, c

    def __repr__(self) -> str:
        return f"FrameTask(frame={self._frame!r}, gain={self._gain}, axes={self._axes!r})"


class PostureTask(Checked, Task):
    """Pull toward a rest configuration: minimise weight/2 ||dq - k (q_rest - q)||^2.

    q_rest: (n,) [rad]; weight >= 0: well below the task's J^T W^2 J so it mostly moves the
    task's null space, well above the damping floor^2 so damping does not cancel it; default
    None: 1e-4 (reach / LYNX_REACH)^2 for the arm it steps (1e-4 for the Lynx); at most 1e6.
    gain k [1/s], at most 1e6. Adds weight I to H and -weight k (q_rest - q) to c. Live.
    """

    code = POSTURE

    def __init__(self, q_rest: ArrayLike, weight: float | None = None, gain: float = 1.0) -> None:
        self.q_rest = q_rest
        self.weight = weight
        self.gain = gain

    @property
    def q_rest(self) -> FloatArray:
        """(n,) the rest configuration [rad] (read-only)."""
        return self._q_rest

    @q_rest.setter
    def q_rest(self, value: ArrayLike) -> None:
        rest = as_float_array("q_rest", value)
        if rest.ndim != 1:
            raise InvalidInputError(f"q_rest must be a 1-D configuration; got shape {rest.shape}")
        check_finite("q_rest", rest)
        self._q_rest = _frozen(rest)
        _touch()

    @property
    def weight(self) -> float | None:
        """The pull's weight (>= 0), or None: DEFAULT_POSTURE_WEIGHT scaled with the arm (`weight_for`)."""
        return self._weight

    @weight.setter
    def weight(self, value: float | None) -> None:
        self._weight = None if value is None else as_bounded("posture weight", value, MAX_WEIGHT)
        _touch()

    def weight_for(self, reach: float) -> float:
        """The weight used for an arm of `reach` [m]: the given one, or 1e-4 (reach / LYNX_REACH)^2."""
        if self._weight is not None:
            return self._weight
        scale = reach_scale(reach)
        return float(f"{DEFAULT_POSTURE_WEIGHT * scale * scale:.12g}")

    @property
    def gain(self) -> float:
        """The pull's gain [1/s]."""
        return self._gain

    @gain.setter
    def gain(self, value: float) -> None:
        self._gain = as_bounded("posture gain", value, MAX_GAIN, " [1/s]")
        _touch()

    def pack(self, robot: object, dt: float) -> FloatArray:
        """[weight, gain, q_rest (n)]."""
        n = robot.n  # type: ignore[attr-defined]
        if self._q_rest.shape != (n,):
            raise InvalidInputError(f"posture q_rest must have shape ({n},); got {self._q_rest.shape}")
        return np.concatenate([[self.weight_for(robot.reach), self._gain], self._q_rest])  # type: ignore[attr-defined]

    def compute_objective(self, state: StepState) -> tuple[float, FloatArray]:
        """(the diagonal weight added to H, the term added to c (n,)); the weight for the state's
        arm (a default weight needs state.configuration, else it is the Lynx's 1e-4)."""
        c = np.zeros(state.q.shape[0])
        configuration = state.configuration
        weight = self.weight_for(LYNX_REACH if configuration is None else configuration.robot.reach)
        pull_objective(weight, self._gain, self._q_rest, state.q, np.zeros_like(c), c)
        return weight, c


class RestPostureTask(Checked, Task):
    """Near singularities, while the task asks for motion, pull toward a rest configuration:
    minimise s/2 ||dq - k (q_rest - q)||^2 with s = weight p^4 min(1, |v*| / speed)^2, where
    p = state.singular_proximity (0 away from a singularity, 1 at one) and v* the linear part
    of the primary task's command.

    Away from singularities s = 0 and it costs no accuracy; at one, where the damping pulls the
    lost directions toward dq = 0 and leaves the way out to chance, it pulls them toward
    q_rest. q_rest: (n,) [rad]; weight: s at the singularity (default 2.5e-3); gain k [1/s];
    speed [m/s] (default 0.1). Live.
    """

    code = REST
    _weight: float
    _gain: float
    _speed: float

    def __init__(self, q_rest: ArrayLike, weight: float = 2.5e-3, gain: float = 1.0, speed: float = 0.1) -> None:
        self.q_rest = q_rest
        self.weight = weight
        self.gain = gain
        self.speed = speed

    @property
    def q_rest(self) -> FloatArray:
        """(n,) the rest configuration [rad] (read-only)."""
        return self._q_rest

    @q_rest.setter
    def q_rest(self, value: ArrayLike) -> None:
        rest = as_float_array("rest", value)
        if rest.ndim != 1:
            raise InvalidInputError(f"rest must be a 1-D configuration [rad]; got shape {rest.shape}")
        check_finite("rest", rest)
        self._q_rest = _frozen(rest)
        _touch()

    weight = property(
        lambda self: self._weight,
        lambda self, v: self._set("_weight", "rest weight", v, MAX_WEIGHT, ""),
        doc="s at a singularity (>= 0).",
    )
    gain = property(
        lambda self: self._gain,
        lambda self, v: self._set("_gain", "rest gain", v, MAX_GAIN, " [1/s]"),
        doc="The pull's gain [1/s].",
    )
    speed = property(
        lambda self: self._speed,
        lambda self, v: self._set("_speed", "rest speed", v, MAX_GAIN, " [m/s]"),
        doc="Command speed [m/s] at which the pull is full.",
    )

    def _set(self, attribute: str, name: str, value: float, upper: float, unit: str) -> None:
        setattr(self, attribute, as_bounded(name, value, upper, unit))
        _touch()

    def pack(self, robot: object, dt: float) -> FloatArray:
        """[weight, gain, speed, q_rest (n)]."""
        n = robot.n  # type: ignore[attr-defined]
        if self._q_rest.shape != (n,):
            raise InvalidInputError(f"rest must have shape ({n},) [rad]; got {self._q_rest.shape}")
        return np.concatenate([[self._weight, self._gain, self._speed], self._q_rest])

    def compute_objective(self, state: StepState) -> tuple[float, FloatArray]:
        """(s on the diagonal, -s k (q_rest - q) added to c (n,))."""
        # no command known: the full pull (a speed of 0 reads as "always full" too)
        xi, speed = (np.zeros(6), 0.0) if state.xi is None else (state.xi, self._speed)
        s = rest_scale(self._weight, state.singular_proximity, xi, speed)
        c = np.zeros(state.q.shape[0])
        pull_objective(s, self._gain, self._q_rest, state.q, np.zeros_like(c), c)
        return s, c


class GuideTask(Task):
    """Pull toward a guide configuration that reaches the target (from `solve_ik`): minimise
    weight/2 ||dq - v_g - k (q_guide - q)||^2 while a guide is set, nothing while none is.

    Strong (default weight 1, above the task's J^T W^2 J): where a straight Cartesian descent
    runs into a joint limit or stalls at a singularity, the arm follows the guide through joint
    space, inside the limits; at the guide both terms vanish, so it costs no accuracy there.
    gain k [1/s] (default 40; a step covers at most half the way, k dt <= 0.5); v_g [rad/s] the
    guide's own velocity when it moves. QPController.track sets it (qp/guide.py has the rules:
    when a held target is searched, when a moving one is followed, when the guide lets go).

    weight > 0, gain > 0 [1/s], release [m] (default 1e-4) <= engage [m] (default 1e-3, at
    most 1), follow (default True): frozen (build another GuideTask); the guide configuration
    is the controller's state (`set_guide`).
    """

    code = GUIDE
    _weight: float
    _gain: float
    _release: float
    _engage: float
    _follow: bool
    _owned: bool
    q_guide: FloatArray | None
    """(n,) the configuration pulled toward [rad], or None."""
    velocity: FloatArray | None
    """(n,) its velocity [rad/s] (a feed-forward), or None."""

    def __init__(
        self, weight: float = 1.0, gain: float = 40.0, release: float = 1e-4, engage: float = 1e-3, follow: bool = True
    ) -> None:
        object.__setattr__(self, "_weight", as_bounded("guide weight", weight, MAX_WEIGHT))
        object.__setattr__(self, "_gain", as_bounded("guide gain", gain, MAX_GAIN, " [1/s]"))
        for name, value in (("weight", self._weight), ("gain", self._gain)):
            if value == 0.0:
                raise InvalidInputError(f"guide {name} must be > 0 (QPController(guide=False) turns the guide off)")
        object.__setattr__(self, "_release", as_bounded("guide release", release, 1.0, " [m]"))
        object.__setattr__(self, "_engage", as_bounded("guide engage", engage, 1.0, " [m]"))
        if self._release > self._engage:
            raise InvalidInputError(
                f"guide release must be <= engage (let go closer than it takes hold); got release {release!r}, "
                f"engage {engage!r} [m]"
            )
        if not isinstance(follow, bool):
            raise InvalidInputError(f"guide follow must be True or False; got {follow!r}")
        object.__setattr__(self, "_follow", follow)
        object.__setattr__(self, "q_guide", None)
        object.__setattr__(self, "velocity", None)
        object.__setattr__(self, "_owned", False)

    weight = property(lambda self: self._weight, doc="Weight of the pull (> 0).")
    gain = property(lambda self: self._gain, doc="Gain of the pull [1/s] (> 0).")
    release = property(lambda self: self._release, doc="Error [m] under which the guide lets go of a held target.")
    engage = property(lambda self: self._engage, doc="Error [m] over which the guide takes hold.")
    follow = property(lambda self: self._follow, doc="Whether a moving target is followed near a singularity.")

    def __setattr__(self, name: str, value: object) -> None:
        raise InvalidInputError(
            f"GuideTask.{name} cannot be assigned (its parameters are frozen: build a new GuideTask and give it to "
            "QPController(guide=...); the guide configuration is set by set_guide)"
        )

    def set_guide(self, q_guide: FloatArray | None, velocity: FloatArray | None = None) -> None:
        """The configuration (n,) [rad] to pull toward, or None to stop pulling; velocity (n,)
        [rad/s]: how fast that configuration moves (a feed-forward), None for a still one."""
        object.__setattr__(self, "q_guide", None if q_guide is None else _frozen(q_guide))
        object.__setattr__(self, "velocity", None if velocity is None else _frozen(velocity))
        if not self._owned:  # a controller's own guide writes its pull into its program itself
            _touch()

    def pack(self, robot: object, dt: float) -> FloatArray:
        """[weight (< 0: no guide set), gain min(k, 0.5 / dt), q_guide (n), v_g (n)]."""
        n = robot.n  # type: ignore[attr-defined]
        if self.q_guide is None:
            return np.concatenate([[-1.0, 0.0], np.zeros(2 * n)])
        velocity = np.zeros(n) if self.velocity is None else self.velocity
        return np.concatenate([[self._weight, min(self._gain, 0.5 / dt)], self.q_guide, velocity])

    def compute_objective(self, state: StepState) -> tuple[float, FloatArray]:
        """(the diagonal weight added to H, the term added to c (n,)); (0, 0) while no guide is set."""
        c = np.zeros(state.q.shape[0])
        if self.q_guide is None:
            return 0.0, c
        velocity = np.zeros_like(c) if self.velocity is None else self.velocity
        pull_objective(self._weight, min(self._gain, 0.5 / state.dt), self.q_guide, state.q, velocity, c)
        return self._weight, c

    def __copy__(self) -> GuideTask:
        return GuideTask(self._weight, self._gain, self._release, self._engage, self._follow)
