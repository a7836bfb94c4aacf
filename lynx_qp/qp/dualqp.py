"""An exact solver of the dense QP with box bounds and rows, compiled (a dual active-set method).

    minimise 1/2 x^T H x + c^T x   subject to   lb <= x <= ub,  G x <= h

for a symmetric positive definite H (the controller's always is: the damping floor adds
lambda^2 I). It is Goldfarb and Idnani's dual method: start at the unconstrained minimiser
(dual feasible), then repeatedly take the most violated constraint and move toward it along the
direction that keeps the active constraints active, dropping an active constraint whose
multiplier would turn negative, until every constraint holds. The active normals stay linearly
independent, every iteration raises the dual objective, and infeasibility is detected when the
violated constraint's normal is a non-positive combination of the active ones. The active-set
quantities are recomputed from a Cholesky factor of H each iteration (the problems are tiny), and
the answer is the exact minimiser of its final active set, refined once.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .._jit import I1, R1, R2, W1, W2, WI1, i8, inline, njit
from ..linalg import cholesky, gram_rows, solve_lower, solve_upper

FloatArray = NDArray[np.float64]
OPTIMAL, CAPPED, NOT_POSITIVE_DEFINITE, INFEASIBLE = 0, 1, 2, 3
"""dual_qp's status codes (as box_qp's)."""
FEASIBILITY = 1e-12
"""Relative tolerance of a constraint's violation (times the scale of its row and bound)."""


def dual_qp(
    H: FloatArray, c: FloatArray, lb: FloatArray, ub: FloatArray, G: FloatArray, h: FloatArray, x: FloatArray
) -> int:
    """Write the minimiser into x (n,); return OPTIMAL, INFEASIBLE (x: the last dual iterate, not
    feasible), NOT_POSITIVE_DEFINITE or CAPPED (the iteration guard; x not trusted).

    H (n, n), c, lb, ub (n,) (+-inf: no bound), G (m, n), h (m,) (m may be 0; h = inf: no row).
    """
    n = c.shape[0]
    m = h.shape[0]
    L = np.zeros((n, n))
    if not cholesky(H, 0.0, 1e-12, L):  # H = L L^T, pivots relative as box_qp's
        return NOT_POSITIVE_DEFINITE
    total_rows = 2 * n + m
    # constraint j: a_j . x <= b_j; j < n: x_j <= ub_j; n <= j < 2n: -x_j <= -lb_j; then G's rows
    bound = np.empty(total_rows)
    norm = np.empty(total_rows)
    for i in range(n):
        bound[i] = ub[i]
        bound[n + i] = -lb[i]
        norm[i] = 1.0
        norm[n + i] = 1.0
    for r in range(m):
        bound[2 * n + r] = h[r]
        total = 0.0
        for i in range(n):
            total += G[r, i] * G[r, i]
        norm[2 * n + r] = math.sqrt(total)
    for j in range(total_rows):  # a row no dq can meet: a bound of -inf, or 0 . x <= a negative bound
        if bound[j] == -math.inf or (norm[j] == 0.0 and bound[j] < 0.0):
            return INFEASIBLE
    active = np.empty(n, dtype=np.int64)
    u = np.empty(n + 1)
    k = 0
    a = np.empty(n)
    w = np.empty(n)
    V = np.empty((n, n))  # column i: L^-1 a_{active[i]}
    M = np.empty((n, n))
    LM = np.zeros((n, n))
    dual = np.empty(n)  # the active multipliers' rate of change
    z = np.empty(n)
    tmp = np.empty(n)
    # the unconstrained minimiser: x = -H^-1 c
    for i in range(n):
        tmp[i] = -c[i]
    solve_lower(L, tmp, tmp, n)
    solve_upper(L, tmp, x, n)
    scale = 1.0
    for i in range(n):
        scale = max(scale, abs(c[i]))
    for _ in range(10 * (total_rows + n) + 50):
        # the most violated constraint (relative to its row's norm and bound)
        p = -1
        worst = 0.0
        for j in range(total_rows):
            if not math.isfinite(bound[j]) or norm[j] == 0.0:
                continue
            if _is_active(active, k, j):
                continue
            violation = (_row_dot(G, n, j, x) - bound[j]) / norm[j]
            if violation > FEASIBILITY * (1.0 + abs(bound[j]) / norm[j]) and violation > worst:
                worst = violation
                p = j
        if p < 0:
            return _refine(L, c, G, bound, active, k, u, x, n)
        u[k] = 0.0  # the new constraint's multiplier
        while True:
            _row(G, n, p, a)
            solve_lower(L, a, w, n)
            gram_rows(V.T, k, M)  # M = V^T V
            for i in range(k):  # V^T w
                total = 0.0
                for s in range(n):
                    total += V[s, i] * w[s]
                tmp[i] = total
            if k > 0 and not cholesky(M[:k, :k], 0.0, 1e-14, LM[:k, :k]):
                return CAPPED  # dependent active normals: cannot happen in exact arithmetic
            if k > 0:  # r = M^-1 V^T w
                solve_lower(LM, tmp, dual, k)
                solve_upper(LM, dual, dual, k)
            # z = -L^-T (w - V r): the primal direction
            for s in range(n):
                total = w[s]
                for i in range(k):
                    total -= V[s, i] * dual[i]
                tmp[s] = total
            solve_upper(L, tmp, z, n)
            znorm = 0.0
            for s in range(n):
                z[s] = -z[s]
                znorm += tmp[s] * tmp[s]
            # the dual step limit: an active multiplier reaching 0
            t1 = math.inf
            drop = -1
            for i in range(k):
                if dual[i] > 1e-14 and u[i] / dual[i] < t1:
                    t1 = u[i] / dual[i]
                    drop = i
            violation = _row_dot(G, n, p, x) - bound[p]
            az = 0.0
            for s in range(n):
                az += a[s] * z[s]
            anorm = norm[p]
            t2 = math.inf
            if k < n and znorm > 1e-24 * anorm * anorm and az < 0.0:
                t2 = max(violation, 0.0) / -az
            if t1 == math.inf and t2 == math.inf:
                return INFEASIBLE
            if t2 == math.inf:  # a_p depends on the active normals: a step in the dual alone
                for i in range(k):
                    u[i] -= t1 * dual[i]
                u[k] += t1
                _drop(active, u, V, drop, k, n)
                k -= 1
                continue
            t = min(t1, t2)
            for s in range(n):
                x[s] += t * z[s]
            for i in range(k):
                u[i] -= t * dual[i]
            u[k] += t
            if t2 <= t1:  # the constraint is met: make it active
                active[k] = p
                for s in range(n):
                    V[s, k] = w[s]
                k += 1
                break
            _drop(active, u, V, drop, k, n)
            k -= 1
    return CAPPED


def _row(G: FloatArray, n: int, j: int, out: FloatArray) -> None:
    """Constraint j's normal a_j (n,) into out."""
    if j < 2 * n:
        for s in range(n):
            out[s] = 0.0
        out[j % n] = 1.0 if j < n else -1.0
    else:
        for s in range(n):
            out[s] = G[j - 2 * n, s]


_row = njit(R2, i8, i8, W1)(_row)


def _row_dot(G: FloatArray, n: int, j: int, x: FloatArray) -> float:
    """a_j . x."""
    if j < n:
        return x[j]
    if j < 2 * n:
        return -x[j - n]
    total = 0.0
    for s in range(n):
        total += G[j - 2 * n, s] * x[s]
    return total


_row_dot = njit(R2, i8, i8, R1)(_row_dot)


def _is_active(active: NDArray[np.int64], k: int, j: int) -> bool:
    for i in range(k):
        if active[i] == j:
            return True
    return False


_is_active = njit(I1, i8, i8)(_is_active)


def _drop(active: NDArray[np.int64], u: FloatArray, V: FloatArray, index: int, k: int, n: int) -> None:
    """Remove active constraint `index` of k, keeping the new constraint's multiplier u[k] last."""
    for i in range(index, k - 1):
        active[i] = active[i + 1]
        u[i] = u[i + 1]
        for s in range(n):
            V[s, i] = V[s, i + 1]
    u[k - 1] = u[k]


_drop = njit(WI1, W1, W2, i8, i8, i8)(_drop)


def _refine(
    L: FloatArray, c: FloatArray, G: FloatArray, bound: FloatArray, active: NDArray[np.int64], k: int,
    u: FloatArray, x: FloatArray, n: int,
) -> int:  # fmt: skip
    """x as the exact minimiser with the final active set held as equalities (x = x0 - H^-1 N^T u,
    N H^-1 N^T u = N x0 - b_N, x0 = -H^-1 c), when that keeps u >= 0; else x as iterated."""
    if k == 0:
        return OPTIMAL
    a = np.empty(n)
    V = np.empty((n, k))
    for i in range(k):
        _row(G, n, active[i], a)
        column = np.empty(n)
        solve_lower(L, a, column, n)
        for s in range(n):
            V[s, i] = column[s]
    y = np.empty(n)  # L^-1 (-c): x0 = L^-T y
    minus_c = np.empty(n)
    for s in range(n):
        minus_c[s] = -c[s]
    solve_lower(L, minus_c, y, n)
    M = np.empty((n, n))
    LM = np.zeros((n, n))
    rhs = np.empty(n)
    gram_rows(V.T, k, M)
    for i in range(k):
        total = 0.0
        for s in range(n):
            total += V[s, i] * y[s]
        rhs[i] = total - bound[active[i]]  # N x0 - b = V^T y - b
    if not cholesky(M[:k, :k], 0.0, 1e-14, LM[:k, :k]):
        return OPTIMAL
    multipliers = np.empty(n)
    solve_lower(LM, rhs, multipliers, k)
    solve_upper(LM, multipliers, multipliers, k)
    for i in range(k):
        if multipliers[i] < 0.0:
            return OPTIMAL
    for s in range(n):
        total = y[s]
        for i in range(k):
            total -= V[s, i] * multipliers[i]
        a[s] = total
    solve_upper(L, a, x, n)
    return OPTIMAL


_refine = inline(_refine)


dual_qp = njit(R2, R1, R1, R1, R2, R1, W1)(dual_qp)
