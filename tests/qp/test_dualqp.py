"""qp/dualqp.py: the compiled dual active-set QP against DAQP on random box-and-row problems."""

from __future__ import annotations

import daqp
import numpy as np

from lynx_qp.qp.dualqp import INFEASIBLE, OPTIMAL, dual_qp


def _daqp(
    H: np.ndarray, c: np.ndarray, lb: np.ndarray, ub: np.ndarray, G: np.ndarray, h: np.ndarray
) -> tuple[np.ndarray, int]:
    m = h.shape[0]
    x, _, flag, _ = daqp.solve(
        H,
        c,
        G,
        np.concatenate([ub, h]),
        np.concatenate([lb, np.full(m, -1e30)]),
        np.zeros(H.shape[0] + m, dtype=np.int32),
    )
    return np.asarray(x), flag


def test_random_problems_match_daqp_and_infeasible_ones_are_named() -> None:
    rng = np.random.default_rng(0)
    feasible = infeasible = 0
    for trial in range(600):
        n, m = int(rng.integers(2, 8)), int(rng.integers(0, 8))
        A = rng.normal(size=(n + 2, n))
        H = A.T @ A + 1e-3 * np.eye(n)
        c = 3.0 * rng.normal(size=n)
        lb, ub = -rng.uniform(0.1, 2.0, size=n), rng.uniform(0.1, 2.0, size=n)
        if trial % 5 == 0:
            lb[0] = ub[0] = 0.3  # a fixed variable
        G, h = rng.normal(size=(m, n)), rng.normal(size=m)
        x = np.zeros(n)
        status = dual_qp(H, c, lb, ub, G, h, x)
        expected, flag = _daqp(H, c, lb, ub, G, h)
        if flag == 1:
            feasible += 1
            assert status == OPTIMAL
            np.testing.assert_allclose(x, expected, atol=1e-8)
            assert np.all(G @ x <= h + 1e-9) and np.all(x >= lb - 1e-12) and np.all(x <= ub + 1e-12)
        else:
            infeasible += 1
            assert status == INFEASIBLE
    assert feasible > 300 and infeasible > 50  # both kinds were met


def test_unconstrained_minimiser_when_nothing_binds() -> None:
    H = np.diag([2.0, 4.0])
    c = np.array([-2.0, -4.0])
    x = np.zeros(2)
    assert dual_qp(H, c, np.full(2, -10.0), np.full(2, 10.0), np.zeros((0, 2)), np.zeros(0), x) == OPTIMAL
    np.testing.assert_allclose(x, [1.0, 1.0])


def test_one_binding_row_gives_the_projected_minimiser() -> None:
    """x0 + x1 <= 1 binding: min (x0 - 1)^2 + 2 (x1 - 1)^2 on the line x0 + x1 = 1."""
    H = np.diag([2.0, 4.0])
    c = np.array([-2.0, -4.0])
    x = np.zeros(2)
    assert dual_qp(H, c, np.full(2, -10.0), np.full(2, 10.0), np.array([[1.0, 1.0]]), np.array([1.0]), x) == OPTIMAL
    np.testing.assert_allclose(x, [1.0 / 3.0, 2.0 / 3.0], atol=1e-14)
