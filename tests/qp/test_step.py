"""qp/step.py: the pure step equals the controller, tasks on any frame, rows that always hold."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import lynx_qp as lq

ARMS = Path(__file__).resolve().parent.parent.parent / "examples" / "arms"


@pytest.fixture(scope="module")
def panda() -> lq.SerialArm:
    return lq.load_arm(ARMS / "panda.urdf", end_effector="panda_hand_tcp")


def _damping(robot: lq.SerialArm) -> lq.AdaptiveDamping:
    return lq.AdaptiveDamping.for_reach(robot.reach)


def test_step_equals_the_controllers_solve_and_track(robot: lq.LynxArm, rng: np.random.Generator) -> None:
    controller = lq.QPController(robot, 0.01, guide=False)
    for q in robot.random_configurations(30, rng):
        v = rng.normal(scale=0.2, size=3)
        omega = rng.normal(scale=0.5, size=3)
        cfg = lq.Configuration(robot, q)
        twist = lq.FrameTask(None, None, twist_ff=np.concatenate([v, omega]))
        pure = lq.step(cfg, [twist], 0.01, damping=_damping(robot))
        controller.reset()
        np.testing.assert_allclose(pure.dq, controller.solve(q, v, omega).dq, atol=1e-12)
        target = robot.fk(robot.random_configurations(1, rng)[0])
        pose = lq.FrameTask(None, target, gain=10.0)
        pure = lq.step(cfg, [pose], 0.01, damping=_damping(robot))
        controller.reset()
        tracked = controller.track(q, target)
        np.testing.assert_allclose(pure.dq, tracked.dq, atol=1e-12)
        assert str(pure.status) == str(tracked.status)


def _converge(robot: lq.SerialArm, q: np.ndarray, tasks: list[lq.FrameTask], steps: int = 1500) -> np.ndarray:
    for _ in range(steps):
        q = q + lq.step(lq.Configuration(robot, q), tasks, 0.01, damping=1e-4).dq * 0.01
    return q


@pytest.mark.parametrize("arm_name", ["panda", "lynx"])
def test_a_frame_task_on_an_inner_link_reaches_its_target_while_the_tip_holds(
    arm_name: str, panda: lq.SerialArm, robot: lq.LynxArm, rng: np.random.Generator
) -> None:
    arm, inner = (panda, "panda_link4") if arm_name == "panda" else (robot, 3)
    q_goal = arm.random_configurations(1, rng, margin=0.3)[0]
    q0 = np.clip(q_goal + rng.normal(scale=0.05, size=arm.n), arm.q_min + 0.1, arm.q_max - 0.1)
    goal = lq.Configuration(arm, q_goal)
    # the elbow to its goal position, its orientation asked turned (unreachable with the tip's
    # pose) but weighted 0: free; the tip to its goal position
    turned = goal.pose(inner).copy()
    turned[:3, :3] = lq.lie.so3_exp(np.array([0.0, 0.0, 0.7])) @ turned[:3, :3]
    elbow = lq.FrameTask(inner, turned, orientation_weight=0.0)
    tip = lq.FrameTask(None, goal.pose(None), orientation_weight=0.0)
    q = _converge(arm, q0, [tip, elbow])
    reached = lq.Configuration(arm, q)
    assert np.linalg.norm(reached.pose(inner)[:3, 3] - goal.pose(inner)[:3, 3]) < 1e-6
    assert np.linalg.norm(reached.pose(None)[:3, 3] - goal.pose(None)[:3, 3]) < 1e-6
    assert np.all(q >= arm.q_min - 1e-9) and np.all(q <= arm.q_max + 1e-9)


class _Rows(lq.Limit):
    def __init__(self, G: np.ndarray, h: np.ndarray) -> None:
        self.G, self.h = G, h

    def compute_inequalities(self, state: lq.StepState) -> tuple[np.ndarray, np.ndarray]:
        return self.G, self.h


def test_rows_hold_when_they_can_and_infeasible_rows_are_flagged(robot: lq.LynxArm, rng: np.random.Generator) -> None:
    import daqp

    seen = {"feasible": 0, "infeasible": 0}
    for _ in range(200):
        q = robot.random_configurations(1, rng)[0]
        target = robot.fk(robot.random_configurations(1, rng)[0])
        m = int(rng.integers(1, 9))
        G, h = rng.normal(size=(m, 5)), rng.normal(loc=-1.0, scale=1.0, size=m)
        cfg = lq.Configuration(robot, q)
        limits = [lq.JointLimits(robot), _Rows(G, h)]
        solution = lq.step(cfg, [lq.FrameTask(None, target)], 0.01, limits=limits)
        lb, ub = solution.lb, solution.ub
        _, _, flag, _ = daqp.solve(
            np.eye(5), np.zeros(5), G, np.concatenate([ub, h]), np.concatenate([lb, np.full(m, -1e30)]),
            np.zeros(5 + m, dtype=np.int32),
        )  # fmt: skip
        assert np.all(np.isfinite(solution.dq))
        assert np.all(solution.dq >= lb - 1e-12) and np.all(solution.dq <= ub + 1e-12)
        if flag == 1:
            seen["feasible"] += 1
            assert np.all(G @ solution.dq <= h + 1e-9)
            assert not solution.status & lq.Status.INFEASIBLE
        else:
            seen["infeasible"] += 1
            assert solution.status & lq.Status.INFEASIBLE
            with pytest.raises(lq.InfeasibleError):
                lq.step(cfg, [lq.FrameTask(None, target)], 0.01, limits=limits, strict=True)
    assert seen["feasible"] > 20 and seen["infeasible"] > 20


def test_user_rows_stay_in_the_compiled_solve_and_match_daqp(robot: lq.LynxArm, rng: np.random.Generator) -> None:
    for _ in range(30):
        q = robot.random_configurations(1, rng)[0]
        G, h = rng.normal(size=(3, 5)), np.abs(rng.normal(size=3)) * 0.05
        limits = [lq.JointLimits(robot), _Rows(G, h)]
        cfg = lq.Configuration(robot, q)
        task = lq.FrameTask(None, robot.fk(robot.random_configurations(1, rng)[0]))
        compiled = lq.step(cfg, [task], 0.01, limits=limits)
        other = lq.step(cfg, [task], 0.01, limits=limits, solver="daqp")
        assert compiled.solver in ("compiled", "unconstrained") and other.solver == "daqp"
        np.testing.assert_allclose(compiled.dq, other.dq, atol=1e-8)


def test_status_is_a_flag_with_the_records_words() -> None:
    status = lq.Status.OUTSIDE_LIMITS | lq.Status.SOLVER_FALLBACK
    assert str(status) == "outside_limits+solver_fallback" and status == "outside_limits+solver_fallback"
    assert str(lq.Status.OPTIMAL) == "optimal" and lq.Status.OPTIMAL == "optimal"
    assert lq.Status.SOLVER_FALLBACK in status and lq.Status.INFEASIBLE not in status
    assert status != "optimal" and lq.Status.OPTIMAL != "infeasible" and status != "outside_limits"
    assert lq.Status.INFEASIBLE != lq.Status.OUTSIDE_LIMITS and "outside_limits" in status
    assert {lq.Status.OPTIMAL: 1}.get("optimal") == 1  # a word finds its status in a dict


def test_a_users_limits_join_the_joint_limits_and_never_replace_them(robot: lq.LynxArm) -> None:
    q = np.array([0.1, 0.2, -0.3, 0.2, 0.0])
    far = robot.fk(np.array([1.2, -1.0, 1.5, -1.5, 1.4]))
    cfg = lq.Configuration(robot, q)
    loose = _Rows(np.ones((1, 5)), np.array([100.0]))
    with_row = lq.step(cfg, [lq.FrameTask(None, far)], 0.01, limits=[loose])
    alone = lq.step(cfg, [lq.FrameTask(None, far)], 0.01)
    assert np.max(np.abs(alone.dq)) == pytest.approx(2.0)  # the speed limit is met ...
    np.testing.assert_allclose(with_row.dq, alone.dq, atol=1e-12)  # ... and still holds with the row
    slow = lq.JointLimits(robot.with_limits(dq_max=0.5))
    assert np.max(np.abs(lq.step(cfg, [lq.FrameTask(None, far)], 0.01, limits=[slow]).dq)) <= 0.5 + 1e-12


def test_the_step_refuses_what_is_not_a_task_or_a_limit(robot: lq.LynxArm) -> None:
    cfg = lq.Configuration(robot, np.zeros(5))
    with pytest.raises(lq.InvalidInputError, match=r"tasks\[0\] must have a compute_objective"):
        lq.step(cfg, ["x"], 0.01)  # type: ignore[list-item]
    with pytest.raises(lq.InvalidInputError, match=r"limits\[0\] must have compute_constraints"):
        lq.step(cfg, [lq.FrameTask()], 0.01, limits=[lq.FrameTask()])  # type: ignore[list-item]
    with pytest.raises(lq.InvalidInputError, match=r"configuration must be a lynx_qp\.Configuration"):
        lq.step(np.zeros(5), [lq.FrameTask()], 0.01)  # type: ignore[arg-type]
    with pytest.raises(lq.InvalidInputError, match="robot must be a SerialArm"):
        lq.Configuration("lynx", np.zeros(5))


def test_the_readmes_one_step_example_runs_as_written(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import re

    root = Path(__file__).resolve().parent.parent.parent
    block = re.search(r"<!-- one-step -->\n```python\n(.*?)```", (root / "README.md").read_text(), re.S)
    assert block is not None, "README lost its one-step example"
    monkeypatch.chdir(root)
    namespace: dict[str, object] = {}
    exec(block.group(1), namespace)
    sol = namespace["sol"]
    assert isinstance(sol, lq.Solution) and sol.status == "optimal" and "optimal" in capsys.readouterr().out
    assert "panda_link4" in namespace["robot"].frame_names  # type: ignore[attr-defined]


FIRST_USE = r"""
import sys
import numpy as np
import lynx_qp as lq
from lynx_qp.qp import dualqp, step

robot = lq.lynx()
q = np.array([0.1, 0.2, -0.3, 0.1, 0.0])
plain = lq.QPController(robot, dt=0.01)
plain.solve(q, np.array([0.01, 0.0, 0.0]))
held = robot.fk(q + 0.8)
for _ in range(30):  # a held target: the guide decides in Python and the step runs again
    plain.track(q, held)
assert plain._guide.searched, "the guide did not search the held target"
lq.step(lq.Configuration(robot, q), [lq.FrameTask(None, held)], 0.01)
print(len(dualqp.dual_qp.signatures), len(step.solve_rows.signatures))


class Rows(lq.Limit):
    def compute_inequalities(self, state):
        return np.eye(5)[:3], np.full(3, 0.5)


lq.QPController(robot, dt=0.01, limits=[Rows()]).solve(q, np.array([0.01, 0.0, 0.0]))
print(len(dualqp.dual_qp.signatures), len(step.solve_rows.signatures))
"""


def test_solve_and_track_without_rows_compile_no_rows_solver(tmp_path: Path) -> None:
    """In a fresh cache, the plain solve, track toward a held target (the guide deciding, the
    step run again) and lq.step do not compile the dual active-set QP (numba prunes the rows tail
    from the step's version without extras); a user's rows compile it, with their own entry."""
    import os
    import subprocess
    import sys

    environment = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    result = subprocess.run(
        [sys.executable, "-c", FIRST_USE], env=environment, capture_output=True, text=True, timeout=600, check=False
    )
    assert result.returncode == 0, result.stderr[-3000:]
    without_rows, with_rows = result.stdout.split("\n")[:2]
    assert without_rows == "0 0", result.stdout
    assert with_rows == "1 1", result.stdout


class _Pin(lq.Limit):
    """Box bounds lb <= dq <= ub of a user's own."""

    def __init__(self, lb: np.ndarray, ub: np.ndarray) -> None:
        self.lb, self.ub = lb, ub

    def compute_bounds(self, state: lq.StepState) -> tuple[np.ndarray, np.ndarray]:
        return self.lb, self.ub


class _Huge(lq.Task):
    """A task whose objective overflows (H = 1e308 I): the step's QP is not finite."""

    def compute_objective(self, state: lq.StepState) -> tuple[float, np.ndarray]:
        return 1e308, np.full(state.q.shape[0], 1e308)


CONTRADICTING = (np.array([[1.0, 0, 0, 0, 0], [-1.0, 0, 0, 0, 0]]), np.array([-1.0, -1.0]))  # dq_0 <= -1, >= 1


def _pinned_answer(robot: lq.LynxArm, q: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The objective's minimiser with dq_0 = 0, the least-violation set of CONTRADICTING (by the
    box QP, no rows)."""
    pin = _Pin(np.array([0.0, -np.inf, -np.inf, -np.inf, -np.inf]), np.array([0.0, np.inf, np.inf, np.inf, np.inf]))
    return lq.step(lq.Configuration(robot, q), [lq.FrameTask(None, target)], 0.01, limits=[pin]).dq


def test_rows_that_cannot_hold_give_the_objectives_best_among_their_least_violations(robot: lq.LynxArm) -> None:
    q = np.array([0.1, 0.2, -0.3, 0.2, 0.0])
    target = robot.fk(q + np.array([0.0, 0.05, -0.05, 0.05, 0.1]))
    expected = _pinned_answer(robot, q, target)
    assert np.abs(expected[1:]).max() > 1e-3  # the objective moves the other joints
    sol = lq.step(lq.Configuration(robot, q), [lq.FrameTask(None, target)], 0.01, limits=[_Rows(*CONTRADICTING)])
    assert sol.status & lq.Status.INFEASIBLE
    np.testing.assert_allclose(sol.dq, expected, atol=1e-8)  # (the rows relaxed by s* (1 + 1e-9) + 1e-12)
    controller = lq.QPController(robot, 0.01, limits=[_Rows(*CONTRADICTING)], solver="daqp")
    controller._backend.solve = lambda *args: None  # type: ignore[union-attr]  # the solver fails: the safe answer
    failed = controller.track(q, target)
    assert failed.status & lq.Status.INFEASIBLE and failed.solver == "fallback"
    np.testing.assert_allclose(failed.dq, expected, atol=1e-8)


def test_a_qp_that_is_not_finite_with_rows_gives_the_least_violation_nearest_zero(robot: lq.LynxArm) -> None:
    q = np.array([0.1, 0.2, -0.3, 0.2, 0.0])
    cfg = lq.Configuration(robot, q)
    sol = lq.step(cfg, [lq.FrameTask(None, robot.fk(q)), _Huge()], 0.01, limits=[_Rows(*CONTRADICTING)])
    assert sol.status & lq.Status.SOLVER_FALLBACK and sol.solver == "fallback"
    np.testing.assert_allclose(sol.dq, np.zeros(5), atol=1e-9)  # dq_0 = 0 breaks the rows least; I decides the rest


def test_a_users_bounds_that_leave_a_joint_nothing_are_infeasible_and_the_joint_limits_hold(
    robot: lq.LynxArm,
) -> None:
    q = np.array([0.1, 0.2, -0.3, 0.2, 0.0])
    above = _Pin(np.array([5.0, -np.inf, -np.inf, -np.inf, -np.inf]), np.full(5, np.inf))  # dq_0 >= 5 > dq_max
    sol = lq.step(lq.Configuration(robot, q), [lq.FrameTask(None, robot.fk(q))], 0.01, limits=[above])
    assert sol.status & lq.Status.INFEASIBLE
    assert np.all(np.abs(sol.dq) <= robot.dq_max + 1e-12)


def test_a_qp_that_is_not_finite_without_rows_gives_the_smallest_dq_in_the_bounds(robot: lq.LynxArm) -> None:
    q = robot.q_max + 0.01  # outside the limits: the bounds only move it back, dq <= -0.5 rad/s
    sol = lq.step(lq.Configuration(robot, q), [lq.FrameTask(None, robot.fk(q)), _Huge()], 0.01)
    assert sol.status & lq.Status.SOLVER_FALLBACK and sol.solver == "fallback"
    np.testing.assert_allclose(sol.dq, sol.ub, atol=1e-12)  # the dq nearest 0 within the bounds
    assert np.all(sol.ub < 0.0)


# -- scaling="direction": the command met exactly along its direction, scaled by alpha ----------


def _off_axis(achieved: np.ndarray, command: np.ndarray) -> float:
    """|the part of `achieved` off the command's axis| / |the part along it|."""
    axis = command / np.linalg.norm(command)
    along = achieved @ axis
    return float(np.linalg.norm(achieved - along * axis) / abs(along))


def _largest_alpha(J: np.ndarray, xi: np.ndarray, lb: np.ndarray, ub: np.ndarray) -> float:
    """max alpha with J dq = alpha xi, lb <= dq <= ub, 0 <= alpha <= 1 (scipy's LP: an independent answer)."""
    from scipy.optimize import linprog

    n = J.shape[1]
    got = linprog(
        np.r_[np.zeros(n), -1.0], A_eq=np.hstack([J, -xi[:, None]]), b_eq=np.zeros(J.shape[0]),
        bounds=[*zip(lb, ub, strict=True), (0.0, 1.0)], method="highs",
    )  # fmt: skip
    assert got.status == 0
    return float(-got.fun)


def _too_fast_twists(panda: lq.SerialArm, count: int, factor: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """(q, xi): configurations inside the limits and twists whose pinv answer is `factor` x the speed limit."""
    rng = np.random.default_rng(11)
    cases = []
    for q in panda.random_configurations(count, rng, margin=0.2):
        xi = rng.normal(size=6)
        xi *= factor / np.max(np.abs(np.linalg.pinv(panda.jacobian(q)) @ xi) / panda.dq_max)
        cases.append((q, xi))
    return cases


def test_direction_scaling_meets_a_too_fast_twist_exactly_along_it_where_the_default_bends_it(
    panda: lq.SerialArm,
) -> None:
    direct = lq.QPController(panda, 0.01, scaling="direction", guide=False)
    default = lq.QPController(panda, 0.01, guide=False)
    bends = []
    for q, xi in _too_fast_twists(panda, 12, 3.0):
        J = panda.jacobian(q)
        s = direct.solve(q, xi[:3], xi[3:])
        assert s.status == "scaled" and 0.0 < s.scale < 1.0
        assert _off_axis(J @ s.dq, xi) < 1e-9
        np.testing.assert_allclose(J @ s.dq, s.scale * xi, rtol=0, atol=1e-12 * np.abs(xi).max())
        assert np.all(s.dq >= s.lb - 1e-12) and np.all(s.dq <= s.ub + 1e-12)
        assert s.scale == pytest.approx(_largest_alpha(J, xi, s.lb, s.ub), abs=1e-9)
        plain = default.solve(q, xi[:3], xi[3:])
        assert np.isnan(plain.scale)
        bends.append(_off_axis(J @ plain.dq, xi))
    assert min(bends) > 0.05  # the least-squares answer trades one axis against another


def test_direction_scaling_meets_a_command_within_the_limits_in_full_and_exactly(panda: lq.SerialArm) -> None:
    direct = lq.QPController(panda, 0.01, scaling="direction", guide=False)
    for q, xi in _too_fast_twists(panda, 6, 0.3):
        s = direct.solve(q, xi[:3], xi[3:])
        assert s.status == "optimal" and s.scale == 1.0
        np.testing.assert_allclose(panda.jacobian(q) @ s.dq, xi, rtol=0, atol=1e-12 * np.abs(xi).max())


def test_direction_scaling_is_stuck_at_a_singular_start_commanded_along_the_lost_direction(
    robot: lq.LynxArm,
) -> None:
    q = np.array([0.0, 0.0, -np.pi / 2, 0.0, 0.0])  # LYNX.md: the arm vertical, singular
    J_v = robot.jacobian(q)[:3]
    lost = np.linalg.svd(J_v)[0][:, -1]  # the direction no joint velocity gives
    assert np.linalg.svd(J_v, compute_uv=False)[-1] < 1e-12
    controller = lq.QPController(robot, 0.01, scaling="direction", guide=False, weights=[1, 1, 1, 0, 0, 0])
    s = controller.solve(q, 0.05 * lost)
    assert s.status == "stuck" and 0.0 <= s.scale < 1e-12  # 0 to rounding
    assert np.abs(J_v @ s.dq).max() < 1e-12
    moving = controller.solve(q, 0.05 * np.linalg.svd(J_v)[0][:, 0])  # a direction it can take
    assert moving.status == "optimal" and moving.scale == 1.0


def test_direction_scaling_minimises_the_other_terms_among_the_exact_answers(panda: lq.SerialArm) -> None:
    q = panda.random_configurations(1, np.random.default_rng(3), margin=0.3)[0]
    posture = lq.PostureTask(np.clip(q + 0.5, panda.q_min, panda.q_max), weight=1.0, gain=1.0)
    controller = lq.QPController(
        panda, 0.01, scaling="direction", guide=False, posture=posture, weights=[1, 1, 1, 0, 0, 0],
        damping=lq.ConstantDamping(0.0),
    )  # fmt: skip
    v = np.array([0.02, -0.01, 0.015])
    s = controller.solve(q, v)
    assert s.status == "optimal" and s.scale == 1.0
    # min 1/2 |dq - g (q_rest - q)|^2 subject to J_v dq = v, by its KKT system
    J_v = panda.jacobian(q)[:3]
    pull = posture.gain * (posture.q_rest - q)
    K = np.block([[np.eye(7), J_v.T], [J_v, np.zeros((3, 3))]])
    expected = np.linalg.solve(K, np.r_[pull, v])[:7]
    np.testing.assert_allclose(s.dq, expected, rtol=0, atol=1e-7)
    assert np.abs(s.dq - np.linalg.pinv(J_v) @ v).max() > 1e-3  # the posture moved it in the null space


class _SlowJoint(lq.Limit):
    """A user's row: joint 0 at most 0.05 rad/s."""

    def compute_inequalities(self, state: lq.StepState) -> tuple[np.ndarray, np.ndarray]:
        return np.eye(1, state.q.shape[0]), np.array([0.05])


def test_direction_scaling_keeps_a_users_rows_and_tracks_along_the_pose_error(panda: lq.SerialArm) -> None:
    q = panda.random_configurations(1, np.random.default_rng(5), margin=0.3)[0]
    target = panda.fk(np.clip(q + 0.6, panda.q_min, panda.q_max))
    controller = lq.QPController(panda, 0.01, scaling="direction", guide=False, limits=[_SlowJoint()])
    s = controller.track(q, target)
    assert s.status == "scaled" and 0.0 < s.scale < 1.0
    assert s.dq[0] <= 0.05 + 1e-12
    xi = lq.lie.pose_error(panda.fk(q), target, controller.tracking_gain)  # track's command, no feed-forward
    assert _off_axis(panda.jacobian(q) @ s.dq, xi) < 1e-9


def test_direction_scaling_is_checked(panda: lq.SerialArm) -> None:
    with pytest.raises(
        lq.InvalidInputError, match=r"scaling must be one of \['least_squares', 'direction'\]; got 'uniform'"
    ):
        lq.QPController(panda, scaling="uniform")
    with pytest.raises(lq.InvalidInputError, match="solver='compiled'"):
        lq.QPController(panda, scaling="direction", solver="osqp")
    controller = lq.QPController(panda, scaling="direction")
    with pytest.raises(lq.InvalidInputError, match="set scaling='least_squares' first"):
        controller.solver = "osqp"
    controller.scaling = "least_squares"
    controller.solver = "osqp"
    assert controller.solve(np.zeros(7) + 0.1, [0.01, 0, 0]).solver == "osqp"


@pytest.mark.parametrize("weights", [np.ones(6), np.array([1.0, 1, 1, 0, 0, 0])])
def test_direction_scaling_meets_a_command_in_reach_with_the_smallest_dq(
    panda: lq.SerialArm, weights: np.ndarray
) -> None:
    """A command the joints can give (xi = J dq0) is met in full with the minimum-norm exact
    answer (the damping alone decides the rest): pinv's, at 300 configurations."""
    rng = np.random.default_rng(21)
    controller = lq.QPController(panda, 0.01, scaling="direction", guide=False)
    rows = weights > 0
    for q in panda.random_configurations(300, rng, margin=0.1):
        J = panda.jacobian(q)
        xi = J @ rng.normal(scale=0.2, size=7)
        s = controller.solve(q, xi[:3], xi[3:], weights)
        assert s.status == "optimal" and s.scale == 1.0
        exact = np.linalg.pinv(J[rows]) @ xi[rows]
        np.testing.assert_allclose(s.dq, exact, rtol=0, atol=1e-8 * max(1.0, np.abs(exact).max()))


def test_direction_scaling_at_a_joint_exactly_on_its_limit_and_at_a_row_of_zero(panda: lq.SerialArm) -> None:
    """A bound of exactly 0 (a joint on its limit, a user's row dq_j <= 0) leaves the command's
    largest fraction as scipy's LP finds it: nothing is shrunk to 0 by rounding."""
    rng = np.random.default_rng(8)
    direct = lq.QPController(panda, 0.01, scaling="direction", guide=False)
    zero_row = lq.QPController(panda, 0.01, scaling="direction", guide=False, limits=[_NoFaster(2, 0.0)])
    for q, xi in _too_fast_twists(panda, 40, 3.0):
        j = int(rng.integers(7))
        q = q.copy()
        q[j] = panda.q_max[j]  # on its upper limit: ub_j = 0
        J = panda.jacobian(q)
        s = direct.solve(q, xi[:3], xi[3:])
        assert s.ub[j] == 0.0
        assert s.scale == pytest.approx(_largest_alpha(J, xi, s.lb, s.ub), abs=1e-9)
        r = zero_row.solve(q, xi[:3], xi[3:])
        assert r.dq[2] <= 1e-9  # (rows hold to step.ROW_TOLERANCE)
        ub = r.ub.copy()
        ub[2] = min(ub[2], 0.0)
        assert r.scale == pytest.approx(_largest_alpha(J, xi, r.lb, ub), abs=1e-9)


class _NoFaster(lq.Limit):
    """A user's row: joint j at most `speed` rad/s."""

    def __init__(self, joint: int, speed: float) -> None:
        self.joint, self.speed = joint, speed

    def compute_inequalities(self, state: lq.StepState) -> tuple[np.ndarray, np.ndarray]:
        return np.eye(1, state.q.shape[0], self.joint), np.array([self.speed])


def test_direction_scaling_refuses_more_weighted_axes_than_joints(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, 0.01, scaling="direction", guide=False)  # all six axes weighted
    q = np.array([0.1, 0.2, -0.3, 0.4, 0.2])
    with pytest.raises(lq.InvalidInputError, match="this 5-joint arm can meet at most 5 at once"):
        controller.track(q, robot.fk(q + 0.1))
    with pytest.raises(lq.InvalidInputError, match="this 5-joint arm can meet at most 5 at once"):
        controller.solve(q, [0.01, 0, 0], [0, 0, 0])
    s = controller.solve(q, [0.01, 0, 0])  # omega None: three axes
    assert s.status == "optimal" and s.scale == 1.0


def test_direction_scaling_without_a_direction_keeping_dq_gives_the_default_answer_stuck(robot: lq.LynxArm) -> None:
    """q outside its limits (the bounds only move it back, 0 excluded) or rows that cannot hold:
    no dq keeps the direction, so the default mode's answer, flagged stuck, scale NaN."""
    weights = [1, 1, 1, 1, 1, 0]
    q = np.array([0.1, 0.2, -0.3, 0.4, 0.2])
    q[0] = robot.q_max[0] + 0.05
    direct = lq.QPController(robot, 0.01, scaling="direction", guide=False, weights=weights)
    default = lq.QPController(robot, 0.01, guide=False, weights=weights)
    s = direct.solve(q, [0.0, 0.02, 0.0], [0, 0, 0])
    assert s.ub[0] < 0.0
    assert s.status == "outside_limits+stuck" and np.isnan(s.scale)
    np.testing.assert_array_equal(s.dq, default.solve(q, [0.0, 0.02, 0.0], [0, 0, 0]).dq)
    impossible = [_NoFaster(1, -1.0), _Slower(1, 1.0)]  # dq_1 <= -1 and dq_1 >= 1
    direct = lq.QPController(robot, 0.01, scaling="direction", guide=False, weights=weights, limits=impossible)
    q_in = np.array([0.1, 0.2, -0.3, 0.4, 0.2])
    s = direct.solve(q_in, [0.0, 0.02, 0.0], [0, 0, 0])
    assert s.status == "infeasible+stuck" and np.isnan(s.scale)
    direct.strict = True
    with pytest.raises(lq.InfeasibleError):
        direct.solve(q_in, [0.0, 0.02, 0.0], [0, 0, 0])


class _Slower(lq.Limit):
    """A user's row: joint j at least `speed` rad/s (-dq_j <= -speed)."""

    def __init__(self, joint: int, speed: float) -> None:
        self.joint, self.speed = joint, speed

    def compute_inequalities(self, state: lq.StepState) -> tuple[np.ndarray, np.ndarray]:
        return -np.eye(1, state.q.shape[0], self.joint), np.array([-self.speed])


def test_direction_scaling_is_stuck_below_a_hundredth_and_still_keeps_the_direction(panda: lq.SerialArm) -> None:
    direct = lq.QPController(panda, 0.01, scaling="direction", guide=False)
    for q, xi in _too_fast_twists(panda, 5, 300.0):
        s = direct.solve(q, xi[:3], xi[3:])
        assert s.status == "stuck" and 0.0 < s.scale < 0.01
        assert _off_axis(panda.jacobian(q) @ s.dq, xi) < 1e-9
        assert np.abs(s.dq / panda.dq_max).max() == pytest.approx(1.0)  # at full speed


def test_direction_scaling_in_solve_with_a_users_rows_and_in_track_with_the_guide(panda: lq.SerialArm) -> None:
    """solve's general path (a user's terms) and track's guide rerun (a held far target: the
    guide's answer is the second call's) both run the direction step."""
    q = panda.random_configurations(1, np.random.default_rng(9), margin=0.3)[0]
    xi = np.array([0.9, -0.4, 0.5, 0.3, -0.6, 0.8])
    limited = lq.QPController(panda, 0.01, scaling="direction", guide=False, limits=[_NoFaster(0, 0.05)])
    s = limited.solve(q, xi[:3], xi[3:])
    assert s.status == "scaled" and s.dq[0] <= 0.05 + 1e-12
    assert _off_axis(panda.jacobian(q) @ s.dq, xi) < 1e-9
    guided = lq.QPController(panda, 0.01, scaling="direction")  # the guide on (the default)
    target = panda.fk(np.clip(q + 1.0, panda.q_min, panda.q_max))
    for _ in range(2):  # the second call holds the target: the guide decides, then the step runs again
        s = guided.track(q, target)
        xi = lq.lie.pose_error(panda.fk(q), target, guided.tracking_gain)
        assert s.status in ("scaled", "stuck") and _off_axis(panda.jacobian(q) @ s.dq, xi) < 1e-9
    assert guided.guide is not None
