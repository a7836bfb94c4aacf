"""The task and limit interface: what one QP step shows them, what they give back, and the
one function that stacks it all.

A task adds 1/2 dq^T H dq + c^T dq to the objective; a limit adds box bounds lb <= dq <= ub
and/or rows G dq <= h, with any status flags it raises. The controller's own terms (the twist
or pose task, the damping, posture, rest and guide; the joint limits) are Tasks and Limits
like a user's: `QPController(tasks=[...], limits=[...])` appends a user's to them, and
`stack` turns the lot into one QP. A user's own task or limit is a small class with one
method, written anywhere.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._jit import R1, R2, njit
from ..exceptions import InvalidInputError

FloatArray = NDArray[np.float64]


LYNX_REACH = 0.477575
"""[m]: the Lynx's reach, the scale of the defaults that depend on an arm's size."""


def reach_scale(reach: float) -> float:
    """reach / LYNX_REACH to 12 digits: exactly 1 for the Lynx (its figures unchanged)."""
    return float(f"{reach / LYNX_REACH:.12g}")


class Checked:
    """A built-in term's guard: assigning a name that is not one of its parameters (a property)
    is an error, not a new attribute that the step would never read."""

    def __setattr__(self, name: str, value: object) -> None:
        if not name.startswith("_") and not isinstance(getattr(type(self), name, None), property):
            known = sorted(key for key in dir(type(self)) if isinstance(getattr(type(self), key, None), property))
            raise InvalidInputError(f"{type(self).__name__} has no parameter {name!r}; its parameters: {known}")
        object.__setattr__(self, name, value)


class Parameters:
    """The count of parameter changes of every built-in term: each setter adds one, and a
    controller whose packed parameters are older repacks before its next step (live parameters
    at the cost of one integer comparison a step)."""

    generation = 0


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
    weights: FloatArray | None = None
    """(6,) the twist task's weights this step (0 on unconstrained axes)."""
    target: FloatArray | None = None
    """(4, 4) track's target pose (None in solve)."""
    twist_ff: FloatArray | None = None
    """(6,) track's feed-forward twist [m/s, rad/s] (None: none)."""
    configuration: Any = None
    """The step's Configuration: any frame's pose and Jacobian (cfg.pose(frame), cfg.jacobian(frame))."""


class Task:
    """An objective term 1/2 dq^T H dq + c^T dq, dq the joint velocity [rad/s].

    Subclasses implement `compute_objective(state) -> (H, c)`: H (n, n) positive
    semi-definite, or a float h meaning h I (cheaper); c (n,). Both must be finite.
    """

    def compute_objective(self, state: StepState) -> tuple[FloatArray | float, FloatArray]:
        raise NotImplementedError


@dataclass(slots=True)
class Constraints:
    """What a limit gives for one step: box bounds lb <= dq <= ub (each (n,) [rad/s], +-inf
    where unbounded, or None), rows G dq <= h (G (m, n), h (m,), or None), and the status
    flags it raises (names joined into Solution.status, e.g. "outside_limits")."""

    lb: FloatArray | None = None
    ub: FloatArray | None = None
    G: FloatArray | None = None
    h: FloatArray | None = None
    flags: tuple[str, ...] = ()


class Limit:
    """A constraint on dq [rad/s]: box bounds and/or inequality rows, and status flags.

    Subclasses implement `compute_constraints(state) -> Constraints`, or one or both of the
    shorter forms: `compute_bounds(state) -> (lb, ub)`, each (n,) [rad/s] (+-inf where
    unbounded); `compute_inequalities(state) -> (G, h)`, G (m, n), h (m,): G dq <= h. The
    default of each is "nothing" (None).
    """

    def compute_bounds(self, state: StepState) -> tuple[FloatArray, FloatArray] | None:
        return None

    def compute_inequalities(self, state: StepState) -> tuple[FloatArray, FloatArray] | None:
        return None

    def compute_constraints(self, state: StepState) -> Constraints:
        """The step's Constraints (by default from compute_bounds and compute_inequalities)."""
        return _constraints_of(self, state)


def _constraints_of(limit: object, state: StepState) -> Constraints:
    """Constraints from a limit's compute_bounds / compute_inequalities (either may be absent)."""
    bounds = getattr(limit, "compute_bounds", None)
    rows = getattr(limit, "compute_inequalities", None)
    box = bounds(state) if bounds is not None else None
    row = rows(state) if rows is not None else None
    name = type(limit).__name__
    for method, got in (("compute_bounds", box), ("compute_inequalities", row)):
        if got is not None and not (isinstance(got, (tuple, list)) and len(got) == 2):
            what = f"a {type(got).__name__} of {len(got)}" if isinstance(got, (tuple, list)) else type(got).__name__
            raise InvalidInputError(f"limit {name}'s {method} gave {what}; it must return a pair of arrays, or None")
    for part, value in zip(("G", "h"), row or (), strict=False):
        kind = np.asarray(value).dtype.kind
        if kind not in "fiu":
            raise InvalidInputError(
                f"limit {name}'s compute_inequalities gave {part} of dtype {np.asarray(value).dtype}; "
                "G and h must be real numbers (float or int)"
            )
    lb, ub = (None, None) if box is None else box
    G, h = (None, None) if row is None else (np.atleast_2d(row[0]), np.atleast_1d(row[1]))
    return Constraints(lb, ub, G, h)


@dataclass(slots=True)
class StackedQP:
    """min 1/2 dq^T H dq + c^T dq, lb <= dq <= ub, G dq <= h (G, h None without rows): H (n, n)
    with every task's diagonal added, c (n,), lb, ub (n,) [rad/s]; flags: the limits' flags."""

    H: FloatArray
    c: FloatArray
    lb: FloatArray
    ub: FloatArray
    G: FloatArray | None
    h: FloatArray | None
    flags: tuple[str, ...]


def _trusted(term: object) -> bool:
    """The package's own terms (checked where they are made); a user's are checked each step."""
    return type(term).__module__.startswith("lynx_qp.")


def check_objective(task: object, H: object, c: object, n: int) -> tuple[FloatArray | float, FloatArray]:
    """A user task's (H, c) as floats of the right shapes, finite, a float H >= 0; or
    InvalidInputError naming the task."""
    name = type(task).__name__
    if isinstance(H, (int, float)) and not isinstance(H, bool):
        if not (math.isfinite(H) and H >= 0):
            raise InvalidInputError(f"task {name} gave H = {H!r}; a float H (H I) must be finite and >= 0")
        H_out: FloatArray | float = float(H)
    else:
        try:
            if np.asarray(H).dtype.kind in "USb":  # a string or a bool is no number
                raise ValueError
            H_array = np.asarray(H, dtype=np.float64)
        except (TypeError, ValueError):
            raise InvalidInputError(
                f"task {name} gave H = {H!r:.60}; H must be a float or a ({n}, {n}) matrix of numbers"
            ) from None
        if H_array.shape != (n, n) or not np.all(np.isfinite(H_array)):
            raise InvalidInputError(
                f"task {name} gave H of shape {H_array.shape}{'' if H_array.shape != (n, n) else ' with NaN or inf'}; "
                f"H must be a float or a finite ({n}, {n}) matrix"
            )
        scale = max(1.0, float(np.max(np.abs(H_array))))
        if np.max(np.abs(H_array - H_array.T)) > 1e-9 * scale:
            raise InvalidInputError(f"task {name} gave an H that is not symmetric; H must be symmetric (H = H^T)")
        lowest = float(np.linalg.eigvalsh(H_array)[0])
        if lowest < -1e-9 * scale:
            raise InvalidInputError(
                f"task {name} gave an H with eigenvalue {lowest:.3g}; H must be positive semi-definite"
            )
        H_out = H_array
    c_array = np.asarray(c, dtype=np.float64)
    if c_array.shape != (n,) or not np.all(np.isfinite(c_array)):
        raise InvalidInputError(
            f"task {name} gave c of shape {c_array.shape}{'' if c_array.shape != (n,) else ' with NaN or inf'}; "
            f"c must be a finite ({n},) vector"
        )
    return H_out, c_array


def rows_valid(G: FloatArray, h: FloatArray) -> bool:
    """Whether every entry of G is finite and none of h is NaN (h = inf: no row)."""
    for r in range(G.shape[0]):
        for j in range(G.shape[1]):
            if not math.isfinite(G[r, j]):
                return False
    for r in range(h.shape[0]):
        if math.isnan(h[r]):
            return False
    return True


rows_valid = njit(R2, R1)(rows_valid)
_NO_ROWS = np.zeros((0, 0))


def check_constraints(limit: object, constraints: Constraints, n: int) -> None:
    """A user limit's Constraints: bounds (n,) without NaN, G (m, n) finite with h (m,) not NaN,
    flags a tuple of strings; or InvalidInputError naming the limit."""
    name = type(limit).__name__
    for key in ("lb", "ub"):
        value = getattr(constraints, key)
        if value is not None and (
            np.shape(value) != (n,) or not rows_valid(_NO_ROWS, np.asarray(value, dtype=np.float64))
        ):
            raise InvalidInputError(
                f"limit {name} gave {key} = {np.asarray(value).tolist()!r}; it must be ({n},) [rad/s] without NaN "
                "(+-inf: unbounded)"
            )
    G, h = constraints.G, constraints.h
    if (G is None) != (h is None):
        raise InvalidInputError(f"limit {name} gave {'G' if h is None else 'h'} alone; rows G dq <= h need both")
    if G is not None and h is not None:
        m = np.shape(h)[0] if np.ndim(h) == 1 else -1
        if np.shape(G) != (m, n):
            raise InvalidInputError(
                f"limit {name} gave G of shape {np.shape(G)} and h of shape {np.shape(h)}; they must be (m, {n}) "
                "and (m,), G finite, h without NaN"
            )
        if not rows_valid(np.asarray(G, dtype=np.float64), np.asarray(h, dtype=np.float64)):
            bad = "G holds NaN or inf" if not np.all(np.isfinite(G)) else "h holds NaN"
            raise InvalidInputError(
                f"limit {name} gave rows whose {bad}; G must be finite, h without NaN (inf: no row)"
            )
    flags = constraints.flags
    if not isinstance(flags, tuple) or not all(isinstance(flag, str) and flag for flag in flags):
        raise InvalidInputError(f"limit {name} gave flags {flags!r}; flags must be a tuple of names (strings)")


@dataclass(slots=True)
class Collected:
    """What a list of tasks and limits gave at one state, summed: H (n, n) and c (n,) or None (no
    task), lb, ub (n,) or None (no bound), the rows' G (m_k, n) and h (m_k,) blocks, the flags."""

    H: FloatArray | None
    c: FloatArray | None
    lb: FloatArray | None
    ub: FloatArray | None
    G: list[FloatArray]
    h: list[FloatArray]
    flags: tuple[str, ...]


def collect(tasks: Sequence[Task], limits: Sequence[Limit], state: StepState) -> Collected:
    """Every task's (H, c) summed (a float H: that much on the diagonal, added last), every limit's
    box intersected and its rows kept, the flags in order; a user's term checked (a package
    term is trusted), a box that leaves no dq refused naming the limit."""
    n = state.q.shape[0]
    H: FloatArray | None = None
    c: FloatArray | None = None
    diagonal = 0.0
    for task in tasks:
        objective = task.compute_objective(state)
        if not _trusted(task):
            if not (isinstance(objective, (tuple, list)) and len(objective) == 2):
                got = objective
                what = f"a {type(got).__name__} of {len(got)}" if isinstance(got, (tuple, list)) else type(got).__name__
                raise InvalidInputError(
                    f"task {type(task).__name__}'s compute_objective gave {what}; it must return a pair (H, c)"
                )
            objective = check_objective(task, objective[0], objective[1], n)
        H_task, c_task = objective
        if H is None or c is None:
            H, c = np.zeros((n, n)), np.zeros(n)
        if isinstance(H_task, float):
            diagonal += H_task
        else:
            H += H_task
        c += c_task
    if H is not None and diagonal:
        H.flat[:: n + 1] += diagonal
    lb: FloatArray | None = None
    ub: FloatArray | None = None
    rows: list[FloatArray] = []
    rhs: list[FloatArray] = []
    flags: list[str] = []
    for limit in limits:
        constraints = limit.compute_constraints(state) if isinstance(limit, Limit) else _constraints_of(limit, state)
        checked = _trusted(limit)
        if not checked:
            if not isinstance(constraints, Constraints):
                raise InvalidInputError(
                    f"limit {type(limit).__name__} gave {type(constraints).__name__} from compute_constraints; it must "
                    "return lq.Constraints(lb=..., ub=..., G=..., h=..., flags=...)"
                )
            check_constraints(limit, constraints, n)
        if constraints.lb is not None:
            lb = np.asarray(constraints.lb, dtype=np.float64) if lb is None else np.maximum(lb, constraints.lb)
        if constraints.ub is not None:
            ub = np.asarray(constraints.ub, dtype=np.float64) if ub is None else np.minimum(ub, constraints.ub)
        if not checked and lb is not None and ub is not None and np.any(lb > ub):
            i = int(np.flatnonzero(lb > ub)[0])
            raise InvalidInputError(
                f"limit {type(limit).__name__} leaves no dq: with it, joint {i}'s bounds are "
                f"[{lb[i]:g}, {ub[i]:g}] [rad/s] (lower above upper)"
            )
        if constraints.G is not None and constraints.h is not None:
            rows.append(np.asarray(constraints.G, dtype=np.float64))
            rhs.append(np.asarray(constraints.h, dtype=np.float64))
        flags.extend(constraints.flags)
    return Collected(H, c, lb, ub, rows, rhs, tuple(flags))


def stack(tasks: Sequence[Task], limits: Sequence[Limit], state: StepState) -> StackedQP:
    """The QP of a list of tasks and limits at `state` (collect's sums, the missing parts filled:
    H, c zeros; lb, ub -+inf; G, h None without rows)."""
    n = state.q.shape[0]
    got = collect(tasks, limits, state)
    H = np.zeros((n, n)) if got.H is None else got.H
    c = np.zeros(n) if got.c is None else got.c
    lb = np.full(n, -np.inf) if got.lb is None else got.lb
    ub = np.full(n, np.inf) if got.ub is None else got.ub
    if not got.G:
        return StackedQP(H, c, lb, ub, None, None, got.flags)
    return StackedQP(H, c, lb, ub, np.vstack(got.G), np.concatenate(got.h), got.flags)


def check_terms(tasks: Sequence[Any], limits: Sequence[Any]) -> None:
    """tasks and limits as sequences of objects with the interface's methods, or InvalidInputError."""
    for name, terms in (("tasks", tasks), ("limits", limits)):
        if isinstance(terms, (Task, Limit)) or not isinstance(terms, (list, tuple)):
            raise InvalidInputError(f"{name} must be a list of objects; got {terms!r} (write {name}=[...])")
    for k, task in enumerate(tasks):
        method = getattr(type(task), "compute_objective", None)
        if not callable(method) or method is Task.compute_objective:
            raise InvalidInputError(f"tasks[{k}] must have a compute_objective(state) method; got {task!r}")
    for k, limit in enumerate(limits):
        own = [
            getattr(type(limit), method, None) is not getattr(Limit, method) and callable(getattr(limit, method, None))
            for method in ("compute_constraints", "compute_bounds", "compute_inequalities")
        ]
        if not any(own):
            raise InvalidInputError(
                f"limits[{k}] must have compute_constraints, compute_bounds or compute_inequalities; got {limit!r}"
            )
