"""The baseline: the compiled DH kernel lynx-qp had before the chain (FK + Jacobian of one q).

Kept only so that benchmarks/kinematics.py can time today's chain kernel against the kernel it
replaced in the same run (the any-arm work promised the Lynx's step would be no slower).
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def point_pose_jacobian(dh, q, frame, offset):  # type: ignore[no-untyped-def]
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
