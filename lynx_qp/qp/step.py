"""The compiled QP step over a program of terms, and `step`, its pure Python entry.

A program is the list of built-in terms as (code, offset) rows into one packed parameter
vector (each term's `pack`); the step computes every chain frame once, runs each term's own
kernel (tasks.py, damping.py, limits.py) in program order, adds a user's terms as extra
matrices (H, c; lb, ub; rows G dq <= h), and solves

    minimise   1/2 dq^T H dq + c^T dq
    subject to lb <= dq <= ub,  G dq <= h

exactly: the unconstrained minimiser when it meets every bound and row, else the box QP
(boxqp.box_qp) or, with rows, the dual active-set QP (dualqp.dual_qp). Rows that cannot all
hold give the dq that breaks them least (a QP with slacks, weighted far above the
objective), flagged INFEASIBLE; a QP that is not finite gives the smallest dq that keeps
every bound and breaks the rows least, flagged FALLBACK. dq is never NaN.

With scaling="direction" (direction_solve; the entries solve_direction and track_direction)
the primary task's weighted axes are met exactly at a fraction alpha of its command,

    maximise alpha in [0, 1]  subject to  J_w dq = alpha xi_w, the bounds and rows,

the other terms minimised in what is left (Drake's DiffIK formulation), flagged SCALED when
alpha < 1 and STUCK when alpha < STUCK_BELOW.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._checks import MAX_POSITION, MAX_WEIGHT, as_vector
from .._jit import C1, I2, R1, R2, W1, W2, helper, inline, njit
from ..configuration import Configuration
from ..exceptions import InfeasibleError, InvalidInputError
from ..kinematics import frame_from_frames, frame_pose_jacobian_into, frames_into
from ..lie import pose_defects
from ..linalg import cholesky, gram_rows, kth_singular_value, mat_mul, mat_vec, null_space, solve_lower, solve_upper
from .base import Limit, StepState, Task, check_terms, collect, rows_valid
from .boxqp import OPTIMAL, box_qp
from .damping import DAMPING_SIZE, AdaptiveDamping, ConstantDamping, damping_lambda, singular_proximity
from .dualqp import INFEASIBLE as ROWS_INFEASIBLE
from .dualqp import dual_qp
from .guide import NEAR as GUIDE_NEAR
from .guide import ON as GUIDE_ON
from .guide import guide_check
from .limits import JOINT_LIMITS, JointLimits, check_dt, joint_bounds
from .solution import STEP_SCALED, STEP_STUCK, Solution, Status, status_of
from .solvers import COMPILED, make_backend
from .tasks import (
    F_FF,
    F_FF_TASK_AXES,
    F_HAS_TARGET,
    F_K,
    F_TARGET,
    F_W,
    F_X,
    FRAME,
    FRAME_SIZE,
    GUIDE,
    POSTURE,
    REST,
    frame_objective,
    pull_objective,
    rest_scale,
)  # fmt: skip

FloatArray = NDArray[np.float64]

# bits of the step's flags (limits.OUTSIDE = 1 and limits.RELAXED = 2 come first)
SOLVED_BOX, SOLVED_ROWS, FALLBACK, INFEASIBLE, BAD_INPUT, GUIDE_BUSY, TOO_FAST, BAD_WEIGHTS = (
    4,
    8,
    16,
    32,
    64,
    128,
    256,
    512,
)
SCALED, STUCK = STEP_SCALED, STEP_STUCK
"""scaling="direction": the command was scaled by alpha < 1; alpha < STUCK_BELOW (or no dq keeps
the direction within the limits: the default mode's answer then)."""
TOO_MANY_AXES = 4096
"""scaling="direction" with more weighted axes than joints: refused (nothing solved)."""
WEIGHTED_SHIFT = 13  # flags >> WEIGHTED_SHIFT: min(k, n), k the weighted axes
STUCK_BELOW = 0.01
"""alpha under which a direction-preserving step is stuck (Drake's DiffIK threshold)."""
ALPHA_TARGET = 2.0
"""direction_solve's alpha term is 1/2 s (ALPHA_TARGET - alpha)^2, s the primary task's scale: its
pull at alpha <= 1 is at least s, far above the other terms' (a posture, the damping), while the
unconstrained minimiser stays near the command (no large numbers to cancel)."""
RANK_TOLERANCE = 1e-10
"""A weighted row within this fraction of the largest row of the span of the others is dependent."""
LAZY = -1.0
"""sigma_min when at least the damping threshold (or the damping is constant): the step does not
depend on its value, which Solution computes when read."""
TRY, ROWS, ASSEMBLE, USER, DECIDED, KEEP, DAMPING = 0, 1, 2, 3, 4, 5, 6
HEADER = DAMPING + DAMPING_SIZE
"""params' header: the options and the damping's parameters; dq_prev (n,) follows, then the terms."""
ROW_TOLERANCE = 1e-9
"""A row G dq <= h + this counts as met by the unconstrained minimiser."""
QP_FIRST, SAFE, SAFE_IDENTITY = 0, 1, 2
"""solve_with_rows' modes: the QP, then the safe answer if it fails; the safe answer at once;
the safe answer with H = I and c = 0 (H or c not finite)."""


def task_sigma_min(rows: FloatArray, k: int, H: FloatArray, threshold: float) -> float:
    """sigma_min of the tasks: the min(k, n)-th singular value of the k weighted rows (rows[:k],
    H their normal matrix (n, n)); NaN when k = 0; LAZY when every singular value is at least
    `threshold` (a Cholesky factor of M - threshold^2 I exists, M = rows rows^T for k <= n, else
    H), or the damping is constant (threshold <= 0)."""
    if k == 0:
        return math.nan
    n = H.shape[0]
    if threshold <= 0.0:
        return LAZY
    m = n if k > n else k
    M = np.empty((m, m))
    if k > n:
        for i in range(n):
            for j in range(n):
                M[i, j] = H[i, j]
    else:
        gram_rows(rows, k, M)
    if cholesky(M, threshold * threshold, 0.0, np.zeros((m, m))):
        return LAZY
    return kth_singular_value(H, m)


task_sigma_min = inline(task_sigma_min)


def frame_count(program: NDArray[np.int64]) -> int:
    """How many frame tasks a program holds."""
    count = 0
    for t in range(program.shape[0]):
        if program[t, 0] == FRAME:
            count += 1
    return count


frame_count = inline(frame_count)


def frame_terms(
    table: FloatArray, F: FloatArray, program: NDArray[np.int64], params: FloatArray, H: FloatArray, c: FloatArray,
    rows: FloatArray, primary: FloatArray,
) -> int:  # fmt: skip
    """Every frame task of the program added to H (n, n) and c (n,) (tasks.frame_objective), its
    weighted rows stacked into rows; primary (6,) receives the first task's command. Returns the
    number of weighted rows."""
    n = H.shape[0]
    T = np.empty((4, 4))
    J = np.empty((6, n))
    X = np.empty((4, 4))
    xi = np.empty(6)
    weighted = 0
    first = True
    for t in range(program.shape[0]):
        if program[t, 0] != FRAME:
            continue
        o = program[t, 1]
        p = params[o : o + FRAME_SIZE]
        for i in range(4):
            for j in range(4):
                X[i, j] = p[F_X + 4 * i + j]
        frame_from_frames(table, F, int(p[F_K]), X, T, J)
        weighted += frame_objective(T, J, p, H, c, xi, rows, weighted)
        if first:
            for i in range(6):
                primary[i] = xi[i]
            first = False
    return weighted


frame_terms = inline(frame_terms)


def measure(
    table: FloatArray, q: FloatArray, program: NDArray[np.int64], params: FloatArray, primary: FloatArray
) -> tuple[float, float, float]:
    """(sigma_min, damping lambda, singular proximity) of the program's tasks at q, sigma_min's
    value computed (never LAZY); primary (6,) receives the first task's command: what a user's
    term sees in its StepState."""
    n = q.shape[0]
    damping = params[DAMPING : DAMPING + DAMPING_SIZE]
    F = np.empty((n + 1, 4, 4))
    frames_into(table, q, F)
    H = np.zeros((n, n))
    c = np.zeros(n)
    rows = np.empty((6 * max(frame_count(program), 1), n))
    weighted = frame_terms(table, F, program, params, H, c, rows, primary)
    sigma = task_sigma_min(rows, weighted, H, damping[0])
    if sigma == LAZY:
        sigma = kth_singular_value(H, weighted if weighted < n else n)
    return sigma, damping_lambda(damping, sigma), singular_proximity(damping, sigma)


measure = njit(R2, R1, I2, R1, W1)(measure)


def _step_core(
    table: FloatArray, q: FloatArray, F: FloatArray, program: NDArray[np.int64], params: FloatArray,
    E2: FloatArray | None, E1: FloatArray | None, out: FloatArray, scale: FloatArray | None,
) -> tuple[int, float, float, float]:  # fmt: skip
    """One step: dq, lb, ub, c, the tasks' H and the whole H into out (4 + 2n, n) rows 0, 1, 2,
    3, 4:4+n, 4+n:; returns (flags, sigma_min (may be LAZY), damping lambda, singular proximity).

    params: the header (HEADER: the options [try the unconstrained minimiser first, rows on,
    assemble only (stop once out's QP is written: another solver takes it), user terms on,
    the guide decided, keep dq], the damping's parameters), dq_prev (n,) [rad/s], then the
    terms' parameters (pack_program). F (n + 1, 4, 4): the chain frames at q (frames_into). E2
    (n + m, n): a user's H, then rows G; E1 (3n + m,): a user's c, lb, ub, then h (empty_extras
    when none). Both None: no user terms, the version the plain entries compile, whose branches
    on them numba prunes, so it holds neither the rows solver (dual_qp) nor the safe answer.
    scale (1,): scaling="direction" (direction_solve), alpha written into it (NaN when no dq keeps
    the direction); None (pruned) in the default mode's entries.
    """
    n = q.shape[0]
    options = params[:HEADER]
    damping = params[DAMPING : DAMPING + DAMPING_SIZE]
    dq_prev = params[HEADER : HEADER + n]
    H = np.zeros((n, n))
    c = np.zeros(n)
    primary = np.zeros(6)
    rows = np.empty((6 * max(frame_count(program), 1), n))
    weighted = frame_terms(table, F, program, params, H, c, rows, primary)
    for i in range(n):
        for j in range(n):
            out[4 + i, j] = H[i, j]
    sigma = task_sigma_min(rows, weighted, H, damping[0])
    lam = damping_lambda(damping, sigma)
    proximity = singular_proximity(damping, sigma)
    diagonal = lam * lam
    lb = out[1]
    ub = out[2]
    for i in range(n):
        lb[i] = -math.inf
        ub[i] = math.inf
    box_lb = np.empty(n)
    box_ub = np.empty(n)
    no_velocity = np.zeros(n)
    flags = 0
    for t in range(program.shape[0]):
        code = program[t, 0]
        o = program[t, 1]
        if code == POSTURE:
            weight = params[o]
            diagonal += weight
            pull_objective(weight, params[o + 1], params[o + 2 : o + 2 + n], q, no_velocity, c)
        elif code == REST:
            s = rest_scale(params[o], proximity, primary, params[o + 2])
            diagonal += s
            pull_objective(s, params[o + 1], params[o + 3 : o + 3 + n], q, no_velocity, c)
        elif code == GUIDE:
            weight = params[o]
            if weight >= 0.0:
                diagonal += weight
                pull_objective(
                    weight, params[o + 1], params[o + 2 : o + 2 + n], q, params[o + 2 + n : o + 2 + 2 * n], c
                )
        elif code == JOINT_LIMITS:
            flags |= joint_bounds(params[o:], n, q, dq_prev, box_lb, box_ub)
            for i in range(n):
                lb[i] = max(lb[i], box_lb[i])
                ub[i] = min(ub[i], box_ub[i])
    for i in range(n):
        H[i, i] += diagonal
    if E2 is not None and E1 is not None and options[3] != 0.0:  # (pruned when compiled without extras)
        flags |= _add_user_terms(E2, E1, H, c, lb, ub)
    for i in range(n):
        out[3, i] = c[i]
        for j in range(n):
            out[4 + n + i, j] = H[i, j]
    weighted_flag = (weighted if weighted < n else n) << WEIGHTED_SHIFT
    if options[2] != 0.0:
        return flags | weighted_flag, sigma, lam, proximity
    dq = out[0]
    if scale is not None and E2 is not None and E1 is not None:  # scaling="direction" (pruned elsewhere)
        kept = direction_solve(rows, program, params, primary, H, c, lb, ub, E2[n:], E1[3 * n :], dq, scale)
        if kept >= 0:
            return flags | kept | weighted_flag, sigma, lam, proximity
        if kept == -2:  # refused (the caller names it)
            for i in range(n):
                dq[i] = 0.0
            return flags | TOO_MANY_AXES | weighted_flag, sigma, lam, proximity
        flags |= STUCK  # no dq keeps the direction within the limits: the default answer follows
    total = 0.0
    for i in range(n):
        total += c[i]
        for j in range(n):
            total += H[i, j]
    finite = math.isfinite(total)
    # the unconstrained minimiser by Cholesky (its pivots relative, as box_qp's)
    L = np.zeros((n, n))
    factored = finite and cholesky(H, 0.0, 1e-12, L)
    within = factored
    if factored:
        y = np.empty(n)
        solve_lower(L, -c, y, n)
        solve_upper(L, y, dq, n)
        for i in range(n):
            if not (lb[i] <= dq[i] <= ub[i]):
                within = False
        if within and E2 is not None and E1 is not None and options[1] != 0.0:
            within = _rows_hold(E2[n:], E1[3 * n :], dq)
    elif finite:  # H singular to working precision (no damping, few weighted axes): a touch of damping
        biggest = 1.0
        for i in range(n):
            biggest = max(biggest, abs(H[i, i]))
        for i in range(n):
            H[i, i] += 1e-10 * biggest
            dq[i] = 0.0
    if within and options[0] != 0.0:
        return flags | weighted_flag, sigma, lam, proximity
    if E2 is not None and E1 is not None and options[1] != 0.0 and E1.shape[0] > 3 * n:
        flags |= solve_with_rows(H, c, lb, ub, E2[n:], E1[3 * n :], QP_FIRST if finite else SAFE_IDENTITY, dq)
    elif not finite or box_qp(H, c, lb, ub, dq) != OPTIMAL:
        _nearest_zero(lb, ub, dq)
        flags |= FALLBACK
    else:
        flags |= SOLVED_BOX
    return flags | weighted_flag, sigma, lam, proximity


_step_core = helper(_step_core)


def _nearest_zero(lb: FloatArray, ub: FloatArray, dq: FloatArray) -> None:
    """dq = the smallest dq within lb <= dq <= ub (0 clipped into the bounds): the fallback's answer."""
    for i in range(dq.shape[0]):
        dq[i] = min(max(0.0, lb[i]), ub[i])


_nearest_zero = inline(_nearest_zero)


def direction_solve(
    rows: FloatArray, program: NDArray[np.int64], params: FloatArray, xi: FloatArray, H: FloatArray, c: FloatArray,
    lb: FloatArray, ub: FloatArray, G: FloatArray, h: FloatArray, dq: FloatArray, scale: FloatArray,
) -> int:  # fmt: skip
    """scaling="direction": dq meeting the primary frame task's weighted axes exactly at a
    fraction alpha of its command xi (6,), J_w dq = alpha xi_w, alpha in [0, 1] as large as the
    bounds lb <= dq <= ub and rows G dq <= h allow; then, alpha held, the objective H, c
    minimised in what is left (there the primary task's own part is constant, so the other
    terms decide). rows[:k]: the primary's weighted rows w_r J_r (frame_objective). In x = (dq,
    alpha) each stage's equalities are eliminated exactly (x = x0 + Z y, Z a basis of the null
    space of [W J_w, -W xi_w], with alpha's row in the second stage) and its QP in y solved by
    dual_qp. Writes dq and scale[0] = alpha; returns SOLVED_ROWS, with SCALED or STUCK; -1 when
    no dq keeps the direction within the limits, -2 (TOO_MANY_AXES) when more axes are weighted
    than the arm has joints (J_w dq = alpha xi_w then holds for alpha = 0 alone): dq untouched,
    alpha NaN."""
    n = H.shape[0]
    N = n + 1
    o = program[0, 1]  # the primary: the program's first term (a FRAME)
    k = 0
    for r in range(6):
        if params[o + F_W + r] != 0.0:
            k += 1
    if k > n:
        scale[0] = math.nan
        return -2
    A = np.zeros((k + 1, N))  # the primary's equalities, then (second stage) alpha's
    Hs = np.zeros((N, N))  # the objective in x (alpha's entries 0: it is held in the second stage)
    cs = np.zeros(N)
    size = 0.0
    for i in range(n):
        size += H[i, i]
        cs[i] = c[i]
        for j in range(n):
            Hs[i, j] = H[i, j]
    size = max(size / n, 1e-300)  # the objective's scale (the primary's rows dominate it)
    largest = 0.0
    row = 0
    for r in range(6):
        w = params[o + F_W + r]
        if w == 0.0:
            continue
        b = w * xi[r]
        A[row, n] = -b
        total = b * b
        for j in range(n):
            A[row, j] = rows[row, j]
            total += rows[row, j] * rows[row, j]
        largest = max(largest, total)
        row += 1
    A[k, n] = max(math.sqrt(largest), 1.0)
    for i in range(n):
        Hs[i, i] += 1e-9 * size  # the other terms may be 0 in the null space: the smallest dq then
    m = h.shape[0]
    count = 2 + m
    for i in range(n):
        count += (1 if ub[i] < math.inf else 0) + (1 if lb[i] > -math.inf else 0)
    Gx = np.zeros((count, N))  # the limits in x: dq's bounds, 0 <= alpha <= 1, a user's rows
    hx = np.empty(count)
    u = 0
    for i in range(N):
        high = ub[i] if i < n else 1.0
        low = lb[i] if i < n else 0.0
        if high < math.inf:
            Gx[u, i] = 1.0
            hx[u] = high
            u += 1
        if low > -math.inf:
            Gx[u, i] = -1.0
            hx[u] = -low
            u += 1
    for r in range(m):
        hx[u] = h[r]
        for j in range(n):
            Gx[u, j] = G[r, j]
        u += 1
    x = np.zeros(N)
    Z = np.empty((N, N))
    Hq = np.zeros((N, N))
    cq = np.zeros(N)
    for stage in range(2):
        if stage == 0:  # alpha: 1/2 size (ALPHA_TARGET - alpha)^2, dq barely regularised
            d = null_space(A, k, RANK_TOLERANCE, Z)
            if d < 0:  # not finite
                scale[0] = math.nan
                return -1
            for i in range(n):
                Hq[i, i] = 1e-6 * size
            Hq[n, n] = size
            cq[n] = -ALPHA_TARGET * size
        else:  # alpha held: the other terms
            d = null_space(A, k + 1, RANK_TOLERANCE, Z)
            for i in range(N):
                cq[i] = cs[i]
                for j in range(N):
                    Hq[i, j] = Hs[i, j]
        if d == 0:
            if stage == 0:
                for r in range(count):  # x = 0 alone: where the limits allow it
                    if hx[r] < 0.0:
                        scale[0] = math.nan
                        return -1
            break
        basis = Z[:, :d]  # the reduced QP: x = x0 + basis y
        HZ = np.empty((N, d))
        mat_mul(Hq, basis, HZ)
        Hy = np.empty((d, d))
        mat_mul(basis.T, HZ, Hy)
        gradient = np.empty(N)  # of the stage's objective at x
        mat_vec(Hq, x, gradient)
        for i in range(N):
            gradient[i] += cq[i]
        cy = np.empty(d)
        mat_vec(basis.T, gradient, cy)
        Gy = np.empty((count, d))
        mat_mul(Gx, basis, Gy)
        hy = np.empty(count)
        mat_vec(Gx, x, hy)
        for r in range(count):
            hy[r] = hx[r] - hy[r]
            if stage == 1:  # the first stage's answer meets the limits to rounding: it is the start
                hy[r] = max(hy[r], 0.0)
        y = np.zeros(d)
        free = np.full(d, math.inf)
        if dual_qp(Hy, cy, -free, free, Gy, hy, y) != OPTIMAL:
            if stage == 1:
                break  # (rounding at the first stage's limits): its answer
            for r in range(count):  # x = 0 where the limits allow it: the answer when the largest
                if hx[r] < 0.0:  # alpha is 0 at a point where limits meet (their degenerate corner)
                    scale[0] = math.nan
                    return -1
            continue  # x = 0; the other terms in what it leaves
        step = np.empty(N)
        mat_vec(basis, y, step)
        for i in range(N):
            x[i] += step[i]
    # within rounding of the limits: shrunk toward 0 where that meets them (the direction kept
    # exactly), then clipped (where a limit excludes 0: q outside its limits, an acceleration bound)
    t = 1.0
    at = np.empty(count)
    mat_vec(Gx, x, at)
    for r in range(count):
        if at[r] > hx[r] > 0.5 * at[r]:  # an excess of rounding's size (a limit at 0 is clipped)
            t = min(t, hx[r] / at[r])
    for i in range(n):
        dq[i] = min(max(t * x[i], lb[i]), ub[i])
    alpha = min(max(t * float(x[n]), 0.0), 1.0)
    scale[0] = 1.0 if alpha > 1.0 - 1e-12 else alpha  # the bound alpha <= 1 met, to rounding
    if alpha < STUCK_BELOW:
        return STUCK | SOLVED_ROWS
    if alpha < 1.0 - 1e-9:
        return SCALED | SOLVED_ROWS
    return SOLVED_ROWS


direction_solve = inline(direction_solve)


def _add_user_terms(
    E2: FloatArray, E1: FloatArray, H: FloatArray, c: FloatArray, lb: FloatArray, ub: FloatArray
) -> int:
    """A user's H and c (E2[:n], E1[:n]) added to the step's, its bounds (E1[n:2n], E1[2n:3n])
    intersected with the step's; INFEASIBLE when they leave a joint nothing (the joint limits
    then hold), else 0."""
    n = c.shape[0]
    flags = 0
    for i in range(n):
        c[i] += E1[i]
        low, high = max(lb[i], E1[n + i]), min(ub[i], E1[2 * n + i])
        if low <= high:
            lb[i], ub[i] = low, high
        else:
            flags |= INFEASIBLE
        for j in range(n):
            H[i, j] += E2[i, j]
    return flags


_add_user_terms = inline(_add_user_terms)


def _rows_hold(G: FloatArray, h: FloatArray, dq: FloatArray) -> bool:
    """Whether G dq <= h + ROW_TOLERANCE, row by row."""
    for r in range(h.shape[0]):
        total = 0.0
        for j in range(dq.shape[0]):
            total += G[r, j] * dq[j]
        if not total <= h[r] + ROW_TOLERANCE:
            return False
    return True


_rows_hold = inline(_rows_hold)


def solve_with_rows(
    H: FloatArray, c: FloatArray, lb: FloatArray, ub: FloatArray, G: FloatArray, h: FloatArray, mode: int,
    dq: FloatArray,
) -> int:  # fmt: skip
    """dq minimising 1/2 dq^T H dq + c^T dq within lb <= dq <= ub and the rows G dq <= h (m > 0),
    by the dual active-set QP (mode QP_FIRST: then clipped to the box); returns SOLVED_ROWS,
    INFEASIBLE or FALLBACK.

    When the rows cannot all hold (INFEASIBLE), the QP fails (FALLBACK), or at once in the modes
    SAFE and SAFE_IDENTITY (FALLBACK), the safe answer (INFEASIBLE whenever its least violation
    shows that the rows cannot all hold): dq within the box that breaks the
    rows least, the objective deciding among those. First the least squared violation s* (a QP in
    (dq, s): G dq - s <= h, s >= 0, dq barely regularised), then the objective's minimiser under the
    rows relaxed by s* (rows that can hold get s* = 0 to rounding and hold); if that fails, the
    first QP's dq, and if the first fails too, the smallest dq in the box. The three QPs share one
    call of dual_qp (one call site for LLVM to optimise where there were three: it compiles faster).
    """
    n = c.shape[0]
    m = h.shape[0]
    if mode == SAFE_IDENTITY:
        objective_H = np.eye(n)
        objective_c = np.zeros(n)
    else:
        objective_H = H
        objective_c = c
    none = np.zeros(0)
    He, Ge = np.zeros((0, 0)), np.zeros((0, 0))  # the least-violation QP's, built when it is needed
    ce, lbe, ube, least, relaxed = none, none, none, none, none
    flag = SOLVED_ROWS if mode == QP_FIRST else FALLBACK
    phase = 0 if mode == QP_FIRST else 1  # 0: the QP itself; 1: the least violation; 2: the rows relaxed
    while True:
        if phase == 1:
            size = n + m
            He, ce, lbe, ube = np.zeros((size, size)), np.zeros(size), np.empty(size), np.empty(size)
            Ge, least, relaxed = np.zeros((m, size)), np.zeros(size), np.empty(m)
            for i in range(n):
                He[i, i] = 1e-12
                lbe[i] = lb[i]
                ube[i] = ub[i]
            for r in range(m):
                He[n + r, n + r] = 1.0
                lbe[n + r] = 0.0
                ube[n + r] = math.inf
                for j in range(n):
                    Ge[r, j] = G[r, j]
                Ge[r, n + r] = -1.0
            P_H, P_c, P_lb, P_ub, P_G, P_h, P_x = He, ce, lbe, ube, Ge, h, least
        else:
            P_H, P_c, P_lb, P_ub, P_G, P_h, P_x = objective_H, objective_c, lb, ub, G, h if phase == 0 else relaxed, dq
        status = dual_qp(P_H, P_c, P_lb, P_ub, P_G, P_h, P_x)
        if phase == 0:
            if status == OPTIMAL:
                break
            flag = INFEASIBLE if status == ROWS_INFEASIBLE else FALLBACK
            phase = 1
        elif phase == 1:
            if status != OPTIMAL:
                if status == ROWS_INFEASIBLE:  # even with slack (a bound of -inf): the rows cannot hold
                    flag |= INFEASIBLE
                _nearest_zero(lb, ub, dq)
                break
            for r in range(m):
                slack = least[n + r]
                relaxed[r] = h[r] + (slack * (1.0 + 1e-9) + 1e-12 if slack > 1e-12 else 0.0)  # rounding: no slack
                if slack > 1e-9 * (1.0 + abs(h[r])):  # the rows cannot all hold (whatever a solver said)
                    flag |= INFEASIBLE
            phase = 2
        else:
            if status != OPTIMAL:
                for i in range(n):
                    dq[i] = least[i]
            break
    if mode == QP_FIRST:
        for i in range(n):
            dq[i] = min(max(dq[i], lb[i]), ub[i])
    return flag


solve_with_rows = inline(solve_with_rows)


def frames_and_step(
    table: FloatArray, q: FloatArray, program: NDArray[np.int64], params: FloatArray, E2: FloatArray | None,
    E1: FloatArray | None, out: FloatArray,
) -> tuple[int, float, float, float]:  # fmt: skip
    """The chain frames at q, _step_core, then, when the header's KEEP is set (the compiled solver
    answered), dq copied into params' dq_prev (the acceleration limit's reference for the next step)."""
    n = q.shape[0]
    F = np.empty((n + 1, 4, 4))
    frames_into(table, q, F)
    return step_with_frames(table, q, F, program, params, E2, E1, out, None)


def step_core(
    table: FloatArray, q: FloatArray, program: NDArray[np.int64], params: FloatArray, E2: FloatArray, E1: FloatArray,
    out: FloatArray,
) -> tuple[int, float, float, float]:  # fmt: skip
    """frames_and_step compiled on its own: lq.step's kernel with a user's terms (E2, E1)."""
    return frames_and_step(table, q, program, params, E2, E1, out)


def step_core_plain(
    table: FloatArray, q: FloatArray, program: NDArray[np.int64], params: FloatArray, out: FloatArray
) -> tuple[int, float, float, float]:
    """frames_and_step without a user's terms (its compiled code holds no rows solver)."""
    return frames_and_step(table, q, program, params, None, None, out)


def step_with_frames(
    table: FloatArray, q: FloatArray, F: FloatArray, program: NDArray[np.int64], params: FloatArray,
    E2: FloatArray | None, E1: FloatArray | None, out: FloatArray, scale: FloatArray | None,
) -> tuple[int, float, float, float]:  # fmt: skip
    """step_core with the chain frames F (n + 1, 4, 4) at q already computed (scale: _step_core's)."""
    result = _step_core(table, q, F, program, params, E2, E1, out, scale)
    if params[KEEP] != 0.0 and params[ASSEMBLE] == 0.0:
        for i in range(q.shape[0]):
            params[HEADER + i] = out[0, i]
    return result


step_with_frames = inline(step_with_frames)
frames_and_step = inline(frames_and_step)
step_core = njit(R2, R1, I2, W1, R2, R1, W2)(step_core)
step_core_plain = njit(R2, R1, I2, W1, W2)(step_core_plain)


def pack_program(robot: Any, dt: float, terms: Sequence[Any]) -> tuple[NDArray[np.int64], FloatArray]:
    """The program (T, 2) of (code, offset) rows and the packed parameters: the header (zeros:
    the caller sets it), dq_prev (zeros), then each built-in term's `pack(robot, dt)`, in order."""
    program = np.empty((len(terms), 2), dtype=np.int64)
    chunks = [np.zeros(HEADER + robot.n)]
    offset = HEADER + robot.n
    for t, term in enumerate(terms):
        chunk = term.pack(robot, dt)
        program[t] = (term.code, offset)
        chunks.append(chunk)
        offset += chunk.shape[0]
    return program, np.concatenate(chunks)


def is_builtin(term: object) -> bool:
    """Whether the compiled step runs this term itself (a package term with a program code)."""
    return type(term).__module__.startswith("lynx_qp.") and hasattr(type(term), "code")


def user_terms(
    tasks: Sequence[Any], limits: Sequence[Any], state: StepState, n: int
) -> tuple[FloatArray, FloatArray, tuple[str, ...]]:
    """A user's tasks and limits at `state`, checked and summed (base.collect), as the step takes
    them: (E2 = [H; G] (n + m, n), E1 = [c, lb, ub, h] (3n + m,), their flags)."""
    got = collect(tasks, limits, state)
    m = sum(block.shape[0] for block in got.G)
    E2 = np.empty((n + m, n))
    E1 = np.empty(3 * n + m)
    if got.H is None or got.c is None:
        E2[:n] = 0.0
        E1[:n] = 0.0
    else:
        E2[:n] = got.H
        E1[:n] = got.c
    E1[n : 2 * n] = -np.inf if got.lb is None else got.lb
    E1[2 * n : 3 * n] = np.inf if got.ub is None else got.ub
    row = n
    for G, h in zip(got.G, got.h, strict=True):
        E2[row : row + G.shape[0]] = G
        E1[2 * n + row : 2 * n + row + G.shape[0]] = h
        row += G.shape[0]
    return E2, E1, got.flags


def finish(
    out: FloatArray,
    flags: int,
    sigma: float,
    lam: float,
    start: float,
    extra_flags: tuple[str, ...] = (),
    solver: str = COMPILED,
) -> Solution:
    """The Solution of a step_core call (dq is row 0 of out: the caller owns it); solver: the
    name of who solved it when a solver was called."""
    if flags & FALLBACK:
        solver = "fallback"
    elif not flags & (SOLVED_BOX | SOLVED_ROWS | INFEASIBLE):
        solver = "unconstrained"
    if extra_flags:
        status = status_of(flags, extra_flags)
        notes = tuple(flag for flag in extra_flags if flag != "solver_inaccurate")
    else:
        key = flags & _STATUS_BITS
        if key not in _STATUSES:  # (Status.OPTIMAL is falsy: no `get(key) or ...`)
            _STATUSES[key] = status_of(key)
        status = _STATUSES[key]
        notes = ()
    elapsed = time.perf_counter() - start
    return Solution(out[0], status, elapsed, sigma, lam, solver, out, flags >> WEIGHTED_SHIFT, notes)


_STATUS_BITS = 1 | 2 | FALLBACK | INFEASIBLE | SCALED | STUCK
_STATUSES: dict[int, Status] = {}


def solve_with(
    backend: Any, out: FloatArray, E2: FloatArray, E1: FloatArray, flags: int
) -> tuple[FloatArray, int, bool]:
    """The assembled QP of out solved by another backend: (dq, flags, inaccurate)."""
    n = out.shape[1]
    G, h = E2[n:], E1[3 * n :]
    H, c, lb, ub = out[4 + n : 4 + 2 * n], out[3], out[1], out[2]
    rows = h.shape[0] > 0
    possible = not rows or not bool(np.any(h == -np.inf))  # a row no dq meets: the proven answer at once
    solved = None
    if possible and np.isfinite(H).all():
        solved = backend.solve(H, c, lb, ub, G if rows else None, h if rows else None)
    if solved is not None and rows:  # a backend's tolerance may break a row: the proven answer then
        trial = np.clip(np.asarray(solved, dtype=np.float64), lb, ub)
        if np.any(G @ trial > h + ROW_TOLERANCE * (1.0 + np.abs(h))):
            solved = None
    inaccurate = False
    if solved is None:  # the smallest least-squares minimiser, clipped; with rows, the slack QP
        finite = bool(np.isfinite(H).all() and np.isfinite(c).all())
        if not rows:
            dq = np.linalg.lstsq(H, -c, rcond=1e-10)[0] if finite else np.zeros(n)
            return np.clip(np.nan_to_num(dq, nan=0.0, posinf=0.0, neginf=0.0), lb, ub), flags | FALLBACK, False
        dq = np.zeros(n)
        scale = max(1.0, float(np.max(np.abs(np.diag(H))))) if finite else 1.0
        H_safe = H + 1e-10 * scale * np.eye(n) if finite else np.eye(n)
        flag = solve_with_rows(H_safe, c, lb, ub, G, h, SAFE if finite else SAFE_IDENTITY, dq)
        return dq, flags | FALLBACK | flag, False  # and INFEASIBLE where the rows cannot all hold
    dq = np.asarray(solved, dtype=np.float64)
    if not backend.exact and not rows:
        refined = dq.copy()
        if box_qp(H, c, lb, ub, refined) == OPTIMAL:
            dq = refined
        else:
            inaccurate = True
    np.clip(dq, lb, ub, out=dq)
    return dq, flags, inaccurate


_EMPTY: dict[int, tuple[FloatArray, FloatArray]] = {}


def empty_extras(n: int) -> tuple[FloatArray, FloatArray]:
    """(E2, E1) of no user terms, for n joints (shared, read-only)."""
    if n not in _EMPTY:
        E2 = np.zeros((n, n))
        E1 = np.concatenate([np.zeros(n), np.full(n, -np.inf), np.full(n, np.inf)])
        E2.flags.writeable = False
        E1.flags.writeable = False
        _EMPTY[n] = (E2, E1)
    return _EMPTY[n]


def step(
    configuration: Configuration,
    tasks: Sequence[Task],
    dt: float,
    *,
    limits: Sequence[Limit] | None = None,
    damping: float | ConstantDamping | AdaptiveDamping | None = None,
    solver: str | None = None,
    strict: bool = False,
    dq_prev: Any = None,
) -> Solution:
    """One differential-IK step at `configuration`: the dq [rad/s] (n,) minimising every task
    within every limit, for control period dt [s]. A pure function of its arguments.

    tasks: FrameTask, PostureTask, RestPostureTask, GuideTask or a user's Task (compute_objective);
    limits: further limits (a user's Limit objects): the robot's position and velocity limits
    (JointLimits(robot)) always hold, and a JointLimits in the list (another gain, an
    acceleration limit) takes the default one's place; damping: None (AdaptiveDamping()), a float (constant
    lambda) or a damping object; solver: None or "compiled" (exact, compiled), or a name of
    `available_solvers()`; strict: raise InfeasibleError instead of the safe answer when the rows
    cannot all hold; dq_prev: (n,) the previous dq [rad/s] for an acceleration limit (zeros).
    """
    if not isinstance(configuration, Configuration):
        raise InvalidInputError(f"configuration must be a lynx_qp.Configuration; got {type(configuration).__name__}")
    start = time.perf_counter()
    robot = configuration.robot
    n = robot.n
    dt = check_dt(dt)
    check_terms(tasks, () if limits is None else limits)
    given = [] if limits is None else list(limits)
    # the robot's joint limits always hold; a JointLimits in the list replaces the default one
    limit_list = given if any(isinstance(limit, JointLimits) for limit in given) else [JointLimits(robot), *given]
    damper = as_damping(damping)
    builtin_tasks: list[Any] = [task for task in tasks if is_builtin(task)]
    frame_first = sorted(builtin_tasks, key=lambda task: task.code != FRAME)
    builtin_limits = [limit for limit in limit_list if is_builtin(limit)]
    program, params = pack_program(robot, dt, [*frame_first, *builtin_limits])
    previous = np.zeros(n) if dq_prev is None else as_vector("dq_prev", dq_prev, n)
    params[HEADER : HEADER + n] = previous
    params[DAMPING : DAMPING + DAMPING_SIZE] = damper.pack()
    backend = None if solver in (None, COMPILED) else make_backend(solver, n)
    user_tasks = [task for task in tasks if not is_builtin(task)]
    user_limits = [limit for limit in limit_list if not is_builtin(limit)]
    params[TRY], params[ROWS], params[ASSEMBLE] = 1.0, 1.0, 0.0 if backend is None else 1.0
    extra_flags: tuple[str, ...] = ()
    if user_tasks or user_limits:
        T, J = configuration.pose_jacobian(None)
        xi = np.zeros(6)
        sigma, lam, proximity = measure(robot.chain.table, configuration.q, program, params, xi)
        state = StepState(
            configuration.q, T, J, dt, previous, sigma_min=sigma, damping=lam, singular_proximity=proximity, xi=xi,
            configuration=configuration,
        )  # fmt: skip
        E2, E1, extra_flags = user_terms(user_tasks, user_limits, state, n)
        params[USER] = 1.0
    else:
        E2, E1 = empty_extras(n)
    out = np.empty((4 + 2 * n, n))
    table = robot.chain.table
    if params[USER] != 0.0:
        flags, sigma, lam, _ = step_core(table, configuration.q, program, params, E2, E1, out)
    else:
        flags, sigma, lam, _ = step_core_plain(table, configuration.q, program, params, out)
    if backend is not None:
        dq, flags, inaccurate = solve_with(backend, out, E2, E1, flags)
        out[0] = dq
        if inaccurate:
            extra_flags = (*extra_flags, "solver_inaccurate")
        if flags & FALLBACK == 0:
            flags |= SOLVED_BOX
    if strict and flags & INFEASIBLE:
        raise InfeasibleError(
            f"the limits cannot all hold at q = {configuration.q.tolist()}: the rows G dq <= h within the joint "
            "limits, or a user's bounds against them"
        )
    return finish(out, flags, sigma, lam, start, extra_flags, COMPILED if backend is None else backend.name)


def as_damping(damping: object) -> ConstantDamping | AdaptiveDamping:
    """None or "adaptive" (adaptive, its defaults), a float (constant lambda) or a damping object;
    any other string is refused, naming what is allowed."""
    if damping is None or (isinstance(damping, str) and damping == "adaptive"):
        return AdaptiveDamping()
    if isinstance(damping, (ConstantDamping, AdaptiveDamping)):
        return damping
    if isinstance(damping, str):
        raise InvalidInputError(
            f"damping must be None or 'adaptive' (adaptive), a number from 0 to 1000 (a constant lambda), or "
            f"lq.ConstantDamping / lq.AdaptiveDamping; got {damping!r}"
        )
    return ConstantDamping(damping)  # type: ignore[arg-type]


MAX_SPEED = 1e3
"""[m/s] and [rad/s]: the largest commanded twist entry solve accepts (as task files)."""


def valid_weights(w: FloatArray) -> bool:
    """Whether w (6,) holds finite weights from 0 to MAX_WEIGHT, at least one > 0 (as_weights' rule)."""
    some = False
    for i in range(6):
        if not (0.0 <= w[i] <= MAX_WEIGHT):  # NaN too
            return False
        if w[i] > 0.0:
            some = True
    return some


valid_weights = njit(R1)(valid_weights)


def solve_command(
    q: FloatArray, v: FloatArray, omega: FloatArray, w: FloatArray, program: NDArray[np.int64], params: FloatArray
) -> int:
    """solve's checks and its command xi = [v, omega] (NaN axes weight 0) written into the primary
    frame task (the program's first term); 0, or BAD_INPUT (q not finite), BAD_WEIGHTS, TOO_FAST
    (an entry of xi beyond MAX_SPEED, inf too), with nothing written."""
    n = q.shape[0]
    total = 0.0
    for i in range(n):
        total += q[i]
    if not math.isfinite(total):
        return BAD_INPUT
    if not valid_weights(w):
        return BAD_WEIGHTS
    for i in range(6):
        if abs(v[i] if i < 3 else omega[i - 3]) > MAX_SPEED:  # inf too (NaN is not: an unconstrained axis)
            return TOO_FAST
    o = program[0, 1]
    for i in range(6):
        value = v[i] if i < 3 else omega[i - 3]
        if math.isnan(value):
            params[o + F_FF + i] = 0.0
            params[o + F_W + i] = 0.0
        else:
            params[o + F_FF + i] = value
            params[o + F_W + i] = w[i]
    params[o + F_HAS_TARGET] = 0.0
    params[o + F_FF_TASK_AXES] = 1.0  # solve's command is in the controller's frame
    return 0


solve_command = inline(solve_command)


def solve_step(
    table: FloatArray, q: FloatArray, v: FloatArray, omega: FloatArray, w: FloatArray, program: NDArray[np.int64],
    params: FloatArray, E2: FloatArray | None, E1: FloatArray | None, out: FloatArray, scale: FloatArray | None,
) -> tuple[int, float, float, float]:  # fmt: skip
    """QPController.solve's step: solve_command, then step_core (a refused input: its flag,
    nothing done; the caller raises)."""
    refused = solve_command(q, v, omega, w, program, params)
    if refused:
        return refused, math.nan, math.nan, 0.0
    F = np.empty((q.shape[0] + 1, 4, 4))
    frames_into(table, q, F)
    return step_with_frames(table, q, F, program, params, E2, E1, out, scale)


solve_step = inline(solve_step)


def solve_entry(
    table: FloatArray, q: FloatArray, v: FloatArray, omega: FloatArray, w: FloatArray, program: NDArray[np.int64],
    params: FloatArray, E2: FloatArray, E1: FloatArray, out: FloatArray,
) -> tuple[int, float, float, float]:  # fmt: skip
    """solve_step compiled on its own: the entry of a step with a user's terms (E2, E1)."""
    return solve_step(table, q, v, omega, w, program, params, E2, E1, out, None)


solve_entry = njit(R2, R1, R1, R1, R1, I2, W1, R2, R1, W2)(solve_entry)


def solve_prepare(
    table: FloatArray, q: FloatArray, v: FloatArray, omega: FloatArray, w: FloatArray, program: NDArray[np.int64],
    params: FloatArray, T: FloatArray, J: FloatArray, xi: FloatArray,
) -> tuple[int, float, float, float]:  # fmt: skip
    """The first half of a solve step with a user's terms: solve_command, then what the user's
    terms see: the end effector's T (4, 4) and J (6, n), the primary task's command xi (6,), and
    (flags, sigma_min, damping, proximity) (measure). step_core does the rest."""
    refused = solve_command(q, v, omega, w, program, params)
    if refused:
        return refused, math.nan, math.nan, 0.0
    frame_pose_jacobian_into(table, q, q.shape[0], np.zeros(3), T, J, np.empty((8, 3)))
    sigma, lam, proximity = measure(table, q, program, params, xi)
    return 0, sigma, lam, proximity


solve_prepare = njit(R2, R1, R1, R1, R1, I2, W1, W2, W2, W1)(solve_prepare)


def track_checks(q: FloatArray, target: FloatArray, ff: FloatArray, w: FloatArray) -> int:
    """track's checks: 0, or BAD_INPUT (q or ff not finite, the target not a pose within
    MAX_POSITION), BAD_WEIGHTS."""
    n = q.shape[0]
    total = 0.0
    for i in range(n):
        total += q[i]
    for i in range(6):
        total += ff[i]
    finite, bottom, orthonormality, determinant = pose_defects(target)
    far = max(abs(target[0, 3]), abs(target[1, 3]), abs(target[2, 3])) > MAX_POSITION
    if not math.isfinite(total) or not finite or bottom > 1e-9 or orthonormality > 1e-6 or determinant < 0.0 or far:
        return BAD_INPUT
    if not valid_weights(w):
        return BAD_WEIGHTS
    return 0


track_checks = inline(track_checks)


def track_command(
    target: FloatArray, ff: FloatArray, w: FloatArray, program: NDArray[np.int64], params: FloatArray
) -> None:
    """track's command written into the primary frame task: the target, the base-frame
    feed-forward, the weights."""
    o = program[0, 1]
    params[o + F_HAS_TARGET] = 1.0
    params[o + F_FF_TASK_AXES] = 0.0  # track's feed-forward is base-frame
    for i in range(4):
        for j in range(4):
            params[o + F_TARGET + 4 * i + j] = target[i, j]
    for i in range(6):
        params[o + F_FF + i] = ff[i]
        params[o + F_W + i] = w[i]


track_command = inline(track_command)


def track_step(
    table: FloatArray, q: FloatArray, target: FloatArray, ff: FloatArray, w: FloatArray, program: NDArray[np.int64],
    params: FloatArray, guide: FloatArray, E2: FloatArray | None, E1: FloatArray | None, out: FloatArray,
    scale: FloatArray | None,
) -> tuple[int, float, float, float]:  # fmt: skip
    """QPController.track's step: track_checks, the guide's per-call test (guide.guide_check, when
    guide[ON] and the header's DECIDED is 0: GUIDE_BUSY returned, nothing else done, when its
    rules must decide in Python), track_command, then step_core; the singular proximity kept in
    the guide state for the next call. A refused input: its flag, nothing done (the caller raises)."""
    n = q.shape[0]
    refused = track_checks(q, target, ff, w)
    if refused:
        return refused, math.nan, math.nan, 0.0
    F = np.empty((n + 1, 4, 4))
    frames_into(table, q, F)
    if guide[GUIDE_ON] != 0.0 and params[DECIDED] == 0.0 and guide_check(F[n], target, w, guide):
        return GUIDE_BUSY, math.nan, math.nan, 0.0  # F[n]: the end effector's pose (the chain's last frame)
    track_command(target, ff, w, program, params)
    result = step_with_frames(table, q, F, program, params, E2, E1, out, scale)
    guide[GUIDE_NEAR] = result[3]
    return result


track_step = inline(track_step)


def track_entry(
    table: FloatArray, q: FloatArray, target: FloatArray, ff: FloatArray, w: FloatArray, program: NDArray[np.int64],
    params: FloatArray, guide: FloatArray, E2: FloatArray, E1: FloatArray, out: FloatArray,
) -> tuple[int, float, float, float]:  # fmt: skip
    """track_step compiled on its own (as solve_entry)."""
    return track_step(table, q, target, ff, w, program, params, guide, E2, E1, out, None)


track_entry = njit(R2, R1, R2, R1, R1, I2, W1, W1, R2, R1, W2)(track_entry)


def track_prepare(
    table: FloatArray, q: FloatArray, target: FloatArray, ff: FloatArray, w: FloatArray, program: NDArray[np.int64],
    params: FloatArray, T: FloatArray, J: FloatArray, xi: FloatArray,
) -> tuple[int, float, float, float]:  # fmt: skip
    """What a user's terms see in a track step (as solve_prepare): track_checks, track_command,
    T, J, xi and (flags, sigma_min, damping, proximity)."""
    refused = track_checks(q, target, ff, w)
    if refused:
        return refused, math.nan, math.nan, 0.0
    track_command(target, ff, w, program, params)
    frame_pose_jacobian_into(table, q, q.shape[0], np.zeros(3), T, J, np.empty((8, 3)))
    sigma, lam, proximity = measure(table, q, program, params, xi)
    return 0, sigma, lam, proximity


track_prepare = njit(R2, R1, R2, R1, R1, I2, W1, W2, W2, W1)(track_prepare)


MODEL_TAIL = 7
"""A model buffer's last entries: where its parts are (pack_model)."""


def pack_model(
    table: FloatArray, program: NDArray[np.int64], params: FloatArray, guide: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """One buffer (C-contiguous) holding a controller's chain table, program, parameters and guide
    state, so its step passes one array where it passed four: (model, its params view, its guide
    view). Layout: params, the program (as floats), the table (row-major), the guide state, then
    MODEL_TAIL entries [params size, program at, program rows, table at, table rows, table
    columns, guide at]."""
    P, rows, (t_rows, t_cols), g = params.size, program.shape[0], table.shape, guide.size
    program_at = P
    table_at = program_at + 2 * rows
    guide_at = table_at + t_rows * t_cols
    model = np.empty(guide_at + g + MODEL_TAIL)
    model[:P] = params
    model[program_at:table_at] = program.reshape(-1)
    model[table_at:guide_at] = table.reshape(-1)
    model[guide_at : guide_at + g] = guide
    model[-MODEL_TAIL:] = (P, program_at, rows, table_at, t_rows, t_cols, guide_at)
    return model, model[:P], model[guide_at : guide_at + g]


def model_parts(model: FloatArray) -> tuple[FloatArray, NDArray[np.int64], FloatArray, FloatArray]:
    """(table, program, params, guide) of a pack_model buffer (views, the program a copy)."""
    end = model.shape[0] - MODEL_TAIL
    size, program_at, rows = int(model[end]), int(model[end + 1]), int(model[end + 2])
    table_at, t_rows, t_cols, guide_at = (
        int(model[end + 3]),
        int(model[end + 4]),
        int(model[end + 5]),
        int(model[end + 6]),
    )
    program = np.empty((rows, 2), dtype=np.int64)
    for t in range(rows):
        program[t, 0] = int(model[program_at + 2 * t])
        program[t, 1] = int(model[program_at + 2 * t + 1])
    table = model[table_at : table_at + t_rows * t_cols].reshape((t_rows, t_cols))
    return table, program, model[:size], model[guide_at:end]


model_parts = inline(model_parts)


def solve_plain(
    model: FloatArray, q: FloatArray, v: FloatArray, omega: FloatArray, w: FloatArray, out: FloatArray
) -> tuple[int, float, float, float]:
    """solve_entry for a controller's model (pack_model) without a user's terms: the common call,
    with the fewest arguments to pass."""
    table, program, params, _ = model_parts(model)
    return solve_step(table, q, v, omega, w, program, params, None, None, out, None)  # no extras: no rows solver


solve_plain = njit(C1, R1, R1, R1, R1, W2)(solve_plain)


def rows_extras(G: FloatArray, h: FloatArray, n: int) -> tuple[bool, FloatArray, FloatArray]:
    """A user's rows G dq <= h (G (m, n), h (m,)) as the step's extras (E2, E1: no H, c or
    bounds); False (and empty extras) when the shapes disagree, G is not finite or h holds NaN."""
    m = G.shape[0]
    if G.shape[1] != n or h.shape[0] != m or not rows_valid(G, h):
        return False, np.zeros((n, n)), np.zeros(3 * n)
    E2 = np.zeros((n + m, n))
    E1 = np.empty(3 * n + m)
    for i in range(n):
        E1[i] = 0.0
        E1[n + i] = -math.inf
        E1[2 * n + i] = math.inf
    for r in range(m):
        E1[3 * n + r] = h[r]
        for j in range(n):
            E2[n + r, j] = G[r, j]
    return True, E2, E1


rows_extras = inline(rows_extras)


def solve_rows(
    model: FloatArray, q: FloatArray, v: FloatArray, omega: FloatArray, w: FloatArray, G: FloatArray, h: FloatArray,
    out: FloatArray,
) -> tuple[int, float, float, float]:  # fmt: skip
    """solve_plain with a user's rows G dq <= h alone (rows_extras; BAD_INPUT, nothing done, when
    they are not valid rows: the caller's checks then name the fault)."""
    valid, E2, E1 = rows_extras(G, h, q.shape[0])
    if not valid:
        return BAD_INPUT, math.nan, math.nan, 0.0
    table, program, params, _ = model_parts(model)
    return solve_step(table, q, v, omega, w, program, params, E2, E1, out, None)


solve_rows = njit(C1, R1, R1, R1, R1, R2, R1, W2)(solve_rows)


def track_plain(
    model: FloatArray, q: FloatArray, target: FloatArray, ff: FloatArray, w: FloatArray, out: FloatArray
) -> tuple[int, float, float, float]:
    """track_entry for a controller's model without a user's terms (as solve_plain)."""
    table, program, params, guide = model_parts(model)
    return track_step(table, q, target, ff, w, program, params, guide, None, None, out, None)


track_plain = njit(C1, R1, R2, R1, R1, W2)(track_plain)


def track_rows(
    model: FloatArray, q: FloatArray, target: FloatArray, ff: FloatArray, w: FloatArray, G: FloatArray,
    h: FloatArray, out: FloatArray,
) -> tuple[int, float, float, float]:  # fmt: skip
    """track_plain with a user's rows alone (as solve_rows)."""
    valid, E2, E1 = rows_extras(G, h, q.shape[0])
    if not valid:
        return BAD_INPUT, math.nan, math.nan, 0.0
    table, program, params, guide = model_parts(model)
    return track_step(table, q, target, ff, w, program, params, guide, E2, E1, out, None)


track_rows = njit(C1, R1, R2, R1, R1, R2, R1, W2)(track_rows)


def solve_direction(
    model: FloatArray, q: FloatArray, v: FloatArray, omega: FloatArray, w: FloatArray, E2: FloatArray,
    E1: FloatArray, out: FloatArray,
) -> tuple[int, float, float, float]:  # fmt: skip
    """solve's step with scaling="direction" (direction_solve), a user's terms in E2, E1
    (empty_extras when none); out (5 + 2n, n): its last row's first entry receives alpha."""
    table, program, params, _ = model_parts(model)
    return solve_step(table, q, v, omega, w, program, params, E2, E1, out, out[out.shape[0] - 1, :1])


solve_direction = njit(C1, R1, R1, R1, R1, R2, R1, W2)(solve_direction)


def track_direction(
    model: FloatArray, q: FloatArray, target: FloatArray, ff: FloatArray, w: FloatArray, E2: FloatArray,
    E1: FloatArray, out: FloatArray,
) -> tuple[int, float, float, float]:  # fmt: skip
    """track's step with scaling="direction" (as solve_direction)."""
    table, program, params, guide = model_parts(model)
    return track_step(table, q, target, ff, w, program, params, guide, E2, E1, out, out[out.shape[0] - 1, :1])


track_direction = njit(C1, R1, R2, R1, R1, R2, R1, W2)(track_direction)
