"""lynx_qp/linalg.py: the null-space basis the direction-preserving step eliminates with."""

from __future__ import annotations

import numpy as np
import pytest

from lynx_qp.linalg import null_space


@pytest.mark.parametrize(("k", "N", "rank"), [(3, 5, 3), (6, 8, 6), (5, 5, 5), (4, 7, 2), (0, 4, 0), (6, 6, 4)])
def test_null_space_is_an_orthonormal_basis_of_what_the_rows_leave(k: int, N: int, rank: int) -> None:
    """Against numpy's SVD: the dimension N - rank, Z^T Z = I, A Z = 0 (rows of rank `rank`,
    the dependent ones built as combinations of the others)."""
    rng = np.random.default_rng(k * 10 + N)
    A = np.zeros((max(k, 1), N))
    if k:
        A[:k] = rng.normal(size=(k, rank)) @ rng.normal(size=(rank, N))
    Z = np.full((N, N), np.nan)
    d = null_space(A, k, 1e-10, Z)
    expected = N - (np.linalg.matrix_rank(A[:k]) if k else 0)
    assert d == expected == N - rank
    basis = Z[:, :d]
    np.testing.assert_allclose(basis.T @ basis, np.eye(d), rtol=0, atol=1e-12)
    if k:
        np.testing.assert_allclose(A[:k] @ basis, 0.0, rtol=0, atol=1e-12 * np.abs(A).max())


def test_null_space_reads_only_the_first_k_rows_and_refuses_what_is_not_finite() -> None:
    A = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    Z = np.empty((3, 3))
    assert null_space(A, 1, 1e-10, Z) == 2  # row 1 left out
    np.testing.assert_allclose(np.abs(A[0] @ Z[:, :2]), 0.0, atol=1e-15)
    A[0, 1] = np.nan
    assert null_space(A, 2, 1e-10, Z) == -1


def test_mat_mul_and_mat_vec_equal_numpys_on_views_and_transposes() -> None:
    from lynx_qp.linalg import mat_mul, mat_vec

    rng = np.random.default_rng(2)
    A, B, x = rng.normal(size=(5, 7)), rng.normal(size=(7, 9)), rng.normal(size=7)
    out = np.empty((3, 4))
    mat_mul(A[:3], B[:, ::2][:, :4], out)
    np.testing.assert_allclose(out, A[:3] @ B[:, ::2][:, :4], rtol=0, atol=1e-14)
    square = np.empty((7, 7))
    mat_mul(A.T, A, square)
    np.testing.assert_allclose(square, A.T @ A, rtol=0, atol=1e-14)
    y = np.empty(9)
    mat_vec(B.T, x, y)
    np.testing.assert_allclose(y, B.T @ x, rtol=0, atol=1e-14)
