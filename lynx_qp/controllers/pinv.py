"""The course's IK velocity as a controller: the pseudo-inverse of the weighted Jacobian rows."""

from __future__ import annotations

from typing import Literal

import numpy as np

from .base import ControllerOptions, FloatArray, RowController


class PinvController(RowController):
    """The course's IK velocity: dq = pinv(W_k J_k) W_k xi*_k; with weights of 0 and 1 it is
    exactly `ik_velocity` with the zero-weight axes NaN. No limits."""

    name = "pinv"

    def _solve(self, A: FloatArray, b: FloatArray) -> FloatArray:
        return np.asarray(np.linalg.pinv(A) @ b)


class PinvOptions(ControllerOptions):
    """pinv takes only the common keys."""

    type: Literal["pinv"] = "pinv"
