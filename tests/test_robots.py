"""URDF and MJCF arms: FK and Jacobians against MuJoCo and a hand computation, names and limits."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import lynx_qp as lq
from lynx_qp.lynx import MJCF_FILE, URDF_FILE
from lynx_qp.mujoco_model import mjcf
from lynx_qp.robots.export import urdf

ARMS = Path(__file__).parents[1] / "examples" / "arms"
URDF_ARMS = {"panda.urdf": "panda_hand_tcp", "so_arm.urdf": "gripper_tip", "gantry.urdf": "tool"}


def _mujoco_of_urdf(path: Path) -> mujoco.MjModel:
    """MuJoCo's own compile of a URDF, fixed links kept as bodies (DESIGN.md's notes)."""
    text = path.read_text()
    extra = '<mujoco><compiler fusestatic="false" discardvisual="true" balanceinertia="true"/></mujoco>'
    close = text.index(">", text.index("<robot"))
    return mujoco.MjModel.from_xml_string(text[: close + 1] + extra + text[close + 1 :])


def _mujoco_pose_jacobian(
    model: mujoco.MjModel, arm: lq.SerialArm, q: np.ndarray, body: str | None = None, site: str | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo's pose (4, 4) and (6, n) Jacobian of a body or site, at q on the arm's joints."""
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    columns = []
    for name, value in zip(arm.joint_names, q, strict=True):
        joint = model.joint(name)
        data.qpos[joint.qposadr[0]] = value
        columns.append(int(joint.dofadr[0]))
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    T = np.eye(4)
    if site is not None:
        index = model.site(site).id
        mujoco.mj_jacSite(model, data, jacp, jacr, index)
        T[:3, :3], T[:3, 3] = data.site_xmat[index].reshape(3, 3), data.site_xpos[index]
    else:
        index = model.body(body).id
        mujoco.mj_jacBody(model, data, jacp, jacr, index)
        T[:3, :3], T[:3, 3] = data.xmat[index].reshape(3, 3), data.xpos[index]
    return T, np.vstack([jacp, jacr])[:, columns]


@pytest.mark.parametrize("name", sorted(URDF_ARMS))
def test_urdf_arm_equals_mujocos_compile_of_the_same_file(name: str, rng: np.random.Generator) -> None:
    arm = lq.load_arm(ARMS / name, end_effector=URDF_ARMS[name])
    model = _mujoco_of_urdf(ARMS / name)
    for q in arm.random_configurations(40, rng):
        T, J = _mujoco_pose_jacobian(model, arm, q, body=URDF_ARMS[name])
        np.testing.assert_allclose(arm.fk(q), T, rtol=0, atol=1e-10)
        np.testing.assert_allclose(arm.jacobian(q), J, rtol=0, atol=1e-10)


def test_mjcf_arm_equals_mujocos_kinematics(rng: np.random.Generator) -> None:
    arm = lq.load_arm(ARMS / "mixed_arm.xml", end_effector="tool")
    model = mujoco.MjModel.from_xml_path(str(ARMS / "mixed_arm.xml"))
    Q = arm.random_configurations(40, rng)
    for q in Q:
        T, J = _mujoco_pose_jacobian(model, arm, q, site="tool")
        np.testing.assert_allclose(arm.fk(q), T, rtol=0, atol=1e-10)
        np.testing.assert_allclose(arm.jacobian(q), J, rtol=0, atol=1e-10)
    body = lq.load_arm(ARMS / "mixed_arm.xml", end_effector="wrist")  # a body as the end effector
    for q in Q[:10]:
        T, J = _mujoco_pose_jacobian(model, body, q, body="wrist")
        np.testing.assert_allclose(body.fk(q), T, rtol=0, atol=1e-10)
        np.testing.assert_allclose(body.jacobian(q), J, rtol=0, atol=1e-10)


HAND_URDF = """<robot name="hand">
  <link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="e"/><link name="side"/>
  <joint name="slide" type="prismatic"><parent link="a"/><child link="b"/>
    <origin xyz="0.1 0.2 0.3" rpy="0.1 0.2 0.3"/><axis xyz="0 2 0"/><limit lower="-1" upper="1" velocity="0.5"/></joint>
  <joint name="spin" type="continuous"><parent link="b"/><child link="c"/>
    <origin xyz="0 0 0.4" rpy="-0.5 0 1.0"/><axis xyz="1 1 0"/></joint>
  <joint name="fix" type="fixed"><parent link="c"/><child link="d"/><origin xyz="0.3 0 0" rpy="0 0.7 0"/></joint>
  <joint name="tilt" type="revolute"><parent link="d"/><child link="e"/>
    <origin xyz="0 0.1 0"/><limit lower="-2" upper="2"/></joint>
  <joint name="branch" type="revolute"><parent link="b"/><child link="side"/><limit lower="-1" upper="1"/></joint>
</robot>
"""


def _hand_fk(q: np.ndarray) -> np.ndarray:
    """HAND_URDF's end-effector pose, multiplied out with scipy's rotations."""

    def origin(xyz: list[float], rpy: list[float]) -> np.ndarray:
        T = np.eye(4)
        T[:3, :3] = Rotation.from_euler("xyz", rpy).as_matrix()  # extrinsic x, y, z: Rz Ry Rx
        T[:3, 3] = xyz
        return T

    def turn(axis: list[float], angle: float) -> np.ndarray:
        T = np.eye(4)
        T[:3, :3] = Rotation.from_rotvec(np.array(axis) / np.linalg.norm(axis) * angle).as_matrix()
        return T

    shift = np.eye(4)
    shift[:3, 3] = [0.0, q[0], 0.0]
    return (
        origin([0.1, 0.2, 0.3], [0.1, 0.2, 0.3])
        @ shift
        @ origin([0, 0, 0.4], [-0.5, 0, 1.0])
        @ turn([1, 1, 0], q[1])
        @ origin([0.3, 0, 0], [0, 0.7, 0])
        @ origin([0, 0.1, 0], [0, 0, 0])
        @ turn([1, 0, 0], q[2])
    )


def test_urdf_arm_equals_a_hand_computation(tmp_path: Path, rng: np.random.Generator) -> None:
    path = tmp_path / "hand.urdf"
    path.write_text(HAND_URDF)
    arm = lq.load_arm(path, end_effector="e")
    assert arm.joint_names == ("slide", "spin", "tilt")
    np.testing.assert_array_equal(arm.prismatic, [True, False, False])
    np.testing.assert_array_equal(arm.q_min, [-1, -np.inf, -2])
    np.testing.assert_array_equal(arm.q_max, [1, np.inf, 2])
    np.testing.assert_array_equal(arm.dq_max, [0.5, 2.0, 2.0])
    h = 1e-6
    for q in rng.uniform(-1, 1, size=(30, 3)):
        np.testing.assert_allclose(arm.fk(q), _hand_fk(q), rtol=0, atol=1e-12)
        J = arm.jacobian(q)
        for i in range(3):  # columns against central differences of the hand computation
            step = np.zeros(3)
            step[i] = h
            plus, minus = _hand_fk(q + step), _hand_fk(q - step)
            np.testing.assert_allclose(J[:3, i], (plus[:3, 3] - minus[:3, 3]) / (2 * h), atol=1e-8)
            spin = (plus[:3, :3] - minus[:3, :3]) / (2 * h) @ _hand_fk(q)[:3, :3].T
            np.testing.assert_allclose(J[3:, i], [spin[2, 1], spin[0, 2], spin[1, 0]], atol=1e-8)


def test_panda_reads_names_and_limits_as_the_file_states_them() -> None:
    arm = lq.load_arm(ARMS / "panda.urdf", end_effector="panda_hand_tcp")
    assert arm.n == 7
    assert arm.joint_names == tuple(f"panda_joint{i}" for i in range(1, 8))
    np.testing.assert_array_equal(arm.q_min, [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973])
    np.testing.assert_array_equal(arm.q_max, [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973])
    np.testing.assert_array_equal(arm.dq_max, [2.175] * 4 + [2.61] * 3)
    # Franka's documented zero pose: flange at (0.088, 0, 0.926), TCP 0.1034 below, hand turned -pi/4
    T = arm.fk(np.zeros(7))
    np.testing.assert_allclose(T[:3, 3], [0.088, 0.0, 0.926 - 0.1034], atol=1e-12)
    np.testing.assert_allclose(T[:3, 2], [0.0, 0.0, -1.0], atol=1e-12)
    assert arm.source is not None and arm.source.format == "urdf" and arm.source.end_effector == "panda_hand_tcp"


def test_mjcf_reads_ranges_references_and_the_site() -> None:
    arm = lq.load_arm(ARMS / "mixed_arm.xml", end_effector="tool")
    assert arm.joint_names == ("lift", "yaw", "shoulder", "elbow", "wrist_pitch", "wrist_roll")
    np.testing.assert_array_equal(arm.prismatic, [True, False, False, False, False, False])
    np.testing.assert_array_equal(arm.q_min, [0.0, -2.5, -1.8, -1.8, -1.8, -3.0])
    np.testing.assert_array_equal(arm.q_max, [0.3, 2.5, 1.8, 1.8, 1.8, 3.0])
    np.testing.assert_array_equal(arm.dq_max, [2.0] * 6)
    assert arm.source is not None and arm.source.end_effector_kind == "site"


def test_the_lynx_as_urdf_and_mjcf_is_the_lynx(robot: lq.LynxArm, rng: np.random.Generator) -> None:
    assert URDF_FILE.read_text() == urdf(robot)  # the shipped files are what the exporters write
    assert MJCF_FILE.read_text() == mjcf(robot)
    Q = robot.random_configurations(500, rng)
    for arm in (lq.load_arm(URDF_FILE), lq.load_arm(MJCF_FILE, end_effector="end_effector")):
        assert arm.joint_names == robot.joint_names
        np.testing.assert_array_equal(arm.q_min, robot.q_min)
        np.testing.assert_array_equal(arm.q_max, robot.q_max)
        np.testing.assert_allclose(arm.fk(Q), robot.fk(Q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(arm.jacobian(Q), robot.jacobian(Q), rtol=0, atol=1e-12)
    np.testing.assert_allclose(robot.fk(np.zeros(5))[:3, 3], [0.255325, 0.0, 0.22225], atol=1e-12)


@pytest.mark.parametrize("name", [*sorted(URDF_ARMS), "mixed_arm.xml"])
def test_generated_model_of_a_file_arm_matches_it(name: str, rng: np.random.Generator) -> None:
    from lynx_qp.mujoco_model import END_EFFECTOR_SITE, build_model, site_jacobian

    arm = lq.load_arm(ARMS / name, end_effector=URDF_ARMS.get(name, "tool"))
    model = build_model(arm)
    data = mujoco.MjData(model)
    for q in arm.random_configurations(20, rng):
        np.testing.assert_allclose(arm.jacobian(q), site_jacobian(model, data, q, END_EFFECTOR_SITE), atol=1e-12)
        np.testing.assert_allclose(data.site_xpos[model.site(END_EFFECTOR_SITE).id], arm.fk(q)[:3, 3], atol=1e-12)


def _urdf(joints: str, links: str = "a b c") -> str:
    names = "".join(f'<link name="{name}"/>' for name in links.split())
    return f'<robot name="r">{names}{joints}</robot>'


GOOD_JOINT = '<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><limit lower="-1" upper="1"/></joint>'
URDF_CASES = {
    "malformed": ("<robot><link name='a'></robot>", "not well-formed XML (mismatched tag: line 1, column 24)"),
    "root element": ("<mujoco/>", "<mujoco>: the root element of a URDF must be <robot>"),
    "unknown end effector": (
        _urdf(GOOD_JOINT, "a b"),
        "end_effector: no link 'tool' in the file; tip links: ['b']; all links: ['a', 'b']",
    ),
    "not connected": (
        _urdf(
            GOOD_JOINT
            + '<joint name="j2" type="revolute"><parent link="c"/><child link="d"/><limit lower="-1" upper="1"/></joint>',
            "a b c d",
        ),
        "end_effector: link 'd' is not connected to the root link 'a' (its chain starts at link 'c')",
    ),
    "mimic": (
        _urdf(
            '<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><limit lower="-1" upper="1"/><mimic joint="x"/></joint>',
            "a b",
        ),
        "joint 'j1' <mimic>: a mimic joint on the chain is not supported",
    ),
    "floating": (
        _urdf('<joint name="j1" type="floating"><parent link="a"/><child link="b"/></joint>', "a b"),
        "joint 'j1': type 'floating' on the chain from 'a' to 'b'; supported: ['revolute', 'continuous', 'prismatic', 'fixed']",
    ),
    "planar": (
        _urdf('<joint name="j1" type="planar"><parent link="a"/><child link="b"/></joint>', "a b"),
        "joint 'j1': type 'planar' on the chain from 'a' to 'b'; supported: ['revolute', 'continuous', 'prismatic', 'fixed']",
    ),
    "zero axis": (
        _urdf(
            '<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/><limit lower="-1" upper="1"/></joint>',
            "a b",
        ),
        "joint 'j1' <axis xyz>: must be a non-zero vector; got [0.0, 0.0, 0.0]",
    ),
    "nan origin": (
        _urdf(
            '<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 nan 0"/><limit lower="-1" upper="1"/></joint>',
            "a b",
        ),
        "joint 'j1' <origin xyz>: must be finite; got '0 nan 0'",
    ),
    "inf rpy": (
        _urdf(
            '<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><origin rpy="inf 0 0"/><limit lower="-1" upper="1"/></joint>',
            "a b",
        ),
        "joint 'j1' <origin rpy>: must be finite; got 'inf 0 0'",
    ),
    "short xyz": (
        _urdf(
            '<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 1"/><limit lower="-1" upper="1"/></joint>',
            "a b",
        ),
        "joint 'j1' <origin xyz>: expected 3 numbers; got 2: '0 1'",
    ),
    "lower above upper": (
        _urdf(
            '<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><limit lower="1" upper="-1"/></joint>',
            "a b",
        ),
        "joint 'j1' <limit>: lower must be below upper; got lower=1.0, upper=-1.0",
    ),
    "no limit": (
        _urdf('<joint name="j1" type="prismatic"><parent link="a"/><child link="b"/></joint>', "a b"),
        "joint 'j1' <limit>: missing (required for prismatic joints)",
    ),
    "bad speed": (
        _urdf(
            '<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><limit lower="-1" upper="1" velocity="0"/></joint>',
            "a b",
        ),
        "joint 'j1' <limit velocity>: must be > 0 [rad/s or m/s]; got 0.0",
    ),
    "unknown link": (
        _urdf(
            '<joint name="j1" type="revolute"><parent link="a"/><child link="zz"/><limit lower="-1" upper="1"/></joint>',
            "a b",
        ),
        "joint 'j1' <child link='zz'>: no such <link> in the file",
    ),
    "two parents": (
        _urdf(
            GOOD_JOINT
            + '<joint name="j2" type="revolute"><parent link="c"/><child link="b"/><limit lower="-1" upper="1"/></joint>',
            "a b c",
        ),
        "joint 'j2' <child link='b'>: that link is already the child of joint 'j1'; a URDF is a tree",
    ),
    "entity": ('<!DOCTYPE r [<!ENTITY x "y">]><robot/>', "<!ENTITY>: entity declarations are not accepted in a URDF"),
    "no movable joint": (
        _urdf('<joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>', "a b"),
        "end_effector: no movable joint between the root link 'a' and link 'b'",
    ),
    "duplicate joint": (
        _urdf(GOOD_JOINT + GOOD_JOINT.replace('"b"', '"c"'), "a b c"),
        "joint 'j1': defined more than once; joint names must be unique",
    ),
    "duplicate link": (_urdf(GOOD_JOINT, "a b b"), "link 'b': defined more than once; link names must be unique"),
    "duplicate joint after another": (  # the name that repeats, not the first one
        _urdf(
            GOOD_JOINT.replace('"j1"', '"j0"').replace('"b"', '"d"') + GOOD_JOINT + GOOD_JOINT.replace('"b"', '"c"'),
            "a b c d",
        ),
        "joint 'j1': defined more than once; joint names must be unique",
    ),
    "a loop beside the root": (  # b and c each other's child: the walk from b never reaches a
        _urdf(
            '<joint name="j1" type="revolute"><parent link="c"/><child link="b"/><limit lower="-1" upper="1"/></joint>'
            '<joint name="j2" type="revolute"><parent link="b"/><child link="c"/><limit lower="-1" upper="1"/></joint>',
            "a b c",
        ),
        "joint 'j1': the joints form a loop",
    ),
    "two origins": (
        _urdf(
            '<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><origin/><origin/><limit lower="-1" upper="1"/></joint>',
            "a b",
        ),
        "joint 'j1' <origin>: given more than once; a joint has at most one",
    ),
    "own parent": (
        _urdf(
            '<joint name="j1" type="revolute"><parent link="a"/><child link="a"/><limit lower="-1" upper="1"/></joint>',
            "a b",
        ),
        "joint 'j1': parent and child are the same link 'a'",
    ),
    "missing lower": (
        _urdf(
            '<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><limit upper="1" velocity="1"/></joint>',
            "a b",
        ),
        "joint 'j1' <limit lower>: missing (a revolute joint's range, [rad])",
    ),
    "no joints": (_urdf("", "a"), "<robot>: no <joint> elements (an arm needs at least one movable joint)"),
    "huge origin": (
        _urdf(
            '<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><origin xyz="1e160 0 0"/><limit lower="-1" upper="1"/></joint>',
            "a b",
        ),
        "joint 'j1' <origin xyz>: each value must be within +-1000; got '1e160 0 0'",
    ),
    "huge axis": (
        _urdf(
            '<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1e308 1e308"/><limit lower="-1" upper="1"/></joint>',
            "a b",
        ),
        "joint 'j1' <axis xyz>: each value must be within +-1000; got '0 1e308 1e308'",
    ),
    "unknown type": (
        _urdf('<joint name="j1" type="hinge"><parent link="a"/><child link="b"/></joint>', "a b"),
        "joint 'j1': unknown type 'hinge'; URDF joint types: ['revolute', 'continuous', 'prismatic', 'fixed', 'floating', 'planar']",
    ),
}
END_EFFECTORS = {"unknown end effector": "tool", "not connected": "d", "a loop beside the root": "b"}


@pytest.mark.parametrize("case", sorted(URDF_CASES))
def test_bad_urdf_is_one_clear_error(case: str, tmp_path: Path) -> None:
    text, message = URDF_CASES[case]
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    with pytest.raises(lq.ArmFileError) as caught:
        lq.load_arm(path, end_effector=END_EFFECTORS.get(case))
    assert str(caught.value) == f"{path}: {message}"


def test_ambiguous_tip_lists_the_candidates() -> None:
    with pytest.raises(lq.ArmFileError) as caught:
        lq.load_arm(ARMS / "panda.urdf")
    assert str(caught.value) == (
        f"{ARMS / 'panda.urdf'}: end_effector: must be given, the file has 3 tip links; "
        "candidates: ['panda_hand_tcp', 'panda_leftfinger', 'panda_rightfinger']"
    )
    with pytest.raises(lq.ArmFileError) as caught:  # one leaf body, but a site: the site may be the tool
        lq.load_arm(ARMS / "mixed_arm.xml")
    assert str(caught.value) == (
        f"{ARMS / 'mixed_arm.xml'}: end_effector: must be given, the model has 1 leaf body and 1 site; "
        "candidates: bodies ['finger'], sites ['tool']"
    )
    with pytest.raises(lq.ArmFileError, match="the model has 1 leaf body and 7 sites"):
        lq.load_arm(MJCF_FILE)  # the shipped Lynx MJCF names its tool site end_effector
    single = lq.load_arm(URDF_FILE)  # one tip link: no name needed
    assert single.source is not None and single.source.end_effector == "end_effector"


MJCF_CASES = {
    "free joint": (
        '<mujoco><worldbody><body name="b"><freejoint name="f"/><geom size="0.1"/></body></worldbody></mujoco>',
        "b",
        "joint 'f' (body 'b'): a free joint on the chain to 'b'; supported: hinge and slide",
    ),
    "ball joint": (
        '<mujoco><worldbody><body name="b"><joint name="s" type="ball"/><geom size="0.1"/></body></worldbody></mujoco>',
        "b",
        "joint 's' (body 'b'): a ball joint on the chain to 'b'; supported: hinge and slide",
    ),
    "unknown end effector": (
        '<mujoco><worldbody><body name="b"><joint name="h"/><geom size="0.1"/><site name="s"/></body></worldbody></mujoco>',
        "tip",
        "end_effector: no body or site 'tip' in the model; bodies: ['b']; sites: ['s']",
    ),
    "no joint": (
        '<mujoco><worldbody><body name="b"><geom size="0.1"/></body></worldbody></mujoco>',
        "b",
        "<worldbody>: the model has no joints (an arm needs a hinge or slide joint)",
    ),
    "coupled": (
        '<mujoco><worldbody><body name="b"><joint name="h1"/><geom size="0.1"/><body name="c"><joint name="h2"/>'
        '<geom size="0.1"/></body></body></worldbody><equality><joint joint1="h1" joint2="h2"/></equality></mujoco>',
        "c",
        "equality 0 (unnamed): couples a joint of the chain to another (like a URDF mimic joint): not supported",
    ),
    "ambiguous": (
        '<mujoco><worldbody><body name="b"><joint name="h"/><geom size="0.1"/><site name="s"/>'
        '<body name="c"><geom size="0.1"/></body><body name="d"><geom size="0.1"/></body></body></worldbody></mujoco>',
        None,
        "end_effector: must be given, the model has 2 leaf bodies and 1 site; candidates: bodies ['c', 'd'], sites ['s']",
    ),
    "not mjcf": ("<robot/>", None, "not an MJCF file (no <mujoco> element)"),
    "nan axis": (
        '<mujoco><worldbody><body name="b"><joint name="h" axis="0 nan 1"/><geom size="0.1"/></body></worldbody></mujoco>',
        "b",
        "MuJoCo warns while compiling it: XML contains a 'NaN'. Please check it carefully.",
    ),
    "reversed range": (
        '<mujoco><compiler angle="radian"/><worldbody><body name="b"><joint name="h" range="1 -1"/><geom size="0.1"/>'
        "</body></worldbody></mujoco>",
        "b",
        "joint 'h' range: lower must be below upper; got 1 -1 (as compiled, [rad] or [m])",
    ),
    "huge position": (
        '<mujoco><worldbody><body name="b" pos="0 0 1e200"><joint name="h"/><geom size="0.1"/></body></worldbody></mujoco>',
        "b",
        "body 'b' pos: each value must be within +-1000; got [0.0, 0.0, 1e+200]",
    ),
}


@pytest.mark.parametrize("case", sorted(MJCF_CASES))
def test_bad_mjcf_is_one_clear_error(
    case: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capfd: pytest.CaptureFixture[str]
) -> None:
    text, end_effector, message = MJCF_CASES[case]
    path = tmp_path / "arm.xml"
    path.write_text(text)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(lq.ArmFileError) as caught:
        lq.load_arm(path, end_effector=end_effector)
    assert str(caught.value) == f"{path}: {message}"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["arm.xml"]  # no MUJOCO_LOG.TXT
    assert capfd.readouterr().err == ""  # MuJoCo's warnings are not printed


def test_mujocos_compile_errors_are_one_line(tmp_path: Path) -> None:
    path = tmp_path / "arm.xml"
    path.write_text('<mujoco><worldbody><body name="b"><joint name="h" range="1 -1"/></body></worldbody></mujoco>')
    with pytest.raises(lq.ArmFileError) as caught:
        lq.load_arm(path, end_effector="b")
    message = str(caught.value)
    assert message.startswith(f"{path}: MuJoCo cannot compile it: ") and "\n" not in message


@pytest.mark.parametrize("suffix", [".urdf", ".xml", ".yaml"])
def test_missing_and_binary_arm_files(suffix: str, tmp_path: Path) -> None:
    path = tmp_path / f"nothing{suffix}"
    with pytest.raises(lq.ArmFileError) as caught:
        lq.load_arm(path)
    assert str(caught.value) == f"{path}: cannot read arm file (No such file or directory)"
    path.write_bytes(b"\x89PNG\r\n\x1a\n\x00\xff\xfe")
    with pytest.raises(lq.ArmFileError, match="not a text file"):
        lq.load_arm(path)


def test_unknown_suffix_and_end_effector_of_a_dh_file(tmp_path: Path) -> None:
    with pytest.raises(lq.ArmFileError) as caught:
        lq.load_arm(tmp_path / "arm.stl")
    assert str(caught.value) == (
        f"{tmp_path / 'arm.stl'}: unknown arm file type '.stl'; accepted: .yaml (DH arm file), .yml (DH arm file), "
        ".urdf (URDF), .xml (MJCF)"
    )
    from lynx_qp.lynx import ARM_FILE

    with pytest.raises(
        lq.ArmFileError, match="a DH arm file's end effector is always its last DH frame; leave end_effector out"
    ):
        lq.load_arm(ARM_FILE, end_effector="tool")


@pytest.mark.parametrize("name", [*sorted(URDF_ARMS), "mixed_arm.xml"])
def test_frames_and_joint_points_equal_mujocos_anchors_and_axes(name: str, rng: np.random.Generator) -> None:
    """frames() (the joints' own frames) against MuJoCo's joint anchors and axes, every joint type."""
    arm = lq.load_arm(ARMS / name, end_effector=URDF_ARMS.get(name, "tool"))
    model = mujoco.MjModel.from_xml_path(str(ARMS / name)) if name.endswith(".xml") else _mujoco_of_urdf(ARMS / name)
    data = mujoco.MjData(model)
    for q in arm.random_configurations(20, rng):
        data.qpos[:] = model.qpos0
        for joint_name, value in zip(arm.joint_names, q, strict=True):
            data.qpos[model.joint(joint_name).qposadr[0]] = value
        mujoco.mj_kinematics(model, data)
        F = arm.frames(q)
        for k, joint_name in enumerate(arm.joint_names):
            joint = model.joint(joint_name).id
            np.testing.assert_allclose(F[k, :3, :3] @ arm.chain.axes[k], data.xaxis[joint], atol=1e-12)
            if not arm.prismatic[k]:  # a hinge's frame origin is its anchor
                np.testing.assert_allclose(F[k, :3, 3], data.xanchor[joint], atol=1e-12)
        points = arm.joint_positions(q)
        np.testing.assert_allclose(points[0], [0.0, 0.0, 0.0], atol=1e-12)  # drawn from the base origin
        np.testing.assert_allclose(points[-1], arm.fk(q)[:3, 3], atol=1e-15)
        np.testing.assert_allclose(F[-1], arm.fk(q), atol=1e-15)


EDGE_MJCF = """<mujoco><compiler angle="radian"/>
  <worldbody>
    <body name="carriage" pos="0.1 0 0.2">
      <joint name="rail" type="slide" axis="1 0 0" ref="0.1" range="-0.5 0.5"/>
      <geom size="0.05"/>
      <body name="tip" pos="0.3 0 0" euler="0.3 0 0">
        <joint name="spin" axis="0 1 1"/>
        <geom size="0.05"/>
        <site name="tip" pos="0.05 0.02 0"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def test_mjcf_slide_reference_unlimited_hinge_and_a_site_named_like_a_body(
    tmp_path: Path, rng: np.random.Generator
) -> None:
    path = tmp_path / "edge.xml"
    path.write_text(EDGE_MJCF)
    arm = lq.load_arm(path, end_effector="tip")  # the site, not the body of the same name
    assert arm.source is not None and arm.source.end_effector_kind == "site"
    np.testing.assert_array_equal(arm.q_min, [-0.5, -np.inf])
    np.testing.assert_array_equal(arm.q_max, [0.5, np.inf])
    model = mujoco.MjModel.from_xml_path(str(path))
    for q in rng.uniform(-0.5, 0.5, size=(20, 2)):
        T, J = _mujoco_pose_jacobian(model, arm, q, site="tip")
        np.testing.assert_allclose(arm.fk(q), T, rtol=0, atol=1e-12)
        np.testing.assert_allclose(arm.jacobian(q), J, rtol=0, atol=1e-12)


def test_unnamed_mjcf_joints_get_names_and_run_on_their_own_plant(tmp_path: Path) -> None:
    from lynx_qp.plants import MujocoPlant

    path = tmp_path / "unnamed.xml"
    path.write_text(
        '<mujoco><compiler angle="radian"/><worldbody><body name="a"><joint axis="0 0 1" range="-2 2"/>'
        '<geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.02"/><body name="b" pos="0.2 0 0">'
        '<joint axis="0 1 0" range="-2 2"/><geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.02"/></body></body></worldbody></mujoco>'
    )
    arm = lq.load_arm(path)
    assert arm.joint_names == ("joint0", "joint1")
    plant = MujocoPlant(arm, 0.01)
    q = plant.reset(np.array([0.1, 0.2]))
    for _ in range(20):
        q = plant.step(q, np.array([0.5, -0.5]))
    np.testing.assert_allclose(q, [0.2, 0.1], atol=1e-2)


def test_the_users_plant_drops_what_it_cannot_keep_and_sets_the_timestep(tmp_path: Path) -> None:
    from lynx_qp.plants import MujocoPlant

    text = (
        (ARMS / "mixed_arm.xml")
        .read_text()
        .replace(
            "</mujoco>",
            '<keyframe><key qpos="0.1 0 0.5 0.8 0.5 0 0.01"/></keyframe><sensor><jointpos joint="finger"/></sensor>'
            '<tendon><fixed name="t"><joint joint="finger" coef="1"/></fixed></tendon>'
            '<equality><joint joint1="finger" polycoef="0.01 0 0 0 0"/></equality></mujoco>',
        )
    )
    path = tmp_path / "busy.xml"
    path.write_text(text)
    arm = lq.load_arm(path, end_effector="tool")
    plant = MujocoPlant(arm, dt=0.003)  # 2 substeps of 1.5 ms, not the file's 2 ms
    model = plant.model
    assert (model.nkey, model.nsensor, model.ntendon, model.neq) == (0, 0, 0, 0)
    assert model.opt.timestep == pytest.approx(0.0015, abs=1e-15) and plant.substeps == 2
    assert model.nu == arm.n and all(model.actuator(i).name == f"lynx_qp_{n}" for i, n in enumerate(arm.joint_names))
    assert np.all(model.body_gravcomp == 1.0)


def test_limits_overridden_by_a_task_file_on_a_file_arm(tmp_path: Path) -> None:
    from lynx_qp.taskfile import load_task

    (tmp_path / "arm.urdf").write_text((ARMS / "gantry.urdf").read_text())
    task = tmp_path / "task.yaml"
    task.write_text(
        "robot: {file: arm.urdf, end_effector: tool}\nstart: [0, 0, 0, 0]\nduration: 0.1\nreference: {type: hold}\n"
        "limits: {q_min: [-0.2, -3, -1, -1], q_max: [0.3, 3, 1, 1]}\n"
    )
    robot = load_task(task)[0].robot
    np.testing.assert_array_equal(robot.q_min, [-0.2, -3, -1, -1])
    np.testing.assert_array_equal(robot.q_max, [0.3, 3, 1, 1])
    np.testing.assert_array_equal(robot.dq_max, [0.5, 2.0, 2.0, 1.5])  # the file's, kept
    assert robot.source is not None and robot.joint_names == ("rail", "turn", "lift", "bend")


def test_continuous_joint_with_a_speed_limit(tmp_path: Path) -> None:
    path = tmp_path / "c.urdf"
    path.write_text(
        _urdf(
            '<joint name="j1" type="continuous"><parent link="a"/><child link="b"/><limit effort="1" velocity="3"/></joint>',
            "a b",
        )
    )
    arm = lq.load_arm(path)
    assert (arm.q_min[0], arm.q_max[0], arm.dq_max[0]) == (-np.inf, np.inf, 3.0)


@pytest.mark.parametrize("name", [*sorted(URDF_ARMS), "mixed_arm.xml"])
def test_exported_urdf_of_every_file_arm_is_the_same_arm(name: str, tmp_path: Path, rng: np.random.Generator) -> None:
    arm = lq.load_arm(ARMS / name, end_effector=URDF_ARMS.get(name, "tool"))
    path = tmp_path / "again.urdf"
    path.write_text(urdf(arm))
    again = lq.load_arm(path)
    np.testing.assert_array_equal(again.prismatic, arm.prismatic)
    np.testing.assert_array_equal(again.q_min, arm.q_min)
    np.testing.assert_array_equal(again.q_max, arm.q_max)
    Q = arm.random_configurations(50, rng)
    np.testing.assert_allclose(again.fk(Q), arm.fk(Q), rtol=0, atol=1e-12)
