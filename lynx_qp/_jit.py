"""The one place that imports numba: `njit` compiles the per-step kernels (cached on disk)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar, cast

import numba

F = TypeVar("F", bound=Callable[..., Any])


def njit(function: F) -> F:
    """Compile `function` in nopython mode, cached beside the module, no GIL needed."""
    return cast(F, numba.njit(cache=True, nogil=True)(function))
