"""The simulation's compiled kernels: the kinematic plant's step into the record, and the
record's post-processing pass (positions, orientations, orientation errors, sigma_min), kept apart from the
Python around them (rollout, plants) so that each side can be mutation-tested in its own mode
(these as plain Python under NUMBA_DISABLE_JIT, the rest compiled)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ._jit import R1, R2, R3, W1, W2, boolean, f8, i8, njit
from .kinematics import frame_pose_jacobian_into
from .lie import pose_error, quaternion_into
from .linalg import kth_singular_value

FloatArray = NDArray[np.float64]


def advance(Q: FloatArray, DQ: FloatArray, row: int, dq: FloatArray, dt: float) -> bool:
    """The kinematic plant's step into a record: DQ[row] = dq (N+1, n) [rad/s] and Q[row] =
    Q[row - 1] + dq dt [rad]; a non-finite dq leaves Q[row] = Q[row - 1]. Whether dq was finite."""
    n = dq.shape[0]
    total = 0.0
    for i in range(n):
        DQ[row, i] = dq[i]
        total += dq[i]
    finite = math.isfinite(total)
    for i in range(n):
        Q[row, i] = Q[row - 1, i] + dq[i] * dt if finite else Q[row - 1, i]
    return finite


advance = njit(W2, W2, i8, R1, f8)(advance)


def with_rotation(E: FloatArray, R: FloatArray) -> FloatArray:
    """E (4, 4) with R (3, 3) as its rotation block (in place); E."""
    for i in range(3):
        for j in range(3):
            E[i, j] = R[i, j]
    return E


with_rotation = njit(W2, R2)(with_rotation)


def trace(
    table: FloatArray, Q: FloatArray, R_ref: FloatArray, w: FloatArray, tool_axes: bool, p: FloatArray,
    quaternion: FloatArray, angle: FloatArray, sigma: FloatArray,
) -> None:  # fmt: skip
    """Per row k of Q (N, n), in one compiled pass without (N, 4, 4) or (N, 6, n) arrays: p[k]
    (3,) the end-effector position [m]; quaternion[k] (4,) its orientation (w, x, y, z), w >= 0;
    angle[k] the norm over the weighted angular axes of the rotation vector of R_ref[k] R(q)^T
    [rad] (R_ref (N, 3, 3) the reference orientations; 0 if no angular axis is weighted);
    sigma[k] the min(k, n)-th singular value of W J (NaN if no axis is weighted), by the
    controller's Jacobi (lynx_qp.linalg) on the k x k W J (W J)^T (k <= n) or on J^T W^2 J.
    tool_axes: the weights w (6,) are on the end effector's own axes (a controller's frame
    "tool"): the rotation vector and J are taken in those axes (R(q)^T applied)."""
    n = Q.shape[1]
    rows = np.flatnonzero(w != 0.0)
    k = rows.shape[0]
    m = min(k, n)
    T = np.empty((4, 4))
    J = np.empty((6, n))
    work = np.empty((8, 3))
    offset = np.zeros(3)
    M = np.empty((m, m))
    E = np.zeros((4, 4))  # the reference pose: R_ref[k], no translation (only its rotation is used)
    E[3, 3] = 1.0
    for index in range(Q.shape[0]):
        frame_pose_jacobian_into(table, Q[index], n, offset, T, J, work)
        for i in range(3):
            p[index, i] = T[i, 3]
        quaternion_into(T[:3, :3], quaternion, index)
        total = 0.0
        if w[3] > 0.0 or w[4] > 0.0 or w[5] > 0.0:
            rotation = pose_error(T, with_rotation(E, R_ref[index]), 1.0)
            for i in range(3):
                component = rotation[3 + i]
                if tool_axes:  # (R^T e)_i
                    component = T[0, i] * rotation[3] + T[1, i] * rotation[4] + T[2, i] * rotation[5]
                if w[3 + i] > 0.0:
                    total += component * component
        angle[index] = math.sqrt(total)
        if tool_axes:  # J's rows in the end effector's axes: R^T J_v, R^T J_w
            for j in range(n):
                for base in (0, 3):
                    a, b, c = J[base, j], J[base + 1, j], J[base + 2, j]
                    for i in range(3):
                        J[base + i, j] = T[0, i] * a + T[1, i] * b + T[2, i] * c
        if k == 0:
            sigma[index] = math.nan
            continue
        if k <= n:
            for a in range(k):
                for b in range(a + 1):
                    value = 0.0
                    for j in range(n):
                        value += J[rows[a], j] * J[rows[b], j]
                    M[a, b] = w[rows[a]] * w[rows[b]] * value
                    M[b, a] = M[a, b]
        else:
            for a in range(n):
                for b in range(a + 1):
                    value = 0.0
                    for r in range(6):
                        value += w[r] * w[r] * J[r, a] * J[r, b]
                    M[a, b] = value
                    M[b, a] = value
        sigma[index] = kth_singular_value(M, m)


trace = njit(R2, R2, R3, R1, boolean, W2, W2, W1, W1)(trace)
