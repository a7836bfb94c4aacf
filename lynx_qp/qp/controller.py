"""QPController: one differential-IK step as a QP over the joint velocity dq.

minimise   1/2 ||W (J dq - xi*)||^2 + 1/2 lambda^2 ||dq||^2 + sum of the tasks' terms
subject to lb <= dq <= ub   (velocity, position through dt, optional acceleration; the limits' boxes)
           G dq <= h        (the limits' rows, if any)
"""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import ik  # at call time only: ik imports qp.tasks
from .._checks import as_configuration, as_float_array, as_vector, check_finite
from .._jit import R1, R2, njit
from ..arm import SerialArm
from ..exceptions import InvalidInputError
from . import fast as fast_path
from . import linalg
from .base import Limit, StepState, Task, stack
from .boxqp import OPTIMAL, box_qp
from .damping import AdaptiveDamping, ConstantDamping
from .fast import _axis_error, _pose_defects, _remember
from .limits import JointLimits, check_dt
from .solvers import DEFAULT_SOLVER, make_backend
from .tasks import GuideTask, PoseTask, PostureTask, RestPostureTask, TwistTask, as_weights

FloatArray = NDArray[np.float64]
UNCONSTRAINED = "unconstrained"
"""Solution.solver when the unconstrained minimiser already met every bound (no solver call)."""
FALLBACK = "fallback"
"""Solution.solver when the solver failed and clipped DLS produced dq."""
_FOLLOW_TRAVEL = 1.0  # [s] at the speed limits: a followed guide farther off is another branch, not a way out
_FOLLOW_WAIT = 10  # calls to wait after a follow run that did not reach the target
MAX_POSITION = 1e3
"""[m]: the largest target coordinate accepted (as for arm and task files)."""
ZERO_EIGENVALUE = linalg.ZERO_EIGENVALUE
"""An eigenvalue of H below this fraction of the largest is taken as 0 (sigma_min = 0)."""
_NO_OMEGA = np.full(3, np.nan)  # solve's omega=None: orientation free
_NO_TWIST = np.zeros(6)  # track's twist_ff=None
_POSITION_AXES = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
_BOUND_TOL = 1e-9
_LIMIT_FLAGS = fast_path.OUTSIDE | fast_path.RELAXED
_SHIFT = fast_path.WEIGHTED_SHIFT
_clock = time.perf_counter
_ROW_TOL = 1e-9


def _vector3(name: str, value: ArrayLike) -> FloatArray:
    """value as a (3,) float64 array (NaN and inf are judged by the caller)."""
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == (3,):
        return value
    array = as_float_array(name, value)
    if array.shape != (3,):
        raise InvalidInputError(f"{name} must have shape (3,); got shape {array.shape}")
    return array


class Solution:
    """One controller step.

    dq: (n,) joint velocity [rad/s], always finite, within [lb, ub].
    status: "optimal" when nothing was repaired; otherwise "+"-joined flags among
    "outside_limits" (q started outside its position limits; the bounds only move it back),
    "acceleration_relaxed" (only after a start outside the limits), "solver_fallback" (the
    solver failed or the QP was not finite; clipped DLS was used, and rows G dq <= h may not
    hold), "solver_inaccurate" (an iterative solver's answer could not be refined to the
    exact optimum; it is used as the solver gave it).
    solve_time_s: the whole step [s]. sigma_min: the smallest of the min(k, n) singular
    values of W J that k weighted axes can have non-zero (NaN when no axis is weighted); where
    the step did not need its value (at or above the adaptive damping's threshold, or constant
    damping) it is computed when first read. damping: lambda used. lb, ub: (n,) bounds
    [rad/s]. active_lower, active_upper: (n,) bools, bounds met to 1e-9. solver: who produced
    dq: the backend's name, "unconstrained" (the unconstrained minimiser met every bound, no
    solver call was needed) or "fallback".
    """

    __slots__ = ("_lb", "_out", "_sigma_min", "_ub", "_weighted", "damping", "dq", "solve_time_s", "solver", "status")

    def __init__(
        self,
        dq: FloatArray,
        status: str,
        solve_time_s: float,
        sigma_min: float,
        damping: float,
        lb: FloatArray | None,
        ub: FloatArray | None,
        solver: str,
        out: FloatArray | None = None,
        weighted: int = 0,
    ) -> None:
        """lb, ub None: rows 1 and 2 of `out` (3 + n, n), the compiled path's, whose rows 3: hold
        the twist task's H for a LAZY sigma_min (with `weighted`: min(k, n))."""
        self.dq = dq
        self.status = status
        self.solve_time_s = solve_time_s
        self._sigma_min = sigma_min
        self.damping = damping
        self._lb = lb
        self._ub = ub
        self.solver = solver
        self._out = out
        self._weighted = weighted

    @property
    def sigma_min(self) -> float:
        """The smallest weighted singular value of the step's twist task (see the class)."""
        if self._sigma_min == fast_path.LAZY and self._out is not None:
            self._sigma_min = linalg.kth_singular_value(self._out[3:], self._weighted)
        return self._sigma_min

    @property
    def lb(self) -> FloatArray:
        """(n,) lower bounds of dq [rad/s]."""
        return self._out[1] if self._lb is None and self._out is not None else self._lb  # type: ignore[return-value]

    @property
    def ub(self) -> FloatArray:
        """(n,) upper bounds of dq [rad/s]."""
        return self._out[2] if self._ub is None and self._out is not None else self._ub  # type: ignore[return-value]

    def __repr__(self) -> str:
        return (
            f"Solution(dq={self.dq!r}, status={self.status!r}, solve_time_s={self.solve_time_s!r}, "
            f"sigma_min={self.sigma_min!r}, damping={self.damping!r}, lb={self.lb!r}, ub={self.ub!r}, "
            f"solver={self.solver!r})"
        )

    @property
    def active_lower(self) -> NDArray[np.bool_]:
        """(n,) True where dq is at its lower bound (to 1e-9 rad/s)."""
        return self.dq <= self.lb + _BOUND_TOL

    @property
    def active_upper(self) -> NDArray[np.bool_]:
        """(n,) True where dq is at its upper bound (to 1e-9 rad/s)."""
        return self.dq >= self.ub - _BOUND_TOL


class QPController:
    """Velocity-level IK by a QP with damping and hard joint limits, for `robot` at period dt [s].

    damping: None (adaptive: AdaptiveDamping()), a float (constant lambda), or a damping object.
    solver: a name from `available_solvers()`; default "daqp" (exact, persistent workspace).
    weights: default 6 per-axis weights (vx vy vz wx wy wz) of the twist task; frame: "base"
    or "tool" axes. position_gain: fraction (0, 1] of the distance to a position limit one step
    may cover. ddq_max: optional joint acceleration limit [rad/s^2] (the arm is taken to
    start at rest; `reset` forgets the previous dq). posture: optional PostureTask.
    tracking_gain: PoseTask gain [1/s] used by `track`. try_unconstrained: first try the
    unconstrained minimiser (one Cholesky solve) and call the solver only when it breaks a
    bound; the result is the same QP optimum either way. tasks: further objective terms
    (`Task` objects); limits: further constraints (`Limit` objects): a user's own task or
    limit needs no change here. rest: (n,) [rad], a configuration to fall back toward near
    singularities (`RestPostureTask`: free away from them, so it costs no accuracy; near one
    it decides the lost directions, e.g. which way the elbow bends when leaving full stretch).
    guide: True (default), False or a GuideTask: `track` consults `solve_ik` so that a target
    some in-limit configuration reaches is reached even where a straight Cartesian descent
    would stop against a joint limit or stall at a singularity: a target held from one call
    to the next is searched (one start a call, never a whole multi-start solve in one step) and
    the arm pulled toward the answer its joints reach soonest; near a singularity a moving
    target the arm lags is followed. The guide lets go once the target is (nearly) met, so
    posture tasks work there; a target that moves every call and is tracked within 1 mm never
    triggers it. Out of reach, the guide is the closest point solve_ik finds. See GuideTask.
    solve_ik weighs base-frame axes: with frame="tool" the guide takes the call's weights as if
    they were base-frame ones (the same when the position weights are equal and the angular
    ones are).
    """

    def __init__(
        self,
        robot: SerialArm,
        dt: float = 0.01,
        *,
        damping: float | ConstantDamping | AdaptiveDamping | None = None,
        solver: str = DEFAULT_SOLVER,
        weights: ArrayLike | None = None,
        frame: str = "base",
        position_gain: float = 0.5,
        ddq_max: ArrayLike | None = None,
        posture: PostureTask | None = None,
        tracking_gain: float = 10.0,
        try_unconstrained: bool = True,
        tasks: Sequence[Task] = (),
        limits: Sequence[Limit] = (),
        rest: ArrayLike | None = None,
        guide: bool | GuideTask = True,
        fast: bool = True,
    ) -> None:
        if not isinstance(robot, SerialArm):
            raise InvalidInputError(f"robot must be a SerialArm (e.g. lynx_qp.lynx()); got {type(robot).__name__}")
        self.robot = robot
        self.dt = check_dt(dt)
        if damping is None:
            self.damping: ConstantDamping | AdaptiveDamping = AdaptiveDamping()
        elif isinstance(damping, (ConstantDamping, AdaptiveDamping)):
            self.damping = damping
        else:
            self.damping = ConstantDamping(damping)
        self._threshold = self.damping.threshold if isinstance(self.damping, AdaptiveDamping) else 0.0
        self.twist_task = TwistTask(weights, frame)
        self._position_weights = self.twist_task.weights * _POSITION_AXES
        self.joint_limits = JointLimits(robot, self.dt, position_gain, ddq_max)
        if posture is not None and not isinstance(posture, PostureTask):
            raise InvalidInputError(f"posture must be a PostureTask (lq.PostureTask(q_rest)) or None; got {posture!r}")
        if posture is not None and posture.q_rest.shape != (robot.n,):
            raise InvalidInputError(f"posture q_rest must have shape ({robot.n},); got {posture.q_rest.shape}")
        self.posture = posture
        _check_terms(tasks, limits)
        self.rest = None if rest is None else RestPostureTask(rest)
        if self.rest is not None and self.rest.q_rest.shape != (robot.n,):
            raise InvalidInputError(f"rest must have shape ({robot.n},) [rad]; got {self.rest.q_rest.shape}")
        self._state = fast_path.State(robot._table)  # dq_prev, the held target, the compiled path's parameters
        self._q_shape = (robot.n,)
        if isinstance(guide, GuideTask):
            self.guide: GuideTask | None = copy.copy(guide)  # its state is this controller's
            self.guide._on_change = None
            self.guide.set_guide(None)
        elif isinstance(guide, bool):
            self.guide = GuideTask() if guide else None
        else:
            raise InvalidInputError(f"guide must be True, False or a GuideTask; got {guide!r}")
        if self.guide is not None:  # solve_ik's starts made now, not in the first guided step
            ik._unit_samples(robot.n, ik.STARTS)
        self._held_target = self._state.held_target  # the last target track saw (NaN: none), and its weights
        self._held_weights = self._state.held_weights
        self._search: ik.IKSearch | None = None
        self._searched = False  # a search has run for the held target
        self._follow_wait = 0
        builtin = [task for task in (posture, self.rest, self.guide) if task is not None]
        self.tasks: list[Task] = [*builtin, *tasks]
        self.limits: list[Limit] = [self.joint_limits, *limits]
        self.pose_task = PoseTask(tracking_gain, frame=frame, argument="tracking_gain")
        self._backend = make_backend(solver, robot.n)
        self.solver = self._backend.name
        self._n = robot.n
        self.try_unconstrained = bool(try_unconstrained)
        if not isinstance(fast, bool):
            raise InvalidInputError(f"fast must be True or False; got {fast!r}")
        self._fast = self._pack_fast() if fast else None
        """The backend while the compiled path serves this controller (None: the general path)."""
        if self.guide is not None:
            self.guide._on_change = self._pack_guide
        self._pack_guide()

    @property
    def try_unconstrained(self) -> bool:
        """Whether a step first tries the unconstrained minimiser (the same optimum either way)."""
        return self._state.scalars[fast_path.TRY_UNCONSTRAINED] != 0.0

    @try_unconstrained.setter
    def try_unconstrained(self, value: bool) -> None:
        self._state.scalars[fast_path.TRY_UNCONSTRAINED] = 1.0 if value else 0.0

    @property
    def _dq_prev(self) -> FloatArray:
        """(n,) the previous step's dq [rad/s], the acceleration limit's reference (a view)."""
        return self._state.dq_prev

    @_dq_prev.setter
    def _dq_prev(self, value: FloatArray) -> None:
        self._state.dq_prev[:] = value

    @property
    def _near_singular(self) -> float:
        """The last step's singular proximity (StepState.singular_proximity): the guide follows above 0."""
        return float(self._state.scalars[fast_path.NEAR])

    @_near_singular.setter
    def _near_singular(self, value: float) -> None:
        self._state.scalars[fast_path.NEAR] = value

    def reset(self) -> None:
        """Forget the previous dq (the acceleration limit's reference: the arm is at rest) and
        any guide."""
        self._dq_prev = np.zeros(self._n)
        self._held_target.fill(np.nan)  # NaN equals nothing: the next target is new
        self._search = None
        self._searched = False
        self._follow_wait = 0
        self._near_singular = 0.0
        if self.guide is not None:
            self.guide.set_guide(None)
        self._pack_guide()

    # -- boundary -----------------------------------------------------------------------------

    def _command(
        self, v: ArrayLike, omega: ArrayLike | None, weights: ArrayLike | None
    ) -> tuple[FloatArray, FloatArray]:
        """Commanded twist xi (6,) with NaN axes set to 0, and the weights (6,) with those axes 0."""
        xi = np.empty(6)
        xi[:3] = _vector3("v", v)
        w = self.twist_task.weights if weights is None else as_weights(weights)
        if omega is None:
            xi[3:] = 0.0
            w = self._position_weights if weights is None else w * _POSITION_AXES
        else:
            xi[3:] = _vector3("omega", omega)
        if np.any(np.abs(xi) > fast_path.MAX_SPEED):
            bad = int(np.flatnonzero(np.abs(xi) > fast_path.MAX_SPEED)[0])
            name, entry = ("v", bad) if bad < 3 else ("omega", bad - 3)
            if np.isinf(xi[bad]):
                raise InvalidInputError(f"{name} must be finite or NaN (unconstrained); entry {entry} is {xi[bad]}")
            unit = "m/s" if bad < 3 else "rad/s"
            raise InvalidInputError(
                f"{name} must be within {fast_path.MAX_SPEED:g} {unit} of 0 on each axis (as task files); "
                f"entry {entry} is {xi[bad]:g}"
            )
        total = sum(xi.tolist())
        if total - total != 0.0:  # NaN somewhere (rare: the fast test is plain floats)
            nan = np.isnan(xi)
            w = w * ~nan
            xi[nan] = 0.0
        return xi, w

    def solve(
        self, q: ArrayLike, v: ArrayLike, omega: ArrayLike | None = None, weights: ArrayLike | None = None
    ) -> Solution:
        """One step toward the commanded end-effector twist.

        q: (n,) [rad] (a 6th gripper entry is ignored); v: (3,) [m/s], omega: (3,) [rad/s] or
        None (orientation unconstrained), base frame (tool frame if frame="tool"); NaN entries
        are unconstrained. weights: 6 per-axis weights overriding the controller's for this step.
        """
        start = _clock()
        if self._fast is self._backend:
            fast_q = type(q) is np.ndarray and q.dtype == np.float64 and q.shape == self._q_shape
            q_now: FloatArray = q if fast_q else as_configuration("q", q, self._n, allow_batch=False)  # type: ignore[assignment]
            v_now = _vector3("v", v)
            omega_now = _NO_OMEGA if omega is None else _vector3("omega", omega)
            if weights is not None:
                w_now = as_weights(weights) if omega is not None else as_weights(weights) * _POSITION_AXES
            else:
                w_now = self.twist_task.weights if omega is not None else self._position_weights
            out, sigma_min, damping, flags = fast_path.fast_solve(q_now, v_now, omega_now, w_now, self._state.buffer)
            if not flags & (fast_path.NEEDS_FALLBACK | fast_path.INFINITE | fast_path.BAD_INPUT):
                return self._fast_solution(out, sigma_min, damping, flags, start)
        q_now = as_configuration("q", q, self._n, allow_batch=False)  # the checks' words
        xi, w = self._command(v, omega, weights)  # the checks' words; or the general path's fallback
        T, J = self.robot._fk_jacobian_unchecked(q_now)
        return self._general_step(q_now, T, J, xi, w, start)

    def track(
        self,
        q: ArrayLike,
        target: ArrayLike,
        twist_ff: ArrayLike | None = None,
        weights: ArrayLike | None = None,
    ) -> Solution:
        """One closed-loop step toward the target pose (4, 4): xi* = xi_ff + K (pose error).

        twist_ff: (6,) feed-forward twist [m/s, rad/s] of the reference, or None. weights as
        in `solve`; weight the angular axes 0 to track the position only. With the guide on
        (the default), a target held from one call to the next is also steered toward by
        `solve_ik`'s answer (see the class docstring).
        """
        start = _clock()
        if (
            self._fast is self._backend
            and type(target) is np.ndarray
            and target.dtype == np.float64
            and target.shape == (4, 4)
        ):
            fast_q = type(q) is np.ndarray and q.dtype == np.float64 and q.shape == self._q_shape
            q_now: FloatArray = q if fast_q else as_configuration("q", q, self._n, allow_batch=False)  # type: ignore[assignment]
            if twist_ff is None:
                ff = _NO_TWIST
            elif type(twist_ff) is np.ndarray and twist_ff.dtype == np.float64 and twist_ff.shape == (6,):
                ff = twist_ff  # its finiteness is checked in the compiled step
            else:
                ff = _as_finite_vector("twist_ff", twist_ff, 6)
            w = self.twist_task.weights if weights is None else as_weights(weights)
            buffer = self._state.buffer
            out, sigma_min, damping, flags = fast_path.track_step(q_now, target, ff, w, buffer)
            if flags & fast_path.BAD_INPUT:  # raise in the words of the checks
                as_configuration("q", q, self._n, allow_batch=False)
                _as_finite_vector("twist_ff", ff, 6)
                _as_pose("target", target)
            elif flags & fast_path.GUIDE_BUSY:
                scalars = self._state.scalars
                self._guide_decide(q_now, target, w, float(scalars[fast_path.ERROR]), scalars[fast_path.SAME] != 0.0)
                out, sigma_min, damping, flags = fast_path.track_resume(q_now, target, ff, w, buffer)
            if not flags & (fast_path.NEEDS_FALLBACK | fast_path.BAD_INPUT):
                return self._fast_solution(out, sigma_min, damping, flags, start)
            if flags & fast_path.NEEDS_FALLBACK:
                T, J = self._state.T.copy(), self._state.J.copy()
                return self._general_step(q_now, T, J, self._track_twist(T, target, ff), w, start, target, ff)
        q_now = as_configuration("q", q, self._n, allow_batch=False)
        T_target = _as_pose("target", target)
        feed = None if twist_ff is None else _as_finite_vector("twist_ff", twist_ff, 6)
        w = self.twist_task.weights if weights is None else as_weights(weights)
        T, J = self.robot._fk_jacobian_unchecked(q_now)
        if self.guide is not None:
            self._update_guide(q_now, T, T_target, w)
        return self._step(q_now, T, J, self._track_twist(T, T_target, feed), w, start, T_target, feed)

    def _track_twist(self, T: FloatArray, target: FloatArray, ff: FloatArray | None) -> FloatArray:
        """track's command xi* (6,), in the tool frame if the controller's frame is "tool"."""
        return self.pose_task.command_at(T, target, ff)

    def _update_guide(self, q: FloatArray, T: FloatArray, target: FloatArray, w: FloatArray) -> None:
        """Set, move or drop the guide for this call's target (see GuideTask for the rules)."""
        guide = self.guide
        assert guide is not None
        error = _axis_error(T, target, w)
        same = _remember(target, w, self._held_target, self._held_weights, guide.release)
        self._guide_decide(q, target, w, error, same)

    def _guide_decide(self, q: FloatArray, target: FloatArray, w: FloatArray, error: float, same: bool) -> None:
        """The guide's rules, given the axis error [m] and whether the target is the held one."""
        self._guide_rules(q, target, w, error, same)
        self._pack_guide()

    def _guide_rules(self, q: FloatArray, target: FloatArray, w: FloatArray, error: float, same: bool) -> None:
        guide = self.guide
        assert guide is not None
        if not same:  # a new target
            self._search = None
            self._searched = False
            if error > guide.engage and guide.follow and self._follow_wait == 0 and self._near_singular > 0.0:
                self._follow(q, target, w)
            else:
                self._follow_wait = max(0, self._follow_wait - 1)
                guide.set_guide(None)
            return
        if error <= guide.release:
            self._search = None
            self._searched = False  # should the error grow past engage again, search again
            guide.set_guide(None)
            return
        if self._search is None:
            if self._searched or (guide.q_guide is None and error <= guide.engage):
                return
            if guide.q_guide is not None:
                guide.set_guide(guide.q_guide)  # a followed guide, now still
            self._search = ik.IKSearch(
                self.robot, self._held_target.copy(), self._held_weights.copy(), q, 1e-9, ik.STARTS, first=False
            )
            self._searched = True
        search = self._search
        search.advance(1)
        found = search.last_q if search.last_residual <= 1e-9 else None
        if found is not None and (guide.q_guide is None or self._travel(q, found) < self._travel(q, guide.q_guide)):
            guide.set_guide(found)
        if search.done:
            if guide.q_guide is None:  # out of reach: the closest point found
                guide.set_guide(search.best_q)
            self._search = None

    def _follow(self, q: FloatArray, target: FloatArray, w: FloatArray) -> None:
        """A moving target the arm is more than `engage` off: one bounded LM run from the last
        guide (or q) for it; the guide moves with it (its velocity a feed-forward), or is
        dropped where the run does not reach it (out of reach: the task alone decides)."""
        guide = self.guide
        assert guide is not None
        robot = self.robot
        previous = guide.q_guide
        start = q if previous is None else previous
        found, residual = ik.bounded_lm(
            robot.chain.table, start, target, w, robot.q_min, robot.q_max, 1e-9, ik.ITERATIONS
        )
        if residual > 1e-9 or self._travel(q, found) > _FOLLOW_TRAVEL:  # out of reach, or far: wait, retry
            guide.set_guide(None)
            self._follow_wait = _FOLLOW_WAIT
            return
        velocity = None
        if previous is not None:
            velocity = (found - previous) / self.dt
            if np.any(np.abs(velocity) > robot.dq_max):  # a jump to another branch, not a motion
                velocity = None
        guide.set_guide(found, velocity)

    def _travel(self, q: FloatArray, q_goal: FloatArray) -> float:
        """Seconds from q to q_goal at the joints' speed limits (the slowest joint's)."""
        return float(np.max(np.abs(q_goal - q) / self.robot.dq_max))

    # -- the per-step path (inputs already checked) ----------------------------------------

    def _pack_fast(self) -> object | None:
        """Pack the built-in terms' parameters into the state; the backend when the compiled
        path can serve this controller, None when a term is not a built-in one."""
        state = self._state
        scalars, vectors = state.scalars, state.vectors
        scalars[fast_path.GAIN] = self.pose_task.gain
        scalars[fast_path.MAX_POSITION] = MAX_POSITION
        guide = self.guide
        scalars[fast_path.GUIDE_ON] = 0.0 if guide is None else 1.0
        scalars[fast_path.TOLERANCE] = -1.0 if guide is None else guide.release  # -1: never "held"
        if guide is not None:
            scalars[fast_path.FOLLOW] = 1.0 if guide.follow else 0.0
            scalars[fast_path.ENGAGE] = guide.engage
            scalars[fast_path.RELEASE] = guide.release
        if self.tasks != [task for task in (self.posture, self.rest, self.guide) if task is not None]:
            return None  # a user's task
        if len(self.limits) != 1 or self._backend.name != DEFAULT_SOLVER:
            return None
        if type(self.damping) not in (ConstantDamping, AdaptiveDamping):
            return None
        if self.posture is not None and type(self.posture) is not PostureTask:
            return None
        if guide is not None and type(guide) is not GuideTask:
            return None
        scalars[fast_path.TOOL] = 1.0 if self.twist_task.frame == "tool" else 0.0
        if isinstance(self.damping, AdaptiveDamping):
            scalars[fast_path.THRESHOLD] = self.damping.threshold
            scalars[fast_path.LAMBDA_MAX] = self.damping.lambda_max
            scalars[fast_path.FLOOR] = self.damping.floor
        else:
            scalars[fast_path.FLOOR] = self.damping.value
        scalars[fast_path.POSTURE_W] = -1.0 if self.posture is None else self.posture.weight
        if self.posture is not None:
            scalars[fast_path.POSTURE_K] = self.posture.gain
            vectors[fast_path.POSTURE_Q] = self.posture.q_rest
        scalars[fast_path.REST_W] = -1.0 if self.rest is None else self.rest.weight
        if self.rest is not None:
            scalars[fast_path.REST_K] = self.rest.gain
            scalars[fast_path.REST_SPEED] = self.rest.speed
            vectors[fast_path.REST_Q] = self.rest.q_rest
        limits = self.joint_limits
        scalars[fast_path.K_OVER_DT] = limits._k_over_dt
        scalars[fast_path.DT] = self.dt
        scalars[fast_path.HAS_ACCELERATION] = 0.0 if limits._dv_max is None else 1.0
        vectors[fast_path.Q_MIN] = limits.q_min
        vectors[fast_path.Q_MAX] = limits.q_max
        vectors[fast_path.DQ_MAX] = limits.dq_max
        vectors[fast_path.BRAKE] = limits._brake
        if limits._dv_max is not None:
            vectors[fast_path.DV_MAX] = limits._dv_max
        return self._backend

    def _step(
        self,
        q: FloatArray,
        T: FloatArray,
        J: FloatArray,
        xi: FloatArray,
        w: FloatArray,
        start: float,
        target: FloatArray | None = None,
        ff: FloatArray | None = None,
    ) -> Solution:
        if self._fast is self._backend:
            out, sigma_min, damping, flags = fast_path.fast_track(J, T, xi, w, q, self._state.buffer)
            if not flags & fast_path.NEEDS_FALLBACK:
                return self._fast_solution(out, sigma_min, damping, flags, start)
        return self._general_step(q, T, J, xi, w, start, target, ff)

    def _pack_guide(self) -> None:
        """The guide's current state into the compiled path's parameters: its pull, and whether
        its rules can change anything this call (if not, a track step needs no Python)."""
        scalars, vectors = self._state.scalars, self._state.vectors
        guide = self.guide
        if guide is not None and guide.q_guide is not None:
            scalars[fast_path.GUIDE_W] = guide.weight
            scalars[fast_path.GUIDE_K] = min(guide.gain, 0.5 / self.dt)
            vectors[fast_path.GUIDE_Q] = guide.q_guide
            vectors[fast_path.GUIDE_V] = 0.0 if guide.velocity is None else guide.velocity
        else:
            scalars[fast_path.GUIDE_W] = -1.0
        idle = guide is not None and guide.q_guide is None and self._search is None and self._follow_wait == 0
        scalars[fast_path.GUIDE_IDLE] = 1.0 if idle else 0.0
        scalars[fast_path.SEARCHED] = 1.0 if self._searched else 0.0

    def _fast_solution(self, out: FloatArray, sigma_min: float, damping: float, flags: int, start: float) -> Solution:
        """The compiled path's Solution (its dq_prev already updated)."""
        limits = self.joint_limits
        if flags & _LIMIT_FLAGS:
            outside, relaxed = bool(flags & fast_path.OUTSIDE), bool(flags & fast_path.RELAXED)
            limits.outside, limits.relaxed = outside, relaxed
            status = "+".join(
                name for name, on in (("outside_limits", outside), ("acceleration_relaxed", relaxed)) if on
            )
        else:
            status = "optimal"
            limits.outside = limits.relaxed = False
        solver = fast_path.SOLVER if flags & fast_path.SOLVED else UNCONSTRAINED
        elapsed = _clock() - start
        return Solution(out[0], status, elapsed, sigma_min, damping, None, None, solver, out, flags >> _SHIFT)

    def _general_step(
        self,
        q: FloatArray,
        T: FloatArray,
        J: FloatArray,
        xi: FloatArray,
        w: FloatArray,
        start: float,
        target: FloatArray | None = None,
        ff: FloatArray | None = None,
    ) -> Solution:
        """Build the step's state, stack every task and limit, try the unconstrained minimiser,
        solve, fall back, report. xi: (6,) the command in the task frame (track: the pose
        task's toward `target` with feed-forward ff)."""
        state = StepState(q, T, J, self.dt, self._dq_prev, xi=xi, weights=w, target=target, twist_ff=ff)
        state.sigma_min = self.twist_task.singular_value(state)
        state.damping = self.damping.compute(state.sigma_min)
        if self._threshold > 0.0 and state.sigma_min < self._threshold:  # False for NaN
            state.singular_proximity = 1.0 - state.sigma_min / self._threshold
        self._near_singular = state.singular_proximity
        # xi is already the pose task's command in track: the twist task of xi is its objective
        qp = stack([self.twist_task, self.damping, *self.tasks], self.limits, state)
        H, c, lb, ub, G, h = qp.H, qp.c, qp.lb, qp.ub, qp.G, qp.h
        minimiser, within = _minimise(H, c, lb, ub)
        self.last_qp = (H, c, lb, ub)  # the step's QP (H damped), for checks and inspection
        if within and G is not None and h is not None:
            within = bool(np.all(G @ minimiser <= h + _ROW_TOL))
        inaccurate = False
        if within and self.try_unconstrained:
            dq, producer = minimiser, UNCONSTRAINED  # meets every bound: it is the QP's solution
        else:
            solved = self._backend.solve(H, c, lb, ub, G, h) if _finite_sum(H, c) else None
            if solved is None:
                dq, producer = self._fallback(H, c, lb, ub), FALLBACK
            else:
                dq, producer = solved, self.solver
                if not self._backend.exact and G is None:
                    inaccurate = not _refine(H, c, lb, ub, dq)  # in place: the exact optimum when it succeeds
                np.maximum(dq, lb, out=dq)  # solver tolerances: never report a bound violated
                np.minimum(dq, ub, out=dq)
        self._dq_prev = dq  # copied into the state: the caller owns dq
        flags = qp.flags + ("solver_fallback",) * (producer == FALLBACK) + ("solver_inaccurate",) * inaccurate
        return Solution(
            dq=dq,
            status="+".join(flags) if flags else "optimal",
            solve_time_s=time.perf_counter() - start,
            sigma_min=state.sigma_min,
            damping=state.damping,
            lb=lb,
            ub=ub,
            solver=producer,
        )

    @staticmethod
    def _fallback(H: FloatArray, c: FloatArray, lb: FloatArray, ub: FloatArray) -> FloatArray:
        """Clipped damped least squares: the minimum-norm minimiser of the (damped) objective,
        by lstsq with singular values below 1e-10 of the largest dropped, clipped into the bounds;
        a QP that is not finite gives the point of the box nearest zero."""
        if not _finite_sum(H, c):
            return np.clip(np.zeros(len(c)), lb, ub)
        dq = np.linalg.lstsq(H, -c, rcond=1e-10)[0]
        return np.clip(np.nan_to_num(dq, nan=0.0, posinf=0.0, neginf=0.0), lb, ub)


def _check_terms(tasks: Sequence[Task], limits: Sequence[Limit]) -> None:
    """tasks and limits as sequences of objects with the interface's methods (a subclass of
    Task or Limit must define one of its own), or InvalidInputError naming the entry."""
    for name, terms in (("tasks", tasks), ("limits", limits)):
        if isinstance(terms, (Task, Limit)) or not isinstance(terms, (list, tuple)):
            raise InvalidInputError(f"{name} must be a list of objects; got {terms!r} (write {name}=[...])")
    for k, task in enumerate(tasks):
        method = getattr(type(task), "compute_objective", None)
        if not callable(method) or method is Task.compute_objective:
            raise InvalidInputError(f"tasks[{k}] must have a compute_objective(state) method; got {task!r}")
    for k, limit in enumerate(limits):
        own = [
            getattr(type(limit), method, None) is not getattr(Limit, method) and callable(getattr(limit, method, None))
            for method in ("compute_constraints", "compute_bounds", "compute_inequalities")
        ]
        if not any(own):
            raise InvalidInputError(
                f"limits[{k}] must have compute_constraints, compute_bounds or compute_inequalities; got {limit!r}"
            )


def _minimise(H: FloatArray, c: FloatArray, lb: FloatArray, ub: FloatArray) -> tuple[FloatArray, bool]:
    """x = -H^-1 c (H (n, n) as stacked, damping included) and whether lb <= x <= ub.

    By Cholesky; a pivot below 1e-12 of its diagonal entry (H singular to working precision,
    e.g. no damping and fewer weighted axes than joints) gives (zeros, False): the solver decides.
    """
    n = c.shape[0]
    L = np.zeros((n, n))
    x = np.zeros(n)
    if not linalg.cholesky(H, 0.0, 1e-12, L):
        return x, False
    y = np.empty(n)
    for i in range(n):  # L y = -c
        s = -c[i]
        for k in range(i):
            s -= L[i, k] * y[k]
        y[i] = s / L[i, i]
    for i in range(n - 1, -1, -1):  # L^T x = y
        s = y[i]
        for k in range(i + 1, n):
            s -= L[k, i] * x[k]
        x[i] = s / L[i, i]
    within = True
    for i in range(n):
        if not (lb[i] <= x[i] <= ub[i]):  # also False for NaN
            within = False
    return x, within


_minimise = njit(R2, R1, R1, R1)(_minimise)


def _finite_sum(H: FloatArray, c: FloatArray) -> bool:
    """Whether every entry of H and c is finite (a sum is NaN or inf otherwise, or overflows)."""
    return math.isfinite(float(H.sum()) + float(c.sum()))


def _as_pose(name: str, value: ArrayLike) -> FloatArray:
    """A (4, 4) homogeneous pose (finite, last row [0 0 0 1], a rotation), or InvalidInputError."""
    T = value if type(value) is np.ndarray and value.dtype == np.float64 else as_float_array(name, value)
    if T.shape != (4, 4):
        raise InvalidInputError(f"{name} must be a (4, 4) pose; got shape {T.shape}")
    finite, bottom, orthonormality, determinant = _pose_defects(T)
    if not finite:
        check_finite(name, T)
    if max(abs(T[0, 3]), abs(T[1, 3]), abs(T[2, 3])) > MAX_POSITION:
        raise InvalidInputError(
            f"{name}'s position must be within {MAX_POSITION:g} m of the base on each axis; got {T[:3, 3].tolist()}"
        )
    if bottom > 1e-9:
        raise InvalidInputError(f"{name}'s last row must be [0, 0, 0, 1]; got {T[3].tolist()}")
    if orthonormality > 1e-6 or determinant < 0.0:
        raise InvalidInputError(
            f"{name}'s rotation is not a rotation: max |R^T R - I| = {orthonormality:.3g}, det R = "
            f"{determinant:.6g} (allowed: 1e-6 and > 0); orthonormalise it"
        )
    return T


def _as_finite_vector(name: str, value: ArrayLike, length: int) -> FloatArray:
    """A finite float vector of the given length, or InvalidInputError (a plain float sum as the fast test)."""
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == (length,):
        total = sum(value.tolist())
        if total - total == 0.0:
            return value
    return as_vector(name, value, length)


def _refine(H: FloatArray, c: FloatArray, lb: FloatArray, ub: FloatArray, x: FloatArray) -> bool:
    """Turn an iterative solver's x (n,) into the exact optimum of the box QP, in place: box_qp
    (a primal active-set method that ends on every input) warm-started at x. True when it
    ends OPTIMAL; False (x unchanged) otherwise."""
    y = x.copy()
    if box_qp(H, c, lb, ub, y) != OPTIMAL:
        return False
    x[:] = y
    return True
