"""Writing an arm's chain as a URDF (the shipped lynx.urdf and lynx.xml come from here and mjcf)."""

from __future__ import annotations

import math
from xml.sax.saxutils import escape

import numpy as np

from ..arm import SerialArm
from ._common import FloatArray

_QUOTE = {'"': "&quot;"}


def rpy_of(rotation: FloatArray) -> tuple[float, float, float]:
    """(roll, pitch, yaw) [rad] with rotation = Rz(yaw) Ry(pitch) Rx(roll) (URDF's convention)."""
    pitch = math.atan2(-rotation[2, 0], math.hypot(rotation[0, 0], rotation[1, 0]))
    if math.hypot(rotation[0, 0], rotation[1, 0]) > 1e-12:
        roll = math.atan2(rotation[2, 1], rotation[2, 2])
        yaw = math.atan2(rotation[1, 0], rotation[0, 0])
    else:  # gimbal lock: put the whole turn in yaw
        roll = 0.0
        yaw = math.atan2(-rotation[0, 1], rotation[1, 1])
    return roll, pitch, yaw


def _numbers(values: FloatArray | tuple[float, ...]) -> str:
    return " ".join(f"{float(x):.17g}" for x in values)


def urdf(arm: SerialArm, *, mass: float = 0.1) -> str:
    """URDF text of `arm`'s chain: links base_link, link0..link{n-1}, end_effector.

    Joint j (the arm's name) joins link{j-1} (base_link for j = 0) to link{j} at placement
    P_j; a fixed joint places `end_effector` at P_n. Each link has a small inertial (mass
    [kg], a sphere-like inertia) so that simulators accept the file; no visuals or meshes.
    """
    inertia = 2.0 / 5.0 * mass * 0.02**2
    inertial = (
        f'<inertial><mass value="{mass:g}"/><inertia ixx="{inertia:g}" ixy="0" ixz="0" '
        f'iyy="{inertia:g}" iyz="0" izz="{inertia:g}"/></inertial>'
    )
    links = ["base_link", *(f"link{j}" for j in range(arm.n)), "end_effector"]
    lines = [f'<robot name="{escape(arm.name, _QUOTE)}">']
    lines += [f'  <link name="{name}">{inertial}</link>' for name in links]
    for j in range(arm.n + 1):
        placement = arm.chain.placements[j]
        origin = f'<origin xyz="{_numbers(placement[:3, 3])}" rpy="{_numbers(rpy_of(placement[:3, :3]))}"/>'
        if j == arm.n:
            lines.append(f'  <joint name="end_effector_joint" type="fixed">{origin}')
        else:
            lower, upper, speed = arm.q_min[j], arm.q_max[j], arm.dq_max[j]
            limited = bool(np.isfinite(lower) and np.isfinite(upper))
            kind = "prismatic" if arm.prismatic[j] else ("revolute" if limited else "continuous")
            bounds = f'lower="{lower:.17g}" upper="{upper:.17g}" ' if limited else ""
            lines.append(f'  <joint name="{escape(arm.joint_names[j], _QUOTE)}" type="{kind}">{origin}')
            lines.append(f'    <axis xyz="{_numbers(arm.chain.axes[j])}"/>')
            lines.append(f'    <limit {bounds}velocity="{speed:.17g}" effort="10"/>')
        lines.append(f'    <parent link="{links[j]}"/><child link="{links[j + 1]}"/>')
        lines.append("  </joint>")
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def write_lynx_files() -> None:
    """Regenerate the shipped lynx_qp/arms/lynx.urdf and lynx.xml from the Lynx's DH table."""
    from ..lynx import MJCF_FILE, URDF_FILE, lynx
    from ..mujoco_model import mjcf

    robot = lynx()
    URDF_FILE.write_text(urdf(robot))
    MJCF_FILE.write_text(mjcf(robot))


if __name__ == "__main__":
    write_lynx_files()
