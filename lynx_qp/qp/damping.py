"""Damping of the QP's Hessian: constant, or adaptive on the tasks' smallest singular value.

Each adds lambda^2 / 2 ||dq||^2 to the objective; lambda is `damping_lambda` of its packed
parameters at the step's sigma_min (one compiled formula, used by the step and by `compute`).
Parameters are live (every setter counts a change, as the tasks' do).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .._checks import as_bounded
from .._jit import R1, f8, njit
from .base import Checked, Parameters, StepState, Task, reach_scale

FloatArray = NDArray[np.float64]
MAX_DAMPING = 1e3
"""Largest damping lambda (and threshold) accepted [units of J]."""
DAMPING_SIZE = 3
"""Packed parameters: [threshold (0: constant), lambda_max, floor (the constant lambda)]."""


def damping_lambda(p: FloatArray, sigma_min: float) -> float:
    """lambda at sigma_min: sqrt(floor^2 + lambda_max^2 (1 - (sigma / threshold)^2)) for
    0 <= sigma < threshold, else floor (NaN, nothing weighted, too). p: [threshold, lambda_max, floor]."""
    threshold, floor = p[0], p[2]
    if not (0.0 <= sigma_min < threshold):
        return floor
    ratio = sigma_min / threshold
    return math.sqrt(floor * floor + p[1] * p[1] * (1.0 - ratio * ratio))


damping_lambda = njit(R1, f8)(damping_lambda)


def singular_proximity(p: FloatArray, sigma_min: float) -> float:
    """1 - sigma_min / threshold inside the threshold, else 0 (constant damping: 0)."""
    threshold = p[0]
    if threshold > 0.0 and 0.0 <= sigma_min < threshold:
        return 1.0 - sigma_min / threshold
    return 0.0


singular_proximity = njit(R1, f8)(singular_proximity)


class _Damping(Checked, Task):
    def pack(self) -> FloatArray:
        raise NotImplementedError

    def compute(self, sigma_min: float) -> float:
        """Damping lambda [units of J] at smallest weighted singular value sigma_min."""
        return float(damping_lambda(self.pack(), float(sigma_min)))

    def compute_objective(self, state: StepState) -> tuple[float, FloatArray]:
        """(lambda^2 on the diagonal, no linear term), lambda = compute(state.sigma_min)."""
        damping = self.compute(state.sigma_min)
        return damping * damping, np.zeros(state.q.shape[0])


class ConstantDamping(_Damping):
    """lambda(sigma) = value for every configuration; the QP adds value^2 ||dq||^2 / 2."""

    def __init__(self, value: float) -> None:
        self.value = value

    @property
    def value(self) -> float:
        """The constant lambda [units of J]."""
        return self._value

    @value.setter
    def value(self, value: float) -> None:
        self._value = as_bounded("damping", value, MAX_DAMPING)
        Parameters.generation += 1

    def pack(self) -> FloatArray:
        return np.array([0.0, 0.0, self._value])

    def __repr__(self) -> str:
        return f"ConstantDamping({self._value})"


class AdaptiveDamping(_Damping):
    """lambda^2 = floor^2 + lambda_max^2 (1 - (sigma / threshold)^2) inside the threshold, else floor^2.

    sigma is the smallest singular value of the weighted task Jacobian W J (of its min(k, n)
    non-trivial ones, k = weighted axes), so damping costs no accuracy away from singularities.
    The floor keeps the QP strictly convex when fewer axes are weighted than there are joints.
    threshold [units of J, m/rad for position rows], lambda_max, floor: >= 0. The defaults
    (0.02, 0.02, 1e-3) are the Lynx's, the smallest that keep its joint speeds smooth through
    its singularities; `AdaptiveDamping.for_reach(reach)` scales threshold and lambda_max with
    an arm's reach [m] (0.02 at the Lynx's LYNX_REACH = 0.4776 m).
    """

    _threshold: float
    _lambda_max: float
    _floor: float

    def __init__(self, threshold: float = 0.02, lambda_max: float = 0.02, floor: float = 1e-3) -> None:
        self.threshold = threshold
        self.lambda_max = lambda_max
        self.floor = floor

    @classmethod
    def for_reach(cls, reach: float) -> AdaptiveDamping:
        """Threshold and lambda_max 0.02 reach / LYNX_REACH [m/rad], floor 1e-3."""
        scale = float(f"{0.02 * reach_scale(reach):.12g}")  # the Lynx's 0.02 exactly
        return cls(threshold=scale, lambda_max=scale)

    def _set(self, attribute: str, name: str, value: float) -> None:
        setattr(self, attribute, as_bounded(name, value, MAX_DAMPING))
        Parameters.generation += 1

    threshold = property(
        lambda self: self._threshold,
        lambda self, v: self._set("_threshold", "threshold", v),
        doc="sigma below which damping rises [units of J].",
    )
    lambda_max = property(
        lambda self: self._lambda_max,
        lambda self, v: self._set("_lambda_max", "lambda_max", v),
        doc="Damping added at sigma = 0.",
    )
    floor = property(
        lambda self: self._floor,
        lambda self, v: self._set("_floor", "floor", v),
        doc="Damping everywhere (keeps the QP strictly convex).",
    )

    def pack(self) -> FloatArray:
        return np.array([self._threshold, self._lambda_max, self._floor])

    def __repr__(self) -> str:
        return f"AdaptiveDamping(threshold={self._threshold}, lambda_max={self._lambda_max}, floor={self._floor})"
