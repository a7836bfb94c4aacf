"""The rollout engine: tracking, the record and its metrics, controllers and plants."""

from __future__ import annotations

import csv
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp import rollout as rollout_module
from lynx_qp.cli import main
from lynx_qp.controllers import Controller, make_controller
from lynx_qp.rollout import ControllerSpec, Scenario, csv_text, rollout, summarize
from lynx_qp.taskfile import load_task
from lynx_qp.trajectories import Circle, Hold

TASKS = Path(__file__).resolve().parent.parent / "tasks"
SUMMARY_KEYS = {
    "task",
    "controller",
    "plant",
    "steps",
    "dt",
    "max_position_error_m",
    "rms_position_error_m",
    "max_orientation_error_rad",
    "peak_joint_speed_ratio",
    "velocity_limit_violations",
    "position_limit_violations",
    "min_singular_value",
    "step_time_us_median",
    "step_time_us_p99",
    "nan_steps",
    "statuses",
}


def circle_scenario(
    robot: lq.LynxArm, controller: str = "qp", closed_loop: bool = True, duration: float = 10.0
) -> Scenario:
    q0 = np.zeros(5)
    reference = Circle([0.255325, 0.0, 0.19225], 0.03, [1, 0, 0], 5.0, robot.fk(q0)[:3, 3])
    spec = ControllerSpec(type=controller, closed_loop=closed_loop)
    return Scenario("circle", robot, q0, 0.01, duration, reference, np.array([1.0, 1, 1, 0, 1, 0]), spec)


def test_closed_loop_qp_circle_stays_within_10_micrometres(robot: lq.LynxArm) -> None:
    record = rollout(circle_scenario(robot))
    summary = summarize(record)
    assert summary["max_position_error_m"] <= 1e-5
    assert summary["steps"] == 1000 and summary["statuses"] == {"optimal": 1000}
    # the whole circle was drawn: the end effector visited both sides of the centre in y and z
    assert record.p[:, 1].min() < -0.029 and record.p[:, 1].max() > 0.029
    assert record.p[:, 2].min() < 0.19225 - 0.029


def test_open_loop_circle_drifts_and_says_so(robot: lq.LynxArm) -> None:
    closed = summarize(rollout(circle_scenario(robot)))
    opened = summarize(rollout(circle_scenario(robot, closed_loop=False)))
    assert opened["max_position_error_m"] > 20 * closed["max_position_error_m"]
    assert opened["max_position_error_m"] > 1e-4


def test_csv_positions_are_the_fk_of_its_q_columns_and_summary_matches_its_errors(tmp_path: Path) -> None:
    out = tmp_path / "run"
    assert main(["run", str(TASKS / "circle.yaml"), "--out", str(out), "--no-plots", "--duration", "3"]) == 0
    with (out / "trajectory.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    summary = json.loads((out / "summary.json").read_text())
    assert len(rows) == summary["steps"] + 1 == 301
    Q = np.array([[float(row[f"q{i}"]) for i in range(5)] for row in rows])
    xyz = np.array([[float(row[c]) for c in ("x", "y", "z")] for row in rows])
    np.testing.assert_allclose(lq.lynx().fk(Q)[:, :3, 3], xyz, rtol=0, atol=1e-9)
    errors = np.array([float(row["position_error"]) for row in rows])
    assert summary["max_position_error_m"] == pytest.approx(errors.max(), rel=1e-11)
    xyz_ref = np.array([[float(row[c]) for c in ("x_ref", "y_ref", "z_ref")] for row in rows])
    np.testing.assert_allclose(np.linalg.norm(xyz - xyz_ref, axis=1), errors, rtol=1e-9, atol=1e-12)
    t = np.array([float(row["t"]) for row in rows])
    np.testing.assert_allclose(t, np.arange(301) * 0.01, atol=1e-12)
    assert rows[0]["status"] == "start" and {row["status"] for row in rows[1:]} == {"optimal"}
    assert SUMMARY_KEYS <= set(summary)


def test_recorded_dq_moves_the_kinematic_plant_to_the_next_row(robot: lq.LynxArm) -> None:
    record = rollout(circle_scenario(robot, "pinv", duration=1.0))
    np.testing.assert_allclose(record.q[1:], record.q[:-1] + record.dq[1:] * 0.01, atol=1e-15)
    np.testing.assert_array_equal(record.dq[0], 0.0)


def test_pinv_steps_are_the_course_ik_velocity(robot: lq.LynxArm) -> None:
    controller = make_controller("pinv", robot, 0.01, [1, 1, 1, 0, 1, 0], closed_loop=False)
    rng = np.random.default_rng(5)
    for q in robot.random_configurations(20, rng, margin=0.1):
        twist = rng.normal(size=6) * 0.05
        dq, status = controller.step(q, np.eye(4), twist)
        expected = lq.ik_velocity(robot, q, twist[:3], [np.nan, twist[4], np.nan])
        np.testing.assert_allclose(dq, expected, atol=1e-12)
        assert status == "ok"


def test_weighted_pinv_and_dls_minimise_the_weighted_residual(robot: lq.LynxArm) -> None:
    weights = np.array([2.0, 1.0, 0.5, 0.0, 3.0, 0.0])
    rng = np.random.default_rng(6)
    q = robot.random_configurations(1, rng, margin=0.1)[0]
    twist = rng.normal(size=6) * 0.05
    J = robot.jacobian(q)
    A, b = weights[:, None] * J, weights * twist
    pinv_dq, _ = make_controller("pinv", robot, 0.01, weights, closed_loop=False).step(q, np.eye(4), twist)
    np.testing.assert_allclose(pinv_dq, np.linalg.lstsq(A, b, rcond=None)[0], atol=1e-10)
    dls_dq, _ = make_controller("dls", robot, 0.01, weights, closed_loop=False, options={"damping": 0.1}).step(
        q, np.eye(4), twist
    )
    np.testing.assert_allclose(dls_dq, np.linalg.solve(A.T @ A + 0.01 * np.eye(5), A.T @ b), atol=1e-10)


def test_closed_loop_adds_gain_times_the_pose_error(robot: lq.LynxArm) -> None:
    q = np.array([0.1, 0.2, -0.3, 0.2, 0.0])
    target = robot.fk(q)
    target[:3, 3] += [0.001, -0.002, 0.0005]
    twist = np.array([0.01, 0.0, 0.0, 0.0, 0.0, 0.0])
    closed = make_controller("pinv", robot, 0.01, [1, 1, 1, 0, 0, 0], gain=4.0)
    dq, _ = closed.step(q, target, twist)
    expected = lq.ik_velocity(robot, q, twist[:3] + 4.0 * np.array([0.001, -0.002, 0.0005]), [np.nan] * 3)
    np.testing.assert_allclose(dq, expected, atol=1e-12)


@pytest.mark.parametrize("path", sorted(TASKS.glob("*.yaml")), ids=lambda p: p.stem)
def test_every_task_file_with_the_qp_keeps_every_limit(path: Path) -> None:
    scenario, _ = load_task(path, controller="qp")
    if scenario.plant != "kinematic":
        pytest.skip("the limits are the kinematic plant's promise; the MuJoCo run is tested below")
    summary = summarize(rollout(scenario))
    assert summary["velocity_limit_violations"] == 0
    assert summary["position_limit_violations"] == 0
    assert summary["nan_steps"] == 0
    assert summary["peak_joint_speed_ratio"] <= 1.0 + 1e-9


def test_pinv_violations_are_counted_as_they_are() -> None:
    scenario, _ = load_task(TASKS / "singular_start.yaml", controller="pinv")
    record = rollout(scenario)
    summary = summarize(record)
    over_speed = np.any(np.abs(record.dq[1:]) > scenario.robot.dq_max + 1e-9, axis=1)
    outside = np.any(
        (record.q[1:] < scenario.robot.q_min - 1e-9) | (record.q[1:] > scenario.robot.q_max + 1e-9), axis=1
    )
    assert summary["velocity_limit_violations"] == int(over_speed.sum()) > 0
    assert summary["position_limit_violations"] == int(outside.sum()) > 0
    assert summary["peak_joint_speed_ratio"] == pytest.approx(np.max(np.abs(record.dq[1:]) / scenario.robot.dq_max))


def test_mujoco_plant_adds_tracking_error_and_time() -> None:
    scenario, _ = load_task(TASKS / "circle_mujoco.yaml")
    scenario.duration = 2.0
    dynamic = summarize(rollout(scenario))
    scenario.plant = "kinematic"
    kinematic = summarize(rollout(scenario))
    assert dynamic["plant"] == "mujoco" and dynamic["steps"] == 200
    assert dynamic["max_position_error_m"] > 10 * kinematic["max_position_error_m"]
    assert dynamic["max_position_error_m"] < 0.01  # still following the circle
    assert dynamic["velocity_limit_violations"] == 0


def test_mink_tracks_the_circle_closed_loop(robot: lq.LynxArm) -> None:
    summary = summarize(rollout(circle_scenario(robot, "mink", duration=2.0)))
    assert summary["max_position_error_m"] < 1e-4
    assert summary["statuses"] == {"ok": 200}
    assert summary["velocity_limit_violations"] == summary["position_limit_violations"] == 0


def test_joint_velocity_reference_moves_the_joints_at_their_speed() -> None:
    scenario, _ = load_task(TASKS / "spiral.yaml")
    scenario.duration = 5.0
    record = rollout(scenario)
    np.testing.assert_allclose(record.q[-1], np.array([0.0072, 0.006, -0.009, 0.009, 0.012]) * 5.0, atol=1e-12)
    assert summarize(record)["controller"] == "joint_velocity"
    assert record.position_error.max() < 1e-12


class _NanEveryThird(Controller):
    name = "nan"

    def step(self, q: np.ndarray, target: np.ndarray, twist_ff: np.ndarray) -> tuple[np.ndarray, str]:
        self.calls = getattr(self, "calls", -rollout_module.WARM_UP_STEPS) + 1  # the rollout's warm-up calls first
        dq = np.full(self.robot.n, np.nan) if self.calls % 3 == 2 else np.full(self.robot.n, 0.01)
        return dq, "ok"


def test_a_nan_command_is_counted_and_the_plant_does_not_move(
    robot: lq.LynxArm, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(
        rollout_module, "make_controller", lambda *a, **k: _NanEveryThird(robot, 0.01, np.ones(6), True, 1.0)
    )
    scenario = Scenario("h", robot, np.zeros(5), 0.01, 0.06, Hold(robot.fk(np.zeros(5))[:3, 3]), np.ones(6))
    record = rollout(scenario)
    summary = summarize(record)
    assert summary["nan_steps"] == 2 and summary["statuses"] == {"ok": 4, "nan": 2}
    np.testing.assert_allclose(record.q[-1], np.full(5, 0.01 * 4 * 0.01))
    assert np.isfinite(record.q).all()
    assert "nan" in csv_text(record).splitlines()[3]


def test_a_non_finite_error_is_not_reported_as_a_small_one(robot: lq.LynxArm) -> None:
    record = rollout(circle_scenario(robot, "pinv", duration=0.1))
    record.position_error[5] = np.inf
    summary = summarize(record)
    assert summary["max_position_error_m"] is None and summary["rms_position_error_m"] is None
    assert summary["nan_steps"] == 1


class _Huge(Controller):
    name = "huge"

    def step(self, q: np.ndarray, target: np.ndarray, twist_ff: np.ndarray) -> tuple[np.ndarray, str]:
        return np.full(self.robot.n, 1e12), "ok"


def test_an_unstable_mujoco_step_is_flagged(robot: lq.LynxArm, monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.chdir(tmp_path)  # MuJoCo would write MUJOCO_LOG.TXT where it runs
    monkeypatch.setattr(rollout_module, "make_controller", lambda *a, **k: _Huge(robot, 0.01, np.ones(6), True, 1.0))
    scenario = Scenario(
        "h", robot, np.zeros(5), 0.01, 0.03, Hold(robot.fk(np.zeros(5))[:3, 3]), np.ones(6), plant="mujoco"
    )
    record = rollout(scenario)
    assert all("plant_unstable" in status for status in record.status[1:])
    assert list(tmp_path.iterdir()) == []  # its warning text kept by the plant, no MUJOCO_LOG.TXT


def test_a_run_pressed_against_a_limit_says_so_and_names_the_joint(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from lynx_qp.cli import main

    assert main(["run", str(TASKS / "wrist.yaml"), "--out", str(tmp_path / "w"), "--no-plots"]) == 0
    printed = capsys.readouterr().out
    summary = json.loads((tmp_path / "w" / "summary.json").read_text())
    assert summary["statuses"] == {"optimal": 800}  # nothing in the statuses says it
    assert summary["steps_at_position_limit"] == 584
    assert summary["joints_at_position_limit"] == {"shoulder_pitch": 9, "wrist_pitch": 584}
    assert "joints_at_position_limit   shoulder_pitch 9 steps (0.09 s), wrist_pitch 584 steps (5.84 s)" in printed
    assert main(["run", str(TASKS / "line.yaml"), "--out", str(tmp_path / "l"), "--no-plots"]) == 0
    line = json.loads((tmp_path / "l" / "summary.json").read_text())
    assert line["steps_at_position_limit"] == 0 and line["joints_at_position_limit"] == {}
    assert "joints_at_position_limit   none" in capsys.readouterr().out


def test_at_a_position_limit_means_within_1e_6(robot: lq.LynxArm) -> None:
    from lynx_qp.rollout import summarize

    scenario, _ = load_task(TASKS / "line.yaml")
    record = rollout(replace(scenario, duration=0.04))
    q = record.q.copy()
    q[1, 0] = robot.q_max[0] - 1e-6  # at the limit (within 1e-6)
    q[2, 2] = robot.q_min[2] + 2e-6  # not yet
    q[3, 4] = robot.q_min[4] - 0.5  # past it
    summary = summarize(replace(record, q=q))
    assert summary["steps_at_position_limit"] == 2
    assert summary["joints_at_position_limit"] == {"base_yaw": 1, "wrist_roll": 1}


def test_a_dq_that_is_not_finite_is_recorded_and_the_arm_does_not_move(robot: lq.LynxArm) -> None:
    from lynx_qp.plants import KinematicPlant, MujocoPlant

    for plant in (KinematicPlant(robot, 0.01), MujocoPlant(robot, 0.01)):
        Q = np.zeros((3, 5))
        DQ = np.zeros((3, 5))
        Q[0] = plant.reset(np.full(5, 0.1))
        for bad in (np.inf, np.nan):
            dq = np.full(5, 0.5)
            dq[2] = bad
            assert plant.advance(Q, DQ, 1, dq) is False
            assert np.isfinite(Q[1]).all()
            if isinstance(plant, KinematicPlant):
                assert np.array_equal(Q[1], Q[0])  # no motion
            else:
                assert np.allclose(Q[1], Q[0], atol=3e-3)  # no command: only gravity's sag
            assert np.array_equal(DQ[1], dq, equal_nan=True)  # recorded as given
        assert plant.advance(Q, DQ, 2, np.full(5, 0.5)) is True
        assert np.all(Q[2] > Q[1])  # a finite one moves it


@pytest.mark.parametrize("weights", [np.ones(6), np.array([1.0, 1, 1, 0, 1, 0]), np.array([2.0, 0.5, 1, 0, 0, 0.3])])
def test_the_records_sigma_min_is_numpys_singular_value(weights: np.ndarray) -> None:
    """The record's sigma_min (a compiled row-by-row kernel) against numpy's SVD of W J, on the
    Lynx and the 7-joint Panda, over random configurations (singular ones included)."""
    from lynx_qp.sim_kernels import trace

    rng = np.random.default_rng(3)
    panda = lq.load_arm(Path(__file__).resolve().parents[1] / "examples" / "arms" / "panda.urdf", "panda_hand_tcp")
    for arm in (lq.lynx(), panda):
        Q = np.vstack([arm.random_configurations(500, rng), np.zeros((1, arm.n))])
        out, p, angle, quaternion = np.empty(len(Q)), np.empty((len(Q), 3)), np.empty(len(Q)), np.empty((len(Q), 4))
        trace(arm._table, Q, np.broadcast_to(np.eye(3), (len(Q), 3, 3)), weights, False, p, quaternion, angle, out)
        np.testing.assert_allclose(p, arm.fk(Q)[:, :3, 3], rtol=0, atol=1e-14)
        k = int(np.count_nonzero(weights))
        expected = np.linalg.svd(arm.jacobian(Q) * weights[:, None], compute_uv=False)[:, min(k, arm.n) - 1]
        np.testing.assert_allclose(out, expected, rtol=1e-9, atol=1e-10)


@pytest.mark.parametrize(
    "weights",
    [
        [1, 1, 1, 0, 0, 0],
        [1, 1, 1, 0.5, 0, 0],
        [0, 0, 0, 0, 0.3, 0],
        [1, 0, 0, 0, 0, 2.0],
        [0, 0, 0, 1, 1, 1.0],
        [0.0] * 6,
    ],
)
@pytest.mark.parametrize("tool_axes", [False, True])
def test_the_records_trace_is_position_weighted_rotation_error_and_sigma_min(
    robot: lq.LynxArm, weights: list, tool_axes: bool
) -> None:
    """sim_kernels.trace per row: the end-effector position, the norm of the rotation vector of
    R0 R(q)^T over the weighted angular axes (weights select, they do not scale), and the
    min(k, n)-th singular value of W J (NaN with no axis weighted), each worked out here; with
    tool_axes (a controller's frame "tool") the rotation vector and J in the tool's own axes."""
    from scipy.spatial.transform import Rotation

    from lynx_qp.sim_kernels import trace

    rng = np.random.default_rng(4)
    Q = robot.random_configurations(4, rng)
    R0 = Rotation.from_rotvec([0.3, -0.2, 0.5]).as_matrix() @ robot.fk(Q[0])[:3, :3]
    w = np.array(weights, dtype=float)
    p, angle, sigma, quaternion = np.empty((4, 3)), np.empty(4), np.empty(4), np.empty((4, 4))
    R_ref = np.array([Rotation.from_rotvec([0.1 * k, 0.0, -0.2]).as_matrix() @ R0 for k in range(4)])  # one a row
    trace(robot._table, Q, R_ref, w, tool_axes, p, quaternion, angle, sigma)
    k = int(np.count_nonzero(w))
    for row, q in enumerate(Q):
        T = robot.fk(q)
        np.testing.assert_allclose(p[row], T[:3, 3], atol=1e-12)
        rotation = Rotation.from_matrix(R_ref[row] @ T[:3, :3].T).as_rotvec()
        J = robot.jacobian(q)
        if tool_axes:
            rotation = T[:3, :3].T @ rotation
            J = np.vstack([T[:3, :3].T @ J[:3], T[:3, :3].T @ J[3:]])
        x, y, z, w_part = Rotation.from_matrix(T[:3, :3]).as_quat()
        np.testing.assert_allclose(quaternion[row], np.sign(w_part) * np.array([w_part, x, y, z]), atol=1e-12)
        np.testing.assert_allclose(angle[row], np.linalg.norm(rotation[w[3:] > 0]), atol=1e-9)
        if k == 0:
            assert np.isnan(sigma[row])
        else:
            values = np.linalg.svd(np.diag(w) @ J, compute_uv=False)
            np.testing.assert_allclose(sigma[row], values[min(k, robot.n) - 1], rtol=1e-9, atol=1e-12)


def _pose_circle(panda: lq.SerialArm, closed_loop: bool, feedforward: str = "secant") -> Scenario:
    """A 4 cm circle with the tool tilting 30 degrees and turning 90 degrees about its axis and
    back (12 s), full-pose weights, on the Panda."""
    from scipy.spatial.transform import Rotation

    from lynx_qp.poses import OrientationWaypoints, PoseReference

    q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    T0 = panda.fk(q0)
    tilt = T0[:3, :3] @ Rotation.from_rotvec([np.pi / 6, 0.0, 0.0]).as_matrix()  # about the tool's own x
    turned = tilt @ Rotation.from_rotvec([0.0, 0.0, np.pi / 2]).as_matrix()
    orientation = OrientationWaypoints(T0[:3, :3], [tilt, turned, T0[:3, :3]], [4.0, 8.0, 12.0], "smooth")
    circle = Circle(T0[:3, 3] - [0.04, 0.0, 0.0], 0.04, [0.0, 0.0, 1.0], 12.0, T0[:3, 3])
    spec = ControllerSpec(type="qp", closed_loop=closed_loop, feedforward=feedforward)
    reference = PoseReference(circle, orientation)
    return Scenario("pose_circle", panda, q0, 0.01, 12.0, reference, np.ones(6), spec)


@pytest.fixture(scope="module")
def panda() -> lq.SerialArm:
    return lq.load_arm(Path(__file__).resolve().parents[1] / "examples" / "arms" / "panda.urdf", "panda_hand_tcp")


@pytest.mark.parametrize("feedforward", ["secant", "analytic"])
def test_a_pose_reference_is_tracked_in_orientation_too(panda: lq.SerialArm, feedforward: str) -> None:
    """The record's orientation error is the reference orientation's (turning along the path),
    the targets carry it and the feed-forward its angular velocity: the closed loop holds the
    pose circle to 10 um and 1e-4 rad (secant feed-forward); the record's quaternions are the poses' and the
    reference's."""
    scenario = _pose_circle(panda, closed_loop=True, feedforward=feedforward)
    record = rollout(scenario)
    summary = summarize(record)
    # the analytic feed-forward (the velocities at t_k) is first order in dt: the secant (default) is not
    position, angle = (1e-5, 1e-4) if feedforward == "secant" else (2e-5, 5e-4)
    assert summary["max_position_error_m"] < position
    assert summary["max_orientation_error_rad"] < angle
    assert 0 < summary["rms_orientation_error_rad"] <= summary["max_orientation_error_rad"]
    from scipy.spatial.transform import Rotation

    reference = scenario.reference
    assert isinstance(reference, lq.poses.PoseReference)
    expected_ref = Rotation.from_matrix(reference.rotations(record.t)).as_quat(canonical=True, scalar_first=True)
    assert record.quaternion_ref is not None and record.quaternion is not None
    np.testing.assert_allclose(record.quaternion_ref, expected_ref, atol=1e-12)
    achieved = Rotation.from_matrix(panda.fk(record.q)[:, :3, :3]).as_quat(canonical=True, scalar_first=True)
    np.testing.assert_allclose(record.quaternion, achieved, atol=1e-12)
    turned = Rotation.from_matrix(reference.rotations(np.array([8.0]))[0] @ reference.rotations(np.array([0.0]))[0].T)
    assert turned.magnitude() > 1.0  # the orientation really moves along the path


def test_a_pose_reference_open_loop_turns_by_its_angular_feedforward(panda: lq.SerialArm) -> None:
    """Open loop, only the feed-forward twist moves the tool: it follows the turning orientation
    to within the secant's first-order drift (without the angular part it would stay behind
    by the whole 90-degree turn)."""
    summary = summarize(rollout(_pose_circle(panda, closed_loop=False)))
    assert summary["max_orientation_error_rad"] < 2e-3


def test_the_csv_has_the_pose_as_quaternions_for_a_pose_reference(panda: lq.SerialArm) -> None:
    scenario = replace(_pose_circle(panda, closed_loop=True), duration=0.5)
    record = rollout(scenario)
    rows = list(csv.DictReader(csv_text(record).splitlines()))
    header = list(rows[0])
    assert header[header.index("z_ref") + 1 : header.index("z_ref") + 9] == [
        "qw", "qx", "qy", "qz", "qw_ref", "qx_ref", "qy_ref", "qz_ref",
    ]  # fmt: skip
    last = rows[-1]
    np.testing.assert_allclose([float(last[f"q{p}"]) for p in "wxyz"], record.quaternion[-1], rtol=0, atol=0)
    plain = next(iter(csv.DictReader(csv_text(rollout(circle_scenario(lq.lynx(), duration=0.1))).splitlines())))
    assert "qw" in plain and "qw_ref" not in plain  # a reference without orientation: no reference column


def test_a_reference_beyond_the_arms_reach_is_flagged_counted_and_located(robot: lq.LynxArm) -> None:
    """A line to (5, 0, 0) m: the steps whose reference lies beyond robot.reach from the base
    end in "+out_of_reach", the summary counts them and says when and where it first left."""
    from lynx_qp.trajectories import Line

    q0 = np.zeros(5)
    line = Line.to(robot.fk(q0)[:3, 3], [5.0, 0.0, 0.0], 1.0)
    scenario = Scenario("far", robot, q0, 0.01, 0.5, line, np.array([1.0, 1, 1, 0, 0, 0]))
    record = rollout(scenario)
    summary = summarize(record)
    beyond = np.linalg.norm(record.p_ref[:-1], axis=1) > robot.reach
    assert 0 < beyond.sum() < 50  # it leaves the reach part way
    assert [s.endswith("+out_of_reach") for s in record.status[1:]] == list(beyond)
    assert summary["steps_out_of_reach"] == int(beyond.sum())
    first = int(np.argmax(beyond))
    where = summary["out_of_reach"]
    assert where["first_t_s"] == record.t[first] and where["reference_m"] == list(record.p_ref[first])
    assert where["distance_m"] > robot.reach >= np.linalg.norm(record.p_ref[first - 1])
    assert summarize(rollout(circle_scenario(robot, duration=0.2)))["out_of_reach"] is None


def test_with_the_qp_on_tool_axes_the_record_measures_the_orientation_on_them(robot: lq.LynxArm) -> None:
    """frame: tool weighs the tool's own axes; the record's orientation error is then the norm
    of R^T log(R_ref R^T) over the weighted ones (here the roll about the tool's z alone)."""
    from scipy.spatial.transform import Rotation

    from lynx_qp.poses import FixedOrientation, PoseReference

    q0 = np.array([0.1, 0.3, -0.6, 0.2, 0.1])
    T0 = robot.fk(q0)
    R_ref = T0[:3, :3] @ Rotation.from_rotvec([0.2, -0.1, 0.4]).as_matrix()  # partly unreachable
    reference = PoseReference(Hold(T0[:3, 3]), FixedOrientation(R_ref))
    weights = np.array([1.0, 1, 1, 0, 0, 1])
    spec = ControllerSpec(type="qp", options={"frame": "tool"})
    record = rollout(Scenario("tool_axes", robot, q0, 0.01, 0.3, reference, weights, spec))
    R = robot.fk(record.q)[:, :3, :3]
    error = Rotation.from_matrix(R_ref @ np.transpose(R, (0, 2, 1))).as_rotvec()
    in_tool = np.einsum("nji,nj->ni", R, error)  # R^T e
    np.testing.assert_allclose(record.orientation_error, np.abs(in_tool[:, 2]), rtol=0, atol=1e-9)
    assert np.abs(np.linalg.norm(error, axis=1) - record.orientation_error).max() > 1e-3  # not the base norm


def test_a_joint_velocity_reference_runs_no_controller_even_when_one_is_given(robot: lq.LynxArm) -> None:
    from lynx_qp.trajectories import JointVelocity

    given = make_controller("pinv", robot, 0.01, np.ones(6))
    spin = JointVelocity(robot, np.zeros(5), np.full(5, 0.1))
    scenario = Scenario("spin", robot, np.zeros(5), 0.01, 0.05, spin, np.ones(6))
    record = rollout(scenario, controller=given)
    assert record.controller == "joint_velocity" and set(record.status[1:]) == {"joint_velocity"}
    np.testing.assert_allclose(record.q[-1], np.full(5, 0.005), rtol=0, atol=1e-15)


def test_a_runs_trajectory_csv_plays_back_as_a_pose_file(tmp_path: Path) -> None:
    """trajectory.csv's t, x, y, z, qw, qx, qy, qz are a pose file's columns (DESIGN.md's names):
    the recorded poses come back from poses.PoseFile."""
    from scipy.spatial.transform import Rotation

    from lynx_qp.poses import PoseFile

    scenario, _ = load_task(Path(__file__).resolve().parents[1] / "tasks" / "lynx_pose_circle.yaml", duration=0.5)
    record = rollout(scenario)
    path = tmp_path / "trajectory.csv"
    path.write_text(csv_text(record))
    played = PoseFile(path)
    np.testing.assert_allclose(played.positions(record.t), record.p, rtol=0, atol=1e-15)
    quaternions = Rotation.from_matrix(played.rotations(record.t)).as_quat(canonical=True, scalar_first=True)
    np.testing.assert_allclose(quaternions, record.quaternion, rtol=0, atol=1e-12)
