"""Small dense linear algebra, compiled once and shared by the QP step, the IK and the simulation
kernels: a Cholesky factor, triangular solves, a Gram matrix, the k-th singular value."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ._jit import R1, R2, W1, W2, f8, i8, njit

FloatArray = NDArray[np.float64]
ZERO_EIGENVALUE = 1e-13
"""An eigenvalue of H below this fraction of the largest is taken as 0 (sigma = 0)."""


def kth_singular_value(H: FloatArray, k: int) -> float:
    """sigma_k, the k-th largest singular value of A from H = A^T A (n, n), 1 <= k <= n: the
    k-th largest eigenvalue of H by cyclic Jacobi rotations (for the small H of an arm, 5-4x
    faster than LAPACK's through numba, and accurate to rounding of the largest), its square
    root; 0 when it is below ZERO_EIGENVALUE of the largest (rounding noise around an exact 0)."""
    n = H.shape[0]
    A = H.copy()
    scale = 0.0
    for i in range(n):
        for j in range(n):
            scale += A[i, j] * A[i, j]
    for _sweep in range(100):
        off = 0.0
        for i in range(n):
            for j in range(i + 1, n):
                off += A[i, j] * A[i, j]
        if not off > 1e-30 * scale:  # also ends on a NaN
            break
        for p in range(n - 1):
            for q in range(p + 1, n):
                apq = A[p, q]
                if apq == 0.0:
                    continue
                theta = (A[q, q] - A[p, p]) / (2.0 * apq)
                t = 1.0 / (abs(theta) + math.sqrt(theta * theta + 1.0))
                if theta < 0.0:
                    t = -t
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                tau = s / (1.0 + c)
                A[p, p] -= t * apq
                A[q, q] += t * apq
                A[p, q] = 0.0
                A[q, p] = 0.0
                for r in range(n):
                    if r != p and r != q:
                        g = A[r, p]
                        h = A[r, q]
                        A[r, p] = g - s * (h + g * tau)
                        A[p, r] = A[r, p]
                        A[r, q] = h + s * (g - h * tau)
                        A[q, r] = A[r, q]
    values = np.empty(n)
    for i in range(n):  # the eigenvalues in ascending order (insertion: n is small)
        value = A[i, i]
        j = i
        while j > 0 and values[j - 1] > value:
            values[j] = values[j - 1]
            j -= 1
        values[j] = value
    value = values[n - k]
    largest = values[n - 1]
    if value <= ZERO_EIGENVALUE * largest:
        return 0.0
    return math.sqrt(value)


kth_singular_value = njit(R2, i8)(kth_singular_value)


def cholesky(M: FloatArray, shift: float, relative: float, L: FloatArray) -> bool:
    """L (m, m) lower triangular with L L^T = M - shift I, written into L (its upper part
    untouched); False (L partly written) at the first pivot not above `relative` times its
    diagonal entry of M - shift I (relative 0: not positive)."""
    m = M.shape[0]
    for j in range(m):
        pivot = M[j, j] - shift
        for i in range(j):
            pivot -= L[j, i] * L[j, i]
        if not pivot > relative * (M[j, j] - shift):
            return False
        L[j, j] = math.sqrt(pivot)
        for i in range(j + 1, m):
            value = M[i, j]
            for r in range(j):
                value -= L[i, r] * L[j, r]
            L[i, j] = value / L[j, j]
    return True


cholesky = njit(R2, f8, f8, W2)(cholesky)


def solve_lower(L: FloatArray, b: FloatArray, out: FloatArray, m: int) -> None:
    """out = L^-1 b for the leading m x m block of a lower triangular L (forward substitution; out
    may be b)."""
    for i in range(m):
        total = b[i]
        for k in range(i):
            total -= L[i, k] * out[k]
        out[i] = total / L[i, i]


solve_lower = njit(R2, R1, W1, i8)(solve_lower)


def solve_upper(L: FloatArray, b: FloatArray, out: FloatArray, m: int) -> None:
    """out = L^-T b for the leading m x m block of a lower triangular L (back substitution; out may be b)."""
    for i in range(m - 1, -1, -1):
        total = b[i]
        for k in range(i + 1, m):
            total -= L[k, i] * out[k]
        out[i] = total / L[i, i]


solve_upper = njit(R2, R1, W1, i8)(solve_upper)


def gram_rows(A: FloatArray, k: int, M: FloatArray) -> None:
    """M[:k, :k] = A[:k] A[:k]^T, the Gram matrix of A's first k rows (symmetric, both halves written)."""
    for a in range(k):
        for b in range(a + 1):
            total = 0.0
            for j in range(A.shape[1]):
                total += A[a, j] * A[b, j]
            M[a, b] = total
            M[b, a] = total


gram_rows = njit(R2, i8, W2)(gram_rows)


def null_space(A: FloatArray, k: int, tolerance: float, Z: FloatArray) -> int:
    """An orthonormal basis of the null space of A[:k] (A (>= k, N)), written into the first
    columns of Z (N, N); returns its dimension N - r, r the numerical rank (-1 when A[:k] is
    not finite): Householder QR of A[:k]^T with column pivoting, stopped when every remaining
    row's part outside the span of those taken is at most `tolerance` times the largest row
    norm (those rows count as dependent). The basis is Q's last N - r columns, exactly
    orthogonal to the rows taken."""
    N = A.shape[1]
    M = np.empty((N, k))
    largest = 0.0
    for i in range(k):
        total = 0.0
        for j in range(N):
            M[j, i] = A[i, j]
            total += A[i, j] * A[i, j]
        largest = max(largest, total)
        if not math.isfinite(total):
            return -1
    Q = np.zeros((N, N))
    for i in range(N):
        Q[i, i] = 1.0
    v = np.empty(N)
    limit = tolerance * tolerance * largest
    r = 0
    while r < min(N, k):
        best, best_norm = r, -1.0
        for col in range(r, k):  # the pivot: the largest remaining part (recomputed: k, N are small)
            total = 0.0
            for i in range(r, N):
                total += M[i, col] * M[i, col]
            if total > best_norm:
                best, best_norm = col, total
        if not best_norm > limit:
            break
        for i in range(N):
            M[i, r], M[i, best] = M[i, best], M[i, r]
        alpha = -math.sqrt(best_norm) if M[r, r] >= 0.0 else math.sqrt(best_norm)
        norm2 = 0.0
        for i in range(r, N):
            v[i] = M[i, r] - alpha if i == r else M[i, r]
            norm2 += v[i] * v[i]
        for col in range(r, k):  # M <- (I - 2 v v^T / v^T v) M
            total = 0.0
            for i in range(r, N):
                total += v[i] * M[i, col]
            factor = 2.0 * total / norm2
            for i in range(r, N):
                M[i, col] -= factor * v[i]
        for row in range(N):  # Q <- Q (I - 2 v v^T / v^T v)
            total = 0.0
            for i in range(r, N):
                total += Q[row, i] * v[i]
            factor = 2.0 * total / norm2
            for i in range(r, N):
                Q[row, i] -= factor * v[i]
        r += 1
    for j in range(r, N):
        for i in range(N):
            Z[i, j - r] = Q[i, j]
    return N - r


null_space = njit(R2, i8, f8, W2)(null_space)


def mat_mul(A: FloatArray, B: FloatArray, out: FloatArray) -> None:
    """out (m, p) = A (m, k) B (k, p) (any layouts, views and transposes too)."""
    for i in range(out.shape[0]):
        for j in range(out.shape[1]):
            total = 0.0
            for e in range(A.shape[1]):
                total += A[i, e] * B[e, j]
            out[i, j] = total


mat_mul = njit(R2, R2, W2)(mat_mul)


def mat_vec(A: FloatArray, x: FloatArray, out: FloatArray) -> None:
    """out (m,) = A (m, k) x (k,)."""
    for i in range(out.shape[0]):
        total = 0.0
        for e in range(A.shape[1]):
            total += A[i, e] * x[e]
        out[i] = total


mat_vec = njit(R2, R1, W1)(mat_vec)
