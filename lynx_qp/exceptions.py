"""The package's exception family: one root, a few precise subclasses."""

from __future__ import annotations


class LynxQPError(Exception):
    """Root of every error lynx_qp raises on purpose."""


class InvalidInputError(LynxQPError, ValueError):
    """An argument has the wrong shape, type or value (NaN, inf, out of range)."""


class ArmFileError(LynxQPError, ValueError):
    """An arm description file is missing, unreadable or malformed."""


class SolverNotFoundError(LynxQPError, ValueError):
    """A QP solver was named that is unknown or not installed."""


class TaskFileError(LynxQPError, ValueError):
    """A task file is missing, unreadable or malformed."""


class InfeasibleError(LynxQPError, RuntimeError):
    """A step with strict=True whose rows cannot all hold within the joint limits."""
