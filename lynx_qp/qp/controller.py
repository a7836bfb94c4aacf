"""QPController: the stateful convenience over the compiled step (step.py).

It keeps what must persist between steps (the previous dq for an acceleration limit, the
reachability guide) and the packed program of its terms, which it rebuilds whenever any of its
own options or any built-in term's parameter changed (base.Parameters.generation): every
public attribute is live or refuses assignment.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_configuration, as_float_array, as_pose, as_vector, as_weights
from ..arm import SerialArm
from ..configuration import Configuration
from ..exceptions import InfeasibleError, InvalidInputError
from . import step as core
from .base import Limit, Parameters, StepState, Task, check_terms
from .damping import AdaptiveDamping, ConstantDamping
from .guide import STATE_SIZE, Guide
from .limits import JointLimits, check_dt
from .options import Options
from .solution import Solution, Status, status_of
from .solvers import COMPILED
from .tasks import (
    F_W,
    FrameTask,
    GuideTask,
    PostureTask,
)

FloatArray = NDArray[np.float64]
_NO_OMEGA = np.full(3, np.nan)
_NO_TWIST = np.zeros(6)
_NO_GUIDE = np.zeros(STATE_SIZE)
_UNCOMMON = core.FALLBACK | core.INFEASIBLE | core.SCALED | core.STUCK | core.TOO_MANY_AXES
_solve_entry = core.solve_entry
_track_entry = core.track_entry
_solve_plain = core.solve_plain
_track_plain = core.track_plain
_solve_rows = core.solve_rows
_track_rows = core.track_rows
_solve_direction = core.solve_direction
_track_direction = core.track_direction
_REFUSED = core.BAD_INPUT | core.TOO_FAST | core.BAD_WEIGHTS
_GUIDE_BUSY = core.GUIDE_BUSY
_NO_RHS = np.zeros(0)
_F8 = np.dtype(np.float64)
_LIMIT_BITS = 1 | 2  # limits.OUTSIDE, limits.RELAXED
_SOLVED = core.SOLVED_BOX | core.SOLVED_ROWS
_SHIFT = core.WEIGHTED_SHIFT
_STATUS_OF: dict[int, Status] = {bits: status_of(bits) for bits in range(4)}
_clock = time.perf_counter
FRAMES = ("base", "tool")


class QPController(Options):
    """Velocity-level IK by a QP with damping and hard joint limits, for `robot` at period dt [s].

    damping: None or "adaptive" (adaptive, scaled with the arm's reach: AdaptiveDamping.for_reach), a float
    (constant lambda), or a damping object. solver: "compiled" (the default: exact, compiled, box
    bounds and rows) or a name from `available_solvers()`. weights: the 6 default per-axis weights
    (vx vy vz wx wy wz); frame: "base" or "tool" axes for them and the command. position_gain:
    fraction (0, 1] of the distance to a position limit one step may cover. ddq_max: optional
    joint acceleration limit [rad/s^2] (the arm starts at rest; `reset` forgets the previous dq).
    posture: optional PostureTask. tracking_gain: the pose gain [1/s] of `track`.
    try_unconstrained: first try the unconstrained minimiser (the same optimum either way).
    tasks: further tasks (FrameTask on any frame, or a user's Task); limits: further limits (a
    user's Limit: its bounds and rows join the compiled solve). rest: (n,) [rad], a configuration
    to fall back toward near singularities (RestPostureTask). guide: True (default), False or a
    GuideTask: `track` consults `solve_ik` so that a target some in-limit configuration reaches
    is reached (qp/guide.py has the rules). strict: raise InfeasibleError when the rows cannot
    all hold, instead of the safe answer. scaling: "least_squares" (a command beyond the limits is met
    in the least-squares sense, which may bend its direction) or "direction" (its largest fraction
    the limits allow, exactly along it: Solution.scale, statuses "scaled" and "stuck").

    Every option is an attribute that takes effect at the next step; so do the parameters of the
    terms it holds (c.damping.floor = 0.01, c.posture.weight = 1.0, c.tasks.append(task)).
    """

    def __init__(
        self,
        robot: SerialArm,
        dt: float = 0.01,
        *,
        damping: float | ConstantDamping | AdaptiveDamping | None = None,
        solver: str = COMPILED,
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
        strict: bool = False,
        scaling: str = "least_squares",
    ) -> None:
        if not isinstance(robot, SerialArm):
            raise InvalidInputError(f"robot must be a SerialArm (e.g. lynx_qp.lynx()); got {type(robot).__name__}")
        check_terms(tasks, limits)
        self._robot = robot
        self._n = robot.n
        self._table = robot.chain.table
        self._q_shape = (robot.n,)
        self._dq_prev = np.zeros(robot.n)
        self._no_extras = core.empty_extras(robot.n)
        self._out_shape = (4 + 2 * robot.n, robot.n)
        self._generation = -1
        self._guide_slot: FloatArray | None = None
        self._dt = check_dt(dt)
        self._primary = FrameTask(None)  # solve's and track's task, its command written per call
        self._joint_limits = JointLimits(robot)
        self.damping = damping
        self.solver = solver
        self.scaling = scaling
        self.weights = weights
        self.frame = frame
        self.position_gain = position_gain
        self.ddq_max = ddq_max
        self.posture = posture
        self.tracking_gain = tracking_gain
        self.try_unconstrained = try_unconstrained
        self.tasks = tasks
        self.limits = limits
        self.rest = rest
        self._guide: Guide | None = None
        self.guide = guide
        self.strict = strict

    # -- options: each setter checks, stores and marks the program stale -----------------------

    def reset(self) -> None:
        """Forget the previous dq (the acceleration limit's reference: the arm is at rest) and any guide."""
        self._dq_prev[:] = 0.0
        if self._guide is not None:
            self._guide.reset()
            self._write_guide()

    def _write_guide(self) -> None:
        """The guide's pull (its state, set by its rules) into the program, in place."""
        if self._guide_slot is not None and self._guide is not None:
            self._guide_slot[:] = self._guide.task.pack(self._robot, self._dt)

    # -- the program -------------------------------------------------------------------------

    def _repack(self) -> None:
        """Pack every built-in term; sort the user's terms out (evaluated per step)."""
        robot, dt, n = self._robot, self._dt, self._n
        terms: list[Any] = [self._primary]
        terms += [task for task in self._tasks if core.is_builtin(task) and isinstance(task, FrameTask)]
        terms += [task for task in (self._posture, self._rest) if task is not None]
        if self._guide is not None:
            terms.append(self._guide.task)
        terms += [task for task in self._tasks if core.is_builtin(task) and not isinstance(task, FrameTask)]
        terms.append(self._joint_limits)
        terms += [limit for limit in self._limits if core.is_builtin(limit)]
        previous = self._dq_prev.copy()
        self._program, params = core.pack_program(robot, dt, terms)
        guide_state = _NO_GUIDE if self._guide is None else self._guide.state
        self._model, self._params, self._guide_state = core.pack_model(self._table, self._program, params, guide_state)
        if self._guide is not None:
            self._guide.state = self._guide_state  # the step reads and writes it inside the model
        self._guide_slot = None
        if self._guide is not None:
            index = next(k for k, term in enumerate(terms) if term is self._guide.task)
            offset = int(self._program[index, 1])
            self._guide_slot = self._params[offset : offset + 2 + 2 * n]
        self._user_tasks = [task for task in self._tasks if not core.is_builtin(task)]
        self._user_limits = [limit for limit in self._limits if not core.is_builtin(limit)]
        self._has_user = bool(self._user_tasks or self._user_limits)
        rows_only = (
            self._backend is None and not self._user_tasks
            and all(isinstance(limit, Limit) and _rows_only(type(limit)) for limit in self._user_limits)
        )  # fmt: skip
        self._row_makers = [limit.compute_inequalities for limit in self._user_limits] if rows_only else None
        self._notes: tuple[str, ...] = ()
        params = self._params
        params[core.TRY] = 1.0 if self._try_unconstrained else 0.0
        params[core.ROWS] = 1.0
        params[core.ASSEMBLE] = 0.0 if self._backend is None else 1.0
        params[core.USER] = 1.0 if self._has_user else 0.0
        params[core.KEEP] = 1.0  # the kernel keeps dq as the next step's dq_prev
        params[core.DAMPING : core.DAMPING + 3] = self._damping.pack()
        self._dq_prev = params[core.HEADER : core.HEADER + n]  # the acceleration reference, in the program
        self._dq_prev[:] = previous
        self._primary_offset = int(self._program[0, 1])
        self._direction = self._scaling == "direction"
        self._out_shape = (5 + 2 * n if self._direction else 4 + 2 * n, n)  # direction: alpha in the last row
        self._generation = Parameters.generation

    def _extras(
        self,
        q: FloatArray,
        a: FloatArray,
        b: FloatArray,
        w: FloatArray,
        target: FloatArray | None,
        ff: FloatArray | None,
    ) -> tuple[FloatArray, FloatArray]:
        """The user's terms at q as the step takes them (step.user_terms: E2, E1), given the step's
        state (step.solve_prepare / track_prepare: the command written, T, J, sigma_min, damping,
        proximity, the primary task's command). a, b: solve's v and omega, or track's target and
        ff. A refused input gives no extras (the entry kernel then names it)."""
        state = _StateOnDemand(self, q, a, b, w, target, ff)
        if state.refused():
            return self._no_extras
        E2, E1, self._notes = core.user_terms(self._user_tasks, self._user_limits, state, self._n)
        return E2, E1

    def _rows(
        self, q: FloatArray, a: FloatArray, b: FloatArray, w: FloatArray, target: FloatArray | None,
        ff: FloatArray | None,
    ) -> tuple[FloatArray, FloatArray] | None:  # fmt: skip
        """The rows of a user's limits that give rows alone (compute_inequalities), stacked, for
        step.solve_rows / track_rows (which check them); None where one gave something else (the
        general path then checks and names it)."""
        state = _StateOnDemand(self, q, a, b, w, target, ff)
        blocks = []
        for make in self._row_makers:  # type: ignore[union-attr]  # set when rows_only
            got = make(state)
            if got is None:
                continue
            if not (type(got) is tuple and len(got) == 2):
                return None
            G, h = got
            if not (type(G) is np.ndarray and G.dtype == _F8 and G.ndim == 2 and type(h) is np.ndarray
                    and h.dtype == _F8 and h.ndim == 1):  # fmt: skip
                return None
            blocks.append((G, h))
        if len(blocks) == 1:
            return blocks[0]
        if not blocks:
            return np.zeros((0, self._n)), _NO_RHS
        return np.concatenate([G for G, _ in blocks]), np.concatenate([h for _, h in blocks])

    def _finish(
        self, out: FloatArray, result: tuple[int, float, float, float], extras: tuple[FloatArray, FloatArray],
        start: float,
    ) -> Solution:  # fmt: skip
        flags, sigma, lam, _ = result
        if flags & core.TOO_MANY_AXES:
            raise InvalidInputError(
                f"scaling='direction' meets the weighted axes exactly, and this {self._n}-joint arm can meet at most "
                f"{self._n} at once; this step weights more (weights {self._weights.tolist()} unless given per call, "
                "the axes of NaN command entries left out): weight fewer axes, or use scaling='least_squares'"
            )
        if self._backend is None and not self._notes and not flags & _UNCOMMON:  # the common step, inline
            status = _STATUS_OF[flags & _LIMIT_BITS]
            solver = COMPILED if flags & _SOLVED else "unconstrained"
            elapsed = _clock() - start
            return Solution(out[0], status, elapsed, sigma, lam, solver, out, flags >> _SHIFT)
        notes = self._notes
        if self._backend is not None:
            dq, flags, inaccurate = core.solve_with(self._backend, out, extras[0], extras[1], flags)
            out[0] = dq
            if inaccurate:
                notes = (*notes, "solver_inaccurate")
            if not flags & core.FALLBACK:
                flags |= core.SOLVED_BOX
            self._dq_prev[:] = dq
        if self._strict and flags & core.INFEASIBLE:
            raise InfeasibleError(
                "the limits cannot all hold at this q: the rows G dq <= h within the joint limits, or a user's "
                "bounds against them"
            )
        solver = COMPILED if self._backend is None else self._backend.name
        return core.finish(out, flags, sigma, lam, start, notes, solver)

    # -- the steps -----------------------------------------------------------------------------

    def solve(
        self, q: ArrayLike, v: ArrayLike, omega: ArrayLike | None = None, weights: ArrayLike | None = None
    ) -> Solution:
        """One step toward the commanded end-effector twist.

        q: (n,) [rad] (a 6th gripper entry is ignored); v: (3,) [m/s], omega: (3,) [rad/s] or
        None (orientation unconstrained), base frame (tool frame if frame="tool"); NaN entries
        are unconstrained. weights: 6 per-axis weights overriding the controller's for this step.
        """
        start = _clock()
        if self._generation != Parameters.generation:
            self._repack()
        q_now = q if type(q) is np.ndarray and q.dtype == _F8 and q.shape == self._q_shape else self._q(q)
        v_now = v if type(v) is np.ndarray and v.dtype == _F8 and v.shape == (3,) else _vector3("v", v)
        omega_now = (  # NaN: the angular weights 0
            _NO_OMEGA if omega is None
            else omega if type(omega) is np.ndarray and omega.dtype == _F8 and omega.shape == (3,)
            else _vector3("omega", omega)
        )  # fmt: skip
        w = self._weights if weights is None else _weights(weights)
        out = np.empty(self._out_shape)
        extras = self._no_extras
        if self._direction:
            if self._has_user:
                extras = self._extras(q_now, v_now, omega_now, w, None, None)
            result = _solve_direction(self._model, q_now, v_now, omega_now, w, *extras, out)
        elif not self._has_user:
            result = _solve_plain(self._model, q_now, v_now, omega_now, w, out)
        else:
            rows = None if self._row_makers is None else self._rows(q_now, v_now, omega_now, w, None, None)
            if rows is not None:
                result = _solve_rows(self._model, q_now, v_now, omega_now, w, rows[0], rows[1], out)
            if rows is None or result[0] & _REFUSED:  # the general path (its checks name a fault)
                extras = self._extras(q_now, v_now, omega_now, w, None, None)
                result = _solve_entry(
                    self._table, q_now, v_now, omega_now, w, self._program, self._params, *extras, out
                )
        flags = result[0]
        if flags & _REFUSED:
            self._q(q)
            as_weights(w)
            _too_fast(v_now, omega_now)
        if flags & _UNCOMMON or self._backend is not None or self._notes:
            return self._finish(out, result, extras, start)
        solver = COMPILED if flags & _SOLVED else "unconstrained"  # the common step (as _finish's)
        return Solution(out[0], _STATUS_OF[flags & _LIMIT_BITS], _clock() - start, result[1], result[2], solver, out,
                        flags >> _SHIFT)  # fmt: skip

    def track(
        self, q: ArrayLike, target: ArrayLike, twist_ff: ArrayLike | None = None, weights: ArrayLike | None = None
    ) -> Solution:
        """One closed-loop step toward the target pose (4, 4): xi* = xi_ff + K (pose error).

        twist_ff: (6,) feed-forward twist [m/s, rad/s] of the reference, or None. weights as in
        `solve` (default: the controller's, the full pose); weight the angular axes 0 to track the
        position only. With the guide on (the default), a target held from one call to the next is
        also steered toward by `solve_ik`'s answer.
        """
        start = _clock()
        if self._generation != Parameters.generation:
            self._repack()
        q_now = q if type(q) is np.ndarray and q.dtype == _F8 and q.shape == self._q_shape else self._q(q)
        if not (type(target) is np.ndarray and target.dtype == _F8 and target.shape == (4, 4)):
            target = as_pose("target", target)
        if twist_ff is None:
            ff = _NO_TWIST
        elif type(twist_ff) is np.ndarray and twist_ff.dtype == _F8 and twist_ff.shape == (6,):
            ff = twist_ff  # its finiteness is checked in the compiled step
        else:
            ff = as_vector("twist_ff", twist_ff, 6)
        w = self._weights if weights is None else _weights(weights)
        out = np.empty(self._out_shape)
        extras = self._no_extras
        rows = None
        if self._direction:
            if self._has_user:
                extras = self._extras(q_now, target, ff, w, target, None if twist_ff is None else ff)
            result = _track_direction(self._model, q_now, target, ff, w, *extras, out)
        elif not self._has_user:
            result = _track_plain(self._model, q_now, target, ff, w, out)
        else:
            user_ff = None if twist_ff is None else ff
            rows = None if self._row_makers is None else self._rows(q_now, target, ff, w, target, user_ff)
            if rows is not None:
                result = _track_rows(self._model, q_now, target, ff, w, rows[0], rows[1], out)
            if rows is None or result[0] & _REFUSED:  # the general path (its checks name a fault)
                rows = None
                extras = self._extras(q_now, target, ff, w, target, user_ff)
                result = _track_entry(
                    self._table, q_now, target, ff, w, self._program, self._params, self._guide_state, *extras, out
                )
        if result[0] & _GUIDE_BUSY:
            assert self._guide is not None
            self._guide.decide(q_now, target, w)
            if self._generation != Parameters.generation:
                self._repack()
            self._write_guide()
            self._params[core.DECIDED] = 1.0
            if self._direction:
                result = _track_direction(self._model, q_now, target, ff, w, *extras, out)
            elif rows is not None:
                result = _track_rows(self._model, q_now, target, ff, w, rows[0], rows[1], out)
            elif not self._has_user:  # the plain entry again (the version with extras holds the rows solver)
                result = _track_plain(self._model, q_now, target, ff, w, out)
            else:
                result = core.track_entry(
                    self._table, q_now, target, ff, w, self._program, self._params, self._guide_state, *extras, out
                )
            self._params[core.DECIDED] = 0.0
        if result[0] & _REFUSED:  # raise in the words of the checks
            self._q(q)
            as_weights(w)
            as_vector("twist_ff", ff, 6)
            as_pose("target", target)
        return self._finish(out, result, extras, start)

    def _q(self, q: ArrayLike) -> FloatArray:
        return as_configuration("q", q, self._n, allow_batch=False, gripper=self._robot.gripper)

    def __repr__(self) -> str:
        return f"QPController({self._robot!r}, dt={self._dt}, damping={self._damping!r}, solver={self._solver!r})"


def _rows_only(kind: type[Limit]) -> bool:
    """Whether a Limit subclass gives rows alone: compute_inequalities, the rest Limit's."""
    return kind.compute_constraints is Limit.compute_constraints and kind.compute_bounds is Limit.compute_bounds


class _StateOnDemand(StepState):
    """The StepState a user's term sees in a controller's step: q, dt, dq_prev, target and
    twist_ff set; T, J, xi, weights, sigma_min, damping, singular_proximity and configuration
    computed when first read (step.solve_prepare / track_prepare), so a term that reads none of
    them costs no kinematics. Read them during the step (a state kept and read later gives them
    at q as it is then: q is the caller's array). a, b: solve's v and omega, or track's target
    and feed-forward."""

    __slots__ = ("_a", "_b", "_configuration", "_controller", "_values", "_w")

    def __init__(
        self, controller: QPController, q: FloatArray, a: FloatArray, b: FloatArray, w: FloatArray,
        target: FloatArray | None, ff: FloatArray | None,
    ) -> None:  # fmt: skip
        self.q = q
        self.dt = controller._dt
        self.dq_prev = controller._dq_prev.copy()  # now: the step overwrites the controller's
        self.target = target
        self.twist_ff = ff
        self._controller = controller
        self._a, self._b, self._w = a, b, w
        self._values: tuple[Any, ...] | None = None
        self._configuration: Configuration | None = None

    def _prepared(self) -> tuple[Any, ...]:
        if self._values is None:
            c = self._controller
            T, J, xi = np.empty((4, 4)), np.empty((6, c._n)), np.empty(6)
            prepare = core.solve_prepare if self.target is None else core.track_prepare
            refused, sigma, lam, proximity = prepare(c._table, self.q, self._a, self._b, self._w, c._program, c._params,
                                                     T, J, xi)  # fmt: skip
            o = c._primary_offset
            self._values = (refused, T, J, xi, c._params[o + F_W : o + F_W + 6].copy(), sigma, lam, proximity)
        return self._values

    def refused(self) -> bool:
        """Whether the step's checks refuse its inputs (the entry kernel then names them)."""
        return bool(self._prepared()[0])

    T = property(lambda self: self._prepared()[1])
    J = property(lambda self: self._prepared()[2])
    xi = property(lambda self: self._prepared()[3])
    weights = property(lambda self: self._prepared()[4])
    sigma_min = property(lambda self: self._prepared()[5])
    damping = property(lambda self: self._prepared()[6])
    singular_proximity = property(lambda self: self._prepared()[7])

    @property
    def configuration(self) -> Configuration:
        if self._configuration is None:
            self._configuration = Configuration.of_checked(self._controller._robot, self.q)
        return self._configuration


def _vector3(name: str, value: ArrayLike) -> FloatArray:
    """value as a (3,) float64 array (NaN and inf are judged by the compiled step)."""
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == (3,):
        return value
    array = as_float_array(name, value)
    if array.shape != (3,):
        raise InvalidInputError(f"{name} must have shape (3,); got shape {array.shape}")
    return array


def _weights(value: ArrayLike) -> FloatArray:
    """Per-call weights: a float64 (6,) array as it is (the compiled step checks it); else as_weights."""
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == (6,):
        return value
    return as_weights(value)


def _too_fast(v: FloatArray, omega: FloatArray) -> None:
    """InvalidInputError naming the first command entry that is infinite or beyond MAX_SPEED."""
    xi = np.concatenate([v, omega])
    bad = int(np.flatnonzero(np.abs(xi) > core.MAX_SPEED)[0])
    name, entry = ("v", bad) if bad < 3 else ("omega", bad - 3)
    if np.isinf(xi[bad]):
        raise InvalidInputError(f"{name} must be finite or NaN (unconstrained); entry {entry} is {xi[bad]}")
    unit = "m/s" if bad < 3 else "rad/s"
    raise InvalidInputError(
        f"{name} must be within {core.MAX_SPEED:g} {unit} of 0 on each axis (as task files); "
        f"entry {entry} is {xi[bad]:g}"
    )
