"""DH arm files (YAML): a table of a, alpha, d, offset and limits per joint."""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

from ..arm import DEFAULT_DQ_MAX, ArmSource, SerialArm
from ..exceptions import ArmFileError, InvalidInputError
from ._common import read_text

_PI_EXPRESSION = re.compile(r"^\s*([+-])?\s*(\d+(?:\.\d*)?|\.\d+)?\s*\*?\s*pi\s*(?:/\s*(\d+(?:\.\d*)?))?\s*$")
_JOINT_KEYS = {"name", "a", "alpha", "d", "offset", "q_min", "q_max", "dq_max"}
_REQUIRED_JOINT_KEYS = ("a", "alpha", "d", "q_min", "q_max")
_ARM_KEYS = {"name", "joints", "points"}


def _number(where: str, value: Any, angle: bool) -> float:
    """A float from a YAML scalar; angles may also be written like 'pi/2' or '-0.5*pi'."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):  # YAML true/false is no number
        return float(value)
    if angle and isinstance(value, str):
        match = _PI_EXPRESSION.match(value)
        if match:
            sign = -1.0 if match.group(1) == "-" else 1.0
            factor = float(match.group(2)) if match.group(2) else 1.0
            divisor = float(match.group(3)) if match.group(3) else 1.0
            if divisor != 0.0:
                return sign * factor * math.pi / divisor
    allowed = "a number or an expression like 'pi/2', '-pi/2', '0.5*pi'" if angle else "a number"
    raise ArmFileError(f"{where}: expected {allowed}; got {value!r}")


def arm_from_dict(data: Any, source: str = "arm", origin: ArmSource | None = None) -> SerialArm:
    """Build a SerialArm from an arm description (the parsed contents of an arm file).

    Format: {name: str, joints: [{name, a [m], alpha [rad], d [m], offset [rad], q_min [rad],
    q_max [rad], dq_max [rad/s]}, ...], points: [{frame: int, offset: [x, y, z] [m]}, ...]};
    name, offset (0), dq_max (2.0) and points (frame origins) are optional. source: the file's
    name in errors; origin: where the arm was read from (the arm's `source`).
    """
    if not isinstance(data, dict):
        raise ArmFileError(f"{source}: expected a mapping with keys {sorted(_ARM_KEYS)}; got {type(data).__name__}")
    unknown = sorted(set(map(str, data)) - _ARM_KEYS)
    if unknown:
        raise ArmFileError(f"{source}: unknown key {unknown[0]!r}; allowed keys: {sorted(_ARM_KEYS)}")
    joints = data.get("joints")
    if not isinstance(joints, list) or not joints:
        raise ArmFileError(f"{source}: joints: expected a non-empty list of joints; got {joints!r}")
    rows, lower, upper, speed, names = [], [], [], [], []
    for i, joint in enumerate(joints):
        where = f"{source}: joints[{i}]"
        if not isinstance(joint, dict):
            raise ArmFileError(f"{where}: expected a mapping with keys {sorted(_JOINT_KEYS)}; got {joint!r}")
        unknown = sorted(set(map(str, joint)) - _JOINT_KEYS)
        if unknown:
            raise ArmFileError(f"{where}: unknown key {unknown[0]!r}; allowed keys: {sorted(_JOINT_KEYS)}")
        for key in _REQUIRED_JOINT_KEYS:
            if key not in joint:
                raise ArmFileError(f"{where}: missing key {key!r}; required keys: {list(_REQUIRED_JOINT_KEYS)}")
        rows.append(
            [
                _number(f"{where}.a", joint["a"], angle=False),
                _number(f"{where}.alpha", joint["alpha"], angle=True),
                _number(f"{where}.d", joint["d"], angle=False),
                _number(f"{where}.offset", joint.get("offset", 0.0), angle=True),
            ]
        )
        lower.append(_number(f"{where}.q_min", joint["q_min"], angle=True))
        upper.append(_number(f"{where}.q_max", joint["q_max"], angle=True))
        speed.append(_number(f"{where}.dq_max", joint.get("dq_max", DEFAULT_DQ_MAX), angle=False))
        names.append(str(joint.get("name", f"q{i}")))
    points = None
    if data.get("points") is not None:
        entries = data["points"]
        if not isinstance(entries, list) or not entries:
            raise ArmFileError(f"{source}: points: expected a non-empty list of {{frame, offset}}; got {entries!r}")
        points = []
        for k, entry in enumerate(entries):
            where = f"{source}: points[{k}]"
            if not isinstance(entry, dict) or set(map(str, entry)) - {"frame", "offset"} or "frame" not in entry:
                raise ArmFileError(f"{where}: expected a mapping with keys 'frame' and 'offset'; got {entry!r}")
            frame = entry["frame"]
            if isinstance(frame, bool) or not isinstance(frame, int) or not 0 <= frame <= len(rows):
                raise ArmFileError(f"{where}.frame: expected an integer from 0 to {len(rows)}; got {frame!r}")
            offset = entry.get("offset", [0.0, 0.0, 0.0])
            if not isinstance(offset, list) or len(offset) != 3:
                raise ArmFileError(f"{where}.offset: expected a list of 3 numbers [m]; got {offset!r}")
            points.append((frame, [_number(f"{where}.offset[{j}]", x, angle=False) for j, x in enumerate(offset)]))
    try:
        return SerialArm(
            rows,
            lower,
            upper,
            speed,
            name=str(data.get("name", "arm")),
            joint_names=names,
            points=points,
            source=origin,
        )
    except InvalidInputError as error:
        raise ArmFileError(f"{source}: {error}") from None


def load_dh_file(path: Path) -> SerialArm:
    """Read a DH arm file (YAML, see `arm_from_dict` for the format) into a SerialArm."""
    from .._yaml import parse

    text = read_text(path, "an arm file is YAML text")
    return arm_from_dict(parse(text, str(path), ArmFileError), source=str(path), origin=ArmSource(path, "yaml"))
