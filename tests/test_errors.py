"""Bad input: each raises the package's own error, with a message naming argument, value and rule."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp.qp import guide as g


@pytest.mark.parametrize(
    ("q", "message"),
    [
        ([0, 0, np.nan, 0, 0], "q must be finite; entry 2 is nan (in [ 0. 0. nan 0. 0.])"),
        (np.array([0, np.inf, 0, 0, 0]), "q must be finite; entry 1 is inf (in [ 0. inf 0. 0. 0.])"),
        ([0, 0, 0], "q must have shape (5,) or (6,), or (N, 5) / (N, 6) for a batch; got shape (3,)"),
        (np.zeros((2, 7)), "q must have shape (5,) or (6,), or (N, 5) / (N, 6) for a batch; got shape (2, 7)"),
        ("abc", "q must be an array of numbers; got 'abc'"),
    ],
)
def test_bad_configuration(robot: lq.LynxArm, q: object, message: str) -> None:
    for call in (robot.fk, robot.jacobian, robot.joint_positions):
        with pytest.raises(lq.InvalidInputError) as info:
            call(q)
        assert str(info.value) == message


@pytest.mark.parametrize(
    ("q", "message"),
    [
        ([0, 0, np.nan, 0, 0], "q must be finite; entry 2 is nan (in [ 0. 0. nan 0. 0.])"),
        (np.zeros((2, 5)), "q must have shape (5,) or (6,); got shape (2, 5)"),  # one configuration only
        ([0, 0, 0], "q must have shape (5,) or (6,); got shape (3,)"),
    ],
)
def test_bad_configuration_of_the_one_configuration_calls(robot: lq.LynxArm, q: object, message: str) -> None:
    with pytest.raises(lq.InvalidInputError) as info:
        robot.fk_jacobian(q)
    assert str(info.value) == message


def test_bad_configuration_in_batch(robot: lq.LynxArm) -> None:
    Q = np.zeros((4, 5))
    Q[3, 1] = -np.inf
    with pytest.raises(lq.InvalidInputError, match=re.escape("q must be finite; entry (3, 1) is -inf")):
        robot.jacobian(Q)


def test_errors_are_value_errors_of_the_family() -> None:
    assert issubclass(lq.InvalidInputError, lq.LynxQPError)
    assert issubclass(lq.InvalidInputError, ValueError)
    assert issubclass(lq.ArmFileError, lq.LynxQPError)


@pytest.mark.parametrize("joint", [6, -1, 2.0, True, "ee"])
def test_joint_index_out_of_range(robot: lq.LynxArm, joint: object) -> None:
    with pytest.raises(lq.InvalidInputError) as info:
        robot.jacobian(np.zeros(5), joint=joint)  # type: ignore[arg-type]
    assert str(info.value) == f"joint must be an integer from 0 to 5 or None; got {joint!r}"
    with pytest.raises(lq.InvalidInputError, match="joint must be an integer from 0 to 5"):
        lq.fk_velocity(robot, np.zeros(5), np.zeros(5), joint=joint)  # type: ignore[arg-type]


def test_velocity_arguments(robot: lq.LynxArm) -> None:
    with pytest.raises(lq.InvalidInputError, match=re.escape("dq must have shape (5,) or (6,); got shape (4,)")):
        lq.fk_velocity(robot, np.zeros(5), np.zeros(4))
    with pytest.raises(lq.InvalidInputError, match=re.escape("v must have shape (3,); got shape (2,)")):
        lq.ik_velocity(robot, np.zeros(5), [0, 0], [0, 0, 0])
    with pytest.raises(lq.InvalidInputError, match=re.escape("omega must be finite; entry 1 is inf")):
        lq.ik_velocity(robot, np.zeros(5), [0, 0, 0], [0, np.inf, 0])
    with pytest.raises(lq.InvalidInputError, match=re.escape("damping must be a finite number >= 0; got -1.0")):
        lq.dls_velocity(robot, np.zeros(5), [0, 0, 0], [0, 0, 0], damping=-1.0)


def test_serial_arm_constructor() -> None:
    with pytest.raises(lq.InvalidInputError, match=re.escape("dh must have shape (n, 4) with n >= 1")):
        lq.SerialArm(np.zeros((3, 3)), np.zeros(3), np.ones(3))
    with pytest.raises(
        lq.InvalidInputError,
        match=re.escape("q_min must be below q_max for every joint; joint 1 (q1) has q_min=2.0 >= q_max=1.0"),
    ):
        lq.SerialArm(np.zeros((2, 4)), [0, 2], [1, 1])
    with pytest.raises(lq.InvalidInputError, match=re.escape("dq_max must be positive and finite [rad/s]")):
        lq.SerialArm(np.zeros((2, 4)), [0, 0], [1, 1], dq_max=[1, 0])
    with pytest.raises(
        lq.InvalidInputError, match=re.escape("q_max must be a scalar or have shape (2,); got shape (3,)")
    ):
        lq.SerialArm(np.zeros((2, 4)), [0, 0], [1, 1, 1])


GOOD_JOINT = "{a: 0.1, alpha: pi/2, d: 0, q_min: -1, q_max: 1}"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("joints: [", "invalid YAML at line 1, column 10: expected the node content, but found '<stream end>'"),
        ("- 1\n- 2\n", "expected a mapping with keys ['joints', 'name', 'points']; got list"),
        ("name: x\n", "joints: expected a non-empty list of joints; got None"),
        ("joints: []\ncolour: red\n", "unknown key 'colour'; allowed keys: ['joints', 'name', 'points']"),
        ("joints:\n  - {a: 0.1, alpha: 0, d: 0, q_min: -1}\n", "joints[0]: missing key 'q_max'; required keys:"),
        ("joints:\n  - {a: 0.1, alpha: 0, d: 0, q_min: -1, q_max: 1, mass: 2}\n", "joints[0]: unknown key 'mass'"),
        (
            "joints:\n  - {a: 0.1, alpha: half, d: 0, q_min: -1, q_max: 1}\n",
            "joints[0].alpha: expected a number or an expression like 'pi/2', '-pi/2', '0.5*pi'; got 'half'",
        ),
        ("joints:\n  - {a: one, alpha: 0, d: 0, q_min: -1, q_max: 1}\n", "joints[0].a: expected a number; got 'one'"),
        (
            "joints:\n  - {a: 0.1, alpha: 0, d: 0, q_min: 1, q_max: -1}\n",
            "q_min must be below q_max for every joint; joint 0 (q0) has q_min=1.0 >= q_max=-1.0",
        ),
        (
            "joints:\n  - {a: 0.1, alpha: 0, d: 0, q_min: -1, q_max: 1, dq_max: -2}\n",
            "dq_max must be positive and finite [rad/s]",
        ),
        (
            f"joints:\n  - {GOOD_JOINT}\npoints:\n  - {{frame: 3}}\n",
            "points[0].frame: expected an integer from 0 to 1; got 3",
        ),
        (
            f"joints:\n  - {GOOD_JOINT}\npoints:\n  - {{frame: 1, offset: [0, 0]}}\n",
            "points[0].offset: expected a list of 3 numbers [m]; got [0, 0]",
        ),
    ],
)
def test_malformed_arm_file(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "arm.yaml"
    path.write_text(text)
    with pytest.raises(lq.ArmFileError) as info:
        lq.load_arm(path)
    assert str(info.value).startswith(f"{path}: ")
    assert message in str(info.value)


def test_missing_arm_file(tmp_path: Path) -> None:
    path = tmp_path / "nope.yaml"
    with pytest.raises(lq.ArmFileError, match=re.escape(f"{path}: cannot read arm file (No such file or directory)")):
        lq.load_arm(path)


def test_arm_file_angle_expressions(tmp_path: Path) -> None:
    path = tmp_path / "arm.yaml"
    path.write_text(
        "name: two\njoints:\n"
        "  - {a: 0.1, alpha: -pi/2, d: 0, offset: 0.5*pi, q_min: -pi, q_max: pi}\n"
        "  - {a: 0.2, alpha: 2pi/3, d: 0.1, q_min: -1, q_max: 1, dq_max: 3}\n"
    )
    arm = lq.load_arm(path)
    np.testing.assert_allclose(arm.dh, [[0.1, -np.pi / 2, 0, np.pi / 2], [0.2, 2 * np.pi / 3, 0.1, 0]])
    np.testing.assert_allclose(arm.q_min, [-np.pi, -1])
    np.testing.assert_allclose(arm.dq_max, [2.0, 3.0])
    assert arm.name == "two" and arm.joint_names == ("q0", "q1")


def test_arm_files_read_yaml_12_floats(tmp_path: Path) -> None:
    path = tmp_path / "arm.yaml"
    path.write_text("joints:\n  - {a: 1e-1, alpha: 0, d: 0, q_min: -3, q_max: 3}\n")
    assert lq.load_arm(path).dh[0, 0] == 0.1


def test_the_library_refuses_what_task_files_refuse() -> None:
    """One set of checks: all-zero weights, a dt over 1 s, complex numbers, no generator."""
    robot = lq.lynx()
    controller = lq.QPController(robot, 1.0)  # the longest period task files take
    q = np.zeros(5)
    with pytest.raises(lq.InvalidInputError, match=r"^weights: at least one axis must have a weight > 0"):
        controller.solve(q, [0.01, 0.0, 0.0], weights=[0] * 6)
    with pytest.raises(lq.InvalidInputError, match=r"^weights: at least one axis must have a weight > 0"):
        lq.QPController(robot, weights=[0] * 6)
    with pytest.raises(lq.InvalidInputError, match=r"^q must be real numbers; got complex values"):
        robot.fk(np.zeros(5) + 1j)
    with pytest.raises(lq.InvalidInputError, match=r"^rng must be a numpy.random.Generator"):
        robot.random_configurations(3)


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_the_compiled_checks_say_what_the_checks_say(robot: lq.LynxArm, bad: float) -> None:
    """float64 arrays take the compiled path, whose checks (q, twist_ff, the target) end in the
    same one-line messages as the Python checks'; nothing of the step is kept."""
    controller = lq.QPController(robot)
    q = np.zeros(5)
    q[1] = bad
    target = robot.fk(np.zeros(5))
    for call in (lambda: controller.solve(q, np.zeros(3)), lambda: controller.track(q, target)):
        with pytest.raises(lq.InvalidInputError, match=re.escape(f"q must be finite; entry 1 is {bad}")):
            call()
    ff = np.zeros(6)
    ff[4] = bad
    with pytest.raises(lq.InvalidInputError, match=re.escape(f"twist_ff must be finite; entry 4 is {bad}")):
        controller.track(np.zeros(5), target, ff)
    far = target.copy()
    far[2, 3] = 2e3
    with pytest.raises(lq.InvalidInputError, match=re.escape("target's position must be within 1000 m")):
        controller.track(np.zeros(5), far)
    assert np.isnan(controller._guide.state[g.HELD_TARGET : g.HELD_TARGET + 16]).all()  # no bad target was remembered
    controller._guide.state[g.NEAR] = 0.3
    with pytest.raises(lq.InvalidInputError):
        controller.solve(q, np.zeros(3))
    assert controller._guide.state[g.NEAR] == 0.3  # a refused call leaves the step's state as it was


def test_solve_refuses_a_command_beyond_what_task_files_accept(robot: lq.LynxArm) -> None:
    """|v|, |omega| over 1000 m/s, rad/s (the task files' bound) is refused on both paths, in the
    same words; 999 m/s is taken (and limited by the joint speeds)."""
    q = np.full(5, 0.1)
    for solver in ("compiled", "daqp"):
        controller = lq.QPController(robot, solver=solver)
        with pytest.raises(lq.InvalidInputError, match=re.escape("v must be within 1000 m/s of 0 on each axis")):
            controller.solve(q, np.array([1e300, 0.0, 0.0]))
        with pytest.raises(lq.InvalidInputError, match=re.escape("omega must be within 1000 rad/s of 0 on each")):
            controller.solve(q, np.zeros(3), np.array([0.0, 0.0, -5e3]))
        assert np.all(np.abs(controller.solve(q, np.array([999.0, 0.0, 0.0])).dq) <= robot.dq_max)


@pytest.mark.parametrize("solver", ["compiled", "daqp"])
def test_solve_names_the_command_and_its_unit_on_either_path(robot: lq.LynxArm, solver: str) -> None:
    """The general path (fast=False) checks v and omega itself: the same words as the compiled
    path's boundary; exactly 1000 is within the bound; omega's entry 0 is in rad/s."""
    controller = lq.QPController(robot, solver=solver)
    q = np.full(5, 0.1)
    with pytest.raises(lq.InvalidInputError) as info:
        controller.solve(q, [0.0, 0.0])
    assert str(info.value) == "v must have shape (3,); got shape (2,)"
    with pytest.raises(lq.InvalidInputError) as info:
        controller.solve(q, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0])
    assert str(info.value) == "omega must have shape (3,); got shape (4,)"
    with pytest.raises(lq.InvalidInputError) as info:
        controller.solve(q, np.zeros(3), np.array([-1000.5, 0.0, 0.0]))
    assert str(info.value) == ("omega must be within 1000 rad/s of 0 on each axis (as task files); entry 0 is -1000.5")
    with pytest.raises(lq.InvalidInputError) as info:
        controller.solve(q, np.array([1000.0, 0.0, 1000.5]), np.zeros(3))  # 1000: not the one named
    assert str(info.value) == "v must be within 1000 m/s of 0 on each axis (as task files); entry 2 is 1000.5"
    edge = controller.solve(q, np.array([1000.0, 0.0, 0.0]), np.array([0.0, -1000.0, 0.0]))
    assert np.all(np.abs(edge.dq) <= robot.dq_max + 1e-12)


_JOINT = {"a": 0.1, "alpha": 0, "d": 0.2, "q_min": -1, "q_max": 1}
_ANGLE = "a number or an expression like 'pi/2', '-pi/2', '0.5*pi'"


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({}, "arm: joints: expected a non-empty list of joints; got None"),
        ([], "arm: expected a mapping with keys ['joints', 'name', 'points']; got list"),
        ({"joints": {}}, "arm: joints: expected a non-empty list of joints; got {}"),
        ({"joints": []}, "arm: joints: expected a non-empty list of joints; got []"),
        (
            {"joints": [5]},
            "arm: joints[0]: expected a mapping with keys "
            "['a', 'alpha', 'd', 'dq_max', 'name', 'offset', 'q_max', 'q_min']; got 5",
        ),
        ({"joints": [_JOINT | {"a": "pi"}]}, "arm: joints[0].a: expected a number; got 'pi'"),
        ({"joints": [_JOINT | {"d": "pi/2"}]}, "arm: joints[0].d: expected a number; got 'pi/2'"),
        ({"joints": [_JOINT, _JOINT | {"d": True}]}, "arm: joints[1].d: expected a number; got True"),
        ({"joints": [_JOINT | {"offset": "x"}]}, f"arm: joints[0].offset: expected {_ANGLE}; got 'x'"),
        ({"joints": [_JOINT | {"q_min": "x"}]}, f"arm: joints[0].q_min: expected {_ANGLE}; got 'x'"),
        ({"joints": [_JOINT | {"q_max": False}]}, f"arm: joints[0].q_max: expected {_ANGLE}; got False"),
        ({"joints": [_JOINT | {"dq_max": "pi"}]}, "arm: joints[0].dq_max: expected a number; got 'pi'"),
        ({"joints": [_JOINT | {"alpha": "pi/0"}]}, f"arm: joints[0].alpha: expected {_ANGLE}; got 'pi/0'"),
    ],
)
def test_each_arm_table_key_is_checked_as_a_length_or_an_angle(data: object, message: str) -> None:
    from lynx_qp.robots.dh import arm_from_dict

    with pytest.raises(lq.ArmFileError) as raised:
        arm_from_dict(data)
    assert str(raised.value) == message


def test_an_arm_tables_angles_and_defaults() -> None:
    from lynx_qp.robots.dh import arm_from_dict

    arm = arm_from_dict({"joints": [_JOINT | {"alpha": "pi/2", "offset": "-0.5*pi", "q_min": "-pi", "q_max": "pi/2"}]})
    np.testing.assert_allclose(arm.dh, [[0.1, np.pi / 2, 0.2, -np.pi / 2]], rtol=1e-15)
    assert list(arm.q_min) == [-np.pi] and list(arm.q_max) == [np.pi / 2]
    assert list(arm.dq_max) == [2.0] and arm.joint_names == ("q0",) and arm.name == "arm"


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_a_pose_farther_than_1000_m_on_any_one_axis_is_refused_and_1000_is_allowed(axis: int) -> None:
    from lynx_qp._checks import as_pose as _as_pose

    far = np.eye(4)
    far[axis, 3] = -1000.5
    with pytest.raises(lq.InvalidInputError) as caught:
        _as_pose("target", far)
    assert str(caught.value) == (
        f"target's position must be within 1000 m of the base on each axis; got {far[:3, 3].tolist()}"
    )
    edge = np.eye(4)
    edge[:3, 3] = [1000.0, -1000.0, 1000.0]
    assert _as_pose("target", edge) is edge
    np.testing.assert_array_equal(_as_pose("target", edge.tolist()), edge)  # a nested list: checked the same


@pytest.mark.parametrize("solver", ["compiled", "daqp"])
def test_solve_refuses_a_batch_of_configurations_on_either_path(robot: lq.LynxArm, solver: str) -> None:
    controller = lq.QPController(robot, solver=solver)
    with pytest.raises(lq.InvalidInputError) as caught:
        controller.solve(np.zeros((2, 5)), np.zeros(3))
    assert str(caught.value) == "q must have shape (5,) or (6,); got shape (2, 5)"
    with pytest.raises(lq.InvalidInputError) as caught:
        controller.solve(np.zeros((2, 5)).tolist(), np.zeros(3))
    assert str(caught.value) == "q must have shape (5,) or (6,); got shape (2, 5)"
