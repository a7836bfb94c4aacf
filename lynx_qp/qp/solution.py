"""What one step returns: the joint velocity, a Status flag, and what the step saw."""

from __future__ import annotations

import enum
import math

import numpy as np
from numpy.typing import NDArray

from ..linalg import kth_singular_value

FloatArray = NDArray[np.float64]
LAZY = -1.0
_BOUND_TOL = 1e-9


class Status(enum.Flag):
    """What a step repaired or met; str() is the word written in records: "optimal" when
    nothing, else the names joined by "+" ("outside_limits+solver_fallback")."""

    OPTIMAL = 0
    OUTSIDE_LIMITS = 1
    """q started outside its position limits; the bounds only move it back."""
    ACCELERATION_RELAXED = 2
    """The acceleration bound was relaxed (only after a start outside the limits)."""
    SOLVER_FALLBACK = 4
    """The QP was not finite or the solver failed: the smallest dq within the bounds that breaks
    the rows least was used."""
    SOLVER_INACCURATE = 8
    """An iterative solver's answer could not be refined to the exact optimum."""
    INFEASIBLE = 16
    """The rows G dq <= h could not all hold within the bounds: the dq breaking them least."""
    SCALED = 32
    """scaling="direction": the limits allow only a fraction alpha < 1 of the command (Solution.scale),
    met exactly along its direction."""
    STUCK = 64
    """scaling="direction": alpha < 0.01 (a singular direction, limits that allow no motion along
    it, or a command over 100 times what they allow), or no dq keeps the direction within the
    limits (scale NaN: the default mode's answer)."""

    def __str__(self) -> str:
        word = _WORDS.get(self._value_)
        if word is None:  # made once per combination of flags, then looked up (records write it every step)
            members = [m.name.lower() for m in Status if m and m._value_ & self._value_ == m._value_]  # type: ignore[union-attr]
            word = _WORDS[self._value_] = "+".join(members) if members else "optimal"
        return word

    def __eq__(self, other: object) -> bool:
        if isinstance(other, str):
            return str(self) == other
        return super().__eq__(other)

    def __hash__(self) -> int:
        return hash(str(self))  # equal to its word, so sets and dicts of either agree

    def __contains__(self, other: object) -> bool:
        if isinstance(other, str):
            return other in str(self).split("+")
        return isinstance(other, Status) and super().__contains__(other)


_WORDS: dict[int, str] = {}
STEP_SCALED, STEP_STUCK = 1024, 2048
"""The compiled step's flags for Status.SCALED and Status.STUCK (qp/step.py's SCALED, STUCK)."""


def status_of(flags: int, notes: tuple[str, ...] = ()) -> Status:
    """The Status of a compiled step's flags (limits.OUTSIDE 1, RELAXED 2; step's FALLBACK 16,
    INFEASIBLE 32, SCALED 1024, STUCK 2048) and of the notes a caller adds ("solver_inaccurate")."""
    status = Status.OPTIMAL
    if flags & 1:
        status |= Status.OUTSIDE_LIMITS
    if flags & 2:
        status |= Status.ACCELERATION_RELAXED
    if flags & 16:
        status |= Status.SOLVER_FALLBACK
    if flags & 32:
        status |= Status.INFEASIBLE
    if flags & STEP_STUCK:
        status |= Status.STUCK
    elif flags & STEP_SCALED:
        status |= Status.SCALED
    if "solver_inaccurate" in notes:
        status |= Status.SOLVER_INACCURATE
    return status


class Solution:
    """One step.

    dq: (n,) joint velocity [rad/s], always finite, within [lb, ub]. status: a Status.
    notes: the flags a user's limits raised (names). solve_time_s: the whole step [s].
    sigma_min: the smallest of the min(k, n) singular values of the tasks' weighted Jacobian
    W J (k weighted axes; NaN when none); computed when first read where the step did not
    need it. damping: the lambda used. lb, ub: (n,) bounds [rad/s]. active_lower,
    active_upper: (n,) bools, bounds met to 1e-9. solver: who produced dq: "compiled" (the
    compiled exact solver), another backend's name, "unconstrained" (the unconstrained
    minimiser met every bound and row: no solver call) or "fallback". scale: with
    scaling="direction", the fraction alpha of the command met exactly along it (NaN otherwise).
    """

    __slots__ = ("_out", "_sigma_min", "_weighted", "damping", "dq", "notes", "solve_time_s", "solver", "status")

    def __init__(
        self,
        dq: FloatArray,
        status: Status,
        solve_time_s: float,
        sigma_min: float,
        damping: float,
        solver: str,
        out: FloatArray,
        weighted: int = 0,
        notes: tuple[str, ...] = (),
    ) -> None:
        """out: the compiled step's (4 + 2n, n) rows: dq, lb, ub, c, the tasks' H (for a LAZY
        sigma_min, with `weighted`: min(k, n)), the whole H; with scaling="direction" one more
        row, alpha its first entry (`scale`)."""
        self.dq = dq
        self.status = status
        self.solve_time_s = solve_time_s
        self._sigma_min = sigma_min
        self.damping = damping
        self.solver = solver
        self._out = out
        self._weighted = weighted
        self.notes = notes

    @property
    def sigma_min(self) -> float:
        """The smallest weighted singular value of the step's tasks (see the class)."""
        if self._sigma_min == LAZY:
            n = self._out.shape[1]
            self._sigma_min = float(kth_singular_value(self._out[4 : 4 + n], self._weighted))
        return self._sigma_min

    @property
    def scale(self) -> float:
        """scaling="direction": alpha in [0, 1], the fraction of the command met exactly along its
        direction (NaN when no dq keeps the direction: status "stuck"); NaN in the default mode."""
        n = self._out.shape[1]
        return float(self._out[4 + 2 * n, 0]) if self._out.shape[0] > 4 + 2 * n else math.nan

    @property
    def lb(self) -> FloatArray:
        """(n,) lower bounds of dq [rad/s]."""
        return self._out[1]

    @property
    def ub(self) -> FloatArray:
        """(n,) upper bounds of dq [rad/s]."""
        return self._out[2]

    @property
    def label(self) -> str:
        """The status word with the user's notes: what records write."""
        text = str(self.status)
        if not self.notes:
            return text
        return "+".join(self.notes) if text == "optimal" else "+".join([text, *self.notes])

    @property
    def active_lower(self) -> NDArray[np.bool_]:
        """(n,) True where dq is at its lower bound (to 1e-9 rad/s)."""
        return self.dq <= self.lb + _BOUND_TOL

    @property
    def active_upper(self) -> NDArray[np.bool_]:
        """(n,) True where dq is at its upper bound (to 1e-9 rad/s)."""
        return self.dq >= self.ub - _BOUND_TOL

    def __repr__(self) -> str:
        return (
            f"Solution(dq={self.dq!r}, status={str(self.status)!r}, solve_time_s={self.solve_time_s!r}, "
            f"sigma_min={self.sigma_min!r}, damping={self.damping!r}, lb={self.lb!r}, ub={self.ub!r}, "
            f"solver={self.solver!r}" + ("" if math.isnan(self.scale) else f", scale={self.scale!r}") + ")"
        )
