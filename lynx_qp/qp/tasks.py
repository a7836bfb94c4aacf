"""Tasks: the twist task (per-axis weighted), the pose task (closed-loop twist), the posture task."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_float_array, as_non_negative, as_vector, check_finite
from .._jit import njit
from ..exceptions import InvalidInputError

FloatArray = NDArray[np.float64]
FRAMES = ("base", "tool")


def as_weights(value: ArrayLike) -> FloatArray:
    """6 per-axis weights (vx vy vz wx wy wz), finite and >= 0; 0 = unconstrained axis."""
    weights = as_vector("weights", value, 6)
    if np.any(weights < 0):
        raise InvalidInputError(f"weights must be >= 0 (0 = unconstrained); got {weights}")
    return weights


class TwistTask:
    """Track a commanded twist: minimise 1/2 ||W (J dq - xi*)||^2 (the course's IK, weighted).

    weights: 6 per-axis weights (vx vy vz wx wy wz) >= 0, default all 1; weight 0 deletes the
    row exactly as the course's NaN does. frame: "base" (xi* and the axes in the base frame) or
    "tool" (xi* and the axes in the end-effector frame). A NaN in xi* gives that axis weight 0.
    """

    def __init__(self, weights: ArrayLike | None = None, frame: str = "base") -> None:
        if frame not in FRAMES:
            raise InvalidInputError(f"frame must be one of {list(FRAMES)}; got {frame!r}")
        self.weights = np.ones(6) if weights is None else as_weights(weights).copy()
        self.weights.flags.writeable = False  # the controller derives state from it once
        self.frame = frame

    def compute_objective(
        self, J: FloatArray, T: FloatArray, xi: FloatArray, weights: FloatArray
    ) -> tuple[FloatArray, FloatArray, int]:
        """H = J'^T W^2 J' (n, n), c = -J'^T W^2 xi* (n,) and the count of weighted axes.

        J: (6, n) base-frame Jacobian; T: (4, 4) tool pose; J' = J in the task frame;
        xi: (6,) finite commanded twist (the controller has already given NaN axes weight 0).
        """
        if self.frame == "tool":
            Rt = T[:3, :3].T
            J = np.vstack([Rt @ J[:3], Rt @ J[3:]])
        return _normal_equations(J, xi, weights)


@njit
def _normal_equations(J: FloatArray, xi: FloatArray, w: FloatArray) -> tuple[FloatArray, FloatArray, int]:
    n = J.shape[1]
    H = np.zeros((n, n))
    c = np.zeros(n)
    weighted = 0
    for r in range(J.shape[0]):
        if w[r] == 0.0:
            continue
        weighted += 1
        w2 = w[r] * w[r]
        for i in range(n):
            a = w2 * J[r, i]
            c[i] -= a * xi[r]
            for j in range(i, n):
                H[i, j] += a * J[r, j]
    for i in range(n):
        for j in range(i):
            H[i, j] = H[j, i]
    return H, c, weighted


def orientation_error(R_target: FloatArray, R: FloatArray) -> FloatArray:
    """Rotation vector (3,) [rad] of R_target R^T in the base frame: the turn from R to R_target."""
    E = R_target @ R.T
    cos_angle = max(-1.0, min(1.0, (E[0, 0] + E[1, 1] + E[2, 2] - 1.0) / 2.0))
    skew = np.array([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]]) / 2.0
    angle = math.acos(cos_angle)
    sin_angle = math.sin(angle)
    if sin_angle > 1e-6:
        return skew * (angle / sin_angle)
    if cos_angle > 0:  # small angle: the skew part is the rotation vector to first order
        return skew
    # Near pi: the axis from the symmetric part, E + I = 2 a a^T, sign from the skew part.
    B = (E + np.eye(3)) / 2.0
    column = int(np.argmax(np.diag(B)))
    axis = B[:, column] / math.sqrt(max(B[column, column], 1e-300))
    if skew @ axis < 0:
        axis = -axis
    return axis * angle


class PoseTask:
    """Closed-loop pose tracking: xi* = xi_ff + K [p* - p; log(R* R^T)] for the twist task.

    gain K [1/s] (default 10: about 63 % of an error removed in 0.1 s); the feed-forward
    twist xi_ff [m/s, rad/s] is the reference trajectory's own twist, base frame.
    """

    def __init__(self, gain: float = 10.0, *, argument: str = "gain") -> None:
        self.gain = as_non_negative(argument, gain, " [1/s]")

    def compute_twist(self, T: FloatArray, T_target: FloatArray, twist_ff: FloatArray | None) -> FloatArray:
        """Commanded twist (6,) [m/s, rad/s] from pose T (4, 4) toward T_target (4, 4)."""
        error = np.empty(6)
        error[:3] = T_target[:3, 3] - T[:3, 3]
        error[3:] = orientation_error(T_target[:3, :3], T[:3, :3])
        twist = self.gain * error
        return twist if twist_ff is None else twist + twist_ff


class PostureTask:
    """Pull toward a rest configuration: minimise weight/2 ||dq - k (q_rest - q)||^2.

    q_rest: (n,) [rad]; weight >= 0: well below the task's J^T W^2 J (~1e-2 for the Lynx's
    position rows) so it mostly moves the task's null space, well above the damping floor^2
    (1e-6) so damping does not cancel it; the default 1e-4 leaks ~1e-3 of its motion into the
    task. gain k [1/s]. Adds weight I to H and -weight k (q_rest - q) to c.
    """

    def __init__(self, q_rest: ArrayLike, weight: float = 1e-4, gain: float = 1.0) -> None:
        rest = as_float_array("q_rest", q_rest)
        if rest.ndim != 1:
            raise InvalidInputError(f"q_rest must be a 1-D configuration; got shape {rest.shape}")
        check_finite("q_rest", rest)
        self.q_rest = rest
        self.weight = as_non_negative("posture weight", weight)
        self.gain = as_non_negative("posture gain", gain)

    def compute_objective(self, q: FloatArray) -> tuple[float, FloatArray]:
        """(diagonal weight added to H, term added to c (n,))."""
        return self.weight, -self.weight * self.gain * (self.q_rest - q)
