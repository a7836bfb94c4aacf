"""Boundary validation shared by the public functions: shapes, finiteness, indices."""

from __future__ import annotations

import math
import numbers

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .exceptions import InvalidInputError
from .lie import pose_defects


def _describe(value: object) -> str:
    """A one-line picture of a value for an error message (at most 120 characters)."""
    if _is_arraylike(value):
        try:
            text = np.array2string(np.asarray(value), precision=6, threshold=12)  # lines joined below
        except (TypeError, ValueError):
            text = repr(value)
    else:
        text = repr(value)
    text = " ".join(text.split())
    return text if len(text) <= 120 else text[:117] + "..."


def _holds_bool(value: list[object] | tuple[object, ...]) -> bool:
    """Whether a (nested) list or tuple holds a bool anywhere."""
    return any(isinstance(x, (bool, np.bool_)) or (isinstance(x, (list, tuple)) and _holds_bool(x)) for x in value)


def _is_arraylike(value: object) -> bool:
    return isinstance(value, (list, tuple, np.ndarray))


def as_float_array(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """`value` as a float64 array, or InvalidInputError naming `name`."""
    if value is None:
        raise InvalidInputError(f"{name} must be an array of numbers; got None")
    if isinstance(value, np.ndarray):
        kind = value.dtype.kind
    else:
        try:
            kind = np.asarray(value).dtype.kind
        except ValueError:  # a ragged nesting
            raise InvalidInputError(
                f"{name} must be an array of numbers of one shape (rows of equal length); got {_describe(value)}"
            ) from None
        if kind != "b" and isinstance(value, (list, tuple)) and _holds_bool(value):  # numpy would make True 1.0
            raise InvalidInputError(f"{name} must be numbers, not True or False; got {repr(value)[:120]}")
    if kind in "USb" or (kind == "O" and not _all_numbers(value)):  # a string or a bool is no number
        raise InvalidInputError(f"{name} must be an array of numbers; got {_describe(value)}")
    if np.iscomplexobj(value):
        raise InvalidInputError(f"{name} must be real numbers; got complex values {_describe(value)}")
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be an array of numbers; got {_describe(value)}") from None
    return array


def check_finite(name: str, array: NDArray[np.float64]) -> None:
    """Raise InvalidInputError if `array` holds NaN or inf, naming the first bad entry."""
    bad = ~np.isfinite(array)
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        where = index[0] if len(index) == 1 else index
        raise InvalidInputError(
            f"{name} must be finite; entry {where} is {float(array[index])} (in {_describe(array)})"
        )


def as_configuration(
    name: str, value: ArrayLike, n: int, *, allow_batch: bool = True, gripper: bool = False
) -> NDArray[np.float64]:
    """Joint configuration(s) as an array of shape (n,) or (N, n), finite numbers (not strings
    or bools). gripper: a last axis of length n + 1 (the course's gripper entry, for an arm that
    declares one) is accepted and dropped.
    """
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == (n,):
        total = sum(value.tolist())  # fast path: NaN and inf make total - total non-zero
        if total - total == 0.0:
            return value
    array = as_float_array(name, value)
    widths = (n, n + 1) if gripper else (n,)
    one = f"({n},) or ({n + 1},)" if gripper else f"({n},)"
    batch = f"(N, {n}) / (N, {n + 1})" if gripper else f"(N, {n})"
    shapes = one + (f", or {batch} for a batch" if allow_batch else "")
    if array.ndim not in ((1, 2) if allow_batch else (1,)) or array.shape[-1] not in widths:
        raise InvalidInputError(f"{name} must have shape {shapes}; got shape {array.shape}")
    if array.shape[-1] == n + 1:
        array = array[..., :n]
    check_finite(name, array)
    return array


def _all_numbers(value: object) -> bool:
    """Whether an object array's entries are all real numbers (no bool, no string)."""
    try:
        flat = np.asarray(value, dtype=object).ravel()
    except (TypeError, ValueError):
        return False
    return all(isinstance(x, numbers.Real) and not isinstance(x, (bool, np.bool_)) for x in flat)


def as_vector(name: str, value: ArrayLike, length: int, *, allow_nan: bool = False) -> NDArray[np.float64]:
    """A 1-D float vector of the given length; NaN allowed only if `allow_nan`, inf never."""
    array = as_float_array(name, value)
    if array.shape != (length,):
        raise InvalidInputError(f"{name} must have shape ({length},); got shape {array.shape}")
    check_finite(name, np.where(np.isnan(array), 0.0, array) if allow_nan else array)
    return array


def as_non_negative(name: str, value: object, unit: str = "") -> float:
    """A finite real number >= 0 as a float (bool refused); `unit` (e.g. " [1/s]") goes in the message."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value) or value < 0:
        raise InvalidInputError(f"{name} must be a finite number >= 0{unit}; got {value!r}")
    return float(value)


def as_index(name: str, value: object, count: int, *, optional: bool = False) -> int:
    """An integer index in 0..count-1 (bool and float are refused); `optional`: the message
    says None is allowed too (the caller handles None itself)."""
    allowed = f"an integer from 0 to {count - 1}" + (" or None" if optional else "")
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise InvalidInputError(f"{name} must be {allowed}; got {value!r}")
    if not 0 <= value < count:
        raise InvalidInputError(f"{name} must be {allowed}; got {value}")
    return int(value)


def as_bounded(name: str, value: object, upper: float, unit: str = "") -> float:
    """A finite real number in [0, upper] as a float (bool refused); `unit` goes in the message."""
    if (
        isinstance(value, bool)
        or not isinstance(value, numbers.Real)
        or not math.isfinite(value)
        or not 0 <= float(value) <= upper
    ):
        raise InvalidInputError(f"{name} must be a finite number from 0 to {upper:g}{unit}; got {value!r}")
    return float(value)


MAX_WEIGHT = 1e6
"""Largest task or posture weight accepted: far beyond any use, far from overflowing the QP."""
MAX_POSITION = 1e3
"""[m]: the largest target coordinate accepted (as for arm and task files)."""


def as_weights(value: ArrayLike, name: str = "weights") -> NDArray[np.float64]:
    """6 per-axis weights (vx vy vz wx wy wz), finite, from 0 (unconstrained axis) to MAX_WEIGHT."""
    weights = as_vector(name, value, 6)
    if np.any(weights < 0):
        raise InvalidInputError(f"{name} must be >= 0 (0 = unconstrained); got {weights}")
    if np.any(weights > MAX_WEIGHT):
        raise InvalidInputError(f"{name} must be finite, from 0 (unconstrained) to {MAX_WEIGHT:g}; got {weights}")
    if not np.any(weights > 0):
        raise InvalidInputError(
            f"{name}: at least one axis must have a weight > 0 (all 0 asks for nothing); got {weights}"
        )
    return weights


def as_pose(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """A (4, 4) homogeneous pose (finite, last row [0 0 0 1], a rotation), or InvalidInputError."""
    T = as_float_array(name, value)
    if T.shape != (4, 4):
        raise InvalidInputError(f"{name} must be a (4, 4) pose; got shape {T.shape}")
    check_finite(name, T)
    _, bottom, orthonormality, determinant = pose_defects(T)
    if np.max(np.abs(T[:3, 3])) > MAX_POSITION:
        raise InvalidInputError(
            f"{name}'s position must be within {MAX_POSITION:g} m of the base on each axis; got {T[:3, 3].tolist()}"
        )
    if bottom > 1e-9:
        raise InvalidInputError(f"{name}'s last row must be [0, 0, 0, 1]; got {T[3].tolist()}")
    if orthonormality > 1e-6 or determinant < 0.0:
        raise InvalidInputError(
            f"{name}'s rotation is not a rotation: max |R^T R - I| = {orthonormality:.3g}, det R = "
            f"{determinant:.6g} (allowed: 1e-6 and > 0); orthonormalise it"
        )
    return T
