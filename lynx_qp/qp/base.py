"""The task and limit interface: what one QP step shows them, and what they give back.

A task adds 1/2 dq^T H dq + c^T dq to the objective; a limit adds box bounds lb <= dq <= ub
and/or rows G dq <= h. `QPController(tasks=[...], limits=[...])` stacks every contribution
and solves; a user's own task or limit is a small class with one method, written anywhere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(slots=True)
class StepState:
    """One step's state, shared read-only by every task and limit.

    q: (n,) configuration [rad]; T: (4, 4) end-effector pose in the base frame [m];
    J: (6, n) end-effector Jacobian, rows vx vy vz [m/s] then wx wy wz [rad/s] per rad/s,
    base frame; dt: control period [s]; dq_prev: (n,) the previous step's dq [rad/s] (zeros
    after a reset: the arm is taken to start at rest); sigma_min: the smallest weighted
    singular value of the twist task (NaN when no axis is weighted); damping: the lambda the
    controller's damping gives at sigma_min; singular_proximity: 1 - sigma_min / threshold
    of the adaptive damping, clipped to [0, 1]: 0 away from a singularity (sigma_min above the
    threshold, or constant damping), 1 at one; xi: (6,) the twist task's command [m/s, rad/s]
    (unconstrained axes 0).
    """

    q: FloatArray
    T: FloatArray
    J: FloatArray
    dt: float
    dq_prev: FloatArray
    sigma_min: float = math.nan
    damping: float = 0.0
    singular_proximity: float = 0.0
    xi: FloatArray | None = None


class Task:
    """An objective term 1/2 dq^T H dq + c^T dq, dq the joint velocity [rad/s].

    Subclasses implement `compute_objective(state) -> (H, c)`: H (n, n) positive
    semi-definite, or a float h meaning h I (cheaper); c (n,). Both must be finite.
    """

    def compute_objective(self, state: StepState) -> tuple[FloatArray | float, FloatArray]:
        raise NotImplementedError


class Limit:
    """A constraint on dq [rad/s]: box bounds and/or inequality rows.

    Subclasses implement one or both: `compute_bounds(state) -> (lb, ub)`, each (n,) [rad/s]
    (+-inf where unbounded); `compute_inequalities(state) -> (G, h)`, G (m, n), h (m,):
    G dq <= h. The default of each is "nothing" (None).
    """

    def compute_bounds(self, state: StepState) -> tuple[FloatArray, FloatArray] | None:
        return None

    def compute_inequalities(self, state: StepState) -> tuple[FloatArray, FloatArray] | None:
        return None
