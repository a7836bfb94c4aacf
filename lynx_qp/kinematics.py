"""Standard-DH chain maths, batched over N configurations: frames, points, geometric Jacobians.

Convention (as in LYNX.md): A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i), theta_i = q_i + offset_i,
T_0k = A_1 ... A_k. Joint i (0-based) turns about z of frame i at the origin of frame i.
Every function takes q of shape (N, n) [rad] and loops over joints only, never over configurations.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ._jit import R1, R2, i8, njit

FloatArray = NDArray[np.float64]

BATCH_CHUNK = 4096
"""Configurations processed at once by batched paths, so temporaries stay in cache."""


def chain_frames(dh: FloatArray, q: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Rotation and origin of every DH frame 0..n in the base frame.

    dh: (n, 4) rows [a m, alpha rad, d m, theta offset rad]; q: (N, n) joint angles [rad].
    Returns R: (n + 1, 3, 3, N) with R[k, :, j, :] the j-th axis of frame k, and
    o: (n + 1, 3, N) frame origins [m]. Configuration is the last (contiguous) axis.
    """
    n = dh.shape[0]
    count = q.shape[0]
    R = np.empty((n + 1, 3, 3, count))
    o = np.empty((n + 1, 3, count))
    R[0] = np.eye(3)[:, :, None]
    o[0] = 0.0
    theta = (q + dh[:, 3]).T  # (n, N)
    cos_t, sin_t = np.cos(theta), np.sin(theta)
    for i in range(n):
        a, alpha, d = dh[i, 0], dh[i, 1], dh[i, 2]
        ca, sa = np.cos(alpha), np.sin(alpha)
        x, y, z = R[i, :, 0], R[i, :, 1], R[i, :, 2]
        c, s = cos_t[i], sin_t[i]
        x_new = c * x + s * y  # Rz(theta) turns x and y of the parent frame
        y_turned = c * y - s * x
        R[i + 1, :, 0] = x_new
        R[i + 1, :, 1] = ca * y_turned + sa * z  # then Rx(alpha) turns y and z
        R[i + 1, :, 2] = ca * z - sa * y_turned
        o[i + 1] = o[i] + d * z + a * x_new
    return R, o


def point_positions(R: FloatArray, o: FloatArray, frames: NDArray[np.intp], offsets: FloatArray) -> FloatArray:
    """Positions (P, 3, N) [m] of points fixed in frames `frames` (P,) at `offsets` (P, 3) [m]."""
    return o[frames] + np.einsum("pijn,pj->pin", R[frames], offsets)


def point_jacobian(R: FloatArray, o: FloatArray, frame: int, p: FloatArray) -> FloatArray:
    """Geometric Jacobian (N, 6, n) of point p (3, N) [m] fixed in frame `frame`.

    Column i < frame is [z_i x (p - o_i); z_i]; columns i >= frame are zero (those joints do
    not move the point). Rows vx vy vz [m/s per rad/s], wx wy wz [rad/s per rad/s], base frame.
    """
    n = R.shape[0] - 1
    J = np.zeros((p.shape[1], 6, n))
    for i in range(frame):
        z = R[i, :, 2]
        r = p - o[i]
        J[:, 0, i] = z[1] * r[2] - z[2] * r[1]
        J[:, 1, i] = z[2] * r[0] - z[0] * r[2]
        J[:, 2, i] = z[0] * r[1] - z[1] * r[0]
        J[:, 3:, i] = z.T
    return J


def poses(R: FloatArray, o: FloatArray, frame: int) -> FloatArray:
    """Homogeneous transforms (N, 4, 4) of frame `frame` in the base frame."""
    count = o.shape[2]
    T = np.zeros((count, 4, 4))
    T[:, :3, :3] = np.moveaxis(R[frame], 2, 0)
    T[:, :3, 3] = o[frame].T
    T[:, 3, 3] = 1.0
    return T


def dh_transform(a: float, alpha: float, d: float, theta: float) -> FloatArray:
    """One DH link transform A = Rz(theta) Tz(d) Tx(a) Rx(alpha), (4, 4)."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def point_pose_jacobian(dh: FloatArray, q: FloatArray, frame: int, offset: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Pose (4, 4) of frame `frame` moved to the point at `offset` (3,) [m] in it, and that
    point's geometric Jacobian (6, n), for one configuration q (n,) [rad].

    The per-step path of any arm (frame = n, offset 0: the end effector): the same chain as
    `chain_frames`, compiled, without the batch axis. Columns frame..n-1 are zero.
    """
    n = dh.shape[0]
    R = np.eye(3)
    o = np.zeros(3)
    axes = np.empty((frame, 3))
    origins = np.empty((frame, 3))
    for i in range(frame):
        axes[i] = R[:, 2]
        origins[i] = o
        theta = q[i] + dh[i, 3]
        c, s = np.cos(theta), np.sin(theta)
        ca, sa = np.cos(dh[i, 1]), np.sin(dh[i, 1])
        x = c * R[:, 0] + s * R[:, 1]
        y_turned = c * R[:, 1] - s * R[:, 0]
        y = ca * y_turned + sa * R[:, 2]
        z = ca * R[:, 2] - sa * y_turned
        o = o + dh[i, 2] * R[:, 2] + dh[i, 0] * x
        R = np.empty((3, 3))
        R[:, 0], R[:, 1], R[:, 2] = x, y, z
    p = o + R[:, 0] * offset[0] + R[:, 1] * offset[1] + R[:, 2] * offset[2]
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    J = np.zeros((6, n))
    for i in range(frame):
        z = axes[i]
        r = p - origins[i]
        J[0, i] = z[1] * r[2] - z[2] * r[1]
        J[1, i] = z[2] * r[0] - z[0] * r[2]
        J[2, i] = z[0] * r[1] - z[1] * r[0]
        J[3:, i] = z
    return T, J


point_pose_jacobian = njit(R2, R1, i8, R1)(point_pose_jacobian)
