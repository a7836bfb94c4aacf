"""Singularity measures of a Jacobian: singular values, manipulability, condition number, rank."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._checks import as_float_array, as_non_negative, check_finite
from .exceptions import InvalidInputError

FloatArray = NDArray[np.float64]

AXES = ("vx", "vy", "vz", "wx", "wy", "wz")
ROW_GROUPS = {"all": (0, 1, 2, 3, 4, 5), "position": (0, 1, 2), "orientation": (3, 4, 5)}

Rows = str | Sequence[int] | Sequence[bool] | NDArray[np.bool_] | None


def select_rows(J: ArrayLike, rows: Rows = None) -> FloatArray:
    """The chosen rows of Jacobian(s) J (..., 6, n).

    rows: None or "all"; "position" (vx vy vz) or "orientation" (wx wy wz); a list of axis
    indices 0..5; or a boolean mask of 6 entries (True = keep). Returns (..., k, n).
    """
    array = as_float_array("J", J)
    if array.ndim < 2:
        raise InvalidInputError(f"J must have shape (..., m, n); got shape {array.shape}")
    check_finite("J", array)
    if rows is None:
        return array
    m = array.shape[-2]
    if isinstance(rows, str):
        if m != 6:
            raise InvalidInputError(f"rows must be None for a Jacobian without 6 rows; got {rows!r}")
        if rows not in ROW_GROUPS:
            raise InvalidInputError(f"rows must be one of {sorted(ROW_GROUPS)}; got {rows!r}")
        index = np.array(ROW_GROUPS[rows])
    else:
        selection = np.asarray(rows)
        if selection.dtype == bool:
            if selection.shape != (m,):
                raise InvalidInputError(f"rows as a mask must have {m} entries; got shape {selection.shape}")
            index = np.flatnonzero(selection)
        elif selection.ndim == 1 and np.issubdtype(selection.dtype, np.integer) and selection.size > 0:
            if selection.min() < 0 or selection.max() >= m:
                raise InvalidInputError(f"rows indices must be from 0 to {m - 1}; got {selection.tolist()}")
            index = selection
        else:
            raise InvalidInputError(
                f"rows must be None, 'all', 'position', 'orientation', a list of row indices or a "
                f"mask of {m} booleans; got {rows!r}"
            )
    if index.size == 0:
        raise InvalidInputError("rows selects no row; keep at least one")
    return array[..., index, :]


def singular_values(J: ArrayLike, rows: Rows = None) -> FloatArray:
    """Singular values of J (..., m, n) (rows chosen as in `select_rows`), descending: (..., min(k, n))."""
    sigma = np.linalg.svd(select_rows(J, rows), compute_uv=False).astype(np.float64, copy=False)
    return sigma


def manipulability(J: ArrayLike, rows: Rows = None) -> FloatArray | float:
    """Yoshikawa's measure, the product of the singular values (= sqrt(det(J J^T)) for k <= n).

    For k > n rows (the full 6 x 5 Jacobian) it is sqrt(det(J^T J)), the same product.
    """
    value = np.prod(singular_values(J, rows), axis=-1)
    return float(value) if np.ndim(value) == 0 else value


def condition_number(J: ArrayLike, rows: Rows = None) -> FloatArray | float:
    """sigma_max / sigma_min of the chosen rows; inf where sigma_min is 0."""
    sigma = singular_values(J, rows)
    with np.errstate(divide="ignore", invalid="ignore"):
        value = np.where(sigma[..., -1] > 0, sigma[..., 0] / sigma[..., -1], np.inf)
    return float(value) if np.ndim(value) == 0 else value


def numerical_rank(J: ArrayLike, rows: Rows = None, tol: float | None = None) -> int | NDArray[np.intp]:
    """Count of singular values above tol (default max(k, n) * eps * sigma_max, as numpy's)."""
    selected = select_rows(J, rows)
    sigma = np.linalg.svd(selected, compute_uv=False)
    if tol is None:
        limit = max(selected.shape[-2:]) * np.finfo(np.float64).eps * sigma[..., :1]
    else:
        limit = np.asarray(as_non_negative("tol", tol))
    rank = np.sum(sigma > limit, axis=-1)
    return int(rank) if np.ndim(rank) == 0 else rank
