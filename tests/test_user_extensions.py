"""A user's own task and limit, written here outside the package, run in QPController unchanged."""

from __future__ import annotations

import re

import numpy as np
import pytest

import lynx_qp as lq


class AbovePlaneLimit(lq.Limit):
    """Keep the end effector above the plane z = z_min [m]: -J_z dq <= k (z - z_min) / dt."""

    def __init__(self, z_min: float, gain: float = 0.5) -> None:
        self.z_min = z_min
        self.gain = gain

    def compute_inequalities(self, state: lq.StepState) -> tuple[np.ndarray, np.ndarray]:
        G = -state.J[2:3]
        h = np.array([self.gain * (state.T[2, 3] - self.z_min) / state.dt])
        return G, h


class ManipulabilityTask(lq.Task):
    """Climb the manipulability m(q) = sqrt(det(J_p J_p^T)) of the position rows:
    minimise weight/2 ||dq - gain grad m(q)||^2 (like the posture task, toward a gradient step)."""

    def __init__(self, robot: lq.SerialArm, weight: float = 1e-4, gain: float = 20.0) -> None:
        self.robot = robot
        self.weight = weight
        self.gain = gain

    def compute_objective(self, state: lq.StepState) -> tuple[float, np.ndarray]:
        h = 1e-6
        steps = state.q + h * np.eye(len(state.q))
        values = [lq.manipulability(self.robot.jacobian(q), "position") for q in (*steps, state.q)]
        gradient = (np.array(values[:-1]) - values[-1]) / h
        return self.weight, -self.weight * self.gain * gradient


def test_plane_limit_holds_where_the_command_would_cross_it(robot: lq.LynxArm) -> None:
    plane = 0.15
    for solver in ("daqp", "osqp", "quadprog"):
        controller = lq.QPController(robot, 0.01, limits=[AbovePlaneLimit(plane)], solver=solver)
        free = lq.QPController(robot, 0.01, solver=solver)
        q = q_free = np.zeros(5)
        lowest, lowest_free = 1.0, 1.0
        for _ in range(300):  # 0.1 m/s straight down for 3 s: 0.3 m, through the plane
            q = q + controller.solve(q, [0.0, 0.0, -0.1]).dq * 0.01
            q_free = q_free + free.solve(q_free, [0.0, 0.0, -0.1]).dq * 0.01
            lowest = min(lowest, robot.fk(q)[2, 3])
            lowest_free = min(lowest_free, robot.fk(q_free)[2, 3])
        assert lowest >= plane - 1e-9, solver
        assert lowest < plane + 1e-4, solver  # it did press against the plane
        assert lowest_free < plane - 0.05  # without the limit the command goes through it


def test_manipulability_task_raises_manipulability_in_the_null_space(robot: lq.LynxArm) -> None:
    q0 = np.array([0.2, 0.2, -1.4, 1.2, 0.0])
    target = robot.fk(q0)
    weights = [1, 1, 1, 0, 0, 0]
    with_task = lq.QPController(robot, 0.01, tasks=[ManipulabilityTask(robot)])
    without = lq.QPController(robot, 0.01)
    q_a = q_b = q0
    for _ in range(200):  # hold the position: only the null space can move
        q_a = q_a + with_task.track(q_a, target, weights=weights).dq * 0.01
        q_b = q_b + without.track(q_b, target, weights=weights).dq * 0.01
    m0 = lq.manipulability(robot.jacobian(q0), "position")
    assert lq.manipulability(robot.jacobian(q_a), "position") > m0 * 1.01
    assert abs(lq.manipulability(robot.jacobian(q_b), "position") - m0) < 1e-3 * m0
    assert np.linalg.norm(robot.fk(q_a)[:3, 3] - target[:3, 3]) < 1e-4


def test_an_object_without_the_methods_is_refused(robot: lq.LynxArm) -> None:

    with pytest.raises(lq.InvalidInputError, match=r"tasks\[0\] must have a compute_objective\(state\) method"):
        lq.QPController(robot, tasks=[object()])  # type: ignore[list-item]
    with pytest.raises(lq.InvalidInputError, match=r"limits\[0\] must have compute_constraints, compute_bounds or"):
        lq.QPController(robot, limits=[42])  # type: ignore[list-item]


class SlowZoneLimit(lq.Limit):
    """Below z_slow [m], every joint at most `speed` [rad/s], and the status says "slow_zone"."""

    def __init__(self, z_slow: float, speed: float) -> None:
        self.z_slow = z_slow
        self.speed = speed

    def compute_constraints(self, state: lq.StepState) -> lq.Constraints:
        if state.T[2, 3] >= self.z_slow:
            return lq.Constraints()
        cap = np.full(state.q.shape[0], self.speed)
        return lq.Constraints(lb=-cap, ub=cap, flags=("slow_zone",))


def test_the_controllers_own_terms_are_tasks_and_limits_like_a_users(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, 0.01, posture=lq.PostureTask(np.zeros(5)), rest=np.zeros(5))
    for term in (lq.FrameTask(), controller.damping, controller.posture, controller.rest, controller.guide):
        assert isinstance(term, lq.Task), term
    assert isinstance(lq.JointLimits(robot), lq.Limit)
    assert isinstance(lq.QPController(robot, damping=0.05).damping, lq.Task)
    q = np.zeros(5)
    state = _state_at(robot, q)
    state.xi, state.sigma_min = np.full(6, 0.01), 0.01
    H, c = lq.FrameTask(None, None, twist_ff=state.xi).compute_objective(state)
    J = state.J
    np.testing.assert_allclose(H, J.T @ J, atol=1e-15)
    np.testing.assert_allclose(c, -J.T @ state.xi, atol=1e-15)
    damping_H, _ = controller.damping.compute_objective(state)
    assert damping_H == pytest.approx(controller.damping.compute(0.01) ** 2)
    constraints = lq.JointLimits(robot).compute_constraints(state)
    assert constraints.flags == () and constraints.lb is not None and constraints.G is None


def test_a_limit_with_its_own_status_flag_runs_without_touching_the_controller(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, 0.01, limits=[SlowZoneLimit(z_slow=0.25, speed=0.1)])
    q = np.zeros(5)
    flagged = 0
    for _ in range(150):  # down at 0.1 m/s from z ~ 0.37 m: into the slow zone
        sol = controller.solve(q, [0.0, 0.0, -0.1])
        z = robot.fk(q)[2, 3]
        if z < 0.25:
            assert "slow_zone" in sol.notes and sol.label == "slow_zone"
            assert np.all(np.abs(sol.dq) <= 0.1 + 1e-12)
            flagged += 1
        else:
            assert "slow_zone" not in sol.notes
        q = q + sol.dq * 0.01
    assert flagged > 20
    stacked = lq.stack([lq.FrameTask()], [SlowZoneLimit(1.0, 0.1)], _state_at(robot, q))
    assert stacked.flags == ("slow_zone",) and np.all(stacked.ub == 0.1)


def _state_at(robot: lq.LynxArm, q: np.ndarray) -> lq.StepState:
    state = lq.StepState(q, robot.fk(q), robot.jacobian(q), 0.01, np.zeros(5), configuration=lq.Configuration(robot, q))
    state.xi, state.weights = np.zeros(6), np.ones(6)
    return state


class _Bounds(lq.Limit):
    def __init__(self, lb: object, ub: object) -> None:
        self.lb, self.ub = lb, ub

    def compute_bounds(self, state: lq.StepState) -> tuple[np.ndarray, np.ndarray]:
        return self.lb, self.ub  # type: ignore[return-value]


class _Rows(lq.Limit):
    def __init__(self, G: object, h: object, flags: object = ()) -> None:
        self.G, self.h, self.flags = G, h, flags

    def compute_constraints(self, state: lq.StepState) -> lq.Constraints:
        return lq.Constraints(G=self.G, h=self.h, flags=self.flags)  # type: ignore[arg-type]


class _Objective(lq.Task):
    def __init__(self, H: object, c: object) -> None:
        self.H, self.c = H, c

    def compute_objective(self, state: lq.StepState) -> tuple[float, np.ndarray]:
        return self.H, self.c  # type: ignore[return-value]


FIVE = np.zeros(5)


@pytest.mark.parametrize(
    ("term", "message"),
    [
        (_Bounds(np.full(5, np.nan), np.ones(5)), "limit _Bounds gave lb = [nan, nan, nan, nan, nan]; it must be (5,)"),
        (_Bounds(np.ones(5), -np.ones(5)), "limit _Bounds leaves no dq: with it, joint 0's bounds are [1, -1]"),
        (_Bounds(np.zeros(3), np.ones(3)), "limit _Bounds gave lb = [0.0, 0.0, 0.0]; it must be (5,)"),
        (_Rows(np.zeros((1, 5)), np.array([np.nan])), "limit _Rows gave rows whose h holds NaN"),
        (_Rows(np.zeros((2, 3)), np.zeros(1)), "limit _Rows gave G of shape (2, 3) and h of shape (1,)"),
        (_Rows(np.zeros((1, 5)), None), "limit _Rows gave G alone; rows G dq <= h need both"),
        (_Rows(np.zeros((1, 5)), np.ones(1), flags="abc"), "limit _Rows gave flags 'abc'; flags must be a tuple"),
        (_Objective(np.full((5, 5), np.nan), FIVE), "task _Objective gave H of shape (5, 5) with NaN or inf"),
        (_Objective(np.eye(3), FIVE), "task _Objective gave H of shape (3, 3); H must be a float or a finite (5, 5)"),
        (_Objective(-1.0, FIVE), "task _Objective gave H = -1.0; a float H (H I) must be finite and >= 0"),
        (_Objective(1.0, np.full(5, np.nan)), "task _Objective gave c of shape (5,) with NaN or inf"),
    ],
)
@pytest.mark.parametrize("call", ["solve", "track"])
def test_a_users_term_that_gives_bad_output_is_named(robot: lq.LynxArm, term: object, message: str, call: str) -> None:
    """Never a NaN dq reported optimal, a silent repair or a numpy traceback: one error naming the term."""
    kind = {"tasks": [term]} if isinstance(term, lq.Task) else {"limits": [term]}
    controller = lq.QPController(robot, 0.01, **kind)  # type: ignore[arg-type]
    q = np.array([0.1, 0.2, -0.3, 0.2, 0.0])
    with pytest.raises(lq.InvalidInputError, match=re.escape(message)):
        if call == "solve":
            controller.solve(q, [0.1, 0.0, 0.0])
        else:
            controller.track(q, robot.fk(np.zeros(5)))


def test_terms_without_their_method_or_not_in_a_list_are_refused(robot: lq.LynxArm) -> None:
    class NoMethod(lq.Limit):
        pass

    class NoObjective(lq.Task):
        pass

    with pytest.raises(lq.InvalidInputError, match=re.escape("limits[0] must have compute_constraints")):
        lq.QPController(robot, limits=[NoMethod()])
    with pytest.raises(lq.InvalidInputError, match=re.escape("tasks[0] must have a compute_objective(state) method")):
        lq.QPController(robot, tasks=[NoObjective()])
    with pytest.raises(lq.InvalidInputError, match=re.escape("tasks must be a list of objects; got")):
        lq.QPController(robot, tasks=lq.GuideTask())  # type: ignore[arg-type]
    with pytest.raises(lq.InvalidInputError, match=re.escape("posture must be a PostureTask")):
        lq.QPController(robot, posture="x")  # type: ignore[arg-type]


class _Flagged(lq.Limit):
    """One row G dq <= h and a flag of its own."""

    def __init__(self, row: np.ndarray, bound: float, flag: str) -> None:
        self.row, self.bound, self.flag = row, bound, flag

    def compute_constraints(self, state: lq.StepState) -> lq.Constraints:
        return lq.Constraints(G=self.row[None, :], h=np.array([self.bound]), flags=(self.flag,))


def test_rows_and_flags_of_several_limits_are_all_kept_in_order(robot: lq.LynxArm) -> None:
    first = _Flagged(np.eye(5)[0], 0.1, "first")
    second = _Flagged(np.eye(5)[1], 0.2, "second")
    state = _state_at(robot, np.full(5, 0.1))
    stacked = lq.stack([], [first, second], state)
    np.testing.assert_array_equal(stacked.G, [np.eye(5)[0], np.eye(5)[1]])
    np.testing.assert_array_equal(stacked.h, [0.1, 0.2])
    assert stacked.flags == ("first", "second")
    controller = lq.QPController(robot, 0.01, limits=[first, second])
    sol = controller.solve(np.full(5, 0.1), [0.5, 0.5, 0.5])
    assert sol.label == "first+second" and sol.notes == ("first", "second") and sol.status == "optimal"
    assert sol.dq[0] <= 0.1 + 1e-9 and sol.dq[1] <= 0.2 + 1e-9  # both rows held


def test_the_label_lists_the_status_then_the_limits_flags(robot: lq.LynxArm, monkeypatch: pytest.MonkeyPatch) -> None:
    controller = lq.QPController(
        robot, 0.01, limits=[_Flagged(np.eye(5)[0], 0.1, "mine")], try_unconstrained=False, solver="daqp"
    )
    monkeypatch.setattr(controller._backend, "solve", lambda *args: None)  # the solver fails
    sol = controller.solve(np.full(5, 0.1), [0.5, 0.5, 0.5])
    assert sol.label == "solver_fallback+mine" and sol.solver == "fallback"
    assert sol.dq[0] <= 0.1 + 1e-12  # the fallback keeps the row


@pytest.mark.parametrize("axes", ["base", "local"])
def test_a_frame_task_as_a_term_gives_the_weighted_objective_of_its_command(robot: lq.LynxArm, axes: str) -> None:
    """FrameTask.compute_objective, the Task protocol a user composes with: xi* = xi_ff + K [p* -
    p; log(R* R^T)] (in the frame's own axes for axes="local"), and the (H, c) of 1/2 ||W (J' dq -
    xi*)||^2, worked out here independently."""
    from scipy.spatial.transform import Rotation

    q = np.array([0.3, -0.4, 0.5, 0.2, -0.6])
    T, J = robot.fk_jacobian(q)
    target = T.copy()
    target[:3, 3] += [0.01, -0.02, 0.015]
    target[:3, :3] = Rotation.from_rotvec([0.05, -0.1, 0.08]).as_matrix() @ T[:3, :3]
    ff = np.array([0.001, 0.002, -0.003, 0.01, 0.0, -0.02])
    weights = np.array([1.0, 2.0, 0.5, 0.3, 0.0, 1.5])
    state = _state_at(robot, q)
    task = lq.FrameTask(None, target, weights[:3], weights[3:], gain=4.0, axes=axes, twist_ff=ff)

    rotation = Rotation.from_matrix(target[:3, :3] @ T[:3, :3].T).as_rotvec()
    xi = ff + 4.0 * np.concatenate([target[:3, 3] - T[:3, 3], rotation])
    Jf = J.copy()
    if axes == "local":
        R = T[:3, :3]
        xi = np.concatenate([R.T @ xi[:3], R.T @ xi[3:]])
        Jf = np.vstack([R.T @ J[:3], R.T @ J[3:]])
    H, c = task.compute_objective(state)
    W2 = np.diag(weights**2)
    np.testing.assert_allclose(H, Jf.T @ W2 @ Jf, atol=1e-12)
    np.testing.assert_allclose(c, -Jf.T @ W2 @ xi, atol=1e-12)


@pytest.mark.parametrize("frame", ["base", "tool"])
def test_track_toward_a_target_given_as_nested_lists_steps_as_with_an_array(robot: lq.LynxArm, frame: str) -> None:
    """A target that is not a float (4, 4) array goes through the checks first: the same steps,
    the same solution fields."""
    q0 = np.array([0.2, -0.3, 0.6, 0.1, 0.4])
    target = robot.fk(np.array([0.35, -0.1, 0.4, 0.3, 0.2]))
    ff = [0.001, 0.0, -0.002, 0.0, 0.01, 0.0]
    by_array, by_list = lq.QPController(robot, frame=frame), lq.QPController(robot, frame=frame)
    q_array, q_list = q0.copy(), q0.copy()
    for _ in range(25):
        a = by_array.track(q_array, target, np.array(ff))
        b = by_list.track(q_list.tolist(), target.tolist(), ff)
        np.testing.assert_allclose(b.dq, a.dq, atol=1e-12)
        assert (b.status, b.solver) == (a.status, a.solver)
        np.testing.assert_allclose([b.sigma_min, b.damping], [a.sigma_min, a.damping], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(np.vstack([b.lb, b.ub]), np.vstack([a.lb, a.ub]), atol=1e-12)
        q_array = q_array + 0.01 * a.dq
        q_list = q_list + 0.01 * b.dq
    assert np.linalg.norm(robot.fk(q_list)[:3, 3] - target[:3, 3]) < np.linalg.norm(robot.fk(q0)[:3, 3] - target[:3, 3])


class _Witness(lq.Task):
    """A term that adds nothing and keeps what each step's state said of the target."""

    def __init__(self) -> None:
        self.seen: list[tuple[object, object]] = []

    def compute_objective(self, state: lq.StepState) -> tuple[float, np.ndarray]:
        self.seen.append((state.target, state.twist_ff))
        return 0.0, np.zeros(len(state.q))


def test_a_users_term_sees_tracks_target_and_feed_forward_and_none_in_solve(robot: lq.LynxArm) -> None:
    witness = _Witness()
    controller = lq.QPController(robot, tasks=[witness])
    q = np.array([0.2, -0.3, 0.6, 0.1, 0.4])
    target = robot.fk(np.array([0.3, -0.1, 0.4, 0.3, 0.2]))
    ff = np.array([0.001, 0.0, -0.002, 0.0, 0.01, 0.0])
    controller.track(q, target, ff)
    controller.track(q, target)
    controller.solve(q, np.zeros(3))
    (target_1, ff_1), (target_2, ff_2), (target_3, ff_3) = witness.seen
    np.testing.assert_array_equal(target_1, target)
    np.testing.assert_array_equal(ff_1, ff)
    np.testing.assert_array_equal(target_2, target)
    assert ff_2 is None and target_3 is None and ff_3 is None


def test_a_steps_solve_time_is_the_time_it_took(robot: lq.LynxArm, monkeypatch: pytest.MonkeyPatch) -> None:
    """solve_time_s is the step's own duration [s] on either path: with the clock stood in for
    (0.25 s from the call's start to its end), exactly that."""
    from lynx_qp.qp import controller as controller_module

    controller = lq.QPController(robot)
    q = np.full(5, 0.1)
    controller.solve(q, np.zeros(3))  # any first-call work done
    ticks = iter([100.0, 100.25, 100.25, 100.25])
    monkeypatch.setattr(controller_module, "_clock", lambda: next(ticks))
    monkeypatch.setattr(controller_module.time, "perf_counter", lambda: next(ticks))
    solution = controller.solve(q, np.array([0.01, 0.0, 0.0]))
    assert solution.solve_time_s == pytest.approx(0.25)


class _TupleLimit(lq.Limit):
    def compute_constraints(self, state: lq.StepState) -> lq.Constraints:
        return (None, None)  # type: ignore[return-value]


@pytest.mark.parametrize(
    ("term", "message"),
    [
        (_TupleLimit(), "limit _TupleLimit gave tuple from compute_constraints; it must return lq.Constraints"),
        (
            _Objective(-np.eye(5), FIVE),
            "task _Objective gave an H with eigenvalue -1; H must be positive semi-definite",
        ),
        (_Objective(np.triu(np.ones((5, 5))), FIVE), "task _Objective gave an H that is not symmetric"),
        (_Rows(np.full((1, 5), np.inf), np.ones(1)), "limit _Rows gave rows whose G holds NaN or inf"),
    ],
)
def test_a_users_term_of_the_wrong_kind_or_an_indefinite_h_is_named(
    robot: lq.LynxArm, term: object, message: str
) -> None:
    kind = {"tasks": [term]} if isinstance(term, lq.Task) else {"limits": [term]}
    controller = lq.QPController(robot, 0.01, **kind)  # type: ignore[arg-type]
    with pytest.raises(lq.InvalidInputError, match=re.escape(message)):
        controller.solve(np.zeros(5), [0.1, 0.0, 0.0])


def test_weights_given_as_strings_or_bools_are_refused(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot)
    for bad in (["1"] * 6, [True] * 6):
        with pytest.raises(lq.InvalidInputError, match="weights must be an array of numbers"):
            controller.weights = bad  # type: ignore[assignment]
        with pytest.raises(lq.InvalidInputError, match="weights must be an array of numbers"):
            controller.track(np.zeros(5), robot.fk(np.zeros(5)), weights=bad)


class _Rows(lq.Limit):
    """compute_inequalities returning whatever it was given."""

    def __init__(self, got: object) -> None:
        self.got = got

    def compute_inequalities(self, state: lq.StepState) -> object:
        return self.got


@pytest.mark.parametrize(
    ("got", "message"),
    [
        ((np.eye(5)[:1], np.ones(1), "extra"), "gave a tuple of 3; it must return a pair of arrays, or None"),
        (np.eye(5)[:1], "gave ndarray; it must return a pair"),
        ((np.eye(5)[:1] * (1 + 1j), np.ones(1)), "gave G of dtype complex128; G and h must be real numbers"),
        ((np.eye(5)[:1] > 0, np.ones(1)), "gave G of dtype bool; G and h must be real numbers"),
        ((np.eye(5)[:1], np.array(["1"])), "gave h of dtype <U1; G and h must be real numbers"),
    ],
)
def test_rows_that_are_not_a_pair_of_real_arrays_are_named(robot: lq.LynxArm, got: object, message: str) -> None:
    controller = lq.QPController(robot, 0.01, limits=[_Rows(got)])
    with pytest.raises(lq.InvalidInputError, match=re.escape(f"limit _Rows's compute_inequalities {message}")):
        controller.solve(np.full(5, 0.1), [0.05, 0.0, 0.0])


@pytest.mark.parametrize(
    ("G", "h"),
    [
        (np.zeros((1, 5)), np.array([-1.0])),  # 0 . dq <= -1
        (np.array([[1e-300, 0.0, 0.0, 0.0, 0.0]]), np.array([-1.0])),  # its norm underflows to 0
        (np.eye(5)[:1], np.array([-np.inf])),
    ],
)
@pytest.mark.parametrize("solver", ["compiled", "daqp", "osqp"])
def test_rows_no_dq_can_meet_are_infeasible_and_strict_raises(
    robot: lq.LynxArm, G: np.ndarray, h: np.ndarray, solver: str
) -> None:
    q = np.array([0.1, 0.2, -0.3, 0.2, 0.0])
    sol = lq.QPController(robot, 0.01, limits=[_Rows((G, h))], solver=solver).solve(q, [0.05, 0.0, 0.0])
    assert sol.status & lq.Status.INFEASIBLE, sol.status
    assert np.isfinite(sol.dq).all()
    with pytest.raises(lq.InfeasibleError):
        lq.QPController(robot, 0.01, limits=[_Rows((G, h))], solver=solver, strict=True).solve(q, [0.05, 0.0, 0.0])


def test_contradicting_rows_with_another_solver_are_infeasible_and_strict_raises(robot: lq.LynxArm) -> None:
    """dq_0 <= -1 and dq_0 >= 1: daqp fails, the compiled safe answer shows the rows cannot hold."""
    rows = _Rows((np.array([[1.0, 0, 0, 0, 0], [-1.0, 0, 0, 0, 0]]), np.array([-1.0, -1.0])))
    q = np.array([0.1, 0.2, -0.3, 0.2, 0.0])
    sol = lq.QPController(robot, 0.01, limits=[rows], solver="daqp").solve(q, [0.05, 0.0, 0.0])
    assert sol.status & lq.Status.INFEASIBLE and sol.solver == "fallback", (sol.status, sol.solver)
    assert abs(sol.dq[0]) <= 1.0 + 1e-9  # between the two rows: each broken by at most 1 (least squares)
    with pytest.raises(lq.InfeasibleError):
        lq.QPController(robot, 0.01, limits=[rows], solver="daqp", strict=True).solve(q, [0.05, 0.0, 0.0])


@pytest.mark.parametrize("solver", ["daqp", "osqp"])
def test_a_backend_breaking_a_row_by_its_tolerance_gives_the_proven_answer(robot: lq.LynxArm, solver: str) -> None:
    """Rows dq0 <= 0.5 and dq0 >= 0.5 + 1e-7 cannot both hold: a backend that answers within its
    own tolerance is not taken; the step gives the compiled least-violation answer, flagged."""
    G = np.zeros((2, 5))
    G[0, 0], G[1, 0] = 1.0, -1.0
    rows = _Rows((G, np.array([0.5, -(0.5 + 1e-7)])))
    q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])
    compiled = lq.QPController(robot, 0.01, limits=[rows]).solve(q, [0.5, 0.0, 0.0])
    other = lq.QPController(robot, 0.01, limits=[rows], solver=solver).solve(q, [0.5, 0.0, 0.0])
    assert compiled.status & lq.Status.INFEASIBLE and other.status & lq.Status.INFEASIBLE
    np.testing.assert_allclose(other.dq, compiled.dq, atol=1e-9)


class _Objective(lq.Task):
    def __init__(self, got: object) -> None:
        self.got = got

    def compute_objective(self, state: lq.StepState) -> object:  # type: ignore[override]
        return self.got


@pytest.mark.parametrize(
    ("got", "message"),
    [
        (None, "compute_objective gave NoneType; it must return a pair (H, c)"),
        (1.0, "compute_objective gave float; it must return a pair (H, c)"),
        ((1.0, np.zeros(5), 0), "compute_objective gave a tuple of 3; it must return a pair (H, c)"),
        (("1", np.zeros(5)), "gave H = '1'; H must be a float or a (5, 5) matrix of numbers"),
    ],
)
def test_an_objective_that_is_not_a_pair_is_named(robot: lq.LynxArm, got: object, message: str) -> None:
    with pytest.raises(lq.InvalidInputError, match=re.escape(message)):
        lq.QPController(robot, 0.01, tasks=[_Objective(got)]).solve(np.full(5, 0.1), [0.05, 0.0, 0.0])
