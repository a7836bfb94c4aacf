"""Tests from the review of the run/rollout change: each kills a mutant that the other tests let through."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import lynx_qp
import lynx_qp as lq
from lynx_qp import rollout as rollout_module
from lynx_qp.controllers import Controller, make_controller
from lynx_qp.lie import orientation_error, pose_error
from lynx_qp.plants import MujocoPlant
from lynx_qp.rollout import ControllerSpec, Scenario, rollout, summarize
from lynx_qp.taskfile import load_task
from lynx_qp.trajectories import Circle, JointVelocity, Line, Waypoints

TASKS = Path(lynx_qp.__file__).parent.parent / "tasks"
START = np.array([0.255325, 0.0, 0.22225])


@pytest.mark.parametrize("angle", [1e-9, 0.3, 1.0, 2.0, 2.8, 3.0, np.pi - 1e-7])
def test_orientation_error_is_the_rotation_vector(angle):
    rng = np.random.default_rng(1)
    for _ in range(20):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        R = Rotation.random(random_state=rng).as_matrix()
        Rt = Rotation.from_rotvec(angle * axis).as_matrix() @ R
        np.testing.assert_allclose(orientation_error(Rt, R), angle * axis, atol=1e-9)


def test_pose_task_gain_scales_rotation():
    R = Rotation.from_rotvec([0, 0.2, 0]).as_matrix()
    T = np.eye(4)
    Tt = np.eye(4)
    Tt[:3, :3] = R
    np.testing.assert_allclose(pose_error(T, Tt, 4.0)[3:], [0, 0.8, 0], atol=1e-12)


def test_steps_round_to_nearest():
    s = Scenario("x", lq.lynx(), np.zeros(5), 0.1, 0.7, Line(START, [0, 0, 0]), np.ones(6))
    assert s.steps == 7


def test_open_loop_file_is_open_loop():
    s, _ = load_task(TASKS / "circle_open_loop.yaml")
    assert s.controller.closed_loop is False


def test_smooth_is_min_jerk():
    w = Waypoints(START, [[0.2, 0.1, 0.15]], [2.0], "smooth")
    s = 10 * 0.25**3 - 15 * 0.25**4 + 6 * 0.25**5
    np.testing.assert_allclose(w.positions(np.array([0.5]))[0], START + s * (np.array([0.2, 0.1, 0.15]) - START))


def test_joint_velocity_starts_at_start():
    r = lq.lynx()
    q0 = np.array([0.3, 0.2, -0.4, 0.1, 0.2])
    ref = JointVelocity(r, q0, [0.1] * 5)
    np.testing.assert_allclose(ref.positions(np.array([0.0]))[0], r.fk(q0)[:3, 3])


def test_qp_gain_reaches_qp():
    r = lq.lynx()
    q = np.array([0.1, 0.2, -0.3, 0.2, 0.0])
    target = r.fk(q)
    target[:3, 3] += [0.001, -0.002, 0.0005]
    c = make_controller("qp", r, 0.01, [1, 1, 1, 0, 0, 0], gain=4.0, options={"guide": False})  # 2.3 mm: no guide
    dq, _ = c.step(q, target, np.zeros(6))
    expected = lq.ik_velocity(r, q, 4.0 * np.array([0.001, -0.002, 0.0005]), [np.nan] * 3)
    np.testing.assert_allclose(dq, expected, atol=1e-5)


def test_qp_open_loop_holds_weighted_angular_axis():
    r = lq.lynx()
    rng = np.random.default_rng(3)
    c = make_controller("qp", r, 0.01, [1, 1, 1, 0, 1, 0], closed_loop=False)
    for q in r.random_configurations(5, rng, margin=0.3):
        twist = np.array([0.01, 0.0, 0.0, 0.0, 0.0, 0.0])
        dq, _ = c.step(q, np.eye(4), twist)
        assert abs((r.jacobian(q) @ dq)[4]) < 1e-4


def test_mujoco_reset_uses_q():
    r = lq.lynx()
    q = np.array([0.3, 0.2, -0.4, 0.1, 0.2])
    np.testing.assert_allclose(MujocoPlant(r, 0.01).reset(q), q)


def test_mujoco_plant_physics_settings():
    p = MujocoPlant(lq.lynx(), 0.01)
    assert p.substeps == 5 and p.model.opt.timestep == pytest.approx(0.002)
    np.testing.assert_allclose(p.model.opt.gravity, [0, 0, -9.81])
    np.testing.assert_allclose(p.model.actuator_gainprm[:, 0], 5.0)


def test_sigma_min_is_the_kth_singular_value():
    r = lq.lynx()
    w = np.array([1.0, 1, 1, 0, 1, 0])
    rec = rollout(Scenario("h", r, np.zeros(5), 0.01, 0.02, Line(START, [0, 0, 0]), w, ControllerSpec("pinv")))
    assert rec.sigma_min[0] == pytest.approx(np.linalg.svd(w[:, None] * r.jacobian(np.zeros(5)), compute_uv=False)[3])


class Spy(Controller):
    def step(self, q, target, ff):
        self.seen = getattr(self, "seen", [])
        self.seen.append((target[:3, 3].copy(), ff.copy()))
        return np.zeros(self.robot.n), "ok"


@pytest.mark.parametrize("ff", ["secant", "analytic"])
def test_rollout_feeds_targets_and_feedforward(ff, monkeypatch):
    r = lq.lynx()
    spy = Spy(r, 0.01, np.ones(6), True, 1.0)
    monkeypatch.setattr(rollout_module, "make_controller", lambda *a, **k: spy)
    ref = Circle([0.255325, 0, 0.19225], 0.03, [1, 0, 0], 0.5, START)
    rollout(Scenario("c", r, np.zeros(5), 0.01, 0.05, ref, np.ones(6), ControllerSpec(feedforward=ff)))
    t = np.arange(6) * 0.01
    p = ref.positions(t)
    seen = spy.seen[rollout_module.WARM_UP_STEPS :]  # after warm-up
    np.testing.assert_allclose([s[0] for s in seen], p[:-1])
    want = ref.velocities(t[:-1]) if ff == "analytic" else np.diff(p, axis=0) / 0.01
    np.testing.assert_allclose([s[1][:3] for s in seen], want)


def _circle_record(controller: str = "qp", duration: float = 1.0):  # type: ignore[no-untyped-def]
    scenario, _ = load_task(TASKS / "circle.yaml", controller=controller, duration=duration)
    return rollout(scenario)


def test_summary_figures_are_those_of_the_record() -> None:
    record = _circle_record()
    summary = summarize(record)
    error = record.position_error
    assert summary["rms_position_error_m"] == pytest.approx(float(np.sqrt(np.mean(error**2))), rel=1e-12)
    assert summary["final_position_error_m"] == error[-1]
    assert summary["step_time_us_median"] == pytest.approx(float(np.median(record.step_time_s[1:]) * 1e6))
    assert summary["step_time_us_p99"] == pytest.approx(float(np.percentile(record.step_time_s[1:], 99) * 1e6))
    assert summary["max_orientation_error_rad"] == pytest.approx(float(np.max(record.orientation_error)))
    assert summary["min_singular_value"] == pytest.approx(float(np.min(record.sigma_min)))
    R0 = lq.lynx().fk(np.zeros(5))[:3, :3]
    R = lq.lynx().fk(record.q[-1])[:3, :3]
    assert record.orientation_error[-1] == pytest.approx(abs(Rotation.from_matrix(R0 @ R.T).as_rotvec()[1]), abs=1e-12)


def test_csv_columns_are_the_records_exactly(tmp_path: Path) -> None:
    """Every float of trajectory.csv reads back to the record's own double (an exact writer),
    NaN included; the status column is the record's."""
    from lynx_qp.rollout import csv_columns, csv_text

    record = _circle_record(duration=0.2)
    rows = [line.split(",") for line in csv_text(record).splitlines()]
    header, body = rows[0], rows[1:]
    n = record.q.shape[1]
    expected: dict[str, object] = {"t": record.t}  # from the record's own fields, not csv_columns
    expected.update({f"q{i}": record.q[:, i] for i in range(n)})
    expected.update({f"dq{i}": record.dq[:, i] for i in range(n)})
    expected.update({axis: record.p[:, i] for i, axis in enumerate("xyz")})
    expected.update({f"{axis}_ref": record.p_ref[:, i] for i, axis in enumerate("xyz")})
    assert record.quaternion is not None and record.quaternion_ref is None  # no reference orientation
    expected.update({f"q{part}": record.quaternion[:, i] for i, part in enumerate("wxyz")})
    expected["position_error"] = record.position_error
    expected["orientation_error"] = record.orientation_error
    expected["sigma_min"] = record.sigma_min
    expected["step_time_us"] = record.step_time_s * 1e6
    assert header == [*expected, "status"] and header == list(csv_columns(record)) and len(body) == len(record.t)
    for k, name in enumerate(header[:-1]):
        values = np.array([float(r[k]) for r in body])
        np.testing.assert_array_equal(values, np.asarray(expected[name], dtype=float), err_msg=name)
    assert np.ptp(record.dq[:, 2]) > 0 and np.ptp(record.sigma_min) > 0  # columns that can tell apart
    assert [r[-1] for r in body] == record.status
    assert np.isnan(float(body[0][header.index("step_time_us")]))  # row 0 has no step


def test_violation_counts_use_the_1e9_tolerance() -> None:
    record = _circle_record("pinv", duration=0.05)
    record.dq[2, 1] = record.dq_max[1] + 1e-6
    record.dq[3, 1] = record.dq_max[1] + 1e-12
    record.q[4, 0] = record.q_max[0] + 1e-6
    record.q[5, 0] = record.q_min[0] - 1e-12
    summary = summarize(record)
    assert summary["velocity_limit_violations"] == 1 and summary["position_limit_violations"] == 1


def test_task_file_options_reach_the_scenario(tmp_path: Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_text(
        "name: foo\ndt: 0.02\nduration: 1\nreference: {type: line, velocity: [-0.01, 0, 0]}\n"
        "controller: {type: qp, closed_loop: false, feedforward: analytic, position_gain: 0.25, "
        "damping: {threshold: 0.1}}\nlimits: {q_min: [-1, -1, -1, -1, -1]}\n"
    )
    scenario, _ = load_task(path)
    assert scenario.name == "foo" and scenario.dt == 0.02 and scenario.steps == 50
    assert scenario.controller.closed_loop is False and scenario.controller.feedforward == "analytic"
    assert scenario.controller.options["position_gain"] == 0.25
    assert scenario.controller.options["damping"].threshold == 0.1
    np.testing.assert_array_equal(scenario.robot.q_min, [-1] * 5)
    np.testing.assert_array_equal(scenario.reference.velocity, [-0.01, 0, 0])
    dls = tmp_path / "d.yaml"
    dls.write_text("duration: 1\nreference: {type: hold}\ncontroller: {type: dls}\n")
    spec = load_task(dls)[0].controller
    assert spec.options == {}  # left out: the controller's own default, not a copy of it
    from lynx_qp.controllers import make_controller

    assert make_controller(spec.type, scenario.robot, 0.01, np.ones(6), options=spec.options).damping == 0.05


def test_cli_no_animation_notes_and_infinite_duration(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from lynx_qp.cli import main

    out = tmp_path / "o"
    assert main(["run", str(TASKS / "circle.yaml"), "--out", str(out), "--duration", "0.2", "--no-animation"]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        ".lynx-qp-output.json", "errors.png", "joint_speeds.png", "path.png", "sigma.png", "summary.json", "trajectory.csv",
    ]  # fmt: skip
    capsys.readouterr()
    task = tmp_path / "t.yaml"
    task.write_text("duration: 0.1\nreference: {type: hold}\ncontroller: {type: qp, damping: 0.01}\n")
    assert main(["run", str(task), "--controller", "pinv", "--out", str(tmp_path / "p"), "--no-plots"]) == 0
    assert "note: --controller pinv: ignoring the file's controller options ['damping']" in capsys.readouterr().err
    assert main(["run", str(task), "--duration", "inf", "--out", str(tmp_path / "q")]) == 2
    assert capsys.readouterr().err == "error: --duration: must be a finite number > 0 [s]; got inf\n"


def test_spiral_statuses_and_mink_limits_and_failure(monkeypatch: pytest.MonkeyPatch) -> None:
    scenario, _ = load_task(TASKS / "spiral.yaml", duration=1.0)
    assert summarize(rollout(scenario))["statuses"] == {"joint_velocity": 100}
    slow, _ = load_task(TASKS / "circle.yaml", controller="mink", duration=2.0)
    slow.robot = lq.lynx(dq_max=0.1)  # the circle needs about 0.2 rad/s: mink must hold 0.1
    summary = summarize(rollout(slow))
    assert summary["velocity_limit_violations"] == 0 and summary["peak_joint_speed_ratio"] > 0.99
    import mink

    controller = make_controller("mink", lq.lynx(), 0.01, [1, 1, 1, 0, 0, 0])

    def fail(*args: object, **kwargs: object) -> None:
        raise mink.exceptions.NoSolutionFound("daqp")

    monkeypatch.setattr(mink, "solve_ik", fail)
    dq, status = controller.step(np.zeros(5), lq.lynx().fk(np.zeros(5)), np.zeros(6))
    assert status == "no_solution" and np.array_equal(dq, np.zeros(5))
