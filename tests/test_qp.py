"""The QP controller: equivalence with the course's IK, limits, damping, solvers, robustness."""

from __future__ import annotations

import itertools
import re
import runpy
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import lynx_qp as lq
from lynx_qp.qp.solvers import DEFAULT_SOLVER

ROOT = Path(__file__).resolve().parents[1]
SINGULAR_Q = np.array([0.0, 0.0, -np.pi / 2, 0.0, 0.0])


def expected_bounds(robot: lq.SerialArm, q: np.ndarray, dt: float, gain: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """The DESIGN.md bounds, written out independently: max(-dq_max, k (q_min - q) / dt) ..."""
    lb = np.maximum(-robot.dq_max, gain * (robot.q_min - q) / dt)
    ub = np.minimum(robot.dq_max, gain * (robot.q_max - q) / dt)
    return np.minimum(lb, robot.dq_max), np.maximum(ub, -robot.dq_max)


def test_qp_equals_course_ik_with_zero_weights_as_nan(robot: lq.LynxArm) -> None:
    rng = np.random.default_rng(3)
    controller = lq.QPController(robot, dt=0.01, damping=1e-4)
    checked = 0
    while checked < 220:
        q = robot.random_configurations(1, rng, margin=0.2)[0]
        weights = rng.integers(0, 2, size=6).astype(float)
        if weights.sum() == 0:
            continue
        kept = weights > 0
        if lq.singular_values(robot.jacobian(q)[kept])[-1] < 0.1:
            continue  # only well-conditioned kept rows: there damping 1e-4 changes dq by < 1e-6
        xi = rng.normal(scale=0.05, size=6)
        sol = controller.solve(q, xi[:3], xi[3:], weights=weights)
        target = np.where(kept, xi, np.nan)
        expected = lq.ik_velocity(robot, q, target[:3], target[3:])
        if np.any(np.abs(expected) > 0.9 * robot.dq_max):
            continue  # a bound would be active: not the unconstrained case
        assert sol.status == "optimal" and not sol.active_lower.any() and not sol.active_upper.any()
        np.testing.assert_allclose(sol.dq, expected, atol=1e-6)
        checked += 1


def test_nan_means_weight_zero(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, dt=0.01)
    q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])
    a = controller.solve(q, [0.05, np.nan, 0.01], [np.nan, 0.2, np.nan])
    b = controller.solve(q, [0.05, 0.0, 0.01], [0.0, 0.2, 0.0], weights=[1, 0, 1, 0, 1, 0])
    np.testing.assert_array_equal(a.dq, b.dq)
    c = controller.solve(q, [0.05, 0, 0])
    d = controller.solve(q, [0.05, 0, 0], [0, 0, 0], weights=[1, 1, 1, 0, 0, 0])
    np.testing.assert_array_equal(c.dq, d.dq)


def test_position_only_task_is_minimum_norm(robot: lq.LynxArm) -> None:
    # 3 weighted axes, 5 joints: the floor damping keeps the QP convex and picks the min-norm dq.
    q = np.array([0.2, 0.3, -0.5, 0.4, 0.1])
    sol = lq.QPController(robot, dt=0.01).solve(q, [0.02, -0.01, 0.03])
    # The floor (lambda 1e-3) shrinks dq by about (lambda / sigma)^2 ~ 1e-4 relative.
    np.testing.assert_allclose(sol.dq, lq.ik_velocity(robot, q, [0.02, -0.01, 0.03], [np.nan] * 3), rtol=3e-4)
    assert sol.dq[4] == pytest.approx(0.0, abs=1e-12)  # wrist roll moves nothing of the position


near_singular = st.builds(
    lambda offset: SINGULAR_Q + offset,
    st.lists(st.floats(-1e-6, 1e-6), min_size=5, max_size=5).map(np.array),
)
inside = st.lists(st.floats(0.0, 1.0), min_size=5, max_size=5).map(
    lambda u: lq.lynx().q_min + np.array(u) * (lq.lynx().q_max - lq.lynx().q_min)
)
twists = st.lists(st.floats(-50.0, 50.0), min_size=6, max_size=6).map(np.array)  # up to 100x too fast


@settings(max_examples=150, deadline=None)
@given(q=st.one_of(inside, near_singular), xi=twists, scale=st.sampled_from([0.001, 0.05, 1.0]))
def test_dq_is_finite_and_within_bounds(q: np.ndarray, xi: np.ndarray, scale: float) -> None:
    robot = lq.lynx()
    q = np.clip(q, robot.q_min, robot.q_max)
    for controller in (lq.QPController(robot, dt=0.01), lq.QPController(robot, dt=0.01, damping=0.0)):
        sol = controller.solve(q, scale * xi[:3], scale * xi[3:])
        lb, ub = expected_bounds(robot, q, 0.01)
        assert np.all(np.isfinite(sol.dq))
        assert np.all(sol.dq >= lb - 1e-9) and np.all(sol.dq <= ub + 1e-9)
        assert np.all(np.abs(sol.dq) <= robot.dq_max + 1e-9)


@pytest.mark.parametrize("solver", [name for name in lq.available_solvers() if name != DEFAULT_SOLVER])
def test_every_installed_solver_agrees_with_the_default(robot: lq.LynxArm, solver: str) -> None:
    rng = np.random.default_rng(11)
    default = lq.QPController(robot, dt=0.01, try_unconstrained=False)
    other = lq.QPController(robot, dt=0.01, solver=solver, try_unconstrained=False)
    assert other.solver == solver
    for q in robot.random_configurations(15, rng):
        xi = rng.normal(scale=0.5, size=6)  # often fast enough to hit the velocity bounds
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            got = other.solve(q, xi[:3], xi[3:])
        want = default.solve(q, xi[:3], xi[3:])
        assert got.status == "optimal" and got.solver == solver
        np.testing.assert_allclose(got.dq, want.dq, atol=1e-6)


def test_adaptive_damping_is_the_floor_away_from_singularities(robot: lq.LynxArm) -> None:
    rng = np.random.default_rng(5)
    adaptive = lq.AdaptiveDamping()
    controller = lq.QPController(robot, dt=0.01, damping=adaptive)
    floor_only = lq.QPController(robot, dt=0.01, damping=adaptive.floor)
    checked = 0
    for q in robot.random_configurations(100, rng):
        v = rng.normal(scale=0.02, size=3)
        sol = controller.solve(q, v)
        if sol.sigma_min <= adaptive.threshold:
            continue
        assert sol.damping == pytest.approx(adaptive.floor, abs=1e-9)
        np.testing.assert_allclose(sol.dq, floor_only.solve(q, v).dq, atol=1e-9)
        checked += 1
    assert checked > 50
    assert adaptive.compute(0.0) == pytest.approx(np.hypot(adaptive.floor, adaptive.lambda_max))
    assert adaptive.compute(adaptive.threshold / 2) > adaptive.floor


def test_singular_start_stays_within_limits_where_pinv_explodes() -> None:
    rows = runpy.run_path(str(ROOT / "examples" / "singular_start.py"))["peak_speeds"]()
    for offset, pinv_peak, qp_peak in rows:
        assert qp_peak <= 2.0 + 1e-9, offset
        if 0 < offset <= 1e-3:
            assert pinv_peak > 100.0, offset
    assert max(pinv for _, pinv, _ in rows) > 1000.0


def test_start_outside_the_limits_moves_back_inside(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, dt=0.01)
    q = np.array([1.6, -1.3, 0.0, 0.0, 0.0])  # q0 above its max 1.4, q1 below its min -1.2
    sol = controller.solve(q, [0.1, 0.1, 0.1])
    assert sol.status == "outside_limits"
    assert sol.dq[0] < 0 and sol.dq[1] > 0
    assert np.all(np.abs(sol.dq) <= robot.dq_max + 1e-12)
    for _ in range(100):  # keeps moving back, never away
        q_next = q + sol.dq * controller.dt
        assert np.all(np.maximum(robot.q_min - q_next, 0) <= np.maximum(robot.q_min - q, 0) + 1e-12)
        assert np.all(np.maximum(q_next - robot.q_max, 0) <= np.maximum(q - robot.q_max, 0) + 1e-12)
        q = q_next
        sol = controller.solve(q, [0.1, 0.1, 0.1])
    assert robot.within_limits(q, tol=1e-9)
    assert sol.status == "optimal"


def test_undamped_rank_deficient_qp_goes_to_the_solver(robot: lq.LynxArm) -> None:
    # No damping, 3 weighted axes, 5 joints: H is singular, so the Cholesky shortcut must refuse
    # and the solver (with its own regularisation) must still give a dq that achieves v.
    q = np.array([0.2, 0.3, -0.5, 0.4, 0.1])
    v = np.array([0.02, -0.01, 0.03])
    compiled = lq.QPController(robot, dt=0.01, damping=0.0).solve(q, v)  # a touch of damping, 1e-10 of H's scale
    assert compiled.solver == "compiled" and compiled.status == "optimal"
    np.testing.assert_allclose(robot.jacobian(q)[:3] @ compiled.dq, v, atol=1e-8)
    controller = lq.QPController(robot, dt=0.01, damping=0.0, solver="daqp")
    sol = controller.solve(q, v)
    assert sol.solver == "daqp" and sol.status == "optimal"
    # daqp regularises a singular H itself (proximal term ~1e-6): v is met to a few um/s.
    np.testing.assert_allclose(robot.jacobian(q)[:3] @ sol.dq, v, atol=1e-5)
    if "quadprog" in lq.available_solvers():  # quadprog refuses a singular H outright: the clipped-DLS fallback answers
        fallback = lq.QPController(robot, dt=0.01, damping=0.0, solver="quadprog").solve(q, v)
        assert fallback.status == "solver_fallback" and fallback.solver == "fallback"
        np.testing.assert_allclose(robot.jacobian(q)[:3] @ fallback.dq, v, atol=1e-12)


def test_solver_failure_falls_back(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, dt=0.01)

    class Failing:
        name = "failing"
        exact = True

        def solve(self, H, c, lb, ub, G, h):  # type: ignore[no-untyped-def]
            return None

    controller._backend = Failing()  # type: ignore[assignment]
    sol = controller.solve(np.array([0.3, -0.4, 0.5, -0.6, 0.7]), [5.0, 0, 0])
    assert sol.status == "solver_fallback"
    assert np.all(np.isfinite(sol.dq)) and np.all(np.abs(sol.dq) <= robot.dq_max)


def test_posture_task_moves_only_in_the_null_space(robot: lq.LynxArm) -> None:
    q = np.array([0.2, 0.3, -0.5, 0.4, 0.1])
    rest = np.zeros(5)
    controller = lq.QPController(robot, dt=0.01, posture=lq.PostureTask(rest))
    sol = controller.solve(q, [0.0, 0.0, 0.0])  # hold the position, orientation free
    assert np.dot(sol.dq, rest - q) > 0  # pulled toward the rest configuration
    assert np.linalg.norm(sol.dq) > 1e-2
    # The end effector barely moves: the default weight leaks ~1e-3 of the posture motion.
    assert np.linalg.norm(robot.jacobian(q)[:3] @ sol.dq) < 2e-3 * np.linalg.norm(sol.dq)
    without = lq.QPController(robot, dt=0.01).solve(q, [0.0, 0.0, 0.0])
    np.testing.assert_allclose(without.dq, 0.0, atol=1e-15)  # target already met: zero velocity
    with pytest.raises(lq.InvalidInputError, match=re.escape("posture q_rest must have shape (5,); got (3,)")):
        lq.QPController(robot, posture=lq.PostureTask(np.zeros(3)))


def test_acceleration_limit(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, dt=0.01, ddq_max=10.0)
    q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])
    first = controller.solve(q, [1.0, 0, 0])
    second = controller.solve(q, [-1.0, 0, 0])
    assert np.all(np.abs(second.dq - first.dq) <= 10.0 * 0.01 + 1e-9)


def test_tool_frame_weights(robot: lq.LynxArm) -> None:
    q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])
    R = robot.fk(q)[:3, :3]
    v_base = np.array([0.01, 0.02, -0.01])
    base = lq.QPController(robot, dt=0.01).solve(q, v_base, [0, 0, 0], weights=[1, 1, 1, 1, 1, 1])
    tool = lq.QPController(robot, dt=0.01, frame="tool").solve(q, R.T @ v_base, [0, 0, 0], weights=[1, 1, 1, 1, 1, 1])
    np.testing.assert_allclose(tool.dq, base.dq, atol=1e-12)  # all axes weighted 1: frames agree


def test_track_converges_to_a_target(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, dt=0.01)
    q = np.array([0.1, 0.2, -0.3, 0.2, 0.0])
    target = robot.fk(np.array([0.4, -0.1, 0.2, -0.3, 0.5]))
    errors = []
    for _ in range(300):
        sol = controller.track(q, target, weights=[1, 1, 1, 0, 0, 0])
        q = q + sol.dq * controller.dt
        errors.append(np.linalg.norm(target[:3, 3] - robot.fk(q)[:3, 3]))
    assert errors[-1] < 1e-6
    assert all(b <= a + 1e-12 for a, b in itertools.pairwise(errors))


def test_readme_control_loop_runs_as_written() -> None:
    text = (ROOT / "README.md").read_text()
    block = re.search(r"<!-- control-loop -->\n```python\n(.*?)```", text, re.S)
    assert block is not None, "README lost its control-loop example"
    namespace: dict[str, object] = {}
    exec(compile(block.group(1), "README.md", "exec"), namespace)
    assert float(namespace["error"]) < 1e-6  # type: ignore[arg-type]


def test_every_readme_python_block_runs() -> None:
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
    assert len(blocks) >= 2
    for block in blocks:
        exec(compile(block, "README.md", "exec", dont_inherit=True), {})  # as a script: no __future__ of this file


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"dt": 0.0}, "dt must be a number > 0 and at most 1 [s]; got 0.0"),
        ({"dt": 1e6}, "dt must be a number > 0 and at most 1 [s]; got 1000000.0"),
        ({"damping": -1.0}, "damping must be a finite number from 0 to 1000; got -1.0"),
        ({"position_gain": 2.0}, "position_gain must be a number in (0, 1]; got 2.0"),
        ({"frame": "world"}, "frame must be one of ['base', 'tool']; got 'world'"),
        ({"tracking_gain": "x"}, "tracking_gain must be a finite number from 0 to 1e+06 [1/s]; got 'x'"),
        (
            {"ddq_max": [1, 2]},
            "ddq_max must be a positive finite scalar or (5,) array, at most 1e6 [rad/s^2]; got [1, 2]",
        ),
        ({"weights": [1, 1, 1]}, "weights must have shape (6,); got shape (3,)"),
        ({"weights": [1, 1, 1, -1, 0, 0]}, "weights must be >= 0 (0 = unconstrained)"),
    ],
)
def test_bad_controller_arguments(robot: lq.LynxArm, kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(lq.InvalidInputError, match=re.escape(message)):
        lq.QPController(robot, **kwargs)  # type: ignore[arg-type]


def test_unknown_solver_lists_the_available(robot: lq.LynxArm) -> None:
    with pytest.raises(lq.SolverNotFoundError) as info:
        lq.QPController(robot, solver="gurobi-ultra")
    assert str(info.value) == "solver 'gurobi-ultra' is unknown or not installed; available: " + ", ".join(
        lq.available_solvers()
    )


def test_bad_step_arguments(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot)
    with pytest.raises(lq.InvalidInputError, match=re.escape("q must be finite; entry 0 is nan")):
        controller.solve([np.nan, 0, 0, 0, 0], [0, 0, 0])
    with pytest.raises(lq.InvalidInputError, match=re.escape("v must have shape (3,); got shape (2,)")):
        controller.solve(np.zeros(5), [0, 0])
    with pytest.raises(
        lq.InvalidInputError, match=re.escape("omega must be finite or NaN (unconstrained); entry 2 is inf")
    ):
        controller.solve(np.zeros(5), [0, 0, 0], [0, 0, np.inf])
    with pytest.raises(lq.InvalidInputError, match=re.escape("target must be a (4, 4) pose; got shape (3, 3)")):
        controller.track(np.zeros(5), np.eye(3))


def test_gripper_entry_of_q_is_ignored(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, dt=0.01)
    q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])
    np.testing.assert_array_equal(
        controller.solve(np.append(q, 12.0), [0.01, 0, 0]).dq, controller.solve(q, [0.01, 0, 0]).dq
    )


def test_any_dh_arm(rng: np.random.Generator) -> None:
    # A 6-joint arm can follow a full 6-D twist: the QP gives J^-1 xi where no bound is active.
    dh = np.column_stack(
        [rng.uniform(0.05, 0.3, 6), rng.uniform(-np.pi, np.pi, 6), rng.uniform(0, 0.2, 6), np.zeros(6)]
    )
    arm = lq.SerialArm(dh, -np.pi * np.ones(6), np.pi * np.ones(6), dq_max=5.0)
    controller = lq.QPController(arm, dt=0.01, damping=1e-6)
    checked = 0
    for q in arm.random_configurations(50, rng, margin=0.5):
        J = arm.jacobian(q)
        if lq.singular_values(J)[-1] < 0.05:
            continue
        xi = rng.normal(scale=0.01, size=6)
        expected = np.linalg.solve(J, xi)
        if np.abs(expected).max() > 4.0:
            continue
        np.testing.assert_allclose(controller.solve(q, xi[:3], xi[3:]).dq, expected, atol=1e-8)
        checked += 1
    assert checked >= 10
