"""QP controller features tested by what they do, and properties over drawn settings."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import lynx_qp as lq
from lynx_qp.qp.solvers import available_solvers

Q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])


def test_orientation_tracking_turns_the_tool_to_the_target(robot: lq.LynxArm) -> None:
    q_goal = np.array([0.2, -0.2, 0.4, -0.9, 1.0])
    target = robot.fk(q_goal)
    controller = lq.QPController(robot, 0.01)
    q = Q.copy()
    angles = []
    for _ in range(400):
        q = q + controller.track(q, target, weights=[1, 1, 1, 1, 1, 1]).dq * 0.01
        R = robot.fk(q)[:3, :3]
        angles.append(np.linalg.norm(Rotation.from_matrix(target[:3, :3] @ R.T).as_rotvec()))
    start = np.linalg.norm(Rotation.from_matrix(target[:3, :3] @ robot.fk(Q)[:3, :3].T).as_rotvec())
    assert start > 0.3 and angles[-1] < 1e-6
    assert np.linalg.norm(robot.fk(q)[:3, 3] - target[:3, 3]) < 1e-6


def test_feed_forward_twist_is_followed_when_the_pose_is_met(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, 0.01, damping=1e-6)
    twist = np.array([0.01, -0.02, 0.005, 0.0, 0.0, 0.0])
    sol = controller.track(Q, robot.fk(Q), twist_ff=twist, weights=[1, 1, 1, 0, 0, 0])
    np.testing.assert_allclose(robot.jacobian(Q)[:3] @ sol.dq, twist[:3], atol=1e-9)
    still = controller.track(Q, robot.fk(Q), weights=[1, 1, 1, 0, 0, 0])
    np.testing.assert_allclose(still.dq, 0.0, atol=1e-15)


def test_closed_loop_sign_moves_toward_the_target(robot: lq.LynxArm) -> None:
    target = robot.fk(Q)
    target[:3, 3] += [0.002, 0.0, 0.0]
    target[:3, :3] = Rotation.from_rotvec([0.0, 0.0, 0.01]).as_matrix() @ target[:3, :3]
    controller = lq.QPController(robot, 0.01, damping=1e-6, tracking_gain=10.0)
    sol = controller.track(Q, target, weights=[1, 1, 1, 1, 1, 1])
    twist = robot.jacobian(Q) @ sol.dq
    assert twist[0] > 0.0 and twist[5] > 0.0  # toward +x and turning about +z, as the error says


def test_tool_frame_weights_select_tool_axes(robot: lq.LynxArm) -> None:
    R = robot.fk(Q)[:3, :3]
    v_tool = np.array([0.01, -0.02, 0.03])
    weights = [1, 1, 0, 0, 0, 0]  # the tool's x and y only
    tool = lq.QPController(robot, 0.01, frame="tool", damping=1e-6).solve(Q, v_tool, weights=weights)
    base = lq.QPController(robot, 0.01, damping=1e-6).solve(Q, v_tool, weights=weights)
    np.testing.assert_allclose((R.T @ robot.jacobian(Q)[:3] @ tool.dq)[:2], v_tool[:2], atol=1e-9)
    np.testing.assert_allclose((robot.jacobian(Q)[:3] @ base.dq)[:2], v_tool[:2], atol=1e-9)
    assert np.max(np.abs(tool.dq - base.dq)) > 1e-3


def test_tool_frame_rotates_the_angular_rows_too(robot: lq.LynxArm) -> None:
    R = robot.fk(Q)[:3, :3]
    omega_tool = np.array([0.0, 0.0, 0.3])  # spin about the approach axis: the wrist roll alone
    sol = lq.QPController(robot, 0.01, frame="tool", damping=1e-6).solve(
        Q, [0, 0, 0], omega_tool, weights=[1, 1, 1, 0, 0, 1]
    )
    np.testing.assert_allclose(
        R.T @ robot.jacobian(Q)[3:] @ sol.dq, [*(R.T @ robot.jacobian(Q)[3:] @ sol.dq)[:2], 0.3], atol=1e-9
    )
    np.testing.assert_allclose(sol.dq, [0, 0, 0, 0, 0.3], atol=1e-7)


def test_adaptive_damping_ramp_is_quadratic_in_sigma() -> None:
    damping = lq.AdaptiveDamping(threshold=0.04, lambda_max=0.05, floor=1e-3)
    assert damping.compute(0.05) == 1e-3
    assert damping.compute(0.0) == pytest.approx(math.sqrt(1e-6 + 0.05**2), rel=1e-15)
    assert damping.compute(0.02) == pytest.approx(math.sqrt(1e-6 + 0.05**2 * 0.75), rel=1e-15)
    assert damping.compute(0.03) == pytest.approx(math.sqrt(1e-6 + 0.05**2 * (1 - 0.75**2)), rel=1e-15)


def test_sigma_min_is_the_kth_singular_value_of_the_weighted_jacobian(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, 0.01)
    for weights in ([1, 1, 1, 0, 0, 0], [2, 1, 1, 0, 3, 0], [1, 1, 1, 1, 1, 1], [0, 0, 1, 0, 0, 0]):
        w = np.array(weights, dtype=float)
        sol = controller.solve(Q, [0.01, 0, 0], [0, 0, 0], weights=w)
        k = min(int(np.count_nonzero(w)), 5)
        expected = np.linalg.svd(w[:, None] * robot.jacobian(Q), compute_uv=False)[k - 1]
        assert sol.sigma_min == pytest.approx(expected, rel=1e-9)


def test_damping_follows_sigma_near_a_singularity(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, 0.01)
    near = np.array([0.0, 0.0, -np.pi / 2 + 0.01, 0.0, 0.0])
    sol = controller.solve(near, [0.01, 0, 0])
    assert sol.sigma_min < 0.04
    assert sol.damping == pytest.approx(controller.damping.compute(sol.sigma_min), rel=1e-15)
    assert sol.damping > 0.01


def test_reset_makes_the_next_step_start_from_rest(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, 0.01, ddq_max=5.0)
    for _ in range(30):
        sol = controller.solve(Q, [0.3, 0, 0])
    assert np.max(np.abs(sol.dq)) > 0.2
    controller.reset()
    after = controller.solve(Q, [0.3, 0, 0])
    assert np.max(np.abs(after.dq)) <= 5.0 * 0.01 + 1e-12
    fresh = lq.QPController(robot, 0.01, ddq_max=5.0).solve(Q, [0.3, 0, 0])
    np.testing.assert_allclose(after.dq, fresh.dq, atol=1e-9)


def test_solver_output_is_clipped_into_the_bounds(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, 0.01, try_unconstrained=False)

    class Overshooting:
        name = "overshooting"
        exact = True

        def solve(self, H, c, lb, ub, G, h):  # type: ignore[no-untyped-def]
            return ub + 1e-3

    controller._backend = Overshooting()  # type: ignore[assignment]
    sol = controller.solve(Q, [5.0, 0, 0])
    np.testing.assert_array_equal(sol.dq, sol.ub)


weights_strategy = st.lists(st.sampled_from([0.0, 0.5, 1.0, 3.0]), min_size=6, max_size=6).filter(
    any
)  # all 0 is refused
nan_axes = st.lists(st.booleans(), min_size=6, max_size=6)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**31),
    weights=weights_strategy,
    nan=nan_axes,
    frame=st.sampled_from(["base", "tool"]),
    posture=st.booleans(),
    ddq_max=st.sampled_from([None, 2.0, 20.0]),
    solver=st.sampled_from(available_solvers()),
    dt=st.sampled_from([0.002, 0.01, 0.05]),
    outside=st.booleans(),
    scale=st.sampled_from([0.01, 0.3, 5.0]),
)
def test_property_finite_within_limits_and_optimal(
    seed: int,
    weights: list[float],
    nan: list[bool],
    frame: str,
    posture: bool,
    ddq_max: float | None,
    solver: str,
    dt: float,
    outside: bool,
    scale: float,
) -> None:
    robot = lq.lynx()
    rng = np.random.default_rng(seed)
    q = robot.random_configurations(1, rng, margin=0.0)[0]
    if outside:
        joint = int(rng.integers(5))
        q[joint] = robot.q_max[joint] + 0.05 if rng.random() < 0.5 else robot.q_min[joint] - 0.05
    task = lq.PostureTask(np.zeros(5)) if posture else None
    controller = lq.QPController(robot, dt, frame=frame, posture=task, ddq_max=ddq_max, solver=solver)
    reference = lq.QPController(robot, dt, frame=frame, posture=task, ddq_max=ddq_max, try_unconstrained=False)
    previous = np.zeros(5)
    for _ in range(3):
        xi = rng.normal(size=6) * scale
        xi[np.array(nan)] = np.nan
        sol = controller.solve(q, xi[:3], xi[3:], weights=weights)
        exact = reference.solve(q, xi[:3], xi[3:], weights=weights)
        assert np.isfinite(sol.dq).all()
        assert np.all(sol.dq >= sol.lb - 1e-12) and np.all(sol.dq <= sol.ub + 1e-12)
        assert np.all(np.abs(sol.dq) <= robot.dq_max + 1e-12)
        if not outside:
            q_next = q + sol.dq * dt
            assert np.all(q_next <= robot.q_max + 1e-9) and np.all(q_next >= robot.q_min - 1e-9)
            if ddq_max is not None:
                assert np.all(np.abs(sol.dq - previous) <= ddq_max * dt + 1e-9)
            assert sol.status in ("optimal", "solver_inaccurate")
        else:
            assert "outside_limits" in sol.status or robot.within_limits(q)
        if sol.status == exact.status == "optimal":
            np.testing.assert_allclose(sol.dq, exact.dq, atol=1e-6)
        previous = sol.dq
        q = q + sol.dq * dt


def test_acceleration_limit_is_relaxed_only_to_come_back_inside(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, 0.01, ddq_max=5.0)
    q = Q.copy()
    q[0] = robot.q_max[0] + 0.1  # outside: the position bound asks for dq0 <= -0.5 * 0.1 / 0.01 -> -2
    sol = controller.solve(q, [0.0, 0.0, 0.0])
    assert sol.status == "outside_limits+acceleration_relaxed"
    assert sol.ub[0] == -2.0 and sol.dq[0] == pytest.approx(-2.0)  # from rest, straight back at dq_max
    np.testing.assert_array_less(np.abs(sol.dq[1:]), 5.0 * 0.01 + 1e-12)  # the other joints keep the limit


def test_rest_posture_costs_nothing_away_from_singularities(robot: lq.LynxArm) -> None:
    rest = lq.QPController(robot, 0.01, rest=np.zeros(5))
    plain = lq.QPController(robot, 0.01)
    sol = rest.solve(Q, [0.05, 0, 0])
    assert sol.sigma_min > 0.04
    np.testing.assert_array_equal(sol.dq, plain.solve(Q, [0.05, 0, 0]).dq)


def test_rest_posture_decides_the_way_out_of_full_stretch(robot: lq.LynxArm) -> None:
    from lynx_qp import bench
    from lynx_qp.rollout import rollout
    from lynx_qp.taskfile import load_task

    scenario, _ = load_task(bench_task("stretch.yaml"))
    scenario.controller.options["guide"] = False  # the rest pull alone
    with_rest = rollout(scenario)
    scenario.controller.options.pop("rest")
    without = rollout(scenario)
    assert bench.recovery_time(with_rest, 4.0) < 0.5
    assert bench.recovery_time(without, 4.0) == "never"  # the elbow folds the wrong way and stays stuck
    near = np.array([0.0, 0.1, -np.pi / 2 + 0.02, 0.1, 0.0])
    outward = robot.fk(near)[:3, 3] - [0.0, 0.0, 0.0762]
    v = 0.3 * outward / np.linalg.norm(outward)  # further out than the arm reaches
    pulled = lq.QPController(robot, 0.01, rest=np.zeros(5)).solve(near, v)
    plain = lq.QPController(robot, 0.01).solve(near, v)
    assert pulled.damping > 0.01 and pulled.dq[2] > plain.dq[2] + 1e-2  # the elbow bends back toward q2 = 0
    followed = lq.QPController(robot, 0.01, rest=np.zeros(5)).solve(near, [0.0, 0.0, 0.0])
    np.testing.assert_allclose(followed.dq, 0.0, atol=1e-12)  # no command, no pull: it cannot hold the arm off


def bench_task(name: str) -> str:
    from pathlib import Path

    return str(Path(__file__).resolve().parent.parent / "tasks" / name)
