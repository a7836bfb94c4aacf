"""The compiled box-QP solver (lynx_qp.qp.boxqp): it ends, exactly, on every input.

100,000 random box QPs (n = 1..7, conditioning from the controller's to far worse, bounds
tight, loose, equal, at the unconstrained optimum) against quadprog, a well-kept
Goldfarb-Idnani solver, plus degenerate families built to tie every choice the method makes.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import quadprog

from lynx_qp.qp.boxqp import INFEASIBLE, NOT_POSITIVE_DEFINITE, OPTIMAL, box_qp


def _kkt_residual(H: np.ndarray, c: np.ndarray, lb: np.ndarray, ub: np.ndarray, x: np.ndarray) -> float:
    """Largest violation of the box QP's optimality conditions at x (x assumed in the box)."""
    g = H @ x + c
    worst = 0.0
    for i in range(len(x)):
        if lb[i] == ub[i]:
            continue
        if x[i] == lb[i]:
            worst = max(worst, -g[i])
        elif x[i] == ub[i]:
            worst = max(worst, g[i])
        else:
            worst = max(worst, abs(g[i]))
    return worst


def _random_problem(rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    n = int(rng.integers(1, 8))
    A = rng.normal(size=(n, n)) * 10 ** rng.uniform(-2, 1)
    H = A @ A.T + 10 ** rng.uniform(-6, 0) * np.eye(n)
    c = rng.normal(size=n) * 10 ** rng.uniform(-2, 2)
    lb = rng.normal(size=n)
    ub = lb + np.abs(rng.normal(size=n)) * rng.choice([0.0, 0.1, 1.0, 5.0], size=n)
    kind = rng.integers(0, 4)
    if kind == 1:  # some bounds exactly at the unconstrained optimum
        optimum = np.linalg.solve(H, -c)
        pick = rng.random(n) < 0.5
        lb = np.where(pick, optimum, lb)
        ub = np.maximum(ub, lb)
    elif kind == 2:  # some variables unbounded on one side
        lb = np.where(rng.random(n) < 0.3, -np.inf, lb)
        ub = np.where(rng.random(n) < 0.3, np.inf, ub)
    x0 = np.clip(rng.normal(size=n), np.where(np.isfinite(lb), lb, -10), np.where(np.isfinite(ub), ub, 10))
    return H, c, lb, ub, x0


def test_100000_random_box_qps_end_optimal_and_match_quadprog() -> None:
    rng = np.random.default_rng(20261216)
    compared = worst_gap = worst_kkt = 0.0
    quadprog_off = 0
    for _ in range(100_000):
        H, c, lb, ub, x0 = _random_problem(rng)
        x = x0.copy()
        assert box_qp(H, c, lb, ub, x) == OPTIMAL
        assert np.all(x >= lb) and np.all(x <= ub)  # exactly in the box
        scale = max(1.0, np.abs(c).max(), np.abs(np.diag(H)).max())
        worst_kkt = max(worst_kkt, _kkt_residual(H, c, lb, ub, x) / scale)
        n = len(c)
        finite_lb, finite_ub = np.isfinite(lb), np.isfinite(ub)
        C = np.hstack([np.eye(n)[:, finite_lb], -np.eye(n)[:, finite_ub]])
        b = np.concatenate([lb[finite_lb], -ub[finite_ub]])
        try:
            reference = quadprog.solve_qp(H, -c, C, b)[0] if len(b) else np.linalg.solve(H, -c)
        except ValueError:
            continue  # quadprog refuses some ill-conditioned ones ("constraints are inconsistent")
        projected = np.clip(reference, lb, ub)  # a feasible point: ours is never worse
        objective = 0.5 * x @ H @ x + c @ x
        magnitude = 1.0 + abs(0.5 * x @ H @ x) + abs(c @ x)  # the rounding of the objective scales with it
        assert objective <= 0.5 * projected @ H @ projected + c @ projected + 1e-10 * magnitude
        outside = max(float(np.max(lb - reference, initial=0.0)), float(np.max(reference - ub, initial=0.0)))
        if outside > 1e-12:  # quadprog's own answer leaves the box: the objectives are compared, above
            continue
        compared += 1
        if np.linalg.cond(H) < 1e5:  # the controller's: J^T J (<= ~0.1) over the damping floor^2 (1e-6)
            gap = float(np.max(np.abs(x - reference) / (1.0 + np.abs(reference))))
            if gap > 1e-9:  # then quadprog is the one off: its KKT residual is the larger
                assert _kkt_residual(H, c, lb, ub, x) <= _kkt_residual(H, c, lb, ub, projected)
                quadprog_off += 1
            worst_gap = max(worst_gap, gap)
    assert worst_kkt < 1e-10  # gradient entries at free variables, relative to max(1, |c|, |H_ii|)
    assert compared > 85_000  # seen: 87,654 compared (the rest: quadprog's answer outside the box)
    assert quadprog_off < 10 and worst_gap < 1e-8  # seen: 1 off, by 1.06e-9, at bounds of 1e7


def _enumerated(H: np.ndarray, c: np.ndarray, lb: np.ndarray, ub: np.ndarray) -> np.ndarray:
    """The optimum by trying every active set (n small) and keeping the best feasible KKT point."""
    best, best_value = None, np.inf
    for states in itertools.product((-1, 0, 1), repeat=len(c)):
        s = np.array(states)
        y = np.where(s < 0, lb, np.where(s > 0, ub, 0.0))
        free = np.flatnonzero(s == 0)
        if free.size:
            fixed = np.flatnonzero(s != 0)
            y[free] = np.linalg.solve(H[np.ix_(free, free)], -c[free] - H[np.ix_(free, fixed)] @ y[fixed])
        if np.all(y >= lb - 1e-12) and np.all(y <= ub + 1e-12):
            value = 0.5 * y @ H @ y + c @ y
            if value < best_value:
                best, best_value = y, value
    assert best is not None
    return best


def test_degenerate_integer_problems_with_ties_everywhere() -> None:
    """Integer H, c and bounds: optima on bounds, zero multipliers, ties in every ratio test."""
    rng = np.random.default_rng(7)
    for _ in range(3000):
        n = int(rng.integers(1, 5))
        A = rng.integers(-2, 3, size=(n, n)).astype(float)
        H = A @ A.T + np.eye(n)
        c = rng.integers(-3, 4, size=n).astype(float)
        lb = rng.integers(-2, 1, size=n).astype(float)
        ub = lb + rng.integers(0, 3, size=n)
        x = rng.integers(-2, 3, size=n).astype(float)
        assert box_qp(H, c, lb, ub, x) == OPTIMAL
        expected = _enumerated(H, c, lb, ub)
        np.testing.assert_allclose(x, expected, rtol=0, atol=1e-12)


def test_a_quick_sample_ends_at_the_enumerated_optimum() -> None:
    """The two families above in small (under half a second as plain Python, so a mutation run
    tries it on every mutant first): 120 random problems of n = 1..4 and 120 tie-heavy integer
    ones, each against the optimum found by trying every active set."""
    rng = np.random.default_rng(11)
    for k in range(240):
        if k % 2:
            n = int(rng.integers(1, 5))
            A = rng.integers(-2, 3, size=(n, n)).astype(float)
            H, c = A @ A.T + np.eye(n), rng.integers(-3, 4, size=n).astype(float)
            lb = rng.integers(-2, 1, size=n).astype(float)
            ub, x = lb + rng.integers(0, 3, size=n), rng.integers(-2, 3, size=n).astype(float)
        else:
            H, c, lb, ub, x = _random_problem(rng)
            if len(c) > 4 or not (np.isfinite(lb).all() and np.isfinite(ub).all()):
                continue
        assert box_qp(H, c, lb, ub, x) == OPTIMAL
        assert np.all(x >= lb) and np.all(x <= ub)
        expected = _enumerated(H, c, lb, ub)
        np.testing.assert_allclose(x, expected, rtol=0, atol=1e-9 * (1.0 + np.abs(expected).max()))


def test_status_codes_for_what_it_cannot_solve() -> None:
    x = np.array([0.3, 0.1])
    assert box_qp(np.eye(2), np.zeros(2), np.array([0.0, 1.0]), np.array([1.0, 0.5]), x) == INFEASIBLE
    assert x.tolist() == [0.3, 0.1]  # untouched
    assert box_qp(np.eye(2), np.zeros(2), np.array([0.0, np.nan]), np.array([1.0, 1.0]), x) == INFEASIBLE
    indefinite = np.array([[1.0, 0.0], [0.0, -1.0]])
    assert box_qp(indefinite, np.zeros(2), -np.ones(2), np.ones(2), np.zeros(2)) == NOT_POSITIVE_DEFINITE


@pytest.mark.parametrize("x0", [[0.0, 0.0], [5.0, -5.0], [1.0, 1.0]])
def test_the_answer_does_not_depend_on_the_start(x0: list[float]) -> None:
    H = np.array([[2.0, 0.5], [0.5, 1.0]])
    c = np.array([-4.0, 1.0])
    lb, ub = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
    x = np.array(x0)
    assert box_qp(H, c, lb, ub, x) == OPTIMAL
    np.testing.assert_allclose(x, _enumerated(H, c, lb, ub), rtol=0, atol=1e-15)


def test_a_singular_positive_semidefinite_h_is_refused_not_solved_by_rounding() -> None:
    import lynx_qp as lq

    robot = lq.lynx()  # the position rows of a Lynx Jacobian, undamped: rank 3 of 5
    J = robot.jacobian(np.array([0.3834927245000721, -0.4985545442139372, -1.6565926662233186,
                                 -1.8405005120972953, 0.8464458372009536]))[:3]  # fmt: skip
    H = J.T @ J  # its last pivots are rounding noise, some of them positive
    x = np.zeros(5)
    status = box_qp(H, -J.T @ np.array([0.1, 0.0, 0.05]), -2.0 * np.ones(5), 2.0 * np.ones(5), x)
    assert status == NOT_POSITIVE_DEFINITE
