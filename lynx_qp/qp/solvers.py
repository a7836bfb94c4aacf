"""QP backends for min 1/2 x^T H x + c^T x s.t. lb <= x <= ub, G x <= h: they see only matrices.

"daqp" and "osqp" keep a workspace across steps; any other name qpsolvers knows goes through
qpsolvers.solve_qp (set up on every call). "qpsolvers:NAME" forces the qpsolvers path.
Backends whose answer is exact (active-set solvers) say so in `exact`; the controller refines
the others' answers on box-only QPs to the exact optimum, or reports that it could not.
"""

from __future__ import annotations

import importlib.util
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from ..exceptions import SolverNotFoundError

FloatArray = NDArray[np.float64]
COMPILED = "compiled"
"""The compiled exact solver of the step (box_qp, dual_qp): the default."""
DEFAULT_SOLVER = COMPILED


# DAQP's exit flags (daqp's documentation): 1 optimal, 2 soft optimal; negative: failure.
DAQP_OPTIMAL = 1
DAQP_SOFT_OPTIMAL = 2
EXACT_SOLVERS = ("daqp", "qpsolvers:daqp", "quadprog", "qpsolvers:quadprog")


class Backend(Protocol):
    name: str
    exact: bool

    def solve(
        self, H: FloatArray, c: FloatArray, lb: FloatArray, ub: FloatArray, G: FloatArray | None, h: FloatArray | None
    ) -> FloatArray | None:
        """The minimiser (n,), finite, or None when the solver fails or answers non-finite."""
        ...


def _finite_or_none(x: FloatArray | None) -> FloatArray | None:
    return x if x is not None and bool(np.all(np.isfinite(x))) else None


class DaqpBackend:
    """DAQP (dual active set, exact) with a persistent workspace; rows G are set up anew when
    their count changes."""

    name = "daqp"
    exact = True

    def __init__(self, n: int) -> None:
        import daqp

        self._daqp = daqp
        self._n = n
        self._model = daqp.Model()
        self._rows = -1  # rows of G in the current workspace; -1: none set up

    def solve(
        self, H: FloatArray, c: FloatArray, lb: FloatArray, ub: FloatArray, G: FloatArray | None, h: FloatArray | None
    ) -> FloatArray | None:
        rows = 0 if G is None else G.shape[0]
        if rows:
            assert G is not None and h is not None
            A, upper, lower = G, np.concatenate([ub, h]), np.concatenate([lb, np.full(rows, -1e30)])
        else:
            A, upper, lower = np.zeros((0, self._n)), ub, lb
        if self._rows == rows:
            flag = (
                self._model.update(H=H, f=c, A=A, bupper=upper, blower=lower)
                if rows
                else self._model.update(H=H, f=c, bupper=upper, blower=lower)
            )
        else:
            self._model = self._daqp.Model()
            flag, _ = self._model.setup(H, c, A, upper, lower)
            self._rows = rows  # reset below if the setup failed
        if flag < 0:
            self._rows = -1
            return None
        x, _, exitflag, _ = self._model.solve()
        return _finite_or_none(x) if exitflag in (DAQP_OPTIMAL, DAQP_SOFT_OPTIMAL) else None


class OsqpBackend:
    """OSQP with a persistent, warm-started workspace (tolerances 1e-10; polishing off: box_qp makes
    the answer exact, and OSQP's polisher prints to stdout whatever verbose says); its
    answer is refined by the controller (box-only QPs) or taken as OSQP gives it (with rows)."""

    name = "osqp"
    exact = False

    def __init__(self, n: int, eps: float = 1e-10) -> None:
        import osqp
        import scipy.sparse as sp

        self._osqp = osqp
        self._sp = sp
        self._n = n
        self._eps = eps
        self._solver: Any = None
        self._rows = -1
        self._accepted = (osqp.SolverStatus.OSQP_SOLVED, osqp.SolverStatus.OSQP_SOLVED_INACCURATE)
        # CSC order of a dense upper triangle: column by column, rows 0..j.
        rows, cols = np.triu_indices(n)
        order = np.lexsort((rows, cols))
        self._csc_rows, self._csc_cols = rows[order], cols[order]

    def _setup(self, H: FloatArray, c: FloatArray, A: Any, lower: FloatArray, upper: FloatArray) -> None:
        sp = self._sp
        P = sp.csc_matrix((H[self._csc_rows, self._csc_cols], (self._csc_rows, self._csc_cols)), shape=H.shape)
        solver = self._osqp.OSQP()
        solver.setup(
            P, c, A, lower, upper,
            eps_abs=self._eps, eps_rel=self._eps, max_iter=20000, polishing=False, verbose=False, warm_starting=True,
        )  # fmt: skip
        self._solver = solver

    def solve(
        self, H: FloatArray, c: FloatArray, lb: FloatArray, ub: FloatArray, G: FloatArray | None, h: FloatArray | None
    ) -> FloatArray | None:
        rows = 0 if G is None else G.shape[0]
        lower, upper = (lb, ub) if not rows else (np.concatenate([lb, np.full(rows, -np.inf)]), np.concatenate([ub, h]))
        if self._rows != rows:
            A = self._sp.identity(self._n, format="csc")
            if rows:
                A = self._sp.vstack([A, self._sp.csc_matrix(G)], format="csc")
            self._setup(H, c, A, lower, upper)
            self._rows = rows
        else:
            update: dict[str, Any] = {"Px": H[self._csc_rows, self._csc_cols], "q": c, "l": lower, "u": upper}
            if rows:
                assert G is not None
                update["Ax"] = self._sp.vstack([self._sp.identity(self._n), self._sp.csc_matrix(G)], format="csc").data
            self._solver.update(**update)
        result = self._solver.solve(raise_error=False)  # the status is read below (and no PendingDeprecationWarning)
        if result.info.status_val not in self._accepted:
            return None
        return _finite_or_none(np.array(result.x))  # a copy: the caller keeps and clips it


# Tolerances that make the iterative solvers agree with the exact ones to ~1e-8 rad/s.
TIGHT_SETTINGS: dict[str, dict[str, float]] = {
    "osqp": {"eps_abs": 1e-10, "eps_rel": 1e-10, "max_iter": 20000},
    "proxqp": {"eps_abs": 1e-10, "eps_rel": 0.0},
    "clarabel": {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10},
    "piqp": {"eps_abs": 1e-10, "eps_rel": 1e-10},
    "scs": {"eps_abs": 1e-9, "eps_rel": 1e-9},
}


class QpsolversBackend:
    """Any solver of qpsolvers, through qpsolvers.solve_qp (no persistent workspace), with
    the tight tolerances of TIGHT_SETTINGS where the solver is iterative."""

    def __init__(self, solver: str) -> None:
        import qpsolvers

        self._solve_qp: Any = qpsolvers.solve_qp
        self._solver = solver
        self._settings = TIGHT_SETTINGS.get(solver, {})
        # a sparse-only solver is given sparse matrices (else qpsolvers converts them, and warns)
        self._sparse = solver in qpsolvers.sparse_solvers and solver not in qpsolvers.dense_solvers
        self.name = f"qpsolvers:{solver}"
        self.exact = solver in EXACT_SOLVERS

    def solve(
        self, H: FloatArray, c: FloatArray, lb: FloatArray, ub: FloatArray, G: FloatArray | None, h: FloatArray | None
    ) -> FloatArray | None:
        if self._sparse:
            from scipy import sparse

            H = sparse.csc_matrix(H)
            G = None if G is None else sparse.csc_matrix(G)
        try:
            x = self._solve_qp(H, c, G=G, h=h, lb=lb, ub=ub, solver=self._solver, **self._settings)
        except Exception:  # a backend's own failure is a failed solve, not a crash of the loop
            return None
        return _finite_or_none(x)


def qpsolvers_names() -> list[str]:
    """qpsolvers' names of the solvers installed here (empty without qpsolvers)."""
    try:
        import qpsolvers
    except ImportError:
        return []
    return sorted(qpsolvers.available_solvers)


def available_solvers() -> list[str]:
    """Names `QPController(solver=...)` accepts on this machine, the persistent ones first."""
    direct = [name for name in ("daqp", "osqp") if importlib.util.find_spec(name) is not None]
    others = qpsolvers_names()
    through_qpsolvers = [f"qpsolvers:{name}" for name in direct if name in others]
    return [COMPILED, *direct] + [name for name in others if name not in direct] + through_qpsolvers


def make_backend(name: str, n: int) -> Backend | None:
    """The backend called `name` for n variables (None for the compiled solver), or
    SolverNotFoundError listing those available."""
    if name == COMPILED:
        return None
    available = available_solvers()
    if not isinstance(name, str) or name not in available:
        raise SolverNotFoundError(f"solver {name!r} is unknown or not installed; available: {', '.join(available)}")
    if name == "daqp":
        return DaqpBackend(n)
    if name == "osqp":
        return OsqpBackend(n)
    backend = QpsolversBackend(name.removeprefix("qpsolvers:"))
    backend.name = name
    backend.exact = name in EXACT_SOLVERS
    return backend
