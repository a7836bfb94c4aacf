"""Task files: the schema, the scenario built from a file, and the errors of malformed files."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp.cli import main
from lynx_qp.controllers import PinvController
from lynx_qp.taskfile import load_task
from lynx_qp.trajectories import Circle, JointVelocity, Line, Waypoints

TASKS = Path(__file__).resolve().parent.parent / "tasks"
GOOD = "duration: 1\nreference: {type: hold}\n"

# (file name, text or None for "does not exist", the exact error line after "error: <file>: ")
MALFORMED = [
    (
        "top_unknown.yaml",
        GOOD + "foo: 1\n",
        "foo: unknown key; accepted keys: ['name', 'robot', 'tool', 'start', 'dt', 'duration', 'reference', 'weights', 'controller', 'limits', 'plant', 'benchmark']",
    ),
    (
        "nested_unknown.yaml",
        "duration: 1\nreference: {type: circle, center: [0.2, 0, 0.2], radius: 0.03, period: 5, spin: 2}\n",
        "reference.spin: unknown key; accepted keys: ['type', 'orientation', 'center', 'radius', 'normal', 'period']",
    ),
    (
        "controller_unknown.yaml",
        GOOD + "controller: {type: qp, lambda: 2}\n",
        "controller.lambda: unknown key; accepted keys: ['type', 'closed_loop', 'gain', 'feedforward', 'damping', 'solver', 'position_gain', 'rest', 'guide', 'frame', 'posture', 'scaling']",
    ),
    ("wrong_type.yaml", "duration: one\nreference: {type: hold}\n", "duration: must be a number; got 'one'"),
    ("bool_type.yaml", GOOD + "controller: {closed_loop: 1}\n", "controller.closed_loop: must be true or false; got 1"),
    (
        "guide_type.yaml",
        GOOD + "controller: {guide: 'off'}\n",
        "controller.guide: must be true, false or a mapping with keys ['weight', 'gain', 'release', 'engage', 'follow']; got 'off'",
    ),
    (
        "guide_null.yaml",
        GOOD + "controller: {guide: null}\n",
        "controller.guide: must be true, false or a mapping with keys ['weight', 'gain', 'release', 'engage', 'follow']; got None",
    ),
    (
        "guide_of_dls.yaml",
        GOOD + "controller: {type: dls, guide: false}\n",
        "controller.guide: not an option of controller type 'dls'; its keys: ['type', 'closed_loop', 'gain', 'feedforward', 'damping']",
    ),
    ("negative_dt.yaml", GOOD + "dt: -0.01\n", "dt: must be > 0; got -0.01"),
    ("short_weights.yaml", GOOD + "weights: [1, 1, 1]\n", "weights: must hold exactly 6 entries; got [1, 1, 1]"),
    ("negative_weight.yaml", GOOD + "weights: [1, 1, 1, 0, -1, 0]\n", "weights[4]: must be >= 0; got -1"),
    (
        "radius_zero.yaml",
        "duration: 1\nreference: {type: circle, center: [0.2, 0, 0.2], radius: 0, period: 5}\n",
        "reference.radius: must be > 0; got 0",
    ),
    (
        "normal_zero.yaml",
        "duration: 1\nreference: {type: circle, center: [0.2, 0, 0.2], radius: 0.1, normal: [0, 0, 0], period: 5}\n",
        "reference.normal: must be a non-zero vector; got [0, 0, 0]",
    ),
    (
        "center_short.yaml",
        "duration: 1\nreference: {type: circle, center: [0.2, 0], radius: 0.1, period: 5}\n",
        "reference.center: must hold exactly 3 entries; got [0.2, 0]",
    ),
    (
        "times_decreasing.yaml",
        "duration: 1\nreference: {type: waypoints, points: [[0.2, 0, 0.2], [0.2, 0.1, 0.2]], times: [2, 1]}\n",
        "reference.times: must be strictly increasing [s]; times[1] = 1.0 follows 2.0; got [2, 1]",
    ),
    (
        "times_count.yaml",
        "duration: 1\nreference: {type: waypoints, points: [[0.2, 0, 0.2], [0.2, 0.1, 0.2]], times: [2]}\n",
        "reference.times: must hold one time per point (2 points) [s]; got [2]",
    ),
    (
        "start_length.yaml",
        GOOD + "start: [0, 0, 0]\n",
        "start: must hold 5 or 6 entries ([rad]); got 3: [0.0, 0.0, 0.0]",
    ),
    ("start_nan.yaml", GOOD + "start: [0, 0, .nan, 0, 0]\n", "start[2]: must be a finite number; got nan"),
    (
        "start_expression.yaml",
        GOOD + "start: [0, 0, pie/2, 0, 0]\n",
        "start[2]: must be a number or an expression like 'pi/2'; got 'pie/2'",
    ),
    (
        "missing_arm.yaml",
        GOOD + "robot: nothere.yaml\n",
        "robot: {dir}/nothere.yaml: cannot read arm file (No such file or directory)",
    ),
    (
        "invalid_yaml.yaml",
        "duration: [1\nreference: {type: hold}\n",
        "invalid YAML at line 2, column 10: expected ',' or ']', but got ':'",
    ),
    (
        "empty.yaml",
        "",
        "the file is empty; a task file is a mapping with keys ['name', 'robot', 'tool', 'start', 'dt', 'duration', 'reference', 'weights', 'controller', 'limits', 'plant', 'benchmark']",
    ),
    (
        "a_list.yaml",
        "- 1\n- 2\n",
        "expected a mapping with keys ['name', 'robot', 'tool', 'start', 'dt', 'duration', 'reference', 'weights', 'controller', 'limits', 'plant', 'benchmark']; got a list: [1, 2]",
    ),
    (
        "unknown_controller.yaml",
        GOOD + "controller: {type: lqr}\n",
        "controller.type: must be one of ['pinv', 'dls', 'qp', 'mink']; got 'lqr'",
    ),
    (
        "unknown_solver.yaml",
        GOOD + "controller: {type: qp, solver: foo}\n",
        "controller.solver: must be one of {solvers}; got 'foo'",
    ),
    (
        "option_of_other_type.yaml",
        GOOD + "controller: {type: pinv, damping: 0.1}\n",
        "controller.damping: not an option of controller type 'pinv'; its keys: ['type', 'closed_loop', 'gain', 'feedforward']",
    ),
    (
        "damping_key.yaml",
        GOOD + "controller: {type: qp, damping: {threshold: 0.1, lamda: 2}}\n",
        "controller.damping: unknown key 'lamda'; accepted keys: ['threshold', 'lambda_max', 'floor']",
    ),
    (
        "unknown_reference.yaml",
        "duration: 1\nreference: {type: spline}\n",
        "reference.type: must be one of ['hold', 'line', 'circle', 'waypoints', 'pose_waypoints', 'pose_file', 'joint_velocity']; got 'spline'",
    ),
    (
        "no_reference_type.yaml",
        "duration: 1\nreference: {center: [0, 0, 0]}\n",
        "reference.type: must be one of ['hold', 'line', 'circle', 'waypoints', 'pose_waypoints', 'pose_file', 'joint_velocity']; got None",
    ),
    (
        "line_neither.yaml",
        "duration: 1\nreference: {type: line}\n",
        "reference: give exactly one of 'velocity' [m/s] or 'to' [m]",
    ),
    (
        "missing_duration.yaml",
        "reference: {type: hold}\n",
        "duration: missing required key; required keys here: ['duration', 'reference']",
    ),
    (
        "limits_length.yaml",
        GOOD + "limits: {dq_max: [1, 2]}\n",
        "limits.dq_max: must hold 5 entries ([rad/s], one per joint); got 2: [1.0, 2.0]",
    ),
    (
        "dq_length.yaml",
        "duration: 1\nreference: {type: joint_velocity, dq: [1, 2]}\n",
        "reference.dq: must hold 5 entries ([rad/s], one per joint); got 2: [1.0, 2.0]",
    ),
    ("unknown_plant.yaml", GOOD + "plant: gazebo\n", "plant: must be one of ['kinematic', 'mujoco']; got 'gazebo'"),
    (
        "too_long.yaml",
        "duration: 1.0e6\ndt: 0.001\nreference: {type: hold}\n",
        "duration: 1000000.0 s at dt 0.001 s is 1e+09 steps; at most 10,000,000",
    ),
    (
        "name_dot.yaml",
        GOOD + "name: '.'\n",
        "name: must be a plain folder name (letters, digits, '_', '-', '.'; not '.' or '..'); got '.'",
    ),
    (
        "name_path.yaml",
        GOOD + "name: ../x\n",
        "name: must be a plain folder name (letters, digits, '_', '-', '.'; not '.' or '..'); got '../x'",
    ),
    ("huge_weight.yaml", GOOD + "weights: [1.0e300, 1, 1, 0, 0, 0]\n", "weights[0]: must be <= 1e+06; got 1e+300"),
    (
        "no_weight.yaml",
        GOOD + "weights: [0, 0, null, 0, 0, 0]\n",
        "weights: at least one axis must have a weight > 0 (all 0 or null tracks nothing); got [0, 0, None, 0, 0, 0]",
    ),
    (
        "duplicate_key.yaml",
        GOOD + "duration: 2\n",
        "invalid YAML: duplicate key 'duration' (line 3); each key may appear once",
    ),
    (
        "huge_damping.yaml",
        GOOD + "controller: {damping: 1.0e300}\n",
        "controller.damping: must be a finite number from 0 to 1000; got 1e+300",
    ),
    (
        "huge_gain.yaml",
        GOOD + "controller: {type: mink, gain: 1.0e300}\n",
        "controller.gain: must be <= 1e+06; got 1e+300",
    ),
    (
        "dt_over_duration.yaml",
        "duration: 0.001\nreference: {type: hold}\n",
        "duration: must be at least dt (0.01 s), one control step; got 0.001",
    ),
    ("dt_huge.yaml", GOOD + "dt: 1.0e9\n", "dt: must be <= 1; got 1000000000.0"),
    (
        "huge_velocity.yaml",
        "duration: 1\nreference: {type: line, velocity: [1.0e300, 0, 0]}\n",
        "reference.velocity[0]: must be <= 1000; got 1e+300",
    ),
    (
        "huge_radius.yaml",
        "duration: 1\nreference: {type: circle, center: [0.2, 0, 0.2], radius: 1.0e6, period: 5}\n",
        "reference.radius: must be <= 1000; got 1000000.0",
    ),
    (
        "negative_speed_limit.yaml",
        GOOD + "limits: {dq_max: [1, -1, 1, 1, 1]}\n",
        "limits.dq_max: entry 1 must be a number > 0 and <= 1000 [rad/s] (one, or one per joint); got -1",
    ),
    ("reference_list.yaml", "duration: 1\nreference: [hold]\n", "reference: must be a mapping; got ['hold']"),
    (
        "posture_short.yaml",
        GOOD + "controller: {posture: {q: [0, 0, 0], weight: 0.001}}\n",
        "controller.posture.q: must hold 5 entries ([rad]); got 3: [0.0, 0.0, 0.0]",
    ),
    (
        "posture_unknown_key.yaml",
        GOOD + "controller: {posture: {q: [0, 0, 0, 0, 0], wait: 1}}\n",
        "controller.posture.wait: unknown key; accepted keys: ['q', 'weight', 'gain']",
    ),
    (
        "posture_without_q.yaml",
        GOOD + "controller: {posture: {weight: 1}}\n",
        "controller.posture.q: missing required key; required keys here: ['q']",
    ),
    ("guide_gain_zero.yaml", GOOD + "controller: {guide: {gain: 0}}\n", "controller.guide.gain: must be > 0; got 0"),
    (
        "guide_release_over_engage.yaml",
        GOOD + "controller: {guide: {release: 0.01}}\n",
        "controller.guide: guide release must be <= engage (let go closer than it takes hold); got release 0.01, "
        "engage 0.001 [m]",
    ),
    (
        "ddq_negative.yaml",
        GOOD + "limits: {ddq_max: -1}\n",
        "limits.ddq_max: must be a number > 0 and <= 1e6 [rad/s^2] (one, or one per joint); got -1",
    ),
    (
        "ddq_wrong_length.yaml",
        GOOD + "limits: {ddq_max: [1, 2]}\n",
        "limits.ddq_max: must hold 5 entries ([rad/s^2], one per joint); got 2: [1.0, 2.0]",
    ),
    (
        "frame_world.yaml",
        GOOD + "controller: {frame: world}\n",
        "controller.frame: must be one of ['base', 'tool']; got 'world'",
    ),
    ("binary.yaml", None, "not a text file (invalid UTF-8); a task file is YAML text"),
    ("does_not_exist.yaml", None, "cannot read task file (No such file or directory)"),
]


@pytest.mark.parametrize(("name", "text", "expected"), MALFORMED, ids=[case[0] for case in MALFORMED])
def test_malformed_task_file_exits_2_with_one_line_naming_file_and_key(
    name: str, text: str | None, expected: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / name
    if text is not None:
        path.write_text(text)
    elif name == "binary.yaml":
        path.write_bytes(b"\x89PNG\x00\xff\xfe")
    out = tmp_path / "out"
    code = main(["run", str(path), "--out", str(out), "--no-plots"])
    captured = capsys.readouterr()
    wanted = expected.format(dir=tmp_path, solvers=lq.available_solvers())
    assert code == 2
    assert captured.err == f"error: {path}: {wanted}\n"
    assert captured.out == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ([name] if path.exists() else [])


def test_distinct_malformed_cases_are_at_least_fifteen() -> None:
    assert len({text for _, text, _ in MALFORMED}) >= 15


def test_existing_folder_that_is_not_a_run_is_not_touched(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    task = tmp_path / "t.yaml"
    task.write_text(GOOD)
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep me")
    assert main(["run", str(task), "--out", str(out), "--no-plots"]) == 2
    assert capsys.readouterr().err == (
        f"error: --out: {out} holds files lynx-qp run did not write (notes.txt); choose another folder or move them\n"
    )
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine", "t.yaml"]


def test_a_second_run_replaces_the_first_whole(tmp_path: Path) -> None:
    task = tmp_path / "t.yaml"
    task.write_text(GOOD)
    out = tmp_path / "run"
    assert main(["run", str(task), "--out", str(out), "--no-animation"]) == 0
    assert "path.png" in {p.name for p in out.iterdir()}
    assert main(["run", str(task), "--out", str(out), "--no-plots"]) == 0
    assert sorted(p.name for p in out.iterdir()) == [".lynx-qp-output.json", "summary.json", "trajectory.csv"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run", "t.yaml"]


def test_a_run_folder_with_a_users_file_in_it_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    task = tmp_path / "t.yaml"
    task.write_text(GOOD)
    out = tmp_path / "run"
    assert main(["run", str(task), "--out", str(out), "--no-plots"]) == 0
    (out / "notes.txt").write_text("mine")
    assert main(["run", str(task), "--out", str(out), "--no-plots"]) == 2
    assert "holds files lynx-qp run did not write (notes.txt)" in capsys.readouterr().err
    assert (out / "notes.txt").read_text() == "mine"


def test_circle_file_builds_the_scenario_it_says(robot: lq.LynxArm) -> None:
    scenario, notes = load_task(TASKS / "circle.yaml")
    assert notes == []
    assert scenario.name == "circle" and scenario.dt == 0.01 and scenario.steps == 1000
    assert scenario.plant == "kinematic"
    assert isinstance(scenario.reference, Circle)
    np.testing.assert_array_equal(scenario.reference.center, [0.255325, 0.0, 0.19225])
    assert scenario.reference.radius == 0.03 and scenario.reference.period == 5.0
    np.testing.assert_array_equal(scenario.weights, [1, 1, 1, 0, 1, 0])
    assert scenario.controller.type == "qp" and scenario.controller.closed_loop and scenario.controller.gain == 10


def test_null_weight_angles_and_yaml_exponents(tmp_path: Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_text(
        "duration: 1e-2\nstart: [0, 0, -pi/2, 0, 0, 12]\nweights: [1, 1, 1, null, 0.5, null]\n"
        "reference: {type: line, to: [0.1, 0.0, 0.4]}\ncontroller: {type: qp, damping: 1e-4}\n"
        "limits: {dq_max: 1.5}\n"
    )
    scenario, _ = load_task(path)
    assert scenario.duration == 0.01
    np.testing.assert_array_equal(scenario.start, [0, 0, -math.pi / 2, 0, 0])
    np.testing.assert_array_equal(scenario.weights, [1, 1, 1, 0, 0.5, 0])
    assert scenario.controller.options.pop("damping") == 1e-4
    np.testing.assert_array_equal(scenario.controller.options.pop("rest"), np.zeros(5))  # the default rest
    assert scenario.controller.options == {}
    np.testing.assert_array_equal(scenario.robot.dq_max, [1.5] * 5)
    assert isinstance(scenario.reference, Line)
    np.testing.assert_allclose(scenario.reference.positions(np.array([0.01]))[0], [0.1, 0.0, 0.4], atol=1e-15)


def test_controller_override_drops_options_the_new_type_lacks(tmp_path: Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_text(GOOD + "controller: {type: qp, damping: 0.01, solver: osqp, gain: 3}\n")
    scenario, notes = load_task(path, controller="pinv")
    assert scenario.controller.type == "pinv" and scenario.controller.gain == 3
    assert scenario.controller.options == {}
    assert notes == ["note: --controller pinv: ignoring the file's controller options ['damping', 'solver']"]
    scenario, notes = load_task(path, controller="mink")
    assert scenario.controller.options == {"damping": 0.01, "solver": "osqp"} and notes == []


def test_arm_file_named_relative_to_the_task_file(tmp_path: Path) -> None:
    (tmp_path / "arms").mkdir()
    (tmp_path / "arms" / "two.yaml").write_text(
        "name: two_link\njoints:\n"
        "  - {a: 0.3, alpha: 0, d: 0, q_min: -3, q_max: 3}\n"
        "  - {a: 0.2, alpha: 0, d: 0, q_min: -3, q_max: 3}\n"
    )
    path = tmp_path / "t.yaml"
    path.write_text(
        "robot: arms/two.yaml\nstart: [0.1, 0.2]\nduration: 1\nreference: {type: joint_velocity, dq: [0.1, -0.1]}\n"
    )
    scenario, _ = load_task(path)
    assert scenario.robot.name == "two_link" and scenario.robot.n == 2
    assert isinstance(scenario.reference, JointVelocity)


def test_every_shipped_task_file_loads() -> None:
    files = sorted(TASKS.glob("*.yaml"))
    assert len(files) >= 8
    for path in files:
        scenario, _ = load_task(path)
        assert scenario.name == path.stem


def test_waypoints_file_keeps_its_timing() -> None:
    scenario, _ = load_task(TASKS / "waypoints.yaml")
    assert isinstance(scenario.reference, Waypoints) and scenario.reference.interpolation == "smooth"
    np.testing.assert_array_equal(scenario.reference.times, [0, 2, 4, 6])


def test_pinv_controller_from_a_file_is_the_course_pinv(tmp_path: Path) -> None:
    from lynx_qp.controllers import make_controller

    path = tmp_path / "t.yaml"
    path.write_text(GOOD + "controller: {type: pinv, closed_loop: false}\n")
    scenario, _ = load_task(path)
    spec = scenario.controller
    controller = make_controller(spec.type, scenario.robot, scenario.dt, scenario.weights, closed_loop=spec.closed_loop)
    assert isinstance(controller, PinvController)
    q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])
    dq, _ = controller.step(q, np.eye(4), np.array([0.01, 0.02, 0.0, 0.0, 0.0, 0.0]))
    np.testing.assert_allclose(dq, lq.ik_velocity(scenario.robot, q, [0.01, 0.02, 0.0], [np.nan] * 3), atol=1e-12)


def test_controller_guide_key_reaches_the_qp(tmp_path: Path) -> None:
    from lynx_qp.controllers import make_controller

    for text, expected in (("", True), ("controller: {guide: false}\n", False), ("controller: {guide: true}\n", True)):
        path = tmp_path / "task.yaml"
        path.write_text(GOOD + text)
        scenario, _ = load_task(path)
        spec = scenario.controller
        controller = make_controller(spec.type, scenario.robot, scenario.dt, scenario.weights, options=spec.options)
        assert (controller.qp.guide is not None) is expected  # type: ignore[attr-defined]


def _qp_of(path: Path) -> tuple[lq.QPController, list[str]]:
    from lynx_qp.controllers import make_controller

    scenario, notes = load_task(path)
    spec = scenario.controller
    controller = make_controller(
        spec.type,
        scenario.robot,
        scenario.dt,
        scenario.weights,
        closed_loop=spec.closed_loop,
        gain=spec.gain,
        options=spec.options,
    )  # as the rollout makes it
    return controller.qp, notes  # type: ignore[attr-defined]


def test_every_qp_option_has_a_task_file_key_that_reaches_the_controller(tmp_path: Path) -> None:
    path = tmp_path / "task.yaml"
    path.write_text(
        GOOD + "controller: {frame: tool, solver: osqp, position_gain: 0.3, gain: 7, rest: [0.1, 0, 0, 0, 0],\n"
        "  posture: {q: [0.1, 0.2, 0.3, 0.4, 0.5], weight: 0.002, gain: 3},\n"
        "  guide: {weight: 0.5, gain: 20, release: 0.0002, engage: 0.002, follow: false},\n"
        "  damping: {threshold: 0.03}}\n"
        "limits: {ddq_max: [10, 20, 30, 40, 50]}\n"
    )
    qp, notes = _qp_of(path)
    assert notes == []
    assert qp.frame == "tool"
    assert qp.solver == "osqp" and qp.position_gain == 0.3 and qp.tracking_gain == 7.0
    np.testing.assert_array_equal(qp.rest.q_rest, [0.1, 0, 0, 0, 0])  # type: ignore[union-attr]
    assert qp.posture is not None and (qp.posture.weight, qp.posture.gain) == (0.002, 3.0)
    np.testing.assert_array_equal(qp.posture.q_rest, [0.1, 0.2, 0.3, 0.4, 0.5])
    guide = qp.guide
    assert guide is not None
    assert (guide.weight, guide.gain, guide.release, guide.engage, guide.follow) == (0.5, 20.0, 2e-4, 2e-3, False)
    np.testing.assert_array_equal(qp.ddq_max, [10, 20, 30, 40, 50])
    assert isinstance(qp.damping, lq.AdaptiveDamping) and qp.damping.threshold == 0.03


def test_the_scaling_key_reaches_the_controller_and_refuses_another_solver(tmp_path: Path) -> None:
    path = tmp_path / "task.yaml"
    path.write_text(GOOD + "controller: {scaling: direction}\n")
    qp, _ = _qp_of(path)
    assert qp.scaling == "direction"
    path.write_text(GOOD + "weights: [1, 1, 1, 1, 1, 1]\ncontroller: {scaling: least_squares, solver: osqp}\n")
    qp, _ = _qp_of(path)  # the default mode takes every solver and all six axes
    assert qp.scaling == "least_squares" and qp.solver == "osqp"
    path.write_text(GOOD + "controller: {scaling: direction, solver: osqp}\n")
    with pytest.raises(lq.TaskFileError, match=r"task.yaml: controller.scaling: 'direction' is solved by the compiled"):
        _qp_of(path)
    path.write_text(GOOD + "weights: [1, 1, 1, 1, 1, 1]\ncontroller: {scaling: direction}\n")
    with pytest.raises(
        lq.TaskFileError, match=r"controller.scaling: .* the 5 joints of lynx meet at most 5 at once; weights "
    ):
        _qp_of(path)
    path.write_text(GOOD + "controller: {scaling: uniform}\n")
    with pytest.raises(
        lq.TaskFileError, match=r"controller.scaling: must be one of \['least_squares', 'direction'\]; got 'uniform'"
    ):
        _qp_of(path)


def test_the_tool_key_makes_the_tcp_the_end_effector(tmp_path: Path) -> None:
    path = tmp_path / "task.yaml"
    path.write_text(GOOD + "tool: {position: [0, 0, 0.05], rpy: [0, pi/2, 0]}\n")
    scenario, _ = load_task(path)
    T = np.eye(4)
    T[:3, :3] = [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]
    T[:3, 3] = [0, 0, 0.05]
    np.testing.assert_allclose(scenario.robot.tool, T, rtol=0, atol=1e-15)
    q = scenario.start
    np.testing.assert_allclose(scenario.robot.fk(q), lq.lynx().fk(q) @ T, rtol=0, atol=1e-12)
    path.write_text(GOOD + "tool: {position: [0, 0, 0.05]}\n")
    assert load_task(path)[0].robot.tool[2, 3] == 0.05
    path.write_text(GOOD + "tool: {quaternion: [1, 0, 0, 0.5]}\n")
    with pytest.raises(lq.TaskFileError, match=r"task.yaml: tool: .*quaternion must be a unit quaternion"):
        load_task(path)
    path.write_text(GOOD + "tool: {rpy: [0, 0, 0], quaternion: [1, 0, 0, 0]}\n")
    with pytest.raises(lq.TaskFileError, match=r"tool: give at most one of rpy .*; got \['rpy', 'quaternion'\]"):
        load_task(path)
    path.write_text(GOOD + "tool: {offset: [0, 0, 1]}\n")
    with pytest.raises(
        lq.TaskFileError,
        match=r"tool.offset: unknown key; accepted keys: \['rpy', 'quaternion', 'matrix', 'position'\]",
    ):
        load_task(path)


def test_left_out_keys_take_the_librarys_one_default(tmp_path: Path) -> None:
    """A partial damping, posture or guide mapping gets the library's defaults, not copies."""
    import inspect

    path = tmp_path / "task.yaml"
    path.write_text(
        GOOD + "controller: {damping: {floor: 0.002}, posture: {q: [0, 0, 0, 0, 0]}, guide: {gain: 30}}\n"
        "limits: {ddq_max: 25}\n"
    )
    qp, _ = _qp_of(path)
    default = lq.AdaptiveDamping()
    assert isinstance(qp.damping, lq.AdaptiveDamping)
    assert (qp.damping.threshold, qp.damping.lambda_max, qp.damping.floor) == (
        default.threshold,
        default.lambda_max,
        0.002,
    )
    posture_defaults = inspect.signature(lq.PostureTask).parameters
    assert qp.posture is not None and qp.posture.weight == posture_defaults["weight"].default
    assert qp.posture.gain == posture_defaults["gain"].default
    guide_default = lq.GuideTask()
    assert qp.guide is not None and qp.guide.gain == 30.0
    assert (qp.guide.weight, qp.guide.release, qp.guide.engage) == (
        guide_default.weight, guide_default.release, guide_default.engage
    )  # fmt: skip
    np.testing.assert_array_equal(qp.ddq_max, np.full(5, 25.0))


def test_notes_say_what_a_file_asks_for_that_will_not_happen(tmp_path: Path) -> None:
    path = tmp_path / "task.yaml"
    path.write_text(GOOD + "controller: {damping: 0.02}\n")
    _, notes = _qp_of(path)
    assert notes == [
        "note: controller.damping: with a constant damping the rest pull is off (it acts near singularities, "
        "which only the adaptive damping measures); write damping: adaptive to keep it, or rest: false"
    ]
    path.write_text(GOOD + "controller: {damping: 0.02, rest: false}\n")
    assert _qp_of(path)[1] == []
    path.write_text(GOOD + "controller: {type: dls}\nlimits: {ddq_max: 20}\n")
    assert load_task(path)[1] == [
        "note: limits.ddq_max: only the qp controller has an acceleration limit; dls runs without it"
    ]
    scenario, notes = load_task(path, controller="qp")
    assert notes == [] and scenario.controller.options["ddq_max"] == 20.0
