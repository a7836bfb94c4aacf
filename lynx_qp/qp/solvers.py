"""QP backends for min 1/2 x^T H x + c^T x s.t. lb <= x <= ub: they see only matrices.

"daqp" and "osqp" keep a workspace across steps; any other name qpsolvers knows goes through
qpsolvers.solve_qp (set up on every call). "qpsolvers:NAME" forces the qpsolvers path.
"""

from __future__ import annotations

import importlib.util
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from ..exceptions import SolverNotFoundError

FloatArray = NDArray[np.float64]
DEFAULT_SOLVER = "daqp"


class Backend(Protocol):
    name: str

    def solve(self, H: FloatArray, c: FloatArray, lb: FloatArray, ub: FloatArray) -> FloatArray | None:
        """The minimiser (n,), or None when the solver reports failure."""
        ...


class DaqpBackend:
    """DAQP (dual active set, exact) with a persistent workspace: bounds only, no A rows."""

    name = "daqp"

    def __init__(self, n: int) -> None:
        import daqp

        self._model = daqp.Model()
        self._no_rows = np.zeros((0, n))
        self._ready = False

    def solve(self, H: FloatArray, c: FloatArray, lb: FloatArray, ub: FloatArray) -> FloatArray | None:
        if self._ready:
            flag = self._model.update(H=H, f=c, bupper=ub, blower=lb)
        else:
            flag, _ = self._model.setup(H, c, self._no_rows, ub, lb)
            self._ready = flag >= 0
        if flag < 0:
            self._ready = False
            return None
        x, _, exitflag, _ = self._model.solve()
        return x if exitflag > 0 else None


class OsqpBackend:
    """OSQP with a persistent, warm-started workspace and tolerances tight enough (1e-10) to
    agree with the exact solvers to about 1e-8 rad/s."""

    name = "osqp"

    def __init__(self, n: int, eps: float = 1e-10) -> None:
        import osqp
        import scipy.sparse as sp

        self._osqp = osqp
        self._sp = sp
        self._n = n
        self._upper = np.triu_indices(n)
        self._eps = eps
        self._solver: Any = None
        # CSC order of a dense upper triangle: column by column, rows 0..j.
        rows, cols = np.triu_indices(n)
        order = np.lexsort((rows, cols))
        self._csc_rows, self._csc_cols = rows[order], cols[order]

    def _setup(self, H: FloatArray, c: FloatArray, lb: FloatArray, ub: FloatArray) -> None:
        sp = self._sp
        P = sp.csc_matrix((H[self._csc_rows, self._csc_cols], (self._csc_rows, self._csc_cols)), shape=H.shape)
        solver = self._osqp.OSQP()
        solver.setup(
            P, c, sp.identity(self._n, format="csc"), lb, ub,
            eps_abs=self._eps, eps_rel=self._eps, max_iter=20000, polishing=False, verbose=False, warm_starting=True,
        )  # fmt: skip
        self._solver = solver

    def solve(self, H: FloatArray, c: FloatArray, lb: FloatArray, ub: FloatArray) -> FloatArray | None:
        if self._solver is None:
            self._setup(H, c, lb, ub)
        else:
            self._solver.update(Px=H[self._csc_rows, self._csc_cols], q=c, l=lb, u=ub)
        result = self._solver.solve()
        if result.info.status_val not in (1, 2):  # solved, solved inaccurate
            return None
        x: FloatArray = np.array(result.x)  # a copy: the caller keeps and clips it
        return x if np.all(np.isfinite(x)) else None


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
        self.name = f"qpsolvers:{solver}"

    def solve(self, H: FloatArray, c: FloatArray, lb: FloatArray, ub: FloatArray) -> FloatArray | None:
        try:
            x = self._solve_qp(H, c, lb=lb, ub=ub, solver=self._solver, **self._settings)
        except Exception:  # a backend's own failure is a failed solve, not a crash of the loop
            return None
        return x if x is not None and np.all(np.isfinite(x)) else None


def _qpsolvers_names() -> list[str]:
    try:
        import qpsolvers
    except ImportError:
        return []
    return sorted(qpsolvers.available_solvers)


def available_solvers() -> list[str]:
    """Names `QPController(solver=...)` accepts on this machine, the persistent ones first."""
    direct = [name for name in ("daqp", "osqp") if importlib.util.find_spec(name) is not None]
    others = _qpsolvers_names()
    through_qpsolvers = [f"qpsolvers:{name}" for name in direct if name in others]
    return direct + [name for name in others if name not in direct] + through_qpsolvers


def make_backend(name: str, n: int) -> Backend:
    """The backend called `name` for n variables, or SolverNotFoundError listing those available."""
    available = available_solvers()
    if not isinstance(name, str) or name not in available:
        raise SolverNotFoundError(f"solver {name!r} is unknown or not installed; available: {', '.join(available)}")
    if name == "daqp":
        return DaqpBackend(n)
    if name == "osqp":
        return OsqpBackend(n)
    backend = QpsolversBackend(name.removeprefix("qpsolvers:"))
    backend.name = name
    return backend
