"""The course's velocity kinematics (FK velocity, pinv IK velocity with NaN rows deleted) and DLS."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._checks import as_configuration, as_float_array, as_non_negative, as_vector, check_finite
from .arm import SerialArm
from .exceptions import InvalidInputError

FloatArray = NDArray[np.float64]


def _twist(v: ArrayLike, omega: ArrayLike) -> FloatArray:
    """[v; omega] (6,) with NaN kept (NaN = unconstrained axis), inf refused."""
    return np.concatenate([as_vector("v", v, 3, allow_nan=True), as_vector("omega", omega, 3, allow_nan=True)])


def _joint_rates(robot: SerialArm, dq: ArrayLike) -> FloatArray:
    array = as_float_array("dq", dq)
    if array.shape not in ((robot.n,), (robot.n + 1,)):
        raise InvalidInputError(f"dq must have shape ({robot.n},) or ({robot.n + 1},); got shape {array.shape}")
    array = array[: robot.n]
    check_finite("dq", array)
    return array


def fk_velocity(
    robot: SerialArm, q: ArrayLike, dq: ArrayLike, joint: int | None = None
) -> tuple[FloatArray, FloatArray]:
    """Twist of joint point `joint` (None = end effector): xi = J(q) dq.

    q: (n,) [rad]; dq: (n,) joint velocity [rad/s] (a 6th, gripper, entry of either is ignored).
    Returns v (3,) linear velocity [m/s] and omega (3,) angular velocity [rad/s], base frame.
    """
    rates = _joint_rates(robot, dq)
    xi = robot.jacobian(as_configuration("q", q, robot.n, allow_batch=False, gripper=robot.gripper), joint) @ rates
    return xi[:3], xi[3:]


def ik_velocity(robot: SerialArm, q: ArrayLike, v: ArrayLike, omega: ArrayLike, joint: int | None = None) -> FloatArray:
    """The course's IK velocity: dq = pinv(J_k) xi_k over the axes k whose target is not NaN.

    q: (n,) [rad]; v: (3,) [m/s], omega: (3,) [rad/s] target twist of joint point `joint` in
    the base frame, NaN entries meaning "unconstrained" (their Jacobian rows are deleted).
    Returns dq (n,) [rad/s], the least-squares, minimum-norm joint velocity (no limits: near a
    singularity it is huge, which is what the benchmarks show). All NaN gives zeros.
    """
    xi = _twist(v, omega)
    J = robot.jacobian(as_configuration("q", q, robot.n, allow_batch=False, gripper=robot.gripper), joint)
    kept = ~np.isnan(xi)
    if not kept.any():
        return np.zeros(robot.n)
    return np.linalg.pinv(J[kept]) @ xi[kept]


def dls_velocity(
    robot: SerialArm,
    q: ArrayLike,
    v: ArrayLike,
    omega: ArrayLike,
    damping: float = 0.05,
    joint: int | None = None,
) -> FloatArray:
    """Damped least squares: dq = J_k^T (J_k J_k^T + lambda^2 I)^-1 xi_k over non-NaN axes k.

    Minimises ||J_k dq - xi_k||^2 + lambda^2 ||dq||^2, so ||dq|| <= ||xi_k|| / (2 lambda).
    damping: lambda (in the units of J), >= 0; 0 gives the pinv result. Arguments and result
    as in `ik_velocity`.
    """
    as_non_negative("damping", damping)
    xi = _twist(v, omega)
    J = robot.jacobian(as_configuration("q", q, robot.n, allow_batch=False, gripper=robot.gripper), joint)
    kept = ~np.isnan(xi)
    if not kept.any():
        return np.zeros(robot.n)
    # Through the SVD J_k = U S V^T: dq = V diag(s / (s^2 + lambda^2)) U^T xi_k, well conditioned
    # for any lambda (the normal equations lose ~8 digits when lambda is tiny).
    U, sigma, Vt = np.linalg.svd(J[kept], full_matrices=False)
    cutoff = max(J[kept].shape) * np.finfo(np.float64).eps * sigma[0]
    gain = np.divide(sigma, sigma**2 + damping**2, out=np.zeros_like(sigma), where=sigma > cutoff)
    return Vt.T @ (gain * (U.T @ xi[kept]))
