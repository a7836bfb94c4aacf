"""What the arm-file loaders share: reading a file's text, XML number lists, rotations."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from .._text import read_file_text
from ..exceptions import ArmFileError

FloatArray = NDArray[np.float64]


def read_text(path: Path, what: str) -> str:
    """The UTF-8 text of arm file `path`, or ArmFileError naming it (`what`: what it should be)."""
    return read_file_text(path, "arm file", what, ArmFileError)


MAX_VALUE = 1e3
"""Largest length [m], angle [rad] or speed an arm file may hold: far beyond any arm, so
nothing accepted can overflow the maths."""


def brief(text: str, most: int = 60) -> str:
    """repr of a name from a file, cut to `most` characters."""
    return repr(text) if len(text) <= most else repr(text[: most - 3] + "...")


def names_list(names: list[str], most: int = 40) -> str:
    """A list of names for a message, at most `most` of them."""
    listed = ", ".join(brief(name) for name in names[:most])
    return f"[{listed}{', ...' if len(names) > most else ''}]"


def numbers(
    source: str, where: str, text: str | None, count: int, default: tuple[float, ...], limit: float = MAX_VALUE
) -> FloatArray:
    """`count` finite numbers, each within +-limit, from an attribute's text (space-separated),
    or `default` when the attribute is absent."""
    if text is None:
        return np.array(default, dtype=np.float64)
    parts = text.split()
    wanted = "a number" if count == 1 else f"{count} numbers"
    shown = repr(text) if len(text) <= 80 else repr(text[:77] + "...")
    try:
        values = np.array([float(part) for part in parts], dtype=np.float64)
    except ValueError:
        raise ArmFileError(f"{source}: {where}: expected {wanted}; got {shown}") from None
    if values.shape != (count,):
        raise ArmFileError(f"{source}: {where}: expected {wanted}; got {len(parts)}: {shown}")
    if not np.all(np.isfinite(values)):
        raise ArmFileError(f"{source}: {where}: must be finite; got {shown}")
    if np.any(np.abs(values) > limit):
        raise ArmFileError(f"{source}: {where}: each value must be within +-{limit:g}; got {shown}")
    return values


def rpy_matrix(roll: float, pitch: float, yaw: float) -> FloatArray:
    """R = Rz(yaw) Ry(pitch) Rx(roll) (URDF's fixed-axis roll, pitch, yaw [rad])."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))  # fmt: skip
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def transform(rotation: FloatArray, translation: FloatArray) -> FloatArray:
    """The homogeneous transform (4, 4) of a rotation (3, 3) and a translation (3,) [m]."""
    T = np.eye(4)
    T[:3, :3] = rotation
    T[:3, 3] = translation
    return T


def chain_frames(
    named: list[tuple[str, int, FloatArray]], placements: list[FloatArray], end_effector: str | None
) -> dict[str, tuple[int, FloatArray]]:
    """The named frames of a chain as (chain frame index k, X fixed in chain frame k), from
    (name, k, C): the frame is C (4, 4) after the motion of joint k - 1 (the base for k = 0),
    and chain frame k is that moving frame times placements[k], so X = placements[k]^-1 C.
    The end effector (chain frame n, X = I) keeps its exact identity."""
    frames: dict[str, tuple[int, FloatArray]] = {}
    n = len(placements) - 1
    for name, k, C in named:
        P = placements[k]
        inverse = np.eye(4)
        inverse[:3, :3] = P[:3, :3].T
        inverse[:3, 3] = -P[:3, :3].T @ P[:3, 3]
        frames[name] = (k, inverse @ C)
    if end_effector is not None:
        frames[end_effector] = (n, np.eye(4))
    return frames
