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
from ._common import MAX_VALUE, FloatArray, brief, chain_frames, read_text, transform
from ._common import names_list as _show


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
    warnings: list[str] = []
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(lambda text: warnings.append(" ".join(str(text).split())))
    try:  # MuJoCo's warnings are collected, not printed nor logged to MUJOCO_LOG.TXT
        model = mujoco.MjModel.from_xml_path(str(path))
    except ValueError as error:
        message = " ".join(str(error).split())
        raise ArmFileError(f"{path}: MuJoCo cannot compile it: {message}") from None
    finally:
        mujoco.set_mju_user_warning(previous)
    if warnings:
        raise ArmFileError(f"{path}: MuJoCo warns while compiling it: {warnings[0]}")
    return model


def _check(source: str, where: str, values: Any) -> None:
    """Finite and within +-MAX_VALUE, or ArmFileError naming `where`."""
    array = np.asarray(values, dtype=np.float64)
    if not np.all(np.isfinite(array)):
        raise ArmFileError(f"{source}: {where}: must be finite; got {array.tolist()}")
    if np.any(np.abs(array) > MAX_VALUE):
        raise ArmFileError(f"{source}: {where}: each value must be within +-{MAX_VALUE:g}; got {array.tolist()}")


def _name(model: Any, kind: Any, index: int) -> str:
    import mujoco

    return mujoco.mj_id2name(model, kind, index) or ""


def load_mjcf(path: Path, end_effector: str | None = None) -> SerialArm:
    """The arm of MJCF file `path`: the chain from the world body to body or site `end_effector`.

    A site of that name is taken before a body of that name. end_effector may be None only
    when the model has a single leaf body and no sites (a site is usually the tool). Hinge
    joints [rad] and slide joints [m] with their range when limited (else -inf, inf); speed
    limits 2.0 (MJCF has none). Joints of other branches are ignored. MuJoCo's compiler
    warnings are errors. Raises ArmFileError naming the file and the element.
    """
    import mujoco

    source = str(path)
    model = compile_model(path)
    bodies = [_name(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in range(model.nbody)]
    sites = [_name(model, mujoco.mjtObj.mjOBJ_SITE, s) for s in range(model.nsite)]
    has_child = set(int(p) for p in model.body_parentid[1:])
    leaves = [bodies[b] or f"body {b}" for b in range(1, model.nbody) if b not in has_child]
    site = -1
    if model.njnt == 0:
        raise ArmFileError(f"{source}: <worldbody>: the model has no joints (an arm needs a hinge or slide joint)")
    if end_effector is None:
        if len(leaves) != 1 or model.nsite > 0:
            raise ArmFileError(
                f"{source}: end_effector: must be given, the model has {len(leaves)} leaf "
                f"bod{'y' if len(leaves) == 1 else 'ies'} and {model.nsite} site{'' if model.nsite == 1 else 's'}; "
                f"candidates: bodies {_show(leaves)}, sites {_show([s for s in sites if s])}"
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
            f"{source}: end_effector: no body or site {brief(end_effector)} in the model; bodies: "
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
    body_frames: dict[int, tuple[int, FloatArray]] = {}
    named: list[tuple[str, int, FloatArray]] = []
    for b in path_bodies:
        _check(source, f"body {brief(bodies[b])} pos", model.body_pos[b])
        _check(source, f"body {brief(bodies[b])} orientation (quat)", model.body_quat[b])
        carried = carried @ transform(_rotation(model.body_quat[b]), model.body_pos[b])
        for j in range(model.body_jntadr[b], model.body_jntadr[b] + model.body_jntnum[b]):
            name = _name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or f"joint{j}"
            kind_j = int(model.jnt_type[j])
            if kind_j not in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
                what = {int(mujoco.mjtJoint.mjJNT_FREE): "free", int(mujoco.mjtJoint.mjJNT_BALL): "ball"}[kind_j]
                raise ArmFileError(
                    f"{source}: joint {brief(name)} (body {brief(bodies[b])}): a {what} joint on the chain to "
                    f"{brief(str(end_effector))}; supported: hinge and slide"
                )
            axis = np.array(model.jnt_axis[j], dtype=np.float64)
            _check(source, f"joint {brief(name)} axis", axis)
            _check(source, f"joint {brief(name)} pos", model.jnt_pos[j])
            # a unit vector: MuJoCo's compiler normalises every axis and refuses a shorter one than 1e-14
            reference = float(model.qpos0[model.jnt_qposadr[j]])
            _check(source, f"joint {brief(name)} ref", reference)
            low, high = (float(x) for x in model.jnt_range[j])
            if (low, high) != (0.0, 0.0) and not low < high:
                raise ArmFileError(
                    f"{source}: joint {brief(name)} range: lower must be below upper; got {low:g} {high:g} "
                    f"(as compiled, [rad] or [m])"
                )
            _check(source, f"joint {brief(name)} range", model.jnt_range[j])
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
        if bodies[b]:
            body_frames[b] = (len(names), carried)
            named.append((bodies[b], len(names), carried))
    if site >= 0:
        _check(source, f"site {brief(sites[site])} pos", model.site_pos[site])
        _check(source, f"site {brief(sites[site])} orientation (quat)", model.site_quat[site])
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
    if len(set(names)) != len(names):
        raise ArmFileError(f"{source}: the chain's joint names repeat: {names}")
    for s in range(model.nsite):
        owner = int(model.site_bodyid[s])
        if sites[s] and owner in body_frames and s != site:
            k, C = body_frames[owner]
            named.append((sites[s], k, C @ transform(_rotation(model.site_quat[s]), model.site_pos[s])))
    placements.append(carried)
    return SerialArm.from_chain(
        Chain.make(placements, axes, prismatic),
        lower,
        upper,
        DEFAULT_DQ_MAX,
        name=path.stem,
        joint_names=names,
        source=ArmSource(path, "mjcf", end_effector, kind),
        frames=chain_frames(named, placements, end_effector),
    )
