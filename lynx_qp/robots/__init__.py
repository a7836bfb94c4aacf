"""Arm files, one loader a format: DH tables (YAML), URDF and MJCF; `load_arm` picks by suffix."""

from __future__ import annotations

import os
from pathlib import Path

from ..arm import SerialArm
from ..exceptions import ArmFileError, InvalidInputError
from .dh import arm_from_dict, load_dh_file
from .mjcf import load_mjcf
from .urdf import load_urdf

SUFFIXES = {".yaml": "DH arm file", ".yml": "DH arm file", ".urdf": "URDF", ".xml": "MJCF"}
"""File endings `load_arm` reads, and what each is."""


def load_arm(path: str | Path, end_effector: str | None = None) -> SerialArm:
    """Read an arm file into a SerialArm, by its ending.

    .yaml / .yml: a DH arm file (`arm_from_dict` gives the format; end_effector must be None,
    the tip is the last DH frame); .urdf: the chain from the root link to link `end_effector`;
    .xml: an MJCF, through MuJoCo's compiler, from the world to body or site `end_effector`.
    end_effector may be omitted when the file has a single tip. Raises ArmFileError (the
    file, the element and what is wrong).
    """
    if not isinstance(path, (str, os.PathLike)):
        raise InvalidInputError(f"path must be a file path (str or os.PathLike); got {path!r}")
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        allowed = ", ".join(f"{ending} ({what})" for ending, what in SUFFIXES.items())
        raise ArmFileError(f"{path}: unknown arm file type {path.suffix or '(no ending)'!r}; accepted: {allowed}")
    if end_effector is not None and not isinstance(end_effector, str):
        raise ArmFileError(f"{path}: end_effector: must be a name (a string); got {end_effector!r}")
    if suffix == ".urdf":
        return load_urdf(path, end_effector)
    if suffix == ".xml":
        return load_mjcf(path, end_effector)
    if end_effector is not None:
        raise ArmFileError(
            f"{path}: end_effector: a DH arm file's end effector is always its last DH frame; leave "
            f"end_effector out; got {end_effector!r}"
        )
    return load_dh_file(path)


__all__ = ["SUFFIXES", "arm_from_dict", "load_arm", "load_mjcf", "load_urdf"]
