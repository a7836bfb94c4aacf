"""solve_ik: a global inverse kinematics of a pose within the joint limits (multi-start bounded LSQ).

    minimise   1/2 || W e(q) ||^2,   e(q) = [p(q) - p*; -log(R* R(q)^T)]   over q_min <= q <= q_max

by a compiled bounded Levenberg-Marquardt (the geometric Jacobian W J as the residual's
Jacobian; a variable at a bound that the gradient pushes outward is held there, the others take
the damped Gauss-Newton step, clipped into the box), from q0, the middle of the limits and a
fixed list of quasi-random starts (a scrambled Sobol sequence of a fixed seed: the same inputs
give the same answer), stopping at the first start that reaches the target to `tol`. When none
does, the best start is returned: the closest point that the starts found within the limits.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import kinematics
from ._checks import as_configuration, as_pose, as_weights
from ._jit import R1, R2, W1, W2, boolean, f8, i8, njit
from .arm import SerialArm
from .exceptions import InvalidInputError
from .lie import pose_error
from .linalg import cholesky, solve_lower, solve_upper

FloatArray = NDArray[np.float64]

POSITION_ONLY = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
"""The position rows (vx vy vz), orientation free."""
FULL_POSE = np.ones(6)
"""solve_ik's default weights: the full pose, as QPController.track's and FrameTask's."""
STARTS = 16
"""Starts tried at most by default (q0 and the middle of the limits among them)."""
ITERATIONS = 200
"""Levenberg-Marquardt steps per start at most."""
_SEED = 20261216
_UNLIMITED_SPAN = np.pi  # an unlimited joint's starts are drawn in [-pi, pi]


@dataclass(frozen=True)
class IKResult:
    """What solve_ik found.

    q: (n,) within the limits [rad, or m for a prismatic joint]; error_m: position error |p(q) -
    p*| [m]; orientation_error_rad: |log(R* R(q)^T)| [rad] (whatever the weights); residual: the
    weighted error |W e(q)|; success: every weighted axis's error (base frame) within tol; starts:
    how many starts were run;
    seconds: the call's time [s].
    """

    q: FloatArray
    error_m: float
    orientation_error_rad: float
    residual: float
    success: bool
    starts: int
    seconds: float


def _weighted_error(
    table: FloatArray, q: FloatArray, goal: FloatArray, w: FloatArray, T: FloatArray, J: FloatArray, work: FloatArray,
    local: bool,
) -> FloatArray:  # fmt: skip
    """r = W [p - p*; -log(R* R^T)] (6,) at q, with T (4, 4) and J (6, n) written in place; with
    `local`, the error and J's rows in the end effector's own axes (R^T) before weighting."""
    n = q.shape[0]
    kinematics.frame_pose_jacobian_into(table, q, n, np.zeros(3), T, J, work)
    error = pose_error(T, goal, -1.0)
    if local:
        rotated = np.empty(6)
        column = np.empty(6)
        for r in range(3):
            rotated[r] = T[0, r] * error[0] + T[1, r] * error[1] + T[2, r] * error[2]
            rotated[3 + r] = T[0, r] * error[3] + T[1, r] * error[4] + T[2, r] * error[5]
        for j in range(n):
            for r in range(3):
                column[r] = T[0, r] * J[0, j] + T[1, r] * J[1, j] + T[2, r] * J[2, j]
                column[3 + r] = T[0, r] * J[3, j] + T[1, r] * J[4, j] + T[2, r] * J[5, j]
            for r in range(6):
                J[r, j] = column[r]
        error = rotated
    for i in range(6):
        error[i] *= w[i]
    return error


_weighted_error = njit(R2, R1, R2, R1, W2, W2, W2, boolean)(_weighted_error)


def bounded_lm(
    table: FloatArray, start: FloatArray, goal: FloatArray, w: FloatArray, lower: FloatArray, upper: FloatArray,
    tol: float, iterations: int, local: bool = False,
) -> tuple[FloatArray, float]:  # fmt: skip
    """(q, |W e(q)|) after at most `iterations` bounded Levenberg-Marquardt steps from `start`
    (local: the weights apply in the end effector's own axes)."""
    n = start.shape[0]
    q = start.copy()
    T = np.empty((4, 4))
    J = np.empty((6, n))
    work = np.empty((8, 3))
    r = _weighted_error(table, q, goal, w, T, J, work, local)
    cost = 0.0
    for i in range(6):
        cost += r[i] * r[i]
    mu = 1e-3
    g = np.empty(n)
    A = np.empty((n, n))
    L = np.empty((n, n))
    free = np.empty(n, dtype=np.bool_)
    rhs = np.empty(n)
    step = np.empty(n)
    trial = np.empty(n)
    for _ in range(iterations):
        if cost <= tol * tol:
            break
        for a in range(n):
            total = 0.0
            for k in range(6):
                total += J[k, a] * w[k] * r[k]
            g[a] = total
        for a in range(n):
            free[a] = not ((q[a] <= lower[a] and g[a] > 0.0) or (q[a] >= upper[a] and g[a] < 0.0))
            rhs[a] = -g[a] if free[a] else 0.0
        for a in range(n):
            for b in range(n):
                total = 0.0
                if free[a] and free[b]:
                    for k in range(6):
                        total += J[k, a] * J[k, b] * w[k] * w[k]
                A[a, b] = total
            A[a, a] += mu * (1.0 + A[a, a]) if free[a] else 1.0
        if not cholesky(A, 0.0, 0.0, L):  # A >= mu (1 + A_aa) I: only NaN or inf input gets here
            mu *= 8.0
            if mu > 1e12:
                break
            continue
        solve_lower(L, rhs, rhs, n)
        solve_upper(L, rhs, step, n)
        for a in range(n):
            trial[a] = min(max(q[a] + step[a], lower[a]), upper[a])
        T_trial = np.empty((4, 4))
        J_trial = np.empty((6, n))
        r_trial = _weighted_error(table, trial, goal, w, T_trial, J_trial, work, local)
        trial_cost = 0.0
        for i in range(6):
            trial_cost += r_trial[i] * r_trial[i]
        if trial_cost < cost:
            moved = 0.0
            for a in range(n):
                moved = max(moved, abs(trial[a] - q[a]))
            for a in range(n):
                q[a] = trial[a]
            r, J, cost = r_trial, J_trial, trial_cost
            mu = max(mu * 0.2, 1e-12)
            if moved < 1e-15:
                break
        else:
            mu *= 8.0
            if mu > 1e12:
                break
    return q, np.sqrt(cost)


bounded_lm = njit(R2, R1, R2, R1, R1, R1, f8, i8, boolean)(bounded_lm)


NULL_SPACE_STEPS = 2
"""How many times toward_free_axes moves along the free directions and re-converges."""
FREE_AXES_SLACK = 1e-5
"""The weighted residual toward_free_axes may add to an answer out of reach [m, or rad]."""


def _free_step(
    table: FloatArray, q: FloatArray, q_ref: FloatArray, goal: FloatArray, w: FloatArray, local: bool, step: FloatArray
) -> float:  # fmt: skip
    """free_step's kernel: step (n,) written, the residual returned."""
    n = q.shape[0]
    T = np.empty((4, 4))
    J = np.empty((6, n))
    r = _weighted_error(table, q, goal, w, T, J, np.empty((8, 3)), local)
    residual = 0.0
    for i in range(6):
        residual += r[i] * r[i]
    k = 0
    rows = np.empty((6, n))
    for i in range(6):
        if w[i] > 0.0:
            for j in range(n):
                rows[k, j] = w[i] * J[i, j]
            k += 1
    for j in range(n):
        step[j] = q_ref[j] - q[j]
    if k == 0:
        return math.sqrt(residual)
    M = np.empty((k, k))
    b = np.empty(k)
    largest = 0.0
    for a in range(k):
        total = 0.0
        for j in range(n):
            total += rows[a, j] * step[j]
        b[a] = total
        for c in range(k):
            dot = 0.0
            for j in range(n):
                dot += rows[a, j] * rows[c, j]
            M[a, c] = dot
        largest = max(largest, M[a, a])
    for a in range(k):  # rank-deficient rows (a singular pose): damped, as a truncated pinv would
        M[a, a] += 1e-10 * largest + 1e-300
    L = np.empty((k, k))
    if not cholesky(M, 0.0, 0.0, L):  # damped above: only NaN or inf input gets here (no free move)
        for j in range(n):
            step[j] = 0.0
        return math.sqrt(residual)
    y = np.empty(k)
    solve_lower(L, b, y, k)
    solve_upper(L, y, y, k)
    for j in range(n):
        total = 0.0
        for a in range(k):
            total += rows[a, j] * y[a]
        step[j] -= total
    return math.sqrt(residual)


_free_step = njit(R2, R1, R1, R2, R1, boolean, W1)(_free_step)


def free_step(
    robot: SerialArm, q: FloatArray, q_ref: FloatArray, target: FloatArray, w: FloatArray, local: bool
) -> tuple[FloatArray, float]:
    """(the part of q_ref - q (n,) in the null space of the weighted Jacobian rows at q: what
    the weights leave free, to first order; the weighted residual |W e(q)| toward target)."""
    step = np.empty(robot.n)
    residual = _free_step(robot.chain.table, q, q_ref, target, w, local, step)
    return step, residual


def toward_free_axes(
    robot: SerialArm, q: FloatArray, q_ref: FloatArray, target: FloatArray, w: FloatArray, tol: float, local: bool
) -> FloatArray:
    """q (an answer of bounded_lm toward target with weights w (6,)) moved toward q_ref (n,) in
    the directions the weighted axes leave free (free_step), re-converged by bounded_lm where
    the move changed the weighted axes, while the weighted residual stays within tol (an answer
    that reaches the target) or its value at q + FREE_AXES_SLACK (one out of reach, where the free
    axes still change the weighted residual a little: the log map couples them). A random start fixes the free axes
    arbitrarily (a free wrist roll keeps the start's value); this gives them q_ref's instead, as
    a controller leaving them free would."""
    table = robot.chain.table
    step, residual = free_step(robot, q, q_ref, target, w, local)
    bound = tol if residual <= tol else residual + FREE_AXES_SLACK  # a reached answer stays reached
    for _ in range(NULL_SPACE_STEPS):
        if not np.max(np.abs(step)) > 1e-12:
            break
        trial = np.clip(q + step, robot.q_min, robot.q_max)
        next_step, residual = free_step(robot, trial, q_ref, target, w, local)
        if not residual <= bound:  # the step moved the weighted axes (it is first order): re-converge
            trial, residual = bounded_lm(table, trial, target, w, robot.q_min, robot.q_max, tol, ITERATIONS, local)
            next_step, _ = free_step(robot, trial, q_ref, target, w, local)
        if not residual <= bound:
            break
        q, step = trial, next_step
    return q


def _starts(robot: SerialArm, q0: FloatArray | None, count: int) -> FloatArray:
    """(count, n) start configurations, all within the limits: q0, the middle, then Sobol points.
    An unlimited joint's are drawn in [-pi, pi]; a joint limited on one side only, in the 2 pi
    next to its bound."""
    low_finite, high_finite = np.isfinite(robot.q_min), np.isfinite(robot.q_max)
    lower = np.where(
        low_finite, robot.q_min, np.where(high_finite, robot.q_max - 2 * _UNLIMITED_SPAN, -_UNLIMITED_SPAN)
    )
    upper = np.where(high_finite, robot.q_max, np.where(low_finite, robot.q_min + 2 * _UNLIMITED_SPAN, _UNLIMITED_SPAN))
    fixed = [] if q0 is None else [np.clip(q0, robot.q_min, robot.q_max)]
    fixed.append(np.clip(0.5 * (lower + upper), robot.q_min, robot.q_max))
    samples = lower + unit_samples(robot.n, count) * (upper - lower)
    return np.vstack([*fixed, samples])[:count]


_UNIT_SAMPLES: dict[tuple[int, int], FloatArray] = {}


_SHIPPED = Path(__file__).parent / "data" / "sobol_starts.npz"
"""The STARTS-point sequences for n = 1..32, made by scipy's Sobol(d=n, scramble=True, seed=_SEED)
once and shipped: importing scipy.stats costs ~1 s, which a controller made for a short run
should not pay. Regenerate with the same call if _SEED or STARTS change."""


def unit_samples(n: int, count: int) -> FloatArray:
    """(count, n) points of a scrambled Sobol sequence of a fixed seed in [0, 1)^n (cached)."""
    key = (n, count)
    if key not in _UNIT_SAMPLES:
        if count == STARTS and 1 <= n <= 32:
            with np.load(_SHIPPED) as shipped:
                _UNIT_SAMPLES[key] = shipped[f"n{n}"]
        else:
            from scipy.stats import qmc  # imported here: scipy.stats costs ~1 s at import

            power_of_two = 1 << max(0, count - 1).bit_length()  # Sobol's balance needs 2^m points
            _UNIT_SAMPLES[key] = qmc.Sobol(d=n, scramble=True, seed=_SEED).random(power_of_two)[:count]
    return _UNIT_SAMPLES[key]


class IKSearch:
    """solve_ik spread over calls: `advance(k)` runs at most k more starts, so a controller can
    search while it keeps stepping (a start costs at most ITERATIONS LM steps).

    Inputs are taken as checked (solve_ik checks them): robot, target (4, 4), w (6,) weights,
    q0 (n,) or None, tol, starts. first: stop at the first start that reaches the target to
    tol (solve_ik's rule); False runs every start (a controller then picks among the answers).
    `done` is True once that holds or every start ran; `best_q` and `best_residual` are the
    best so far; `last_q` and `last_residual` the last start's answer.
    """

    def __init__(
        self,
        robot: SerialArm,
        target: FloatArray,
        w: FloatArray,
        q0: FloatArray | None,
        tol: float,
        starts: int,
        *,
        first: bool = True,
        local: bool = False,
    ) -> None:
        self.robot = robot
        self.local = local
        self.target = target
        self.w = w
        self.tol = float(tol)
        self.first = first
        self._starts = _starts(robot, q0, int(starts))
        self.tried = 0
        self.best_q: FloatArray | None = None
        self.best_residual = np.inf
        self.last_q: FloatArray | None = None
        self.last_residual = np.inf
        self.done = False

    def advance(self, budget: int) -> bool:
        """Run up to `budget` further starts; return `done`."""
        robot, table = self.robot, self.robot.chain.table
        for _ in range(budget):
            if self.done:
                break
            start = self._starts[self.tried]
            self.tried += 1
            q, cost = bounded_lm(
                table, start, self.target, self.w, robot.q_min, robot.q_max, self.tol, ITERATIONS, self.local
            )
            self.last_q, self.last_residual = q, cost
            if cost < self.best_residual:
                self.best_q, self.best_residual = q, cost
            self.done = (self.first and cost <= self.tol) or self.tried == len(self._starts)
        return self.done


def solve_ik(
    robot: SerialArm,
    target: ArrayLike,
    *,
    weights: ArrayLike | None = None,
    q0: ArrayLike | None = None,
    tol: float = 1e-9,
    starts: int = STARTS,
) -> IKResult:
    """A configuration within `robot`'s limits whose end effector reaches `target` (4, 4).

    weights: 6 per-axis weights (vx vy vz wx wy wz, base frame) as in QPController.track;
    default all 1, the full pose (as track and FrameTask); weight 0 leaves an axis free.
    q0: (n,) the first start (clipped into the limits), e.g. the
    current configuration. tol: the weighted error [m, rad] that counts as reached (default
    1e-9). starts: at most this many starts (>= 1). Deterministic: the same inputs give the
    same q. When no start reaches the target, the best is returned with success False.
    """
    begin = time.perf_counter()
    if not isinstance(robot, SerialArm):
        raise InvalidInputError(f"robot must be a SerialArm (e.g. lynx_qp.lynx()); got {type(robot).__name__}")
    goal = as_pose("target", target)
    w = FULL_POSE if weights is None else as_weights(weights)  # as_weights refuses all zeros
    first = None if q0 is None else as_configuration("q0", q0, robot.n, allow_batch=False, gripper=robot.gripper)
    if isinstance(tol, bool) or not isinstance(tol, (int, float)) or not 0 < tol < 1:
        raise InvalidInputError(f"tol must be a number in (0, 1) [m, rad]; got {tol!r}")
    if isinstance(starts, bool) or not isinstance(starts, (int, np.integer)) or not 1 <= starts <= 10_000:
        raise InvalidInputError(f"starts must be an integer from 1 to 10000; got {starts!r}")
    weighted = w > 0.0
    scaled = w / w.max()  # the same minimiser; LM's damping is scaled for weights near 1
    # |W e| <= tol min(w) puts every weighted axis within tol (|e_i| <= tol min(w) / w_i)
    search = IKSearch(robot, goal, scaled, first, float(tol) * float(scaled[weighted].min()), int(starts))
    search.advance(int(starts))
    assert search.best_q is not None
    T = robot.fk(search.best_q)
    error = pose_error(T, goal, 1.0)
    return IKResult(
        q=search.best_q,
        error_m=float(np.linalg.norm(error[:3])),
        orientation_error_rad=float(np.linalg.norm(error[3:])),
        residual=float(np.linalg.norm(w * error)),
        success=bool(np.all(np.abs(error[weighted]) <= tol)),
        starts=search.tried,
        seconds=time.perf_counter() - begin,
    )
