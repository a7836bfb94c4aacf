"""Damped least squares as a controller: a constant damping lambda, no limits."""

from __future__ import annotations

from typing import Annotated, Any, Literal

import numpy as np
from numpy.typing import ArrayLike
from pydantic import Field

from .._checks import as_bounded
from ..arm import SerialArm
from ..qp.damping import MAX_DAMPING
from .base import ControllerOptions, FloatArray, RowController

DEFAULT_DLS_DAMPING = 0.05
"""lambda of DLSController when none is given (in the units of J: m/rad, rad/rad)."""


class DLSController(RowController):
    """Damped least squares: dq = A^T (A A^T + lambda^2 I)^-1 b, lambda = `damping` (default
    DEFAULT_DLS_DAMPING = 0.05, in the units of J). No limits."""

    name = "dls"

    def __init__(
        self,
        robot: SerialArm,
        dt: float,
        weights: ArrayLike,
        closed_loop: bool,
        gain: float,
        damping: float = DEFAULT_DLS_DAMPING,
    ) -> None:
        super().__init__(robot, dt, weights, closed_loop, gain)
        self.damping = as_bounded("damping", damping, MAX_DAMPING)
        self._damping_matrix = self.damping**2 * np.eye(len(self._rows))

    def _solve(self, A: FloatArray, b: FloatArray) -> FloatArray:
        return np.asarray(A.T @ np.linalg.solve(A @ A.T + self._damping_matrix, b))


class DLSOptions(ControllerOptions):
    """dls: `damping`, the constant lambda (a number >= 0; left out: DLSController's default)."""

    type: Literal["dls"] = "dls"
    damping: Annotated[float, Field(ge=0, le=MAX_DAMPING)] | None = None

    def factory_options(self, robot: SerialArm, source: str) -> dict[str, Any]:
        return {} if self.damping is None else {"damping": self.damping}
