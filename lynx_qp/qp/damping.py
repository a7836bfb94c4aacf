"""Damping of the QP's Hessian: constant, or adaptive on the task's smallest singular value.

Each is a Task: lambda^2 / 2 ||dq||^2, lambda from the step's sigma_min (StepState.damping,
which the controller sets from `compute`)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .._checks import as_bounded
from .base import StepState, Task

MAX_DAMPING = 1e3
"""Largest damping lambda (and threshold) accepted [units of J]."""


class _Damping(Task):
    _no_c = np.zeros(0)

    def compute(self, sigma_min: float) -> float:
        raise NotImplementedError

    def compute_objective(self, state: StepState) -> tuple[float, NDArray[np.float64]]:
        """(lambda^2 on the diagonal, no linear term), lambda = compute(state.sigma_min)."""
        if self._no_c.shape != state.q.shape:
            self._no_c = np.zeros(state.q.shape[0])
        damping = self.compute(state.sigma_min)
        return damping * damping, self._no_c


class ConstantDamping(_Damping):
    """lambda(sigma) = lambda_0 for every configuration; the QP adds lambda_0^2 ||dq||^2 / 2."""

    def __init__(self, value: float) -> None:
        self.value = as_bounded("damping", value, MAX_DAMPING)

    def compute(self, sigma_min: float) -> float:
        """Damping lambda [units of J] at smallest weighted singular value sigma_min."""
        return self.value

    def __repr__(self) -> str:
        return f"ConstantDamping({self.value})"


class AdaptiveDamping(_Damping):
    """lambda^2 = floor^2 + lambda_max^2 (1 - (sigma / threshold)^2) inside the threshold, else floor^2.

    sigma is the smallest singular value of the weighted task Jacobian W J (of its min(k, n)
    non-trivial ones, k = weighted axes), so damping costs no accuracy away from singularities.
    The floor keeps the QP strictly convex when fewer axes are weighted than there are joints,
    and picks the minimum-norm solution where the task leaves freedom.
    threshold [units of J, m/rad for position rows], lambda_max, floor: >= 0. The defaults
    (0.02, 0.02, 1e-3) are the smallest that keep the joint speeds smooth through the Lynx's
    singularities; the hard velocity limits, not the damping, keep them bounded, and a larger
    lambda_max slows recovery near a singularity (0.05 left 1 of 100 sweep runs 3 mm off).
    """

    def __init__(self, threshold: float = 0.02, lambda_max: float = 0.02, floor: float = 1e-3) -> None:
        self.threshold = as_bounded("threshold", threshold, MAX_DAMPING)
        self.lambda_max = as_bounded("lambda_max", lambda_max, MAX_DAMPING)
        self.floor = as_bounded("floor", floor, MAX_DAMPING)

    def compute(self, sigma_min: float) -> float:
        """Damping lambda [units of J] at smallest weighted singular value sigma_min."""
        if not sigma_min < self.threshold:  # also for NaN: nothing weighted, nothing to damp
            return self.floor
        ratio = sigma_min / self.threshold
        return math.sqrt(self.floor**2 + self.lambda_max**2 * (1.0 - ratio * ratio))

    def __repr__(self) -> str:
        return f"AdaptiveDamping(threshold={self.threshold}, lambda_max={self.lambda_max}, floor={self.floor})"
