"""Arm files read word for word: the DH table's messages (each key named as written, the
default source and name), where a DH file says it came from, and the message helpers the
URDF and MJCF loaders share."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp.arm import ArmSource
from lynx_qp.robots.dh import arm_from_dict

JOINT_KEYS = "['a', 'alpha', 'd', 'dq_max', 'name', 'offset', 'q_max', 'q_min']"


def _joint(**changes: Any) -> dict[str, Any]:
    joint: dict[str, Any] = {"a": 0.1, "alpha": 0.0, "d": 0.0, "q_min": -1.0, "q_max": 1.0}
    joint.update(changes)
    return joint


def _message(data: Any, source: str | None = "arm.yaml") -> str:
    with pytest.raises(lq.ArmFileError) as caught:
        if source is None:
            arm_from_dict(data)
        else:
            arm_from_dict(data, source=source)
    return str(caught.value)


def test_an_arm_table_without_a_source_is_called_arm() -> None:
    assert _message({"joints": []}, source=None) == "arm: joints: expected a non-empty list of joints; got []"


def test_an_arm_table_without_a_name_is_named_arm() -> None:
    assert arm_from_dict({"joints": [_joint()]}).name == "arm"


@pytest.mark.parametrize("joints", [5, "a b", {"a": 1}])
def test_joints_that_are_no_list_are_refused(joints: Any) -> None:
    assert _message({"joints": joints}) == f"arm.yaml: joints: expected a non-empty list of joints; got {joints!r}"


def test_a_joint_that_is_no_mapping_lists_the_keys() -> None:
    assert _message({"joints": [_joint(), 7]}) == (
        f"arm.yaml: joints[1]: expected a mapping with keys {JOINT_KEYS}; got 7"
    )


@pytest.mark.parametrize("key", ["a", "d", "offset", "q_min", "q_max", "dq_max"])
def test_a_word_for_a_number_names_its_key(key: str) -> None:
    allowed = (
        "a number or an expression like 'pi/2', '-pi/2', '0.5*pi'"
        if key in ("offset", "q_min", "q_max")
        else "a number"
    )
    assert _message({"joints": [_joint(**{key: "wide"})]}) == (
        f"arm.yaml: joints[0].{key}: expected {allowed}; got 'wide'"
    )


@pytest.mark.parametrize("key", ["a", "d", "dq_max"])
def test_lengths_and_speeds_take_no_pi_expression(key: str) -> None:
    assert _message({"joints": [_joint(**{key: "pi/2"})]}) == (
        f"arm.yaml: joints[0].{key}: expected a number; got 'pi/2'"
    )


@pytest.mark.parametrize("points", [5, "frame", {"frame": 1}, []])
def test_points_that_are_no_list_are_refused(points: Any) -> None:
    assert _message({"joints": [_joint()], "points": points}) == (
        f"arm.yaml: points: expected a non-empty list of {{frame, offset}}; got {points!r}"
    )


@pytest.mark.parametrize(
    "entry", [5, "frame", {"frame": 1, "offset": [0, 0, 0], "colour": "red"}, {"offset": [0.0, 0.0, 0.0]}]
)
def test_a_point_must_be_a_mapping_of_frame_and_offset(entry: Any) -> None:
    assert _message({"joints": [_joint()], "points": [{"frame": 0}, entry]}) == (
        f"arm.yaml: points[1]: expected a mapping with keys 'frame' and 'offset'; got {entry!r}"
    )


@pytest.mark.parametrize("frame", [True, False, 1.0, 3, -1])
def test_a_points_frame_is_an_integer_in_range(frame: Any) -> None:
    assert _message({"joints": [_joint(), _joint()], "points": [{"frame": frame}]}) == (
        f"arm.yaml: points[0].frame: expected an integer from 0 to 2; got {frame!r}"
    )


@pytest.mark.parametrize("value", ["far", "pi/2"])
def test_a_points_offset_entry_is_a_length(value: str) -> None:
    data = {"joints": [_joint()], "points": [{"frame": 1, "offset": [0.0, value, 0.0]}]}
    assert _message(data) == f"arm.yaml: points[0].offset[1]: expected a number; got {value!r}"


def test_a_dh_file_says_where_it_came_from(tmp_path: Path) -> None:
    path = tmp_path / "two.yaml"
    path.write_text("joints:\n  - {a: 0.1, alpha: 0, d: 0, q_min: -1, q_max: 1}\n")
    arm = lq.load_arm(path)
    assert arm.source == ArmSource(path, "yaml")
    assert (arm.source.path, arm.source.format, arm.source.end_effector) == (path, "yaml", None)


def _mjcf(tmp_path: Path, body: str = "", joint: str = "") -> Path:
    path = tmp_path / "arm.xml"
    path.write_text(
        f'<mujoco><compiler angle="radian"/><worldbody><body name="b" {body}><joint name="h" {joint}/>'
        '<geom size="0.1"/></body></worldbody></mujoco>'
    )
    return path


@pytest.mark.parametrize(
    ("body", "joint", "message"),
    [
        ('pos="0 0 inf"', "", "body 'b' pos: must be finite; got [0.0, 0.0, inf]"),
        ("", 'ref="inf"', "joint 'h' ref: must be finite; got inf"),
        ("", 'pos="0 0 inf"', "joint 'h' pos: must be finite; got [0.0, 0.0, inf]"),
        ("", 'range="-inf 1"', "joint 'h' range: must be finite; got [-inf, 1.0]"),
        ("", 'ref="1e300"', "joint 'h' ref: each value must be within +-1000; got 1e+300"),
        ("", 'range="-1e300 1"', "joint 'h' range: each value must be within +-1000; got [-1e+300, 1.0]"),
        ('pos="0 0 1000.000001"', "", "body 'b' pos: each value must be within +-1000; got [0.0, 0.0, 1000.000001]"),
        # MuJoCo warns of a NaN in the XML (an error here) but normalises inf into one
        ('quat="inf 0 0 1"', "", "body 'b' orientation (quat): must be finite; got [nan, 0.0, 0.0, 0.0]"),
        ("", 'axis="inf 0 1"', "joint 'h' axis: must be finite; got [nan, 0.0, 0.0]"),
    ],
)
def test_mjcf_values_out_of_range_are_named(tmp_path: Path, body: str, joint: str, message: str) -> None:
    path = _mjcf(tmp_path, body, joint)
    with pytest.raises(lq.ArmFileError) as caught:
        lq.load_arm(path, "b")
    assert str(caught.value) == f"{path}: {message}"


def test_a_site_end_effectors_bad_orientation_is_named(tmp_path: Path) -> None:
    path = _mjcf(tmp_path)
    path.write_text(
        path.read_text().replace('<geom size="0.1"/>', '<geom size="0.1"/><site name="tip" quat="inf 0 0 1"/>')
    )
    with pytest.raises(lq.ArmFileError) as caught:
        lq.load_arm(path, "tip")
    assert str(caught.value) == f"{path}: site 'tip' orientation (quat): must be finite; got [nan, 0.0, 0.0, 0.0]"


def test_an_mjcf_value_of_exactly_the_limit_is_accepted(tmp_path: Path) -> None:
    arm = lq.load_arm(_mjcf(tmp_path, 'pos="0 0 1000"', 'range="-1000 1000"'), "b")
    np.testing.assert_array_equal(arm.chain.placements[0][:3, 3], [0.0, 0.0, 1000.0])
    np.testing.assert_array_equal((arm.q_min, arm.q_max), ([-1000.0], [1000.0]))


def test_mujocos_compile_error_is_kept_word_for_word(tmp_path: Path) -> None:
    path = tmp_path / "arm.xml"
    path.write_text('<mujoco><worldbody><body name="b"><joint name="h" range="1 -1"/></body></worldbody></mujoco>')
    with pytest.raises(lq.ArmFileError) as caught:
        lq.load_arm(path, "b")
    assert str(caught.value) == (
        f"{path}: MuJoCo cannot compile it: Error: mass and inertia of moving bodies must be larger than "
        "mjMINVAL Element name 'b', id 1, line 1"
    )


def test_loading_an_mjcf_puts_back_the_users_warning_handler(tmp_path: Path) -> None:
    import mujoco

    def mine(text: str) -> None:
        pass

    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(mine)
    try:
        lq.load_arm(_mjcf(tmp_path), "b")
        assert mujoco.get_mju_user_warning() is mine
    finally:
        mujoco.set_mju_user_warning(previous)


def test_a_hinge_reference_about_a_tilted_axis_is_mujocos_kinematics(tmp_path: Path) -> None:
    import mujoco

    path = tmp_path / "tilted.xml"
    path.write_text(
        '<mujoco><compiler angle="radian"/><worldbody><body name="b" pos="0.1 0 0.2">'
        '<joint name="h" axis="1 0.3 1" ref="0.7" pos="0.02 0.01 0"/><geom size="0.1"/>'
        '<site name="tip" pos="0.3 0.1 0.05"/></body></worldbody></mujoco>'
    )
    arm = lq.load_arm(path, "tip")
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    for q in (0.7, 0.0, -1.2):
        data.qpos[0] = q
        mujoco.mj_kinematics(model, data)
        np.testing.assert_allclose(arm.fk(np.array([q]))[:3, 3], data.site_xpos[0], rtol=0, atol=1e-12)
        np.testing.assert_allclose(arm.fk(np.array([q]))[:3, :3].ravel(), data.site_xmat[0], rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    ("suffix", "what"),
    [(".xml", "an MJCF is XML text"), (".urdf", "a URDF is XML text"), (".yaml", "an arm file is YAML text")],
)
def test_an_arm_file_that_is_no_text_says_what_it_should_be(tmp_path: Path, suffix: str, what: str) -> None:
    path = tmp_path / f"arm{suffix}"
    path.write_bytes(b"<mujoco>\xff\xfe</mujoco>")
    with pytest.raises(lq.ArmFileError) as caught:
        lq.load_arm(path)
    assert str(caught.value) == f"{path}: not a text file (invalid UTF-8); {what}"
    path.write_bytes(b"<mujoco>\x00</mujoco>")
    with pytest.raises(lq.ArmFileError) as caught:
        lq.load_arm(path)
    assert str(caught.value) == f"{path}: not a text file (it holds NUL bytes); {what}"


def _urdf(joints: str, links: str = "a b", name: str = ' name="r"') -> str:
    return f"<robot{name}>" + "".join(f'<link name="{link}"/>' for link in links.split()) + joints + "</robot>"


def _urdf_joint(inner: str, kind: str = "revolute", name: str = ' name="j1"') -> str:
    return f'<joint{name} type="{kind}">{inner}</joint>'


PC = '<parent link="a"/><child link="b"/>'
LIMIT = '<limit lower="-1" upper="1"/>'
MORE_URDF_CASES = {
    "no joint name": (_urdf(_urdf_joint(PC + LIMIT, name="")), "<joint>: missing the name attribute"),
    "empty joint name": (_urdf(_urdf_joint(PC + LIMIT, name=' name=""')), "<joint>: missing the name attribute"),
    "two parents": (
        _urdf(_urdf_joint(PC + '<parent link="a"/>' + LIMIT)),
        "joint 'j1' <parent>: given more than once; a joint has at most one",
    ),
    "two children": (
        _urdf(_urdf_joint(PC + '<child link="b"/>' + LIMIT)),
        "joint 'j1' <child>: given more than once; a joint has at most one",
    ),
    "two axes": (
        _urdf(_urdf_joint(PC + "<axis/><axis/>" + LIMIT)),
        "joint 'j1' <axis>: given more than once; a joint has at most one",
    ),
    "two limits": (
        _urdf(_urdf_joint(PC + LIMIT + LIMIT)),
        "joint 'j1' <limit>: given more than once; a joint has at most one",
    ),
    "two mimics": (
        _urdf(_urdf_joint(PC + LIMIT + '<mimic joint="x"/><mimic joint="x"/>')),
        "joint 'j1' <mimic>: given more than once; a joint has at most one",
    ),
    "no type": (
        _urdf(_urdf_joint(PC + LIMIT, kind="")),
        "joint 'j1': unknown type ''; URDF joint types: ['revolute', 'continuous', 'prismatic', 'fixed', 'floating', "
        "'planar']",
    ),
    "no parent": (
        _urdf(_urdf_joint('<child link="b"/>' + LIMIT)),
        "joint 'j1' <parent>: missing (a joint needs <parent link=\"...\"/>)",
    ),
    "no child": (
        _urdf(_urdf_joint('<parent link="a"/>' + LIMIT)),
        "joint 'j1' <child>: missing (a joint needs <child link=\"...\"/>)",
    ),
    "parent without link": (
        _urdf(_urdf_joint('<parent/><child link="b"/>' + LIMIT)),
        "joint 'j1' <parent>: missing (a joint needs <parent link=\"...\"/>)",
    ),
    "unknown parent": (
        _urdf(_urdf_joint('<parent link="zz"/><child link="b"/>' + LIMIT)),
        "joint 'j1' <parent link='zz'>: no such <link> in the file",
    ),
    "rpy word": (
        _urdf(_urdf_joint(PC + '<origin rpy="0 x 0"/>' + LIMIT)),
        "joint 'j1' <origin rpy>: expected 3 numbers; got '0 x 0'",
    ),
    "short axis": (
        _urdf(_urdf_joint(PC + '<axis xyz="1 0"/>' + LIMIT)),
        "joint 'j1' <axis xyz>: expected 3 numbers; got 2: '1 0'",
    ),
    "revolute without limit": (_urdf(_urdf_joint(PC)), "joint 'j1' <limit>: missing (required for revolute joints)"),
    "prismatic without upper": (
        _urdf(_urdf_joint(PC + '<limit lower="-1"/>', kind="prismatic")),
        "joint 'j1' <limit upper>: missing (a prismatic joint's range, [m])",
    ),
    "revolute without upper": (
        _urdf(_urdf_joint(PC + '<limit lower="-1"/>')),
        "joint 'j1' <limit upper>: missing (a revolute joint's range, [rad])",
    ),
    "lower word": (
        _urdf(_urdf_joint(PC + '<limit lower="x" upper="1"/>')),
        "joint 'j1' <limit lower>: expected a number; got 'x'",
    ),
    "two uppers": (
        _urdf(_urdf_joint(PC + '<limit lower="-1" upper="1 2"/>')),
        "joint 'j1' <limit upper>: expected a number; got 2: '1 2'",
    ),
    "huge lower": (
        _urdf(_urdf_joint(PC + '<limit lower="-2000" upper="1"/>')),
        "joint 'j1' <limit lower>: each value must be within +-1000; got '-2000'",
    ),
    "equal bounds": (
        _urdf(_urdf_joint(PC + '<limit lower="1" upper="1"/>')),
        "joint 'j1' <limit>: lower must be below upper; got lower=1.0, upper=1.0",
    ),
    "negative speed": (
        _urdf(_urdf_joint(PC + '<limit lower="-1" upper="1" velocity="-2"/>')),
        "joint 'j1' <limit velocity>: must be > 0 [rad/s or m/s]; got -2.0",
    ),
    "speed word": (
        _urdf(_urdf_joint(PC + '<limit lower="-1" upper="1" velocity="fast"/>')),
        "joint 'j1' <limit velocity>: expected a number; got 'fast'",
    ),
    "continuous at speed zero": (
        _urdf(_urdf_joint(PC + '<limit velocity="0"/>', kind="continuous")),
        "joint 'j1' <limit velocity>: must be > 0 [rad/s or m/s]; got 0.0",
    ),
    "link without name": ('<robot><link/><link name="b"/></robot>', "<link>: missing the name attribute"),
    "no links": ("<robot></robot>", "<robot>: no <link> elements"),
    "a loop": (
        _urdf(_urdf_joint(PC + LIMIT) + _urdf_joint('<parent link="b"/><child link="a"/>' + LIMIT, name=' name="j2"')),
        "<robot>: no root link (every link is some joint's child: a loop)",
    ),
    "a long link name": (
        _urdf(_urdf_joint(f'<parent link="a"/><child link="{"x" * 70}"/>' + LIMIT)),
        f"joint 'j1' <child link='{'x' * 57}...'>: no such <link> in the file",
    ),
    "a long number list": (
        _urdf(_urdf_joint(PC + f'<origin xyz="{"1 " * 45}"/>' + LIMIT)),
        f"joint 'j1' <origin xyz>: expected 3 numbers; got 45: '{('1 ' * 45)[:77]}...'",
    ),
}


@pytest.mark.parametrize("case", sorted(MORE_URDF_CASES))
def test_more_bad_urdfs_are_one_clear_error(case: str, tmp_path: Path) -> None:
    text, message = MORE_URDF_CASES[case]
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    with pytest.raises(lq.ArmFileError) as caught:
        lq.load_arm(path)
    assert str(caught.value) == f"{path}: {message}"


def test_a_urdfs_defaults_name_axis_and_speed(tmp_path: Path) -> None:
    path = tmp_path / "plain.urdf"
    spin = _urdf_joint(
        '<parent link="b"/><child link="c"/><limit velocity="0.5"/>', kind="continuous", name=' name="j2"'
    )
    path.write_text(_urdf(_urdf_joint(PC + LIMIT) + spin, "a b c", name=""))
    arm = lq.load_arm(path)
    assert arm.name == "plain" and arm.joint_names == ("j1", "j2")
    np.testing.assert_array_equal(arm.chain.axes, [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    np.testing.assert_array_equal(arm.dq_max, [2.0, 0.5])
    np.testing.assert_array_equal((arm.q_min, arm.q_max), ([-1.0, -np.inf], [1.0, np.inf]))
    assert arm.source == ArmSource(path, "urdf", "c", "link")
    path.write_text(_urdf(_urdf_joint(PC, kind="continuous"), name=""))  # a continuous joint needs no <limit>
    arm = lq.load_arm(path)
    np.testing.assert_array_equal((arm.q_min, arm.q_max, arm.dq_max), ([-np.inf], [np.inf], [2.0]))


def _mjcf_file(tmp_path: Path, worldbody: str, name: str = "arm") -> Path:
    path = tmp_path / f"{name}.xml"
    path.write_text(f'<mujoco><compiler angle="radian"/><worldbody>{worldbody}</worldbody></mujoco>')
    return path


BODY_B = '<body name="b"><joint name="h"/><geom size="0.1"/></body>'
MORE_MJCF_CASES = {
    "an empty range": (
        '<body name="b"><joint name="h" range="0.5 0.5"/><geom size="0.1"/></body>',
        "b",
        "joint 'h' range: lower must be below upper; got 0.5 0.5 (as compiled, [rad] or [m])",
    ),
    "a far site": (
        '<body name="b"><joint name="h"/><geom size="0.1"/><site name="s" pos="0 0 1e200"/></body>',
        "s",
        "site 's' pos: each value must be within +-1000; got [0.0, 0.0, 1e+200]",
    ),
    "no joint on the chain": (
        BODY_B + '<body name="c"><geom size="0.1"/></body>',
        "c",
        "end_effector: no hinge or slide joint between the world and 'c'",
    ),
    "a joint named like an unnamed one": (
        '<body name="a"><joint name="joint1"/><geom size="0.1"/><body name="c"><joint/><geom size="0.1"/></body></body>',
        "c",
        "the chain's joint names repeat: ['joint1', 'joint1']",
    ),
    "two leaves, one unnamed": (
        '<body><joint name="h"/><geom size="0.1"/></body><body name="c"><geom size="0.1"/></body>',
        None,
        "end_effector: must be given, the model has 2 leaf bodies and 0 sites; candidates: bodies ['body 1', 'c'], "
        "sites []",
    ),
}


@pytest.mark.parametrize("case", sorted(MORE_MJCF_CASES))
def test_more_bad_mjcfs_are_one_clear_error(case: str, tmp_path: Path) -> None:
    worldbody, end_effector, message = MORE_MJCF_CASES[case]
    path = _mjcf_file(tmp_path, worldbody)
    with pytest.raises(lq.ArmFileError) as caught:
        lq.load_arm(path, end_effector)
    assert str(caught.value) == f"{path}: {message}"


def test_an_mjcfs_single_leaf_body_is_its_end_effector(tmp_path: Path) -> None:
    path = _mjcf_file(tmp_path, BODY_B, name="one")
    arm = lq.load_arm(path)
    assert (arm.name, arm.joint_names) == ("one", ("h",))
    assert arm.source == ArmSource(path, "mjcf", "b", "body")
    np.testing.assert_array_equal(arm.dq_max, [2.0])
    assert lq.load_arm(path, "b").source == ArmSource(path, "mjcf", "b", "body")


def test_an_unnamed_leaf_body_is_an_end_effector_without_a_name(tmp_path: Path) -> None:
    path = _mjcf_file(tmp_path, '<body><joint name="h"/><geom size="0.1"/></body>')
    assert lq.load_arm(path).source == ArmSource(path, "mjcf", None, "body")


def test_the_generated_model_takes_its_options(robot: lq.LynxArm) -> None:
    from lynx_qp.mujoco_model import build_model, mjcf

    model = build_model(robot, velocity_gain=3.5, gravity=True, timestep=0.005)
    assert model.opt.timestep == 0.005 and model.opt.gravity.tolist() == [0.0, 0.0, -9.81]
    names = [f"lynx_qp_{name}" for name in robot.joint_names]
    assert [model.actuator(i).name for i in range(model.nu)] == names
    np.testing.assert_array_equal(model.actuator_gainprm[:, 0], np.full(5, 3.5))
    np.testing.assert_array_equal(model.actuator_biasprm[:, 2], np.full(5, -3.5))  # force = kv (ctrl - qvel)
    np.testing.assert_array_equal(model.actuator_trnid[:, 0], np.arange(5))
    text = mjcf(robot, velocity_gain=3.5)
    assert (
        '\n  <actuator>\n    <velocity name="lynx_qp_base_yaw" joint="base_yaw" kv="3.5"/>\n'
        '    <velocity name="lynx_qp_shoulder_pitch" joint="shoulder_pitch" kv="3.5"/>\n'
    ) in text
    plain = build_model(robot)
    assert (plain.nu, plain.opt.timestep, plain.opt.gravity.tolist()) == (0, 0.002, [0.0, 0.0, 0.0])


def test_the_generated_model_marks_points_limits_and_links(robot: lq.LynxArm, tmp_path: Path) -> None:
    import mujoco

    from lynx_qp.mujoco_model import build_model

    model = build_model(robot)
    sites = [model.site(i).name for i in range(model.nsite)]
    assert sites == ["point0", "point1", "point2", "point3", "point4", "point5", "end_effector"]
    np.testing.assert_array_equal(model.site_bodyid, [0, 1, 2, 3, 4, 5, 5])
    assert model.jnt_limited.all()
    np.testing.assert_array_equal(model.jnt_range, np.column_stack([robot.q_min, robot.q_max]))
    kinds = model.geom_type.tolist()  # the base, then a capsule per link, a sphere where a link has no length
    assert kinds == [mujoco.mjtGeom.mjGEOM_CYLINDER] + [
        mujoco.mjtGeom.mjGEOM_SPHERE if np.linalg.norm(robot.chain.placements[j + 1][:3, 3]) < 1e-9
        else mujoco.mjtGeom.mjGEOM_CAPSULE
        for j in range(5)
    ]  # fmt: skip
    assert mujoco.mjtGeom.mjGEOM_SPHERE in kinds and mujoco.mjtGeom.mjGEOM_CAPSULE in kinds
    np.testing.assert_array_equal(model.geom_size[1:, 0], np.full(5, 0.012))
    path = tmp_path / "spin.urdf"
    spin = _urdf_joint('<parent link="b"/><child link="c"/>', kind="continuous", name=' name="j&quot;2"')
    path.write_text(_urdf(_urdf_joint(PC + LIMIT) + spin, "a b c", name=' name="my &quot;arm&quot;"'))
    unlimited = build_model(lq.load_arm(path))
    assert unlimited.jnt_limited.tolist() == [True, False]
    assert [unlimited.joint(i).name for i in range(2)] == ["j1", 'j"2']
    assert unlimited.names.split(b"\0")[0] == b'my "arm"'  # the model's name comes first


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("a: 1e-3", 0.001), ("a: 1e3", 1000.0), ("a: 1E3", 1000.0), ("a: -2e+2", -200.0), ("a: .5e+1", 5.0),
        ("a: 3.", 3.0), ("a: 1_000.5", 1000.5), ("a: +.inf", np.inf), ("a: -.Inf", -np.inf),
    ],
)  # fmt: skip
def test_yaml_reads_numbers_as_yaml_1_2_does(text: str, value: float) -> None:
    from lynx_qp._yaml import parse

    read = parse(text, "f.yaml", ValueError)["a"]
    assert isinstance(read, float) and read == value


def test_yaml_keeps_integers_and_words_what_they_are() -> None:
    from lynx_qp._yaml import parse

    read = parse("a: 12\nb: 1e3x\nc: .NaN\nd: true", "f.yaml", ValueError)
    assert (read["a"], read["b"], read["d"]) == (12, "1e3x", True) and isinstance(read["a"], int)
    assert np.isnan(read["c"])


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("a: [1, 2", "invalid YAML at line 1, column 9: expected ',' or ']', but got '<stream end>'"),
        ("a: 1\nb: 2\na: 3", "invalid YAML: duplicate key 'a' (line 3); each key may appear once"),
        ("a:\n  b: 1\n  b: 2", "invalid YAML: duplicate key 'b' (line 3); each key may appear once"),
        ("x: {1: a, 1: b}", "invalid YAML: duplicate key 1 (line 1); each key may appear once"),
        ("? [1]\n: 2", "invalid YAML at line 1, column 3: found unhashable key"),
        ("? [1]\n: 2\na: 1\na: 2", "invalid YAML: duplicate key 'a' (line 4); each key may appear once"),
        (
            "a: \x07",
            'invalid YAML: unacceptable character #x0007: special characters are not allowed in "<unicode string>", '
            "position 3",
        ),
        ("- " * 3000 + "1", "invalid YAML: nested too deeply (more levels than any task or arm file needs)"),
    ],
)
def test_yaml_errors_name_the_file_the_place_and_the_problem(text: str, message: str) -> None:
    from lynx_qp._yaml import parse

    with pytest.raises(KeyError) as caught:
        parse(text, "f.yaml", KeyError)
    assert caught.value.args == (f"f.yaml: {message}",)


def test_a_folder_is_no_readable_text_file(tmp_path: Path) -> None:
    from lynx_qp._text import read_file_text

    with pytest.raises(LookupError) as caught:
        read_file_text(tmp_path, "task file", "a task file is YAML", LookupError)
    assert caught.value.args == (f"{tmp_path}: cannot read task file (Is a directory)",)
    (tmp_path / "t.yaml").write_bytes(b"a: \xc3\xa9\n")
    assert read_file_text(tmp_path / "t.yaml", "task file", "a task file is YAML", LookupError) == "a: é\n"


def test_an_attributes_text_is_shown_whole_up_to_80_characters_and_its_limit_is_inclusive() -> None:
    from lynx_qp.robots._common import numbers

    eighty = "1 2 " + "x" * 76
    with pytest.raises(lq.ArmFileError) as caught:
        numbers("f.urdf", "<origin xyz>", eighty, 3, (0.0, 0.0, 0.0))
    assert str(caught.value) == f"f.urdf: <origin xyz>: expected 3 numbers; got {eighty!r}"
    longer = eighty + "y"
    with pytest.raises(lq.ArmFileError) as caught:
        numbers("f.urdf", "<origin xyz>", longer, 3, (0.0, 0.0, 0.0))
    assert str(caught.value) == f"f.urdf: <origin xyz>: expected 3 numbers; got {longer[:77] + '...'!r}"
    np.testing.assert_array_equal(numbers("f.urdf", "<origin xyz>", "1000 -1000 0", 3, (0.0, 0.0, 0.0)), [1e3, -1e3, 0])
    with pytest.raises(lq.ArmFileError, match=r"each value must be within \+-1000; got '1000.001 0 0'$"):
        numbers("f.urdf", "<origin xyz>", "1000.001 0 0", 3, (0.0, 0.0, 0.0))
    absent = numbers("f.urdf", "<origin xyz>", None, 3, (0.0, 1.0, 2.0))
    assert absent.dtype == np.float64 and absent.tolist() == [0.0, 1.0, 2.0]


def test_a_urdf_joint_without_an_origin_or_its_xyz_sits_at_its_parents_origin(tmp_path: Path) -> None:
    path = tmp_path / "arm.urdf"
    path.write_text(
        '<robot name="r"><link name="a"/><link name="b"/><link name="c"/>'
        '<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><limit lower="-1" upper="1"/></joint>'
        '<joint name="j2" type="revolute"><parent link="b"/><child link="c"/><origin rpy="0 0 0.5"/>'
        '<limit lower="-1" upper="1"/></joint></robot>'
    )
    arm = lq.load_arm(path, "c")
    placements = arm.chain.placements
    np.testing.assert_array_equal(placements[0], np.eye(4))  # no origin: the identity
    np.testing.assert_array_equal(placements[1][:3, 3], np.zeros(3))  # rpy only: no translation
    np.testing.assert_allclose(
        placements[1][:3, :3], [[np.cos(0.5), -np.sin(0.5), 0], [np.sin(0.5), np.cos(0.5), 0], [0, 0, 1]]
    )
    np.testing.assert_array_equal(arm.chain.axes, [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])  # URDF's default axis


def test_a_name_is_shown_whole_up_to_60_characters() -> None:
    from lynx_qp.robots._common import brief

    assert brief("n" * 60) == repr("n" * 60)
    assert brief("n" * 61) == repr("n" * 57 + "...")
    assert brief("abcdef", most=5) == repr("ab...")


def test_load_arm_names_a_missing_file_ending_and_a_non_string_end_effector(tmp_path: Path) -> None:
    bare = tmp_path / "arm"
    bare.write_text("")
    with pytest.raises(lq.ArmFileError) as caught:
        lq.load_arm(bare)
    assert str(caught.value).startswith(f"{bare}: unknown arm file type '(no ending)'; accepted: ")
    with pytest.raises(lq.ArmFileError) as caught:
        lq.load_arm(Path(__file__).parents[1] / "examples" / "arms" / "panda.urdf", 5)  # type: ignore[arg-type]
    assert str(caught.value).endswith("panda.urdf: end_effector: must be a name (a string); got 5")
