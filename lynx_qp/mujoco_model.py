"""MuJoCo model (MJCF) generated from any SerialArm's DH chain, with a site at every joint point."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .arm import SerialArm
from .kinematics import dh_transform

if TYPE_CHECKING:
    import mujoco

END_EFFECTOR_SITE = "end_effector"
LINK_RADIUS = 0.012  # [m], only for looks and the inertias MuJoCo needs


def point_site(k: int) -> str:
    """Name of the site of joint point k."""
    return f"point{k}"


def _vec(values: NDArray[np.float64]) -> str:
    return " ".join(f"{x:.17g}" for x in values)


def _quat(rotation: NDArray[np.float64]) -> NDArray[np.float64]:
    import mujoco

    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rotation).ravel())
    return quat


def mjcf(arm: SerialArm, *, velocity_gain: float | None = None, gravity: bool = False, timestep: float = 0.002) -> str:
    """MJCF text of `arm`: body j carries hinge joint j about its z axis at its origin.

    Body j's frame is DH frame j turned by q_j about z, so qpos equals the arm's q [rad]; body
    j + 1 sits in body j at the fixed part of link j, Rz(offset) Tz(d) Tx(a) Rx(alpha). Joint
    ranges are the arm's limits; sites `point{k}` and `end_effector` mark the joint points.
    Links are capsules of density 1000 kg/m^3. velocity_gain: if given, one velocity actuator
    per joint, torque = velocity_gain (ctrl - qvel) [N m s/rad], ctrl the commanded dq
    [rad/s]; gravity: -9.81 m/s^2 along the base z axis, else none; timestep [s].
    """
    links = [dh_transform(a, alpha, d, offset) for a, alpha, d, offset in arm.dh]
    sites_by_body: dict[int, list[str]] = {}
    for k, (frame, offset) in enumerate(zip(arm.point_frames, arm.point_offsets, strict=True)):
        body = int(frame) - 1  # -1: the world body
        where = offset if frame == 0 else links[frame - 1][:3, :3] @ offset + links[frame - 1][:3, 3]
        sites_by_body.setdefault(body, []).append(f'<site name="{point_site(k)}" pos="{_vec(where)}" size="0.006"/>')
    end = links[-1]
    sites_by_body.setdefault(arm.n - 1, []).append(
        f'<site name="{END_EFFECTOR_SITE}" pos="{_vec(end[:3, 3])}" quat="{_vec(_quat(end[:3, :3]))}" size="0.01"/>'
    )

    def body_xml(j: int, depth: int) -> str:
        pad = "  " * depth
        placement = np.eye(4) if j == 0 else links[j - 1]
        lo, hi = arm.q_min[j], arm.q_max[j]
        limit = f' range="{lo:.17g} {hi:.17g}"' if np.isfinite(lo) and np.isfinite(hi) else ' limited="false"'
        tip = links[j][:3, 3]
        if np.linalg.norm(tip) > 1e-9:
            geom = f'<geom type="capsule" fromto="0 0 0 {_vec(tip)}" size="{LINK_RADIUS}"/>'
        else:
            geom = f'<geom type="sphere" size="{LINK_RADIUS}"/>'
        lines = [
            f'{pad}<body name="link{j}" pos="{_vec(placement[:3, 3])}" quat="{_vec(_quat(placement[:3, :3]))}">',
            f'{pad}  <joint name="{arm.joint_names[j]}" type="hinge" axis="0 0 1"{limit}/>',
            f"{pad}  {geom}",
            *(f"{pad}  {site}" for site in sites_by_body.get(j, [])),
        ]
        if j + 1 < arm.n:
            lines.append(body_xml(j + 1, depth + 1))
        lines.append(f"{pad}</body>")
        return "\n".join(lines)

    world_sites = "\n".join(f"    {site}" for site in sites_by_body.get(-1, []))
    actuators = ""
    if velocity_gain is not None:
        rows = "".join(f'\n    <velocity joint="{name}" kv="{velocity_gain:.17g}"/>' for name in arm.joint_names)
        actuators = f"\n  <actuator>{rows}\n  </actuator>"
    g = -9.81 if gravity else 0.0
    return f"""<mujoco model="{arm.name}">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{timestep:.17g}" gravity="0 0 {g}" integrator="implicitfast"/>
  <default><geom density="1000" rgba="0.8 0.5 0.2 1"/></default>
  <worldbody>
    <geom name="base" type="cylinder" size="0.04 0.01" pos="0 0 -0.01" rgba="0.3 0.3 0.3 1"/>
{world_sites}
{body_xml(0, 2)}
  </worldbody>{actuators}
</mujoco>
"""


def build_model(arm: SerialArm, **options: float | bool) -> mujoco.MjModel:
    """Compile `arm`'s MJCF (options as in `mjcf`) into a MuJoCo model (qpos = q [rad], nv = n)."""
    import mujoco

    return mujoco.MjModel.from_xml_string(mjcf(arm, **options))  # type: ignore[arg-type]


def site_jacobian(model: mujoco.MjModel, data: mujoco.MjData, q: NDArray[np.float64], site: str) -> NDArray[np.float64]:
    """MuJoCo's (6, nv) Jacobian [jacp; jacr] of `site` at configuration q [rad], world frame."""
    import mujoco

    data.qpos[:] = q
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    jacp = np.zeros((3, model.nv))
    jacr = np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, data, jacp, jacr, mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site))
    return np.vstack([jacp, jacr])
