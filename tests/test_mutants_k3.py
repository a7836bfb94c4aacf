"""Small behaviours pinned exactly (mutation-testing survivors): the qp step controller's
wiring (its robot, dt and open-loop twist reach QPController; the default rest is clipped into
the limits); every bad reference, arm, limit, gain or plant argument named in its message; arm
files (URDF messages, origins, number lists) and their URDF and MJCF export; read-only arm
arrays; OSQP's None for an infeasible problem; the singularity map's default grid."""

from __future__ import annotations

import math
import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp.bench import workspace_map
from lynx_qp.controllers import QPOptions, QPStepController
from lynx_qp.mujoco_model import mjcf
from lynx_qp.plants import PLANTS, make_plant
from lynx_qp.qp.solvers import make_backend
from lynx_qp.qp.tasks import MAX_GAIN
from lynx_qp.robots import load_arm
from lynx_qp.robots._common import brief, numbers, rpy_matrix
from lynx_qp.robots.export import rpy_of, urdf
from lynx_qp.trajectories import Circle, Line, Waypoints

Q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])
WEIGHTS = np.ones(6)


# --- QPStepController and QPOptions -------------------------------------------------------


def test_the_qp_step_controller_keeps_its_robot_and_passes_dt_on(robot: lq.LynxArm) -> None:
    controller = QPStepController(robot, 0.02, WEIGHTS, True, 10.0)
    assert controller.robot is robot
    assert controller.qp.dt == 0.02


def test_the_open_loop_qp_step_asks_for_the_linear_and_the_angular_twist(robot: lq.LynxArm) -> None:
    twist = np.array([0.01, -0.005, 0.02, 0.1, -0.2, 0.05])
    step = QPStepController(robot, 0.01, WEIGHTS, False, 10.0)
    dq, status = step.step(Q, robot.fk(Q), twist)
    direct = lq.QPController(robot, 0.01, weights=WEIGHTS, tracking_gain=10.0).solve(Q, twist[:3], twist[3:])
    np.testing.assert_array_equal(dq, direct.dq)
    assert status == direct.status
    position_only = lq.QPController(robot, 0.01, weights=WEIGHTS, tracking_gain=10.0).solve(Q, twist[3:])
    assert not np.allclose(dq, position_only.dq)


def test_the_default_rest_is_zero_clipped_into_limits_below_zero(robot: lq.LynxArm) -> None:
    q_min, q_max = robot.q_min.copy(), robot.q_max.copy()
    q_min[1], q_max[1] = -1.0, -0.25  # a joint whose range lies below zero
    q_min[2], q_max[2] = 0.5, 1.0  # and one above it
    arm = lq.SerialArm(robot.dh, q_min, q_max, robot.dq_max)
    rest = QPOptions().factory_options(arm, "task.yaml")["rest"]
    np.testing.assert_array_equal(rest, [0.0, -0.25, 0.5, 0.0, 0.0])


# --- the references' checks ----------------------------------------------------------------


def raises(message: str) -> pytest.RaisesContext[lq.InvalidInputError]:
    """InvalidInputError whose message is `message` (up to numpy's printing of the array
    quoted after "(in" when the message ends there)."""
    pattern = re.escape(message.removesuffix("(in"))
    return pytest.raises(
        lq.InvalidInputError, match=f"^{pattern}" + (r"\(in .*\)$" if message.endswith("(in") else "$")
    )


def circle(**changes: object) -> Circle:
    arguments: dict[str, object] = {
        "center": [0.2, 0.0, 0.2],
        "radius": 0.05,
        "normal": [0.0, 0.0, 1.0],
        "period": 4.0,
        "start": [0.3, 0.0, 0.2],
    }
    arguments.update(changes)
    return Circle(**arguments)  # type: ignore[arg-type]


def test_a_line_names_a_bad_start() -> None:
    with raises("start must have shape (3,) [m]; got shape (2,)"):
        Line([0.1, 0.2], [0.0, 0.0, 0.1])


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"center": [0.2, 0.0]}, "center must have shape (3,) [m]; got shape (2,)"),
        ({"period": 0}, "period must be a finite number > 0 [s]; got 0"),
        ({"period": math.inf}, "period must be a finite number > 0 [s]; got inf"),
        ({"radius": math.inf}, "radius must be a finite number > 0 [m]; got inf"),
        ({"radius": math.nan}, "radius must be a finite number > 0 [m]; got nan"),
        ({"normal": [0.0, 1.0]}, "normal must have shape (3,) (a direction); got shape (2,)"),
        ({"start": [0.3, 0.0]}, "start must have shape (3,) [m]; got shape (2,)"),
    ],
)
def test_a_circle_names_each_bad_argument_and_its_unit(changes: dict[str, object], message: str) -> None:
    with raises(message):
        circle(**changes)


def test_a_circle_started_on_its_axis_starts_at_a_point_of_the_circle() -> None:
    """On the axis every point is nearest: u is normal x (the axis least along the normal)."""
    center = np.array([0.2, 0.0, 0.2])
    ring = circle(normal=[2.0, 0.0, 0.0], start=[0.5, 0.0, 0.2], radius=0.1)  # start on the x axis
    np.testing.assert_array_equal(ring.u, [0.0, 0.0, 1.0])  # x cross y
    np.testing.assert_allclose(ring.positions(np.array([0.0])), [center + np.array([0.0, 0.0, 0.1])], atol=1e-15)
    ring = circle(normal=[0.0, 0.0, -1.0], start=center)  # at the center itself
    np.testing.assert_array_equal(ring.u, [0.0, -1.0, 0.0])  # -z cross x
    np.testing.assert_allclose(np.linalg.norm(ring.positions(np.linspace(0.0, 4.0, 9)) - center, axis=1), 0.05)


START = [0.2, 0.0, 0.2]
POINTS = [[0.25, 0.0, 0.2], [0.25, 0.05, 0.2]]


@pytest.mark.parametrize(
    ("start", "points", "times", "message"),
    [
        (START, None, [1.0, 2.0], "points must be an array of numbers; got None"),
        (START, [0.25, 0.0, 0.2], [1.0], "points must have shape (k, 3) with k >= 1 [m]; got shape (3,)"),
        (START, np.zeros((2, 4)), [1.0, 2.0], "points must have shape (k, 3) with k >= 1 [m]; got shape (2, 4)"),
        (START, np.zeros((0, 3)), [], "points must have shape (k, 3) with k >= 1 [m]; got shape (0, 3)"),
        (START, [[0.25, math.nan, 0.2]], [1.0], "points must be finite; entry (0, 1) is nan (in"),
        (START, POINTS, None, "times must be an array of numbers; got None"),
        (START, POINTS, [1.0], "times must have shape (2,), one per point [s]; got shape (1,)"),
        (START, POINTS, [1.0, math.inf], "times must be finite; entry 1 is inf (in"),
        (START, POINTS, [0.0, 1.0], "times must be strictly increasing and > 0 [s]; got [0. 1.]"),
        ([0.2, 0.0], POINTS, [1.0, 2.0], "start must have shape (3,) [m]; got shape (2,)"),
    ],
)
def test_waypoints_name_each_bad_argument(start: object, points: object, times: object, message: str) -> None:
    with raises(message):
        Waypoints(start, points, times)  # type: ignore[arg-type]


def test_waypoints_are_linear_by_default_and_hold_the_start_before_time_zero() -> None:
    path = Waypoints(START, POINTS, [1.0, 2.0])
    assert path.interpolation == "linear"
    np.testing.assert_allclose(path.positions(np.array([-0.5, 0.5])), [START, [0.225, 0.0, 0.2]], atol=1e-15)


def test_at_a_waypoints_time_the_velocity_is_that_of_the_segment_leaving_it() -> None:
    path = Waypoints(START, POINTS, [1.0, 2.0])
    np.testing.assert_allclose(path.velocities(np.array([0.0, 1.0])), [[0.05, 0.0, 0.0], [0.0, 0.05, 0.0]], atol=1e-15)


# --- arm files: the loader's messages, URDF and MJCF export -------------------------------

JOINT = (
    '<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>{origin}'
    '<axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="2"/></joint>'
)


def write_urdf(folder: Path, joints: list[tuple[str, str, str, str]], links: list[str]) -> Path:
    """A URDF of `links` and revolute `joints` (name, parent, child, origin element)."""
    body = "".join(f'<link name="{link}"/>' for link in links)
    body += "".join(JOINT.format(name=n, parent=p, child=c, origin=o) for n, p, c, o in joints)
    path = folder / "arm.urdf"
    path.write_text(f'<robot name="test">{body}</robot>')
    return path


def test_an_arm_file_with_no_ending_or_a_bad_end_effector_is_named_in_the_message(tmp_path: Path) -> None:
    with pytest.raises(lq.ArmFileError, match=r"^\S*arm: unknown arm file type '\(no ending\)'; accepted: \.yaml"):
        load_arm(tmp_path / "arm")
    message = f"{tmp_path / 'arm.urdf'}: end_effector: must be a name (a string); got 3"
    with pytest.raises(lq.ArmFileError, match=f"^{re.escape(message)}$"):
        load_arm(tmp_path / "arm.urdf", end_effector=3)  # type: ignore[arg-type]


def test_a_urdf_origin_without_xyz_places_the_joint_at_the_parents_origin(tmp_path: Path) -> None:
    origin = '<origin rpy="0 0 0.5"/>'
    path = write_urdf(tmp_path, [("j0", "base", "l0", origin), ("j1", "l0", "tip", origin)], ["base", "l0", "tip"])
    arm = load_arm(path)
    np.testing.assert_array_equal(arm.chain.placements[0][:3, 3], [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(arm.chain.placements[1][:3, 3], [0.0, 0.0, 0.0])


def test_a_urdf_names_the_joint_defined_twice_and_a_loop_of_joints(tmp_path: Path) -> None:
    joints = [("j0", "base", "a", ""), ("j1", "a", "b", ""), ("j1", "b", "c", "")]
    path = write_urdf(tmp_path, joints, ["base", "a", "b", "c"])
    with pytest.raises(lq.ArmFileError, match=r"arm\.urdf: joint 'j1': defined more than once; joint names must be"):
        load_arm(path)
    path = write_urdf(tmp_path, [("j0", "a", "b", ""), ("j1", "b", "a", "")], ["base", "a", "b"])
    with pytest.raises(lq.ArmFileError, match=r"arm\.urdf: joint 'j\d': the joints form a loop$"):
        load_arm(path, end_effector="a")


def test_number_lists_in_arm_files_allow_the_limit_and_show_80_characters() -> None:
    np.testing.assert_array_equal(numbers("f", "w", "1000 -1e3", 2, ()), [1000.0, -1000.0])
    exact = "x" * 80
    with pytest.raises(lq.ArmFileError, match=f"^f: w: expected a number; got '{exact}'$"):
        numbers("f", "w", exact, 1, ())
    with pytest.raises(lq.ArmFileError, match=f"^f: w: expected a number; got '{'x' * 77}...'$"):
        numbers("f", "w", exact + "x", 1, ())


def test_a_name_of_exactly_60_characters_is_shown_whole() -> None:
    assert brief("n" * 60) == repr("n" * 60)
    assert brief("n" * 61) == repr("n" * 57 + "...")


@pytest.mark.parametrize("pitch", [math.pi / 2, -math.pi / 2])
def test_rpy_of_a_gimbal_locked_rotation_gives_it_back(pitch: float) -> None:
    rotation = rpy_matrix(0.0, pitch, 0.7)
    roll, pitch_out, yaw = rpy_of(rotation)
    assert (roll, pitch_out) == (0.0, pytest.approx(pitch))
    np.testing.assert_allclose(rpy_matrix(roll, pitch_out, yaw), rotation, atol=1e-12)


def odd_arm(robot: lq.LynxArm) -> lq.SerialArm:
    """The Lynx table with quoted names, joint 0 unlimited above, joint 1 unlimited, one point."""
    q_min, q_max = robot.q_min.copy(), robot.q_max.copy()
    q_max[0] = math.inf
    q_min[1], q_max[1] = -math.inf, math.inf
    names = ['base "yaw"', "shoulder", "elbow", "wrist", "roll"]
    return lq.SerialArm(
        robot.dh, q_min, q_max, robot.dq_max, name='my "arm"', joint_names=names, points=[(2, [0, 0, 0])]
    )


def test_the_urdf_export_quotes_names_and_writes_unlimited_joints_as_continuous(robot: lq.LynxArm) -> None:
    text = urdf(odd_arm(robot))
    assert '<robot name="my &quot;arm&quot;">' in text
    joints = re.findall(r'<joint name="([^"]*(?:&quot;[^"]*)*)" type="(\w+)">', text)
    assert joints[:3] == [("base &quot;yaw&quot;", "continuous"), ("shoulder", "continuous"), ("elbow", "revolute")]
    limits = re.findall(r"<limit [^>]*>", text)
    assert limits[0] == f'<limit velocity="{robot.dq_max[0]:.17g}" effort="10"/>'
    assert limits[1] == f'<limit velocity="{robot.dq_max[1]:.17g}" effort="10"/>'
    assert limits[2].startswith(f'<limit lower="{robot.q_min[2]:.17g}" upper="{robot.q_max[2]:.17g}" velocity=')


def test_the_mjcf_of_an_arm_with_few_points_and_open_limits_has_its_sites_and_ranges(robot: lq.LynxArm) -> None:
    arm = odd_arm(robot)
    text = mjcf(arm)
    assert re.findall(r'<site name="(\w+)"', text) == ["point0", "end_effector"]
    joints = re.findall(r"<joint name=.*/>", text)
    assert joints[0].endswith(' limited="false"/>')
    assert joints[1].endswith(' limited="false"/>')
    assert f' range="{robot.q_min[2]:.17g} {robot.q_max[2]:.17g}"/>' in joints[2]


# --- single checks: the rows message, OSQP on an infeasible problem ------------------------


def test_rows_selecting_nothing_is_exactly_this_message(robot: lq.LynxArm) -> None:
    with raises("rows selects no row; keep at least one"):
        lq.singular_values(robot.jacobian(np.zeros(5)), [False] * 6)


def test_the_osqp_backend_answers_none_for_an_infeasible_problem_not_an_exception() -> None:
    backend = make_backend("osqp", 3)
    H, c = np.diag([2.0, 1.0, 4.0]), np.array([-2.0, 1.0, 0.0])
    x = backend.solve(H, c, -np.ones(3), np.ones(3), np.ones((1, 3)), np.array([-10.0]))  # sum <= -10: none
    assert x is None


# --- arms, plants and controllers built in code: messages, read-only arrays, default points -----


def test_a_reference_point_with_nan_is_named() -> None:
    with raises("start must be finite; entry 0 is nan (in"):
        Line([math.nan, 0.0, 0.0], [0.0, 0.0, 0.1])


def test_a_controller_gain_out_of_range_is_named_with_its_unit(robot: lq.LynxArm) -> None:
    with raises(f"gain must be a finite number from 0 to {MAX_GAIN:g} [1/s]; got -1.0"):
        QPStepController(robot, 0.01, WEIGHTS, True, -1.0)


def test_an_unknown_plant_is_named_and_the_kinematic_plant_starts_from_a_float_copy(robot: lq.LynxArm) -> None:
    with raises(f"plant must be one of {list(PLANTS)}; got 'nope'"):
        make_plant("nope", robot, 0.01)
    start = [0, 1, 0, 0, 0]
    q = make_plant("kinematic", robot, 0.01).reset(start)  # type: ignore[arg-type]
    assert q.dtype == np.float64 and q.tolist() == [0.0, 1.0, 0.0, 0.0, 0.0]


@pytest.mark.parametrize(
    ("dh", "message"),
    [
        (None, "dh must be an array of numbers; got None"),
        (
            np.zeros((0, 4)),
            "dh must have shape (n, 4) with n >= 1, columns a [m], alpha [rad], d [m], theta offset [rad]; "
            "got shape (0, 4)",
        ),
        ([[math.nan, 0.0, 0.0, 0.0]], "dh must be finite; entry (0, 0) is nan (in"),
    ],
)
def test_a_bad_dh_table_is_named(dh: object, message: str) -> None:
    with raises(message):
        lq.SerialArm(dh, [-1.0], [1.0])  # type: ignore[arg-type]


def test_missing_limits_are_named() -> None:
    with raises("q_min must be an array of numbers; got None"):
        lq.SerialArm([[0.1, 0.0, 0.0, 0.0]], None, [1.0])  # type: ignore[arg-type]


def test_an_arms_limits_and_point_frames_are_read_only(generic_lynx: lq.SerialArm) -> None:
    for array in (generic_lynx.q_min, generic_lynx.dq_max, generic_lynx.dh, generic_lynx.point_frames):
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 0


def test_a_file_arm_whose_chain_starts_at_the_base_origin_adds_no_base_point(tmp_path: Path) -> None:
    origin = '<origin xyz="0 0 0.1"/>'
    path = write_urdf(tmp_path, [("j0", "base", "l0", ""), ("j1", "l0", "tip", origin)], ["base", "l0", "tip"])
    arm = load_arm(path)
    assert arm.n_points == 3 and arm.point_frames.tolist() == [0, 1, 2]
    np.testing.assert_allclose(arm.joint_positions(np.zeros(2)), [[0, 0, 0], [0, 0, 0.1], [0, 0, 0.1]], atol=1e-15)


def test_an_arm_built_in_code_has_no_source_file(generic_lynx: lq.SerialArm) -> None:
    assert generic_lynx.source is None


def test_the_singularity_map_grids_60_values_per_pitch_joint_into_120_pixels(
    robot: lq.LynxArm, monkeypatch: pytest.MonkeyPatch
) -> None:
    """lynx-qp map's defaults, with the kinematics stood in for (all at the origin, sigma 0)."""
    counted: list[int] = []

    def fk(Q: np.ndarray) -> np.ndarray:
        counted.append(len(Q))
        return np.zeros((len(Q), 4, 4))

    stand_in = SimpleNamespace(
        n=5, q_min=robot.q_min, q_max=robot.q_max, fk=fk, jacobian=lambda Q: np.zeros((len(Q), 6, 5))
    )
    monkeypatch.setattr(workspace_map, "lynx", lambda: stand_in)
    monkeypatch.setattr(workspace_map, "singular_values", lambda J: np.zeros((len(J), 3)))
    data = workspace_map.singularity_map()
    assert sum(counted) == 60**3
    assert data["x"].shape == data["z"].shape == (120,) and data["sigma"].shape == (120, 120)


def test_a_reach_row_is_seeded_0_by_default() -> None:
    from lynx_qp import bench

    row = bench.reach_run("pinv", 1)
    assert row["seed"] == 0
    assert row["final_error_max_m"] == bench.reach_run("pinv", 1, seed=0)["final_error_max_m"]
