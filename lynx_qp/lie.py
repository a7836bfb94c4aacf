"""SO(3) and SE(3) in one place, compiled: exp, log, the pose error, composition, interpolation.

Every term that needs a rotation's log or a pose error (the frame tasks, solve_ik, the
guide, the references) calls these kernels. Conventions: a rotation vector r (3,) [rad] is
axis * angle, exp(r) = the rotation by |r| about r / |r|; a twist is (v (3,) [m/s], w (3,)
[rad/s]) in the base frame; the pose error from T to T* is [p* - p; log(R* R^T)], the
base-frame motion that takes T to T* (its angular part exact at every angle, the half turn
included).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._jit import R1, R2, R3, W1, W2, f8, i8, njit
from .exceptions import InvalidInputError

FloatArray = NDArray[np.float64]


def so3_log(E: FloatArray) -> FloatArray:
    """log(E) as a rotation vector (3,) [rad] of a rotation matrix E (3, 3) (so3_log_into)."""
    out = np.empty(3)
    so3_log_into(E, out, 0)
    return out


def so3_log_into(E: FloatArray, out: FloatArray, at: int) -> None:
    """log(E) of a rotation matrix E (3, 3) written into out[at : at + 3] [rad].

    The angle by atan2 of the skew and symmetric parts (exact to rounding at every angle);
    near a half turn the axis comes from the symmetric part and the sign from the skew part.
    """
    sx = (E[2, 1] - E[1, 2]) / 2.0
    sy = (E[0, 2] - E[2, 0]) / 2.0
    sz = (E[1, 0] - E[0, 1]) / 2.0
    sin_angle = math.sqrt(sx * sx + sy * sy + sz * sz)
    cos_angle = (E[0, 0] + E[1, 1] + E[2, 2] - 1.0) / 2.0
    angle = math.atan2(sin_angle, cos_angle)
    if cos_angle > -0.9:  # angle below ~2.69 rad: the skew part fixes the axis well
        factor = 1.0 if sin_angle < 1e-300 else angle / sin_angle
        out[at] = factor * sx
        out[at + 1] = factor * sy
        out[at + 2] = factor * sz
        return
    # (E + E^T) / 2 = cos I + (1 - cos) a a^T: the column of the largest diagonal entry gives a
    best = 0
    for i in range(3):
        if E[i, i] > E[best, best]:
            best = i
    scale = 1.0 - cos_angle
    for i in range(3):
        symmetric = (E[i, best] + E[best, i]) / 2.0
        out[at + i] = (symmetric - (cos_angle if i == best else 0.0)) / scale
    norm = math.sqrt(out[at] * out[at] + out[at + 1] * out[at + 1] + out[at + 2] * out[at + 2])
    sign = 1.0 if out[at] * sx + out[at + 1] * sy + out[at + 2] * sz >= 0.0 else -1.0
    for i in range(3):
        out[at + i] *= sign * angle / norm


so3_log_into = njit(R2, W1, i8)(so3_log_into)
so3_log = njit(R2)(so3_log)


def so3_exp(r: FloatArray) -> FloatArray:
    """exp of a rotation vector r (3,) [rad]: the rotation matrix (3, 3) (Rodrigues' formula)."""
    angle = math.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
    R = np.empty((3, 3))
    if angle < 1e-8:  # second order: 1 - angle^2/6 and 1/2 - angle^2/24 to rounding
        a = 1.0 - angle * angle / 6.0
        b = 0.5 - angle * angle / 24.0
    else:
        a = math.sin(angle) / angle
        b = (1.0 - math.cos(angle)) / (angle * angle)
    x, y, z = r[0], r[1], r[2]
    R[0, 0] = 1.0 - b * (y * y + z * z)
    R[1, 1] = 1.0 - b * (x * x + z * z)
    R[2, 2] = 1.0 - b * (x * x + y * y)
    R[0, 1] = b * x * y - a * z
    R[1, 0] = b * x * y + a * z
    R[0, 2] = b * x * z + a * y
    R[2, 0] = b * x * z - a * y
    R[1, 2] = b * y * z - a * x
    R[2, 1] = b * y * z + a * x
    return R


so3_exp = njit(R1)(so3_exp)


def pose_error(T: FloatArray, T_target: FloatArray, gain: float) -> FloatArray:
    """gain [p* - p; log(R* R^T)] (6,) from pose T (4, 4) to T_target (4, 4), base frame [m, rad]
    (pose_error_into)."""
    twist = np.empty(6)
    pose_error_into(T, T_target, gain, twist)
    return twist


def pose_error_into(T: FloatArray, T_target: FloatArray, gain: float, twist: FloatArray) -> None:
    """pose_error written into twist (6,)."""
    E = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            E[i, j] = T_target[i, 0] * T[j, 0] + T_target[i, 1] * T[j, 1] + T_target[i, 2] * T[j, 2]
    so3_log_into(E, twist, 3)
    for i in range(3):
        twist[i] = gain * (T_target[i, 3] - T[i, 3])
        twist[3 + i] *= gain


pose_error_into = njit(R2, R2, f8, W1)(pose_error_into)
pose_error = njit(R2, R2, f8)(pose_error)


def pose_defects(T: FloatArray) -> tuple[bool, float, float, float]:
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


pose_defects = njit(R2)(pose_defects)


def orientation_error(R_target: ArrayLike, R: ArrayLike) -> FloatArray:
    """Rotation vector (3,) [rad] of R_target R^T in the base frame: the turn from R to R_target."""
    E = np.asarray(R_target, dtype=np.float64) @ np.asarray(R, dtype=np.float64).T
    return so3_log(np.ascontiguousarray(E))


def compose(T_a: ArrayLike, T_b: ArrayLike) -> FloatArray:
    """T_a T_b (4, 4): pose b expressed in frame a, taken to a's parent frame."""
    return np.asarray(T_a, dtype=np.float64) @ np.asarray(T_b, dtype=np.float64)


def inverse(T: ArrayLike) -> FloatArray:
    """The inverse (4, 4) of a rigid transform: [R^T, -R^T p]."""
    pose = np.asarray(T, dtype=np.float64)
    out = np.eye(4)
    out[:3, :3] = pose[:3, :3].T
    out[:3, 3] = -pose[:3, :3].T @ pose[:3, 3]
    return out


def slerp(R_a: ArrayLike, R_b: ArrayLike, s: float) -> FloatArray:
    """The rotation (3, 3) a fraction s in [0, 1] of the way from R_a to R_b along the shortest
    arc: exp(s log(R_b R_a^T)) R_a (the base-frame angular velocity of a uniform s is constant)."""
    Ra = np.ascontiguousarray(R_a, dtype=np.float64)
    step = orientation_error(R_b, Ra)
    return _slerp_many(Ra[None], step[None], np.array([float(s)]))[0]


def slerp_many(R_a: FloatArray, steps: FloatArray, s: FloatArray) -> FloatArray:
    """exp(s_i steps_i) R_a,i (N, 3, 3): rotations R_a (N, 3, 3) turned by the fractions s (N,)
    of base-frame rotation vectors steps (N, 3) [rad] (slerp's formula, for many at once)."""
    N = np.shape(s)[0] if np.ndim(s) == 1 else -1
    if N < 0 or np.shape(R_a) != (N, 3, 3) or np.shape(steps) != (N, 3):
        raise InvalidInputError(
            f"slerp_many takes R_a (N, 3, 3), steps (N, 3) and s (N,); got shapes {np.shape(R_a)}, "
            f"{np.shape(steps)}, {np.shape(s)}"
        )
    return _slerp_many(R_a, steps, s)


def _slerp_many(R_a: FloatArray, steps: FloatArray, s: FloatArray) -> FloatArray:
    """slerp_many's kernel (shapes checked)."""
    out = np.empty((s.shape[0], 3, 3))
    for i in range(s.shape[0]):
        turn = so3_exp(s[i] * steps[i])
        for r in range(3):
            for c in range(3):
                out[i, r, c] = turn[r, 0] * R_a[i, 0, c] + turn[r, 1] * R_a[i, 1, c] + turn[r, 2] * R_a[i, 2, c]
    return out


_slerp_many = njit(R3, R2, R1)(_slerp_many)


def interpolate(T_a: ArrayLike, T_b: ArrayLike, s: float) -> FloatArray:
    """The pose (4, 4) a fraction s of the way from T_a to T_b: positions linearly, rotations by slerp."""
    a = np.asarray(T_a, dtype=np.float64)
    b = np.asarray(T_b, dtype=np.float64)
    out = np.eye(4)
    out[:3, :3] = slerp(a[:3, :3], b[:3, :3], s)
    out[:3, 3] = (1.0 - s) * a[:3, 3] + s * b[:3, 3]
    return out


def quaternion_into(R: FloatArray, out: FloatArray, row: int) -> None:
    """The unit quaternion (w, x, y, z), w >= 0, of a rotation matrix R (3, 3) written into
    out[row] (out (m, 4); Shepperd's method: from the largest of w, x, y, z, no cancellation)."""
    trace = R[0, 0] + R[1, 1] + R[2, 2]
    if trace > R[0, 0] and trace > R[1, 1] and trace > R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + trace)
        w, x, y, z = 0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s
    elif R[0, 0] >= R[1, 1] and R[0, 0] >= R[2, 2]:
        s = 2.0 * math.sqrt(max(1.0 + R[0, 0] - R[1, 1] - R[2, 2], 1e-300))
        w, x, y, z = (R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s
    elif R[1, 1] >= R[2, 2]:
        s = 2.0 * math.sqrt(max(1.0 + R[1, 1] - R[0, 0] - R[2, 2], 1e-300))
        w, x, y, z = (R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s
    else:
        s = 2.0 * math.sqrt(max(1.0 + R[2, 2] - R[0, 0] - R[1, 1], 1e-300))
        w, x, y, z = (R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    sign = 1.0 if w >= 0.0 else -1.0
    out[row, 0] = sign * w / norm
    out[row, 1] = sign * x / norm
    out[row, 2] = sign * y / norm
    out[row, 3] = sign * z / norm


quaternion_into = njit(R2, W2, i8)(quaternion_into)


def quaternions(R: FloatArray) -> FloatArray:
    """The unit quaternions (w, x, y, z), w >= 0, (N, 4) of rotation matrices R (N, 3, 3)."""
    out = np.empty((R.shape[0], 4))
    for i in range(R.shape[0]):
        quaternion_into(R[i], out, i)
    return out


quaternions = njit(R3)(quaternions)


def rotation_steps(R: FloatArray) -> FloatArray:
    """log(R_{k+1} R_k^T) (N - 1, 3) [rad]: the base-frame turn from each rotation of R (N, 3, 3)
    to the next (a secant angular velocity times dt)."""
    out = np.zeros((max(R.shape[0] - 1, 0), 3))
    flat = out.reshape(-1)
    E = np.empty((3, 3))
    for k in range(R.shape[0] - 1):
        for i in range(3):
            for j in range(3):
                E[i, j] = R[k + 1, i, 0] * R[k, j, 0] + R[k + 1, i, 1] * R[k, j, 1] + R[k + 1, i, 2] * R[k, j, 2]
        so3_log_into(E, flat, 3 * k)
    return out


rotation_steps = njit(R3)(rotation_steps)
