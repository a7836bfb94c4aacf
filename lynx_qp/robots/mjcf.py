"""MJCF arms: compiled by MuJoCo's own compiler, the chain from the world to a body or site.

MuJoCo resolves defaults, orientations (quat, euler, axisangle, xyaxes, zaxis), includes and
frames; the compiled model's body placements (body_pos, body_quat), joint anchors and axes
(jnt_pos, jnt_axis, in the body frame), references (qpos0) and ranges give the chain. A body
turns about each hinge's axis through its anchor, in the joints' order, by qpos - qpos0;
the references fold into the placements, so the arm's q is MuJoCo's qpos.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..arm import DEFAULT_DQ_MAX, ArmSource, SerialArm
from ..exceptions import ArmFileError
from ..kinematics import Chain
from ._common import FloatArray, read_text, transform


def _show(names: list[str], most: int = 40) -> str:
    listed = ", ".join(repr(name) for name in names[:most])
    return f"[{listed}{', ...' if len(names) > most else ''}]"


def _rotation(quat: FloatArray) -> FloatArray:
    import mujoco

    matrix = np.empty(9)
    mujoco.mju_quat2Mat(matrix, np.asarray(quat, dtype=np.float64))
    return matrix.reshape(3, 3)


def _axis_angle(axis: FloatArray, angle: float) -> FloatArray:
    """Rotation (3, 3) by `angle` [rad] about the unit `axis`."""
    K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * (K @ K)


def _translation(offset: FloatArray) -> FloatArray:
    return transform(np.eye(3), offset)


def compile_model(path: Path) -> Any:
    """MuJoCo's model of MJCF file `path`, or ArmFileError with MuJoCo's message."""
    import mujoco

    text = read_text(path, "an MJCF is XML text")
    if "<mujoco" not in text:
        raise ArmFileError(f"{path}: not an MJCF file (no <mujoco> element)")
    try:
        return mujoco.MjModel.from_xml_path(str(path))
    except ValueError as error:
        message = " ".join(str(error).split())
        raise ArmFileError(f"{path}: MuJoCo cannot compile it: {message}") from None


def _name(model: Any, kind: Any, index: int) -> str:
    import mujoco

    return mujoco.mj_id2name(model, kind, index) or ""


def load_mjcf(path: Path, end_effector: str | None = None) -> SerialArm:
    """The arm of MJCF file `path`: the chain from the world body to body or site `end_effector`.

    A site of that name is taken before a body of that name. end_effector may be None only
    when the model has a single leaf body. Hinge joints [rad] and slide joints [m] with their
    range when limited (else -inf, inf); speed limits 2.0 (MJCF has none). Joints of other
    branches are ignored. Raises ArmFileError naming the file and the element.
    """
    import mujoco

    source = str(path)
    model = compile_model(path)
    bodies = [_name(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in range(model.nbody)]
    sites = [_name(model, mujoco.mjtObj.mjOBJ_SITE, s) for s in range(model.nsite)]
    has_child = set(int(p) for p in model.body_parentid[1:])
    leaves = [bodies[b] or f"body {b}" for b in range(1, model.nbody) if b not in has_child]
    site = -1
    if end_effector is None:
        if len(leaves) != 1:
            raise ArmFileError(
                f"{source}: end_effector: must be given, the model has {len(leaves)} leaf bodies; candidates: "
                f"bodies {_show(leaves)}, sites {_show([s for s in sites if s])}"
            )
        body = next(b for b in range(1, model.nbody) if b not in has_child)
        kind, end_effector = "body", bodies[body] or None
    elif end_effector in sites:
        site = sites.index(end_effector)
        body = int(model.site_bodyid[site])
        kind = "site"
    elif end_effector in bodies[1:]:
        body = bodies.index(end_effector, 1)
        kind = "body"
    else:
        raise ArmFileError(
            f"{source}: end_effector: no body or site {end_effector!r} in the model; bodies: "
            f"{_show([b for b in bodies[1:] if b])}; sites: {_show([s for s in sites if s])}"
        )
    path_bodies = []
    b = body
    while b != 0:
        path_bodies.append(b)
        b = int(model.body_parentid[b])
    path_bodies.reverse()
    on_chain: set[int] = set()
    placements, axes, prismatic, lower, upper, names = [], [], [], [], [], []
    carried = np.eye(4)
    for b in path_bodies:
        carried = carried @ transform(_rotation(model.body_quat[b]), model.body_pos[b])
        for j in range(model.body_jntadr[b], model.body_jntadr[b] + model.body_jntnum[b]):
            name = _name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or f"joint{j}"
            kind_j = int(model.jnt_type[j])
            if kind_j not in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
                what = {int(mujoco.mjtJoint.mjJNT_FREE): "free", int(mujoco.mjtJoint.mjJNT_BALL): "ball"}[kind_j]
                raise ArmFileError(
                    f"{source}: joint {name!r} (body {bodies[b]!r}): a {what} joint on the chain to {end_effector!r}; "
                    f"supported: hinge and slide"
                )
            axis = np.array(model.jnt_axis[j], dtype=np.float64)
            if np.linalg.norm(axis) < 1e-12:
                raise ArmFileError(f"{source}: joint {name!r}: axis must be a non-zero vector; got {axis.tolist()}")
            axis = axis / np.linalg.norm(axis)
            reference = float(model.qpos0[model.jnt_qposadr[j]])
            if kind_j == mujoco.mjtJoint.mjJNT_HINGE:
                anchor = np.array(model.jnt_pos[j], dtype=np.float64)
                placements.append(
                    carried @ _translation(anchor) @ transform(_axis_angle(axis, -reference), np.zeros(3))
                )
                carried = _translation(-anchor)
            else:
                placements.append(carried @ _translation(-reference * axis))
                carried = np.eye(4)
            axes.append(axis)
            prismatic.append(kind_j == mujoco.mjtJoint.mjJNT_SLIDE)
            limited = bool(model.jnt_limited[j])
            lower.append(float(model.jnt_range[j, 0]) if limited else -np.inf)
            upper.append(float(model.jnt_range[j, 1]) if limited else np.inf)
            names.append(name)
            on_chain.add(j)
    if site >= 0:
        carried = carried @ transform(_rotation(model.site_quat[site]), model.site_pos[site])
    if not names:
        raise ArmFileError(f"{source}: end_effector: no hinge or slide joint between the world and {end_effector!r}")
    for e in range(model.neq):
        if (
            model.eq_type[e] == mujoco.mjtEq.mjEQ_JOINT
            and {int(model.eq_obj1id[e]), int(model.eq_obj2id[e])} & on_chain
        ):
            raise ArmFileError(
                f"{source}: equality {e} ({_name(model, mujoco.mjtObj.mjOBJ_EQUALITY, e) or 'unnamed'}): couples a "
                f"joint of the chain to another (like a URDF mimic joint): not supported"
            )
    for i, (low, high) in enumerate(zip(lower, upper, strict=True)):
        if not low < high:
            raise ArmFileError(f"{source}: joint {names[i]!r} range: lower must be below upper; got {low} {high}")
    if len(set(names)) != len(names):
        raise ArmFileError(f"{source}: the chain's joint names repeat: {names}")
    placements.append(carried)
    return SerialArm.from_chain(
        Chain.make(placements, axes, prismatic),
        lower,
        upper,
        DEFAULT_DQ_MAX,
        name=path.stem,
        joint_names=names,
        source=ArmSource(path, "mjcf", end_effector, kind),
    )
