"""The QP step of the built-in terms in one compiled call: the general path's maths, unrolled.

QPController takes this path when every term is built in (the twist task with its weights and
frame, constant or adaptive damping, PostureTask, RestPostureTask, GuideTask, JointLimits with
its optional acceleration bound) and the solver is the default: normal equations, sigma_min,
damping, the tasks' diagonal and linear terms, the box bounds, the Cholesky shortcut and, when
a bound is met, the exact box-QP solve (boxqp.box_qp) in one call, with the parameters packed
once at construction. The general path (a Task / Limit list, any solver) gives the same answer
to 1e-12 (tests/test_fast_path.py); user tasks or limits, another solver or fast=False take it.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .._jit import C1, R1, R2, W1, W2, boolean, f8, i8, njit
from ..kinematics import frame_pose_jacobian_into
from .boxqp import OPTIMAL, box_qp
from .linalg import cholesky, kth_singular_value
from .tasks import _pose_twist

FloatArray = NDArray[np.float64]

# indices of the packed scalar parameters (and of the few values a step leaves for the next)
TOOL, THRESHOLD, LAMBDA_MAX, FLOOR, POSTURE_W, POSTURE_K, REST_W, REST_K, REST_SPEED = range(9)
K_OVER_DT, DT, HAS_ACCELERATION, GUIDE_W, GUIDE_K, TRY_UNCONSTRAINED = range(9, 15)
N_JOINTS, GAIN, TOLERANCE, MAX_POSITION, GUIDE_ON, GUIDE_IDLE, SEARCHED, FOLLOW, ENGAGE = range(15, 24)
RELEASE, NEAR, ERROR, SAME = range(24, 28)
SCALARS = 28
TABLE_COLUMNS = 16
# rows of the packed per-joint parameters
Q_MIN, Q_MAX, DQ_MAX, BRAKE, DV_MAX, POSTURE_Q, REST_Q, GUIDE_Q, GUIDE_V = range(9)
VECTORS = 9
ANGLE_LENGTH = 0.1
"""[m/rad]: the guide weighs an angular error as this lever arm times the angle (1 mrad = 0.1 mm)."""
TOUCH = 1e-9
"""Gap [rad/s] between the acceleration and position bounds taken as rounding (JointLimits')."""
MAX_SPEED = 1e3
"""[m/s] and [rad/s]: the largest commanded twist entry solve accepts (as task files)."""
SOLVER = "box_qp"
"""Solution.solver when the compiled path's box QP produced dq."""
# bits of the returned flags
OUTSIDE, RELAXED, SOLVED, NEEDS_FALLBACK, INFINITE, BAD_INPUT, GUIDE_BUSY = 1, 2, 4, 8, 16, 32, 64
WEIGHTED_SHIFT = 8  # flags >> WEIGHTED_SHIFT: min(k, n), k the weighted axes


class State:
    """One controller's buffer for the compiled path: parameters, the acceleration reference,
    the guide's held target, scratch, and the chain's table, in one float64 array (one
    argument per call; a numba call costs ~0.1 us per array argument).

    Views (writes go to the buffer): scalars (SCALARS,), vectors (VECTORS, n), dq_prev (n,)
    [rad/s], held_target (4, 4), held_weights (6,), T (4, 4) and J (6, n) the last track
    step's pose and Jacobian, table (n + 1, TABLE_COLUMNS).
    """

    def __init__(self, table: FloatArray) -> None:
        n = table.shape[0] - 1
        if table.shape[1] != TABLE_COLUMNS:
            raise ValueError(f"a chain table has {TABLE_COLUMNS} columns; got {table.shape}")
        self.buffer = np.zeros(_size(n))
        (
            self.scalars, self.vectors, self.dq_prev, self.held_target, self.held_weights, self.T, self.J, self.table,
        ) = _views(self.buffer, n)  # fmt: skip
        self.scalars[N_JOINTS] = n
        self.table[:] = table
        self.held_target.fill(np.nan)


def _size(n: int) -> int:
    return SCALARS + VECTORS * n + n + 16 + 6 + 16 + 6 * n + (n + 1) * TABLE_COLUMNS


def _views(state: FloatArray, n: int) -> tuple[FloatArray, ...]:
    """The State views of a buffer (see State), for n joints."""
    v0 = SCALARS
    p0 = v0 + VECTORS * n
    h0 = p0 + n
    w0 = h0 + 16
    t0 = w0 + 6
    j0 = t0 + 16
    b0 = j0 + 6 * n
    return (
        state[:v0],
        state[v0:p0].reshape((VECTORS, n)),
        state[p0:h0],
        state[h0:w0].reshape((4, 4)),
        state[w0:t0],
        state[t0:j0].reshape((4, 4)),
        state[j0:b0].reshape((6, n)),
        state[b0:].reshape((n + 1, TABLE_COLUMNS)),
    )


_views = njit(C1, i8)(_views)


LAZY = -1.0
"""twist_sigma_min's answer when sigma_min is at least the damping threshold (or the damping
is constant): the step does not depend on its value, which Solution computes when read."""


def twist_sigma_min(Jt: FloatArray, w: FloatArray, H: FloatArray, k: int, threshold: float) -> float:
    """sigma_min of the twist task: the min(k, n)-th singular value of W Jt (Jt (6, n) in the
    task frame, w (6,) weights, k of them > 0, H = Jt^T W^2 Jt (n, n)); NaN when k = 0.

    The damping needs its value only below `threshold`: when threshold <= 0 (constant damping)
    or when M - threshold^2 I has a Cholesky factor (M = W Jt (W Jt)^T over the k weighted rows
    for k <= n, else H: every one of its eigenvalues, the sigma^2, above threshold^2), LAZY."""
    if k == 0:
        return math.nan
    n = H.shape[0]
    if threshold <= 0.0:
        return LAZY
    m = n if k > n else k
    M = np.empty((m, m))
    if k > n:
        M[:, :] = H
    else:
        rows = np.empty(k, dtype=np.int64)
        count = 0
        for r in range(6):
            if w[r] != 0.0:
                rows[count] = r
                count += 1
        for a in range(k):
            ra = rows[a]
            for b in range(a + 1):
                rb = rows[b]
                total = 0.0
                for j in range(n):
                    total += Jt[ra, j] * Jt[rb, j]
                M[a, b] = w[ra] * w[rb] * total
                M[b, a] = M[a, b]
    if cholesky(M, threshold * threshold, 0.0, np.zeros((m, m))):
        return LAZY
    return kth_singular_value(H, m)


twist_sigma_min = njit(R2, R1, R2, i8, f8)(twist_sigma_min)


def _core(
    J: FloatArray, T: FloatArray, xi: FloatArray, w: FloatArray, q: FloatArray, dq_prev: FloatArray,
    scalars: FloatArray, vectors: FloatArray, out: FloatArray,
) -> tuple[float, float, int]:  # fmt: skip
    """One step: writes dq, lb, ub into out[:3] (out (3 + n, n)), the twist task's H into
    out[3:], and, unless it needs the fallback, dq into
    dq_prev (the acceleration reference); returns (sigma_min, damping, flags).

    J (6, n) base-frame Jacobian, T (4, 4) pose, xi (6,) command (finite; in the tool frame
    when scalars[TOOL]), w (6,) weights (0 on the unconstrained axes), q, dq_prev (n,);
    scalars (SCALARS,), vectors (VECTORS, n) packed by QPController; sigma_min may be LAZY (the
    weighted axes' count is then flags >> WEIGHTED_SHIFT). flags: OUTSIDE, RELAXED,
    SOLVED (the box QP ran; else the unconstrained minimiser met every bound), NEEDS_FALLBACK
    (the QP was not finite or not positive definite: the caller falls back).
    """
    n = q.shape[0]
    Jt = np.empty((6, n))
    if scalars[TOOL] != 0.0:
        for r in range(3):
            for j in range(n):
                Jt[r, j] = T[0, r] * J[0, j] + T[1, r] * J[1, j] + T[2, r] * J[2, j]
                Jt[3 + r, j] = T[0, r] * J[3, j] + T[1, r] * J[4, j] + T[2, r] * J[5, j]
    else:
        Jt[:, :] = J
    H = np.zeros((n, n))
    c = np.zeros(n)
    weighted = 0
    for r in range(6):
        if w[r] == 0.0:
            continue
        weighted += 1
        w2 = w[r] * w[r]
        for i in range(n):
            a = w2 * Jt[r, i]
            c[i] -= a * xi[r]
            for j in range(i, n):
                H[i, j] += a * Jt[r, j]
    for i in range(n):
        for j in range(i):
            H[i, j] = H[j, i]
    for i in range(n):
        for j in range(n):
            out[3 + i, j] = H[i, j]  # for a LAZY sigma_min, computed when read
    threshold, floor = scalars[THRESHOLD], scalars[FLOOR]
    sigma_min = twist_sigma_min(Jt, w, H, weighted, threshold)
    if 0.0 <= sigma_min < threshold:
        ratio = sigma_min / threshold
        damping = math.sqrt(floor**2 + scalars[LAMBDA_MAX] ** 2 * (1.0 - ratio * ratio))
    else:
        damping = floor
    diagonal = damping * damping
    proximity = 0.0
    if threshold > 0.0 and 0.0 <= sigma_min < threshold:
        proximity = 1.0 - sigma_min / threshold
    # the built-in tasks, in QPController's order: posture, rest, guide
    weight = scalars[POSTURE_W]
    if weight >= 0.0:
        diagonal += weight
        gain = scalars[POSTURE_K]
        for i in range(n):
            c[i] += -weight * gain * (vectors[POSTURE_Q, i] - q[i])
    if scalars[REST_W] >= 0.0:
        s = scalars[REST_W] * (proximity * proximity) ** 2
        if s > 0.0:
            speed = scalars[REST_SPEED]
            ratio = math.sqrt(xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]) / speed if speed > 0 else 1.0
            s *= min(1.0, ratio) ** 2
        diagonal += s
        gain = scalars[REST_K]
        for i in range(n):
            c[i] += -s * gain * (vectors[REST_Q, i] - q[i])
    weight = scalars[GUIDE_W]
    if weight >= 0.0:
        diagonal += weight
        gain = scalars[GUIDE_K]
        for i in range(n):
            c[i] += -weight * (gain * (vectors[GUIDE_Q, i] - q[i]) + vectors[GUIDE_V, i])
    # joint limits (JointLimits.compute_bounds)
    lb = out[1]
    ub = out[2]
    outside = False
    k_over_dt, dt = scalars[K_OVER_DT], scalars[DT]
    for i in range(n):
        room_up = vectors[Q_MAX, i] - q[i]
        room_down = q[i] - vectors[Q_MIN, i]
        outside = outside or room_up < 0.0 or room_down < 0.0
        a = vectors[BRAKE, i]
        if a > 0.0 and room_up >= 0.0:
            high = math.sqrt(2.0 * a * room_up) - 0.5 * a * dt
        else:
            high = k_over_dt * room_up
        if a > 0.0 and room_down >= 0.0:
            low = 0.5 * a * dt - math.sqrt(2.0 * a * room_down)
        else:
            low = -k_over_dt * room_down
        top = vectors[DQ_MAX, i]
        lb[i] = min(max(low, -top), top)
        ub[i] = min(max(high, -top), top)
    relaxed = False
    if scalars[HAS_ACCELERATION] != 0.0:
        for i in range(n):
            low = max(lb[i], dq_prev[i] - vectors[DV_MAX, i])
            high = min(ub[i], dq_prev[i] + vectors[DV_MAX, i])
            gap = low - high
            if gap > 0.0:
                if gap <= TOUCH:
                    low = high
                else:
                    relaxed = True
                    low, high = lb[i], ub[i]
            lb[i], ub[i] = low, high
    flags = (OUTSIDE if outside else 0) | (RELAXED if relaxed else 0)
    # the Cholesky shortcut (controller._minimise), then the exact box QP
    for i in range(n):
        H[i, i] += diagonal
    dq = out[0]
    total = 0.0
    for i in range(n):
        total += c[i]
        for j in range(n):
            total += H[i, j]
    if not math.isfinite(total):
        return sigma_min, damping, flags | NEEDS_FALLBACK
    L = np.zeros((n, n))
    within = True
    factored = True
    for j in range(n):
        pivot = H[j, j]
        for k in range(j):
            pivot -= L[j, k] * L[j, k]
        if not pivot > 1e-12 * H[j, j]:
            factored = False
            within = False
            break
        L[j, j] = math.sqrt(pivot)
        for i in range(j + 1, n):
            value = H[i, j]
            for k in range(j):
                value -= L[i, k] * L[j, k]
            L[i, j] = value / L[j, j]
    if factored:
        y = np.empty(n)
        for i in range(n):
            value = -c[i]
            for k in range(i):
                value -= L[i, k] * y[k]
            y[i] = value / L[i, i]
        for i in range(n - 1, -1, -1):
            value = y[i]
            for k in range(i + 1, n):
                value -= L[k, i] * dq[k]
            dq[i] = value / L[i, i]
        for i in range(n):
            if not (lb[i] <= dq[i] <= ub[i]):
                within = False
    else:  # H singular to working precision (no damping, few weighted axes): the general path decides
        return sigma_min, damping, flags | NEEDS_FALLBACK
    if not (within and scalars[TRY_UNCONSTRAINED] != 0.0):
        if box_qp(H, c, lb, ub, dq) != OPTIMAL:
            return sigma_min, damping, flags | NEEDS_FALLBACK
        flags |= SOLVED
    dq_prev[:] = dq
    return sigma_min, damping, flags | (min(weighted, n) << WEIGHTED_SHIFT)


_core = njit(R2, R2, R1, R1, R1, W1, R1, R2, W2)(_core)


def _near(sigma_min: float, scalars: FloatArray) -> None:
    """The step's singular proximity (StepState's) into scalars[NEAR], for the next call's guide."""
    threshold = scalars[THRESHOLD]
    scalars[NEAR] = 1.0 - sigma_min / threshold if threshold > 0.0 and 0.0 <= sigma_min < threshold else 0.0


_near = njit(f8, W1)(_near)


def fast_track(
    J: FloatArray, T: FloatArray, xi: FloatArray, w: FloatArray, q: FloatArray, state: FloatArray
) -> tuple[FloatArray, float, float, int]:
    """A step from pose T (4, 4), Jacobian J (6, n) and command xi (6,): (out (3, n) = dq, lb,
    ub, sigma_min, damping, flags); see _core. state: a State's buffer."""
    n = q.shape[0]
    scalars, vectors, dq_prev, _, _, _, _, _ = _views(state, n)
    out = np.empty((3 + n, n))
    sigma_min, damping, flags = _core(J, T, xi, w, q, dq_prev, scalars, vectors, out)
    _near(sigma_min, scalars)
    return out, sigma_min, damping, flags


fast_track = njit(R2, R2, R1, R1, R1, C1)(fast_track)


def fast_solve(
    q: FloatArray, v: FloatArray, omega: FloatArray, w: FloatArray, state: FloatArray
) -> tuple[FloatArray, float, float, int]:
    """`solve`'s step: FK and Jacobian of q, the command xi = [v, omega] with NaN axes given
    weight 0 (omega all NaN: orientation free), then _core. A q that is not finite returns
    BAD_INPUT, an entry of v or omega over MAX_SPEED (inf too) INFINITE, and nothing else is
    done (the caller raises)."""
    n = q.shape[0]
    out = np.empty((3 + n, n))
    total = 0.0
    for i in range(n):
        total += q[i]
    if not math.isfinite(total):
        return out, math.nan, math.nan, BAD_INPUT
    xi = np.empty(6)
    w_step = np.empty(6)
    for i in range(3):
        xi[i] = v[i]
        xi[3 + i] = omega[i]
    for i in range(6):
        if abs(xi[i]) > MAX_SPEED:  # inf too (NaN is not: an unconstrained axis)
            return out, math.nan, math.nan, INFINITE
        if math.isnan(xi[i]):
            xi[i] = 0.0
            w_step[i] = 0.0
        else:
            w_step[i] = w[i]
    scalars, vectors, dq_prev, _, _, T, J, table = _views(state, n)
    frame_pose_jacobian_into(table, q, n, np.zeros(3), T, J, np.empty((8, 3)))
    sigma_min, damping, flags = _core(J, T, xi, w_step, q, dq_prev, scalars, vectors, out)
    _near(sigma_min, scalars)
    return out, sigma_min, damping, flags


fast_solve = njit(R1, R1, R1, R1, C1)(fast_solve)


def _pose_defects(T: FloatArray) -> tuple[bool, float, float, float]:
    """(all 16 entries finite, max |last row - [0 0 0 1]|, max |R^T R - I|, det R) of a (4, 4) matrix."""
    total = 0.0
    for i in range(4):
        for j in range(4):
            total += T[i, j]
    bottom = max(abs(T[3, 0]), abs(T[3, 1]), abs(T[3, 2]), abs(T[3, 3] - 1.0))
    worst = 0.0
    for i in range(3):
        for j in range(3):
            dot = T[0, i] * T[0, j] + T[1, i] * T[1, j] + T[2, i] * T[2, j]
            worst = max(worst, abs(dot - (1.0 if i == j else 0.0)))
    det = (
        T[0, 0] * (T[1, 1] * T[2, 2] - T[1, 2] * T[2, 1])
        - T[0, 1] * (T[1, 0] * T[2, 2] - T[1, 2] * T[2, 0])
        + T[0, 2] * (T[1, 0] * T[2, 1] - T[1, 1] * T[2, 0])
    )
    return math.isfinite(total), bottom, worst, det


_pose_defects = njit(R2)(_pose_defects)


def _axis_error(T: FloatArray, target: FloatArray, w: FloatArray) -> float:
    """The largest error on an axis of weight > 0 from pose T (4, 4) to target (4, 4): [m] on
    the position axes, [rad] x ANGLE_LENGTH on the angular ones."""
    error = _pose_twist(T, target, 1.0)
    worst = 0.0
    for i in range(6):
        if w[i] > 0.0:
            worst = max(worst, abs(error[i]) * (1.0 if i < 3 else ANGLE_LENGTH))
    return worst


_axis_error = njit(R2, R2, R1)(_axis_error)


def _remember(
    target: FloatArray, w: FloatArray, held_target: FloatArray, held_weights: FloatArray, tolerance: float
) -> bool:
    """Whether target (4, 4) is within `tolerance` [m] of the held one (rotation entries within
    tolerance / ANGLE_LENGTH) and w (6,) equals the held weights; if not, both are copied in."""
    same = True
    for i in range(3):  # "not <=": a NaN held target (after a reset) is never the same
        if not abs(target[i, 3] - held_target[i, 3]) <= tolerance:
            same = False
        for j in range(3):
            if not abs(target[i, j] - held_target[i, j]) <= tolerance / ANGLE_LENGTH:
                same = False
    for i in range(6):
        if w[i] != held_weights[i]:
            same = False
    if not same:
        held_target[:, :] = target
        held_weights[:] = w
    return same


_remember = njit(R2, R1, W2, W1, f8)(_remember)


def _guide_quiet(scalars: FloatArray, error: float, same: bool) -> bool:
    """Whether QPController's guide rules would change nothing this call (no guide, no search,
    no wait, and no rule firing), so the step needs no Python: the common case of a target
    that moves and is tracked, or a held target that is met."""
    if scalars[GUIDE_ON] == 0.0:
        return True
    if scalars[GUIDE_IDLE] == 0.0:
        return False
    searched = scalars[SEARCHED] != 0.0
    if not same:
        follow = error > scalars[ENGAGE] and scalars[FOLLOW] != 0.0 and scalars[NEAR] > 0.0
        return not searched and not follow
    if error <= scalars[RELEASE]:
        return not searched
    return searched or error <= scalars[ENGAGE]


_guide_quiet = njit(R1, f8, boolean)(_guide_quiet)


def _track_core(
    q: FloatArray, target: FloatArray, ff: FloatArray, w: FloatArray, scalars: FloatArray, vectors: FloatArray,
    dq_prev: FloatArray, T: FloatArray, J: FloatArray, out: FloatArray,
) -> tuple[FloatArray, float, float, int]:  # fmt: skip
    """xi = ff + gain [p* - p; log(R* R^T)] (rotated into the tool frame when scalars[TOOL]),
    then _core."""
    xi = _pose_twist(T, target, scalars[GAIN])
    for i in range(6):
        xi[i] += ff[i]
    if scalars[TOOL] != 0.0:
        rotated = np.empty(6)
        for r in range(3):
            rotated[r] = T[0, r] * xi[0] + T[1, r] * xi[1] + T[2, r] * xi[2]
            rotated[3 + r] = T[0, r] * xi[3] + T[1, r] * xi[4] + T[2, r] * xi[5]
        xi = rotated
    sigma_min, damping, flags = _core(J, T, xi, w, q, dq_prev, scalars, vectors, out)
    _near(sigma_min, scalars)
    return out, sigma_min, damping, flags


_track_core = njit(R1, R2, R1, R1, W1, W2, W1, R2, R2, W2)(_track_core)


def track_step(
    q: FloatArray, target: FloatArray, ff: FloatArray, w: FloatArray, state: FloatArray
) -> tuple[FloatArray, float, float, int]:
    """`track`'s whole step when the guide has nothing to do: FK and Jacobian (kept in the
    state's T and J), the guide's axis error and held-target test (kept in scalars[ERROR] and
    [SAME]; the target remembered if new), then the command and _core. Returns (out (3, n) =
    dq, lb, ub, sigma_min, damping, flags); GUIDE_BUSY: the guide must decide first, nothing
    after the held-target test was done (the caller decides, then calls track_resume).
    BAD_INPUT: q or ff not finite, or the target not a pose within scalars[MAX_POSITION] [m]
    (nothing done; the caller raises)."""
    n = q.shape[0]
    out = np.empty((3 + n, n))
    total = 0.0
    for i in range(n):
        total += q[i]
    for i in range(6):
        total += ff[i]
    scalars, vectors, dq_prev, held_target, held_weights, T, J, table = _views(state, n)
    finite, bottom, orthonormality, determinant = _pose_defects(target)
    too_far = max(abs(target[0, 3]), abs(target[1, 3]), abs(target[2, 3])) > scalars[MAX_POSITION]
    if not math.isfinite(total) or not finite or bottom > 1e-9 or orthonormality > 1e-6 or determinant < 0.0 or too_far:
        return out, math.nan, math.nan, BAD_INPUT
    frame_pose_jacobian_into(table, q, n, np.zeros(3), T, J, np.empty((8, 3)))
    error = _axis_error(T, target, w)
    same = _remember(target, w, held_target, held_weights, scalars[TOLERANCE])
    scalars[ERROR] = error
    scalars[SAME] = 1.0 if same else 0.0
    if not _guide_quiet(scalars, error, same):
        return out, math.nan, math.nan, GUIDE_BUSY
    return _track_core(q, target, ff, w, scalars, vectors, dq_prev, T, J, out)


track_step = njit(R1, R2, R1, R1, C1)(track_step)


def track_resume(
    q: FloatArray, target: FloatArray, ff: FloatArray, w: FloatArray, state: FloatArray
) -> tuple[FloatArray, float, float, int]:
    """The rest of a track_step that returned GUIDE_BUSY, once the guide has decided."""
    n = q.shape[0]
    scalars, vectors, dq_prev, _, _, T, J, _ = _views(state, n)
    return _track_core(q, target, ff, w, scalars, vectors, dq_prev, T, J, np.empty((3 + n, n)))


track_resume = njit(R1, R2, R1, R1, C1)(track_resume)
