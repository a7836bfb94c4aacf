"""MuJoCo model (MJCF) generated from any SerialArm's chain, with a site at every joint point."""

from __future__ import annotations

from typing import TYPE_CHECKING
from xml.sax.saxutils import escape

import numpy as np
from numpy.typing import NDArray

from .arm import SerialArm

if TYPE_CHECKING:
    import mujoco

QUOTE = {'"': "&quot;"}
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
    """MJCF text of `arm`'s chain: body j is chain frame j and carries joint j.

    Body j sits in body j - 1 (the world for j = 0) at the chain's placement P_j, and its
    joint turns about (hinge) or slides along (slide) the chain's axis a_j through its origin,
    so qpos equals the arm's q [rad or m]. Joint ranges are the arm's limits; sites `point{k}`
    and `end_effector` mark the joint points and the end effector (at P_n in the last body).
    Links are capsules of density 1000 kg/m^3 from each joint to the next. velocity_gain: if
    given, one velocity actuator per joint, force = velocity_gain (ctrl - qvel) [N m s/rad or
    N s/m], ctrl the commanded dq; gravity: -9.81 m/s^2 along the base z axis, else none;
    timestep [s].
    """
    placements = arm.chain.placements
    names = [escape(name, QUOTE) for name in arm.joint_names]
    sites_by_body: dict[int, list[str]] = {}
    for k, (frame, offset) in enumerate(zip(arm.point_frames, arm.point_offsets, strict=True)):
        body = int(frame) - 1  # a point of frame k is fixed in body k - 1 (-1: the world body)
        where = placements[frame][:3, :3] @ offset + placements[frame][:3, 3]
        sites_by_body.setdefault(body, []).append(f'<site name="{point_site(k)}" pos="{_vec(where)}" size="0.006"/>')
    end = placements[arm.n]
    sites_by_body.setdefault(arm.n - 1, []).append(
        f'<site name="{END_EFFECTOR_SITE}" pos="{_vec(end[:3, 3])}" quat="{_vec(_quat(end[:3, :3]))}" size="0.01"/>'
    )

    def body_xml(j: int, depth: int) -> str:
        pad = "  " * depth
        placement = placements[j]
        lo, hi = arm.q_min[j], arm.q_max[j]
        limit = f' range="{lo:.17g} {hi:.17g}"' if np.isfinite(lo) and np.isfinite(hi) else ' limited="false"'
        kind = "slide" if arm.prismatic[j] else "hinge"
        tip = placements[j + 1][:3, 3]
        if np.linalg.norm(tip) > 1e-9:
            geom = f'<geom type="capsule" fromto="0 0 0 {_vec(tip)}" size="{LINK_RADIUS}"/>'
        else:
            geom = f'<geom type="sphere" size="{LINK_RADIUS}"/>'
        lines = [
            f'{pad}<body name="link{j}" pos="{_vec(placement[:3, 3])}" quat="{_vec(_quat(placement[:3, :3]))}">',
            f'{pad}  <joint name="{names[j]}" type="{kind}" axis="{_vec(arm.chain.axes[j])}"{limit}/>',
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
        rows = "".join(
            f'\n    <velocity name="lynx_qp_{name}" joint="{name}" kv="{velocity_gain:.17g}"/>' for name in names
        )
        actuators = f"\n  <actuator>{rows}\n  </actuator>"
    g = -9.81 if gravity else 0.0
    return f"""<mujoco model="{escape(arm.name, QUOTE)}">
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


def user_model(arm: SerialArm, *, velocity_gain: float, timestep: float) -> mujoco.MjModel:
    """The user's own MJCF of `arm` (arm.source) made a plant: its actuators, tendons, sensors,
    equalities and keyframes removed, the joints off the chain removed (their bodies held
    still, welded to their parents), the gravity of every body compensated (gravcomp 1, as a
    servo arm's controller does), the implicit-fast integrator, one velocity actuator `lynx_qp_<joint>` of gain
    velocity_gain [N m s/rad or N s/m] per chain joint; timestep [s]. Its masses, inertias,
    gravity and joint ranges are the file's.
    """
    import mujoco

    assert arm.source is not None
    spec = mujoco.MjSpec.from_file(str(arm.source.path))
    for group in (spec.actuators, spec.tendons, spec.sensors, spec.equalities, spec.keys):
        for element in list(group):
            spec.delete(element)
    chain = set(arm.joint_names)
    for index, joint in enumerate(spec.joints):  # the loader's names for unnamed joints
        if not joint.name:
            joint.name = f"joint{index}"
    for joint in list(spec.joints):
        if joint.name not in chain:
            spec.delete(joint)
    for body in spec.bodies:
        body.gravcomp = 1.0
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST  # stiff actuators on light links
    for name in arm.joint_names:
        actuator = spec.add_actuator(name=f"lynx_qp_{name}", target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        actuator.set_to_velocity(kv=velocity_gain)
    return spec.compile()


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
