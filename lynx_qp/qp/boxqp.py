"""An exact solver of the box-constrained QP, compiled: min 1/2 x^T H x + c^T x, lb <= x <= ub.

A primal active-set method for a symmetric positive definite H (the controller's H always is:
the damping floor adds lambda^2 I). The working set holds the variables fixed at a bound; each
iteration solves the free variables' equality-constrained problem by Cholesky, then either
steps toward it as far as the box allows (fixing the first variable to block) or, at its
minimiser, frees the fixed variable whose multiplier has the wrong sign. The objective never
increases, and strictly decreases on every step of positive length; Bland's rule (the lowest
index among the candidates, both to free and to fix) rules out cycling through the
zero-length steps, so the method ends in finitely many iterations on every input. The
iteration cap (MAX_ITERATIONS_PER_VARIABLE n) is a guard that the property test over 100,000
random box QPs never reaches.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .._jit import R1, R2, W1, njit

FloatArray = NDArray[np.float64]
OPTIMAL, CAPPED, NOT_POSITIVE_DEFINITE, INFEASIBLE = 0, 1, 2, 3
"""box_qp's status codes."""
MAX_ITERATIONS_PER_VARIABLE = 50


def box_qp(H: FloatArray, c: FloatArray, lb: FloatArray, ub: FloatArray, x: FloatArray) -> int:
    """Write the minimiser of 1/2 x^T H x + c^T x over lb <= x <= ub into x (n,); return a status.

    H (n, n) symmetric positive definite, c, lb, ub (n,), lb <= ub (lb = ub fixes a variable).
    x on entry: a starting point (clipped into the box; e.g. the unconstrained minimiser or
    the previous step's answer). Status OPTIMAL (KKT met to 1e-12 relative), CAPPED (the guard
    hit; x is feasible and no worse than the start), NOT_POSITIVE_DEFINITE (a pivot of a free
    block was not above 1e-12 of its diagonal entry: H singular to working precision),
    INFEASIBLE (some lb > ub; x untouched).
    """
    n = c.shape[0]
    for i in range(n):
        if not lb[i] <= ub[i]:  # also NaN
            return INFEASIBLE
    scale = 1.0
    for i in range(n):
        scale = max(scale, abs(c[i]), abs(H[i, i]), abs(lb[i]) if math.isfinite(lb[i]) else 0.0)
        scale = max(scale, abs(ub[i]) if math.isfinite(ub[i]) else 0.0)
    tol = 1e-12 * scale
    fixed = np.zeros(n, dtype=np.int64)  # -1 at lb, +1 at ub, 0 free
    for i in range(n):
        if lb[i] == ub[i]:
            x[i] = lb[i]
            fixed[i] = -1
        else:
            x[i] = min(max(x[i], lb[i]), ub[i])
            if x[i] == lb[i]:
                fixed[i] = -1
            elif x[i] == ub[i]:
                fixed[i] = 1
    free = np.empty(n, dtype=np.int64)
    L = np.empty((n, n))
    rhs = np.empty(n)
    target = np.empty(n)
    for _ in range(MAX_ITERATIONS_PER_VARIABLE * n + 1):
        m = 0
        for i in range(n):
            if fixed[i] == 0:
                free[m] = i
                m += 1
        # the free block's minimiser with the fixed variables held: H_ff t = -(c_f + H_fF x_F)
        for a in range(m):
            i = free[a]
            total = -c[i]
            for j in range(n):
                if fixed[j] != 0:
                    total -= H[i, j] * x[j]
            rhs[a] = total
        for b in range(m):  # Cholesky of H_ff into L
            for a in range(b, m):
                total = H[free[a], free[b]]
                for k in range(b):
                    total -= L[a, k] * L[b, k]
                if a == b:
                    if not total > 1e-12 * H[free[a], free[a]]:  # relative: rounding-level pivots are 0
                        return NOT_POSITIVE_DEFINITE
                    L[b, b] = math.sqrt(total)
                else:
                    L[a, b] = total / L[b, b]
        for a in range(m):
            total = rhs[a]
            for k in range(a):
                total -= L[a, k] * target[k]
            target[a] = total / L[a, a]
        for a in range(m - 1, -1, -1):
            total = target[a]
            for k in range(a + 1, m):
                total -= L[k, a] * target[k]
            target[a] = total / L[a, a]
        # step toward it as far as the box allows; the lowest blocking index is fixed (Bland)
        alpha = 1.0
        blocking = -1
        side = 0
        moved = False
        for a in range(m):
            i = free[a]
            p = target[a] - x[i]
            if p != 0.0:
                moved = True
            if p < 0.0 and x[i] + p < lb[i]:
                ratio = (lb[i] - x[i]) / p
                if ratio < alpha:
                    alpha, blocking, side = ratio, i, -1
            elif p > 0.0 and x[i] + p > ub[i]:
                ratio = (ub[i] - x[i]) / p
                if ratio < alpha:
                    alpha, blocking, side = ratio, i, 1
        if blocking >= 0 or moved:
            for a in range(m):
                i = free[a]
                step = target[a] if blocking < 0 else x[i] + alpha * (target[a] - x[i])  # exact when it gets there
                x[i] = min(max(step, lb[i]), ub[i])
            if blocking >= 0:
                fixed[blocking] = side
                x[blocking] = lb[blocking] if side < 0 else ub[blocking]
                continue
        # at the free block's minimiser: free the lowest-index bound with a wrong-signed multiplier
        release = -1
        for i in range(n):
            if fixed[i] == 0 or lb[i] == ub[i]:
                continue
            g = c[i]
            for j in range(n):
                g += H[i, j] * x[j]
            if (fixed[i] < 0 and g < -tol) or (fixed[i] > 0 and g > tol):
                release = i
                break
        if release < 0:
            return OPTIMAL
        fixed[release] = 0
    return CAPPED


box_qp = njit(R2, R1, R1, R1, W1)(box_qp)
