"""URDF arms: the chain from the root link to an end-effector link, read with the standard XML parser.

Read: <link name>, and per <joint>: name, type, <parent link>, <child link>, <origin xyz rpy>,
<axis xyz> (default 1 0 0, normalised), <limit lower upper velocity>, <mimic>. Never read:
meshes, inertias, visuals, collisions, transmissions; nothing is executed or fetched (no xacro,
no package:// lookups, no entity declarations).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from ..arm import DEFAULT_DQ_MAX, ArmSource, SerialArm
from ..exceptions import ArmFileError
from ..kinematics import Chain
from ._common import FloatArray, brief, chain_frames, numbers, read_text, rpy_matrix, transform
from ._common import names_list as _show

MOVABLE = ("revolute", "continuous", "prismatic")
SUPPORTED = (*MOVABLE, "fixed")
KNOWN = (*SUPPORTED, "floating", "planar")


def _parse(text: str, source: str) -> ET.Element:
    if "<!ENTITY" in text:
        raise ArmFileError(f"{source}: <!ENTITY>: entity declarations are not accepted in a URDF")
    try:
        root = ET.fromstring(text)
    except ET.ParseError as error:
        raise ArmFileError(f"{source}: not well-formed XML ({error})") from None
    if root.tag != "robot":
        raise ArmFileError(f"{source}: <{root.tag}>: the root element of a URDF must be <robot>")
    return root


class _Joint:
    """One <joint> element, checked."""

    def __init__(self, element: ET.Element, source: str, links: set[str]) -> None:
        self.name = element.get("name") or ""
        where = f"joint {brief(self.name)}"
        if not self.name:
            raise ArmFileError(f"{source}: <joint>: missing the name attribute")
        for tag in ("parent", "child", "origin", "axis", "limit", "mimic"):
            if len(element.findall(tag)) > 1:
                raise ArmFileError(f"{source}: {where} <{tag}>: given more than once; a joint has at most one")
        self.type = element.get("type") or ""
        if self.type not in KNOWN:
            raise ArmFileError(f"{source}: {where}: unknown type {self.type!r}; URDF joint types: {list(KNOWN)}")
        self.where = where
        self.element = element
        self.parent = self._link(element, "parent", source, links)
        self.child = self._link(element, "child", source, links)
        if self.parent == self.child:
            raise ArmFileError(f"{source}: {where}: parent and child are the same link {brief(self.child)}")

    def _link(self, element: ET.Element, tag: str, source: str, links: set[str]) -> str:
        node = element.find(tag)
        name = node.get("link") if node is not None else None
        if not name:
            raise ArmFileError(f'{source}: {self.where} <{tag}>: missing (a joint needs <{tag} link="..."/>)')
        if name not in links:
            raise ArmFileError(f"{source}: {self.where} <{tag} link={brief(name)}>: no such <link> in the file")
        return name

    def placement(self, source: str) -> FloatArray:
        origin = self.element.find("origin")
        xyz = numbers(source, f"{self.where} <origin xyz>", None if origin is None else origin.get("xyz"), 3, (0, 0, 0))
        rpy = numbers(source, f"{self.where} <origin rpy>", None if origin is None else origin.get("rpy"), 3, (0, 0, 0))
        return transform(rpy_matrix(*rpy), xyz)

    def axis(self, source: str) -> FloatArray:
        node = self.element.find("axis")
        axis = numbers(source, f"{self.where} <axis xyz>", None if node is None else node.get("xyz"), 3, (1, 0, 0))
        if np.linalg.norm(axis) < 1e-12:
            raise ArmFileError(f"{source}: {self.where} <axis xyz>: must be a non-zero vector; got {axis.tolist()}")
        return axis

    def limits(self, source: str) -> tuple[float, float, float]:
        """(lower, upper, speed) [rad or m, rad/s or m/s]: continuous joints are unlimited."""
        node = self.element.find("limit")
        if node is None and self.type != "continuous":
            raise ArmFileError(f"{source}: {self.where} <limit>: missing (required for {self.type} joints)")
        speed = DEFAULT_DQ_MAX
        if node is not None and node.get("velocity") is not None:
            speed = float(numbers(source, f"{self.where} <limit velocity>", node.get("velocity"), 1, ())[0])
            if speed <= 0:
                raise ArmFileError(f"{source}: {self.where} <limit velocity>: must be > 0 [rad/s or m/s]; got {speed}")
        if self.type == "continuous":
            return -np.inf, np.inf, speed
        assert node is not None
        for bound in ("lower", "upper"):
            if node.get(bound) is None:
                raise ArmFileError(
                    f"{source}: {self.where} <limit {bound}>: missing (a {self.type} joint's range, "
                    f"[{'m' if self.type == 'prismatic' else 'rad'}])"
                )
        lower = float(numbers(source, f"{self.where} <limit lower>", node.get("lower"), 1, ())[0])
        upper = float(numbers(source, f"{self.where} <limit upper>", node.get("upper"), 1, ())[0])
        if not lower < upper:
            raise ArmFileError(
                f"{source}: {self.where} <limit>: lower must be below upper; got lower={lower}, upper={upper}"
            )
        return lower, upper, speed


def load_urdf(path: Path, end_effector: str | None = None) -> SerialArm:
    """The arm of URDF file `path`: the chain from the root link to link `end_effector`.

    end_effector may be None only when the file has a single tip (one link that is no
    joint's parent). Fixed joints fold into the next placement; joints off the chain are
    ignored. Limits: <limit lower upper> [rad or m] (continuous: -inf, inf), <limit velocity>
    [rad/s or m/s] (absent: 2.0). Raises ArmFileError naming the file and the element.
    """
    source = str(path)
    root = _parse(read_text(path, "a URDF is XML text"), source)
    link_names = [node.get("name") or "" for node in root.findall("link")]
    if "" in link_names:
        raise ArmFileError(f"{source}: <link>: missing the name attribute")
    links = set(link_names)
    if not links:
        raise ArmFileError(f"{source}: <robot>: no <link> elements")
    if len(links) != len(link_names):
        twice = next(name for name in link_names if link_names.count(name) > 1)
        raise ArmFileError(f"{source}: link {brief(twice)}: defined more than once; link names must be unique")
    joints = [_Joint(node, source, links) for node in root.findall("joint")]
    if not joints:
        raise ArmFileError(f"{source}: <robot>: no <joint> elements (an arm needs at least one movable joint)")
    joint_names = [joint.name for joint in joints]
    if len(set(joint_names)) != len(joint_names):
        twice = next(name for name in joint_names if joint_names.count(name) > 1)
        raise ArmFileError(f"{source}: joint {brief(twice)}: defined more than once; joint names must be unique")
    parent_joint: dict[str, _Joint] = {}
    for joint in joints:
        if joint.child in parent_joint:
            other = parent_joint[joint.child].name
            raise ArmFileError(
                f"{source}: {joint.where} <child link={brief(joint.child)}>: that link is already the child of joint "
                f"{brief(other)}; a URDF is a tree"
            )
        parent_joint[joint.child] = joint
    roots = [name for name in link_names if name not in parent_joint]
    if not roots:
        raise ArmFileError(f"{source}: <robot>: no root link (every link is some joint's child: a loop)")
    base = roots[0]
    parents = {joint.parent for joint in joints}
    tips = [name for name in link_names if name not in parents and name != base]
    if end_effector is None:
        if len(tips) != 1:
            raise ArmFileError(
                f"{source}: end_effector: must be given, the file has {len(tips)} tip links; candidates: {_show(tips)}"
            )
        end_effector = tips[0]
    elif end_effector not in links:
        raise ArmFileError(
            f"{source}: end_effector: no link {brief(end_effector)} in the file; tip links: {_show(tips)}; "
            f"all links: {_show(link_names)}"
        )
    chain: list[_Joint] = []
    link = end_effector
    while link in parent_joint:
        joint = parent_joint[link]
        chain.append(joint)
        link = joint.parent
        if len(chain) > len(joints):  # unreachable for a tree; guards a malformed loop
            raise ArmFileError(f"{source}: {joint.where}: the joints form a loop")
    if link != base:
        raise ArmFileError(
            f"{source}: end_effector: link {brief(end_effector)} is not connected to the root link {brief(base)} "
            f"(its chain starts at link {brief(link)})"
        )
    chain.reverse()
    placements, axes, prismatic, lower, upper, speed = [], [], [], [], [], []
    names: list[str] = []
    carried = np.eye(4)
    links_on_chain: list[tuple[str, int, FloatArray]] = [(base, 0, carried)]  # (link, joints before it, pose)
    for joint in chain:
        if joint.type not in SUPPORTED:
            raise ArmFileError(
                f"{source}: {joint.where}: type {joint.type!r} on the chain from {brief(base)} to "
                f"{brief(end_effector)}; "
                f"supported: {list(SUPPORTED)}"
            )
        placement = joint.placement(source)
        if joint.type == "fixed":
            carried = carried @ placement
            links_on_chain.append((joint.child, len(names), carried))
            continue
        if joint.element.find("mimic") is not None:
            raise ArmFileError(f"{source}: {joint.where} <mimic>: a mimic joint on the chain is not supported")
        placements.append(carried @ placement)
        carried = np.eye(4)
        axes.append(joint.axis(source))
        prismatic.append(joint.type == "prismatic")
        low, high, limit = joint.limits(source)
        lower.append(low)
        upper.append(high)
        speed.append(limit)
        names.append(joint.name)
        links_on_chain.append((joint.child, len(names), carried))
    if not names:
        raise ArmFileError(
            f"{source}: end_effector: no movable joint between the root link {brief(base)} and link "
            f"{brief(end_effector)}"
        )
    placements.append(carried)
    return SerialArm.from_chain(
        Chain.make(placements, axes, prismatic),
        lower,
        upper,
        speed,
        name=root.get("name") or path.stem,
        joint_names=names,
        source=ArmSource(path, "urdf", end_effector, "link"),
        frames=chain_frames(links_on_chain, placements, end_effector),
    )
