"""What the arm-file loaders share: reading a file's text, XML number lists, rotations."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..exceptions import ArmFileError

FloatArray = NDArray[np.float64]


def read_text(path: Path, what: str) -> str:
    """The UTF-8 text of `path`, or ArmFileError naming it (`what`: what the file should be)."""
    try:
        raw = path.read_bytes()
    except OSError as error:
        raise ArmFileError(f"{path}: cannot read arm file ({error.strerror or error})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ArmFileError(f"{path}: not a text file (invalid UTF-8); {what}") from None
    if "\x00" in text:
        raise ArmFileError(f"{path}: not a text file (it holds NUL bytes); {what}")
    return text


def numbers(source: str, where: str, text: str | None, count: int, default: tuple[float, ...]) -> FloatArray:
    """`count` finite numbers from an attribute's text (space-separated), or `default`."""
    if text is None:
        return np.array(default, dtype=np.float64)
    parts = text.split()
    try:
        values = np.array([float(part) for part in parts], dtype=np.float64)
    except ValueError:
        raise ArmFileError(f"{source}: {where}: expected {count} numbers; got {text!r}") from None
    if values.shape != (count,):
        raise ArmFileError(f"{source}: {where}: expected {count} numbers; got {len(parts)}: {text!r}")
    if not np.all(np.isfinite(values)):
        raise ArmFileError(f"{source}: {where}: must be finite; got {text!r}")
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
