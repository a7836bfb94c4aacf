"""Field types and helpers shared by every task-file schema (the file's own and each
controller's and reference's options): SI ranges, angle expressions, sized vectors.

Kept apart from lynx_qp.taskfile so that a controller or reference module can declare its
task-file keys without importing the task-file package (which imports the registries).
"""

from __future__ import annotations

from typing import Annotated, Any

import numpy as np
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field

from .exceptions import ArmFileError, TaskFileError
from .robots.dh import _number

# Ranges far beyond any arm of this kind, so that no accepted value can overflow the maths.
MAX_LENGTH = 1e3  # [m], and [m/s] for speeds
MAX_ANGLE = 1e3  # [rad], and [rad/s] for joint speeds
MAX_TIME = 1e7  # [s]


def _angle(value: Any) -> Any:
    """Numbers pass; strings like 'pi/2' or '-0.5*pi' become floats [rad]."""
    if isinstance(value, str):
        try:
            return _number("", value, angle=True)
        except ArmFileError:
            raise ValueError("must be a number or an expression like 'pi/2'") from None
    return value


Angle = Annotated[float, BeforeValidator(_angle), Field(allow_inf_nan=False, ge=-MAX_ANGLE, le=MAX_ANGLE)]
Length = Annotated[float, Field(allow_inf_nan=False, ge=-MAX_LENGTH, le=MAX_LENGTH)]
Vector3 = Annotated[list[Length], Field(min_length=3, max_length=3)]


class FileModel(BaseModel):
    """A mapping of a task file: unknown keys, loose types and NaN/inf are errors."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


def show(value: Any) -> str:
    """repr(value), cut to 80 characters (for error messages)."""
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def sized(source: str, key: str, values: list[float], allowed: tuple[int, ...], what: str) -> np.ndarray:
    """`values` as a float array if its length is one of `allowed`, else TaskFileError naming
    the file `source`, the key, the lengths allowed and `what` the entries are (with units)."""
    if len(values) not in allowed:
        wanted = " or ".join(str(a) for a in allowed)
        raise TaskFileError(f"{source}: {key}: must hold {wanted} entries ({what}); got {len(values)}: {show(values)}")
    return np.array(values, dtype=np.float64)
