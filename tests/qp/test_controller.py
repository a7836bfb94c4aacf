"""qp/controller.py: every option and every held term's parameter is live (or refuses assignment)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp import ik
from lynx_qp.qp.options import OPTIONS

Q0 = np.array([0.1, 0.2, -0.3, 0.4, 0.2])


class _Row(lq.Limit):
    """One row: joint 1 at most 0.01 rad/s."""

    def compute_inequalities(self, state: lq.StepState) -> tuple[np.ndarray, np.ndarray]:
        return np.array([[0.0, 1.0, 0.0, 0.0, 0.0]]), np.array([0.01])


def _elbow_task() -> lq.FrameTask:
    target = lq.lynx().frames(Q0 + 0.2)[3]
    return lq.FrameTask(3, target, orientation_weight=0.0)


# option -> (value to assign, keyword the fresh controller is built with)
CASES: dict[str, tuple[Any, dict[str, Any]]] = {
    "dt": (0.05, {"dt": 0.05}),
    "damping": (0.5, {"damping": 0.5}),
    "solver": ("osqp", {"solver": "osqp"}),
    "weights": ([1, 1, 1, 0, 1, 0], {"weights": [1, 1, 1, 0, 1, 0]}),
    "frame": ("tool", {"frame": "tool"}),
    "position_gain": (0.2, {"position_gain": 0.2}),
    "ddq_max": (3.0, {"ddq_max": 3.0}),
    "posture": (lq.PostureTask(Q0, weight=1.0), {"posture": lq.PostureTask(Q0, weight=1.0)}),
    "tracking_gain": (2.0, {"tracking_gain": 2.0}),
    "try_unconstrained": (False, {"try_unconstrained": False}),
    "tasks": ([_elbow_task()], {"tasks": [_elbow_task()]}),
    "limits": ([_Row()], {"limits": [_Row()]}),
    "rest": (np.zeros(5), {"rest": np.zeros(5)}),
    "guide": (lq.GuideTask(weight=2.0), {"guide": lq.GuideTask(weight=2.0)}),
    "strict": (True, {"strict": True}),
    "scaling": ("direction", {"scaling": "direction"}),
}


def _states(robot: lq.LynxArm, count: int = 8) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(7)
    states = []
    for q in robot.random_configurations(count, rng, margin=0.05):
        target = robot.fk(np.clip(q + rng.normal(scale=0.3, size=5), robot.q_min, robot.q_max))
        states.append((q, rng.normal(scale=0.3, size=3), target))
    return states


def _run(controller: lq.QPController, states: list[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> np.ndarray:
    return _run_with_solvers(controller, states)[0]


def _run_with_solvers(
    controller: lq.QPController, states: list[tuple[np.ndarray, np.ndarray, np.ndarray]]
) -> tuple[np.ndarray, set[str]]:
    """Every state's solve and track dq (reset first), and the solvers that answered."""
    controller.reset()
    answers, solvers = [], set()
    for q, v, target in states:
        for solution in (controller.solve(q, v, np.zeros(3)), controller.track(q, target)):
            answers.append(solution.dq.copy())
            solvers.add(solution.solver)
    return np.array(answers), solvers


def test_every_option_has_a_case() -> None:
    assert set(CASES) == set(OPTIONS)


GUIDED = ("guide", "frame", "dt")
"""Options whose change the guide must see too: those cases run with the guide on."""


@pytest.mark.parametrize("name", sorted(CASES))
def test_an_option_assigned_after_construction_acts_as_a_fresh_controller(name: str, robot: lq.LynxArm) -> None:
    value, keywords = CASES[name]
    base: dict[str, Any] = {} if name in GUIDED else {"guide": False}
    states = _states(robot)
    if name == "scaling":  # at most 5 axes on the Lynx, and commands beyond its speed limits
        base["weights"] = [1, 1, 1, 0, 0, 0]
        states = [(q, 40.0 * v, target) for q, v, target in states]
    changed = lq.QPController(robot, 0.01, **base)
    before = _run(changed, states)  # used before the change
    setattr(changed, name, value)
    after, solvers = _run_with_solvers(changed, states)  # before any other object is built
    fresh = lq.QPController(robot, **{"dt": 0.01, **base, **keywords})
    expected, expected_solvers = _run_with_solvers(fresh, states)
    np.testing.assert_allclose(after, expected, atol=1e-12, rtol=0)
    assert solvers == expected_solvers
    if name == "solver":
        assert "osqp" in solvers and "compiled" not in solvers
    elif name == "try_unconstrained":
        assert "unconstrained" not in solvers
    elif name != "strict":  # strict changes what an infeasible step does (below)
        assert np.max(np.abs(after - before)) > 1e-9, "the option changed nothing on these states"
    if name == "scaling":
        changed.reset()
        assert any(changed.solve(q, v, np.zeros(3)).status == "scaled" for q, v, _ in states)
    if name == "dt":
        assert changed.dt == 0.05


class _Impossible(lq.Limit):
    """Rows that cannot hold together: dq_0 >= 1 and dq_0 <= -1."""

    def compute_inequalities(self, state: lq.StepState) -> tuple[np.ndarray, np.ndarray]:
        return np.array([[-1.0, 0, 0, 0, 0], [1.0, 0, 0, 0, 0]]), np.array([-1.0, -1.0])


def test_strict_assigned_after_construction_raises_on_rows_that_cannot_hold(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, limits=[_Impossible()])
    assert controller.solve(Q0, np.zeros(3)).status == "infeasible"
    controller.strict = True
    with pytest.raises(lq.InfeasibleError):
        controller.solve(Q0, np.zeros(3))
    controller.strict = False
    assert controller.solve(Q0, np.zeros(3)).status != "optimal"


CHANGES = {
    "damping.floor": lambda c: setattr(c.damping, "floor", 0.05),
    "damping.threshold": lambda c: setattr(c.damping, "threshold", 0.2),
    "posture.weight": lambda c: setattr(c.posture, "weight", 1.0),
    "posture.q_rest": lambda c: setattr(c.posture, "q_rest", np.zeros(5)),
    "tasks.append": lambda c: c.tasks.append(_elbow_task()),
    "limits.append": lambda c: c.limits.append(_Row()),
    "tasks[0].gain": lambda c: setattr(c.tasks[0], "gain", 1.0),
    "posture = None": lambda c: setattr(c, "posture", None),
}


@pytest.mark.parametrize("change", sorted(CHANGES))
def test_a_held_terms_parameter_changed_in_place_takes_effect(change: str, robot: lq.LynxArm) -> None:
    states = _states(robot)

    def build() -> lq.QPController:
        return lq.QPController(robot, 0.01, guide=False, posture=lq.PostureTask(Q0, weight=1e-3), tasks=[_elbow_task()])

    changed = build()
    before = _run(changed, states)
    CHANGES[change](changed)
    after = _run(changed, states)  # before any other object is built
    fresh = build()
    CHANGES[change](fresh)  # the same change made before the first step
    np.testing.assert_allclose(after, _run(fresh, states), atol=1e-12, rtol=0)
    assert np.max(np.abs(after - before)) > 1e-6  # the change changed something


def test_what_cannot_change_says_so(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot)
    with pytest.raises(lq.InvalidInputError, match="robot"):
        controller.robot = lq.lynx()
    with pytest.raises(lq.InvalidInputError, match=r"no option 'gain'.*tracking_gain"):
        controller.gain = 3.0  # type: ignore[attr-defined]
    assert controller.guide is not None
    with pytest.raises(lq.InvalidInputError, match=r"GuideTask\.weight"):
        controller.guide.weight = 3.0  # type: ignore[misc]
    with pytest.raises(ValueError, match="read-only"):
        controller.weights[0] = 0.0
    with pytest.raises(lq.InvalidInputError, match="damping"):
        controller.damping = -1.0  # type: ignore[assignment]


def test_weights_per_call_equal_weights_built_in(robot: lq.LynxArm) -> None:
    W = np.array([1.0, 1.0, 1.0, 0.0, 1.0, 0.0])
    per_call = lq.QPController(robot, guide=False)
    built = lq.QPController(robot, guide=False, weights=W)
    for q, v, target in _states(robot):
        np.testing.assert_allclose(
            per_call.solve(q, v, np.zeros(3), weights=W).dq, built.solve(q, v, np.zeros(3)).dq, atol=1e-15
        )
        np.testing.assert_allclose(per_call.track(q, target, weights=W).dq, built.track(q, target).dq, atol=1e-15)


def _free_turn_left(robot: lq.LynxArm, guide: bool, offset: np.ndarray) -> tuple[float, float]:
    """frame="tool", weight 0 on the tool's z rotation, a target turned 0.4 rad about that axis and
    moved by offset [m]: (the z turn left after 4 s, the position error [m])."""
    q = np.array([0.2, 0.3, -0.4, 0.5, 0.1])
    turn = np.eye(4)
    turn[:3, :3] = lq.lie.so3_exp(np.array([0.0, 0.0, 0.4]))
    target = robot.fk(q) @ turn
    target[:3, 3] += offset
    controller = lq.QPController(robot, 0.01, frame="tool", weights=[1, 1, 1, 1, 1, 0], guide=guide)
    x = q.copy()
    for _ in range(400):
        x = x + controller.track(x, target).dq * 0.01
    reached = robot.fk(x)
    return abs(lq.lie.so3_log(reached[:3, :3].T @ target[:3, :3])[2]), float(
        np.linalg.norm(reached[:3, 3] - target[:3, 3])
    )


def test_the_guide_keeps_a_free_axis_free(robot: lq.LynxArm) -> None:
    """The issue's case: the target differs from the pose only about the free axis."""
    (guided, _), (plain, _) = (_free_turn_left(robot, guide, np.zeros(3)) for guide in (True, False))
    assert guided == pytest.approx(plain, abs=0.02) and guided > 0.3


def test_the_guide_keeps_a_free_axis_free_while_it_searches(robot: lq.LynxArm) -> None:
    """5 mm off as well, out of the arm's plane: out of reach, so the guide searches solve_ik's
    starts and pulls toward the closest point found; a random start's free wrist roll (0.07 rad
    left of 0.40 before the fix) must not become the arm's."""
    offset = np.array([0.004, -0.003, 0.002])
    guided, guided_error = _free_turn_left(robot, True, offset)
    plain, plain_error = _free_turn_left(robot, False, offset)
    assert guided == pytest.approx(plain, abs=0.02) and guided > 0.3
    assert guided_error <= plain_error + 1e-4  # as close as the arm gets without the guide


def test_a_search_answer_takes_the_free_axes_of_the_arm(robot: lq.LynxArm) -> None:
    """ik.toward_free_axes: a random start's answer (the roll joint free under these weights,
    in the tool's axes) gets q's roll back and keeps meeting the weighted axes."""
    q = np.array([0.2, 0.3, -0.4, 0.5, 0.1])
    w = np.array([1.0, 1.0, 1.0, 1.0, 1.0, 0.0])
    target = robot.fk(np.array([0.25, 0.35, -0.5, 0.45, 0.0]))
    answer, residual = ik.bounded_lm(
        robot.chain.table, np.array([0.3, 0.2, -0.3, 0.4, 1.2]), target, w, robot.q_min, robot.q_max, 1e-9,
        ik.ITERATIONS, True,
    )  # fmt: skip
    assert residual <= 1e-9 and abs(answer[4] - 1.2) < 1e-9  # LM never turns the free roll
    moved = ik.toward_free_axes(robot, answer, q, target, w, 1e-9, True)
    assert abs(moved[4] - q[4]) < 1e-6
    reached = robot.fk(moved)
    np.testing.assert_allclose(reached[:3, 3], target[:3, 3], atol=1e-9)


def test_a_search_answer_keeps_reaching_as_its_free_axes_come_back(robot: lq.LynxArm) -> None:
    """Position only: the free directions are not exactly free (the move turns the position to
    second order), so the answer is re-converged; it must still reach (residual <= tol), and come
    nearer the arm's q. The arm's q a little off the answer: the first-order move then misses by
    less than FREE_AXES_SLACK, which an answer out of reach may keep but a reached one may not."""
    w = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
    rng = np.random.default_rng(5)
    checked = 0
    for start in robot.random_configurations(12, rng, margin=0.1):
        target = robot.fk(robot.random_configurations(1, rng, margin=0.1)[0])
        answer, residual = ik.bounded_lm(
            robot.chain.table, start, target, w, robot.q_min, robot.q_max, 1e-9, ik.ITERATIONS, False
        )
        if residual > 1e-9:
            continue
        q = np.clip(answer + rng.normal(scale=0.02, size=5), robot.q_min, robot.q_max)
        moved = ik.toward_free_axes(robot, answer, q, target, w, 1e-9, False)
        _, moved_residual = ik.free_step(robot, moved, q, target, w, False)
        assert moved_residual <= 1e-9
        assert np.linalg.norm(moved - q) <= np.linalg.norm(answer - q) + 1e-12
        checked += 1
    assert checked >= 6


def test_the_guide_ranks_an_answer_by_its_travel_with_the_free_axes_brought_back(robot: lq.LynxArm) -> None:
    """_free_travel: an answer whose free roll is far from the arm's ranks as near as its weighted
    axes make it, not by the roll (the guide would else keep a worse answer)."""
    controller = lq.QPController(robot, frame="tool", weights=[1, 1, 1, 1, 1, 0])
    q = np.array([0.2, 0.3, -0.4, 0.5, 0.1])
    w = np.array([1.0, 1.0, 1.0, 1.0, 1.0, 0.0])
    answer = q.copy()
    answer[4] = 2.0  # the same pose but the free roll
    guide = controller._guide
    assert guide is not None
    guide.search = ik.IKSearch(robot, robot.fk(q), w, q, 1e-9, ik.STARTS, first=False, local=True)
    assert guide._travel(q, answer) > 0.5
    assert guide._free_travel(q, answer) < 1e-6


def test_terms_added_to_the_live_lists_are_checked(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot)
    with pytest.raises(lq.InvalidInputError, match=r"tasks\[0\] must have a compute_objective"):
        controller.tasks.append("not a task")
    with pytest.raises(lq.InvalidInputError, match=r"limits\[0\] must have compute_constraints"):
        controller.limits.append(lq.FrameTask())
    assert len(controller.tasks) == 0 and len(controller.limits) == 0  # nothing half-added


def test_rest_false_or_none_turns_the_rest_pull_off(robot: lq.LynxArm) -> None:
    near = np.array([0.0, 0.1, -np.pi / 2 + 0.02, 0.1, 0.0])  # near the singular stretch: the pull acts
    v = np.array([0.05, 0.0, 0.0])
    plain = lq.QPController(robot, guide=False)
    assert plain.rest is None  # off by default in the library
    assert lq.QPController(robot, rest=False).rest is None
    controller = lq.QPController(robot, rest=np.full(5, 0.5), guide=False)
    assert isinstance(controller.rest, lq.RestPostureTask)
    pulled = controller.solve(near, v).dq
    assert np.max(np.abs(pulled - plain.solve(near, v).dq)) > 1e-6  # on: it changes the step
    controller.rest = False
    assert controller.rest is None
    np.testing.assert_allclose(controller.solve(near, v).dq, plain.solve(near, v).dq, atol=1e-15)


class _Rows(lq.Limit):
    """A user's limit of rows alone (the controller's rows path): |dq_0 + dq_1| and dq_2 bounded;
    reads the step's J when `reads` (a row along the first Jacobian row)."""

    def __init__(self, bound: float, reads: bool = False) -> None:
        self.bound, self.reads, self.seen = bound, reads, []

    def compute_inequalities(self, state: lq.StepState) -> tuple[np.ndarray, np.ndarray]:
        G = np.array([[1.0, 1.0, 0.0, 0.0, 0.0], [-1.0, -1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0, 0.0]])
        if self.reads:
            self.seen.append((state.J.copy(), state.sigma_min, state.configuration.pose(None)))
            G = np.vstack([G, state.J[:1]])
        return G, np.full(G.shape[0], self.bound)


class _SameRowsGeneral(_Rows):
    """The same rows through compute_constraints (the general path: collect, checks, extras)."""

    def compute_constraints(self, state: lq.StepState) -> lq.Constraints:
        G, h = self.compute_inequalities(state)
        return lq.Constraints(G=G, h=h)


@pytest.mark.parametrize("reads", [False, True])
def test_rows_alone_give_the_general_paths_answer(robot: lq.LynxArm, reads: bool) -> None:
    for bound in (1.5, 0.02):  # loose (unconstrained answer) and binding (the dual QP)
        fast = lq.QPController(robot, limits=[_Rows(bound, reads), _Rows(2 * bound)])
        general = lq.QPController(robot, limits=[_SameRowsGeneral(bound, reads), _SameRowsGeneral(2 * bound)])
        for k, (q, v, target) in enumerate(_states(robot)):
            a, b = fast.solve(q, v), general.solve(q, v)
            if k == 0:  # the two paths are what they are meant to be
                assert fast._row_makers is not None and general._row_makers is None
            np.testing.assert_allclose(a.dq, b.dq, atol=1e-15)
            assert (a.status, a.solver) == (b.status, b.solver)
            a, b = fast.track(q, target), general.track(q, target)  # the guide searches too: a far target
            np.testing.assert_allclose(a.dq, b.dq, atol=1e-15)
            assert (a.status, a.solver) == (b.status, b.solver)
        if bound < 1:
            assert {fast.solve(q, v * 50).solver for q, v, _ in _states(robot)} == {"compiled"}


def test_a_rows_limit_sees_the_steps_state_when_it_reads_it(robot: lq.LynxArm) -> None:
    limit = _Rows(1.5, reads=True)
    controller = lq.QPController(robot, limits=[limit])
    q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])
    controller.solve(q, [0.01, 0.0, 0.0])
    J, sigma, pose = limit.seen[-1]
    np.testing.assert_allclose(J, robot.jacobian(q), atol=1e-12)
    np.testing.assert_allclose(pose, robot.fk(q), atol=1e-12)
    assert sigma == pytest.approx(lq.singular_values(robot.jacobian(q)[:3])[-1], rel=1e-9)


def test_a_rows_limit_that_reads_nothing_costs_no_kinematics(
    robot: lq.LynxArm, monkeypatch: pytest.MonkeyPatch
) -> None:
    from lynx_qp.qp import step as core

    calls: list[str] = []
    real_solve, real_track = core.solve_prepare, core.track_prepare
    monkeypatch.setattr(core, "solve_prepare", lambda *args: calls.append("solve") or real_solve(*args))
    monkeypatch.setattr(core, "track_prepare", lambda *args: calls.append("track") or real_track(*args))
    q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])
    target = robot.fk(q)
    target[:3, 3] += 0.01
    for guide in (False, True):
        reads_nothing = lq.QPController(robot, limits=[_Rows(1.5)], guide=guide)
        reads_nothing.solve(q, [0.01, 0.0, 0.0])
        reads_nothing.track(q, target)
        assert calls == []  # the general path would have measured the state: it runs the rows path
        reads = lq.QPController(robot, limits=[_Rows(1.5, reads=True)], guide=guide)
        reads.solve(q, [0.01, 0.0, 0.0])
        reads.track(q, target)
        assert calls == ["solve", "track"]
        calls.clear()


@pytest.mark.parametrize(
    ("rows", "message"),
    [
        ((np.full((1, 5), np.nan), np.zeros(1)), "G holds NaN or inf"),
        ((np.zeros((1, 4)), np.zeros(1)), r"G of shape \(1, 4\)"),
        ((np.zeros((2, 5)), np.zeros(3)), r"h of shape \(3,\)"),
        ((np.zeros((1, 5)), np.array([np.nan])), "h holds NaN"),
    ],
)
def test_bad_rows_on_the_rows_path_are_named(robot: lq.LynxArm, rows: tuple[Any, Any], message: str) -> None:
    class Bad(lq.Limit):
        def compute_inequalities(self, state: lq.StepState) -> tuple[Any, Any]:
            return rows

    controller = lq.QPController(robot, limits=[Bad()])  # the rows path: its kernel refuses, the checks name
    q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])
    with pytest.raises(lq.InvalidInputError, match=message):
        controller.solve(q, [0.01, 0.0, 0.0])
    with pytest.raises(lq.InvalidInputError, match=message):
        controller.track(q, robot.fk(q))


def test_a_one_row_list_takes_the_general_path(robot: lq.LynxArm) -> None:
    class Listed(lq.Limit):
        def compute_inequalities(self, state: lq.StepState) -> tuple[Any, Any]:
            return [1.0, 1.0, 0.0, 0.0, 0.0], [0.01]  # lists, one row as a vector: checked and converted

    q, v = np.array([0.3, -0.4, 0.5, -0.6, 0.7]), np.array([0.3, 0.1, 0.0])
    row = np.array([1.0, 1.0, 0.0, 0.0, 0.0])
    assert row @ lq.QPController(robot).solve(q, v).dq > 0.01  # the row binds
    assert row @ lq.QPController(robot, limits=[Listed()]).solve(q, v).dq <= 0.01 + 1e-9


@pytest.mark.parametrize(
    ("v", "omega", "weights"),
    [
        ([0.05, 0.0, 0.0], None, [0, 0, 0, 1, 1, 1]),  # omega None leaves the weighted axes free
        ([np.nan, np.nan, np.nan], [0.0, 0.0, 0.1], [1, 1, 1, 0, 0, 0]),
    ],
)
def test_a_solve_that_weights_no_commanded_axis_moves_nothing(
    robot: lq.LynxArm, v: list[float], omega: list[float] | None, weights: list[float]
) -> None:
    """Nothing weighted is asked for (as the course's all-NaN command): dq = 0 without a posture."""
    sol = lq.QPController(robot, 0.01).solve(np.full(5, 0.1), v, omega, weights=weights)
    assert sol.status == "optimal"
    np.testing.assert_array_equal(sol.dq, np.zeros(5))
    moving = lq.QPController(robot, 0.01).solve(np.full(5, 0.1), [0.05, 0.0, 0.0], None, weights=[1, 0, 0, 1, 1, 1])
    assert np.abs(moving.dq).max() > 1e-3  # one weighted commanded axis moves the arm


def test_damping_adaptive_by_name_is_the_default_and_other_words_are_named(robot: lq.LynxArm) -> None:
    q, v = np.array([0.0, 0.0, -np.pi / 2 + 1e-3, 0.0, 0.0]), np.array([0.05, 0.0, 0.0])  # near a singularity
    named = lq.QPController(robot, 0.01, damping="adaptive").solve(q, v)
    default = lq.QPController(robot, 0.01).solve(q, v)
    np.testing.assert_array_equal(named.dq, default.dq)
    assert named.damping == default.damping
    changed = lq.QPController(robot, 0.01, damping=0.5)
    changed.damping = "adaptive"  # live: as a controller built with it
    np.testing.assert_array_equal(changed.solve(q, v).dq, default.dq)
    with pytest.raises(lq.InvalidInputError, match=r"damping must be None or 'adaptive'.*got 'adaptiv'"):
        lq.QPController(robot, 0.01, damping="adaptiv")


@pytest.mark.parametrize("value", ["False", "no", np.nan, 1, None])
def test_try_unconstrained_takes_only_true_or_false(value: object) -> None:
    with pytest.raises(lq.InvalidInputError, match="try_unconstrained must be True or False"):
        lq.QPController(lq.lynx(), 0.01, try_unconstrained=value)  # type: ignore[arg-type]
    controller = lq.QPController(lq.lynx(), 0.01)
    with pytest.raises(lq.InvalidInputError, match="try_unconstrained must be True or False"):
        controller.try_unconstrained = value  # type: ignore[assignment]
    assert controller.try_unconstrained is True
