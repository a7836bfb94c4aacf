"""The reachability guide of QPController.track (on by default): solve_ik steers a held target home."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp import ik
from lynx_qp.qp import guide as g

ARMS = Path(__file__).resolve().parents[1] / "examples" / "arms"
POSITION = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]


def _reach(arm: lq.SerialArm, guide: bool, count: int, seed: int = 5) -> tuple[float, int, float]:
    """(fraction of random reachable targets under 1 mm after 3 s, limit violations, median
    time [s] to get under 1 mm) through `track`, the default controller unless guide is False."""
    rng = np.random.default_rng(seed)
    options = {} if guide else {"guide": False}
    controller = lq.QPController(arm, dt=0.01, weights=POSITION, **options)  # type: ignore[arg-type]
    reached = violations = 0
    times = []
    for _ in range(count):
        q, goal = arm.random_configurations(2, rng)
        target = arm.fk(goal)
        controller.reset()
        first_under = None
        for step in range(300):
            dq = controller.track(q, target).dq
            q = q + dq * 0.01
            assert np.isfinite(dq).all()  # no NaN, ever
            violations += bool(np.any(np.abs(dq) > arm.dq_max + 1e-9) or not arm.within_limits(q, tol=1e-9))
            under = np.linalg.norm(arm.fk(q)[:3, 3] - target[:3, 3]) < 1e-3
            first_under = (step + 1) * 0.01 if under and first_under is None else (first_under if under else None)
        if first_under is not None:
            reached += 1
            times.append(first_under)
    return reached / count, violations, float(np.median(times))


def test_the_guide_reaches_99_percent_of_random_reachable_lynx_targets(robot: lq.LynxArm) -> None:
    with_guide, violations, median = _reach(robot, True, 200)  # the default track
    assert with_guide >= 0.99 and violations == 0 and median <= 1.0
    without, violations, median_without = _reach(robot, False, 200)
    assert without < 0.9 and violations == 0  # the local descent stops against joint limits
    assert median < median_without  # and the guide gets there sooner


@pytest.mark.parametrize(("name", "tip"), [("so_arm.urdf", "gripper_tip"), ("panda.urdf", "panda_hand_tcp")])
def test_the_guide_on_the_5_and_7_joint_test_arms(name: str, tip: str) -> None:
    arm = lq.load_arm(ARMS / name, end_effector=tip)
    fraction, violations, _ = _reach(arm, True, 50)
    assert fraction >= 0.98 and violations == 0


def test_a_moving_target_never_searches_and_a_held_one_once_one_start_a_call(
    robot: lq.LynxArm, monkeypatch: pytest.MonkeyPatch
) -> None:
    searches: list[int] = []
    starts: list[int] = []
    polished: list[int] = []  # bounded_lm runs of ik.toward_free_axes, per call
    polishing = [False]
    real_search, real_lm, real_polish = ik.IKSearch.__init__, ik.bounded_lm, ik.toward_free_axes

    def counted_search(self: ik.IKSearch, *args: object, **kwargs: object) -> None:
        searches.append(1)
        real_search(self, *args, **kwargs)  # type: ignore[arg-type]

    def counted_lm(*args: object) -> object:
        (polished if polishing[0] else starts)[-1] += 1
        return real_lm(*args)

    def counted_polish(*args: object) -> object:
        polishing[0] = True
        try:
            return real_polish(*args)  # type: ignore[arg-type]
        finally:
            polishing[0] = False

    monkeypatch.setattr(ik.IKSearch, "__init__", counted_search)
    monkeypatch.setattr(ik, "bounded_lm", counted_lm)
    monkeypatch.setattr(ik, "toward_free_axes", counted_polish)
    controller = lq.QPController(robot, dt=0.01, weights=POSITION)
    q = np.array([0.1, 0.2, 0.3, 0.1, 0.0])
    start = robot.fk(q)
    feed_forward = np.array([0.05, 0.0, 0.0, 0.0, 0.0, 0.0])
    for k in range(100):  # a line, followed within 1 mm: the target moves every call
        target = start.copy()
        target[:3, 3] += [0.0005 * k, 0.0, 0.0]
        starts.append(0)
        polished.append(0)
        q = q + controller.track(q, target, feed_forward).dq * 0.01
    assert np.linalg.norm(robot.fk(q)[:3, 3] - target[:3, 3]) < 1e-3
    assert searches == [] and max(starts) == 0
    target = robot.fk(np.array([2.0, 0.9, -1.2, 1.5, 0.0]))  # then a far target, held
    seen_guide = False
    for _ in range(200):
        starts.append(0)
        polished.append(0)
        q = q + controller.track(q, target).dq * 0.01
        seen_guide |= controller.guide is not None and controller.guide.q_guide is not None
    assert searches == [1] and max(starts) == 1  # one search, never more than one start a call
    assert 0 < max(polished) <= ik.NULL_SPACE_STEPS  # and a start's answer re-converged a bounded few times
    assert sum(starts[100:]) == ik.STARTS  # every start (the pose is not near a singularity: no following)
    assert seen_guide
    assert np.linalg.norm(robot.fk(q)[:3, 3] - target[:3, 3]) < 1e-4
    assert controller.guide is not None and controller.guide.q_guide is None  # let go at the target
    controller.guide.set_guide(np.zeros(5))
    controller.reset()
    assert controller.guide.q_guide is None


def test_a_search_needing_several_starts_is_spread_over_calls(robot: lq.LynxArm) -> None:
    rng = np.random.default_rng(0)
    for _ in range(300):  # find a target whose first starts (q0, the middle) both fail
        q0, goal = robot.random_configurations(2, rng)
        target = robot.fk(goal)
        search = ik.IKSearch(robot, target, ik.POSITION_ONLY, q0, 1e-9, ik.STARTS)
        search.advance(ik.STARTS)
        if search.tried >= 3:
            break
    assert search.tried >= 3 and search.best_residual <= 1e-9
    controller = lq.QPController(robot, dt=0.01, weights=POSITION)
    q = q0.copy()
    for _ in range(search.tried + 1):  # the first call only sees the target
        assert controller.guide is not None and controller.guide.q_guide is None
        q = q + controller.track(q, target).dq * 0.01
    assert controller.guide.q_guide is not None  # found on the call that ran the last start
    assert np.linalg.norm(robot.fk(controller.guide.q_guide)[:3, 3] - target[:3, 3]) < 1e-9


def test_out_of_reach_the_guide_ends_within_0_05_mm_of_the_closest_point(robot: lq.LynxArm) -> None:
    rng = np.random.default_rng(0)
    worst_guided, worst_plain = 0.0, 0.0
    for _ in range(6):  # targets 0.5 m from the shoulder (reach 0.40 m), in random upward directions
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        direction[2] = abs(direction[2])
        target = np.eye(4)
        target[:3, 3] = np.array([0.0, 0.0, 0.0762]) + 0.5 * direction
        closest = lq.solve_ik(robot, target, weights=POSITION)
        assert not closest.success
        for guide in (True, False):
            for rest in (None, np.zeros(5)):  # the task files' rest pull, which held the QP off
                controller = lq.QPController(robot, dt=0.01, weights=POSITION, guide=guide, rest=rest)
                q = np.zeros(5)
                for _ in range(500):
                    q = q + controller.track(q, target).dq * 0.01
                assert robot.within_limits(q, tol=1e-9)
                excess = float(np.linalg.norm(robot.fk(q)[:3, 3] - target[:3, 3])) - closest.error_m
                if guide:
                    worst_guided = max(worst_guided, excess)
                else:
                    worst_plain = max(worst_plain, excess)
    assert worst_guided < 5e-5
    assert worst_plain > 0.1  # without the guide two of them stop 32 and 36 cm farther


def test_guide_argument() -> None:
    robot = lq.lynx()
    assert isinstance(lq.QPController(robot).guide, lq.GuideTask)  # on by default
    assert lq.QPController(robot, guide=False).guide is None
    task = lq.GuideTask(weight=2.0, gain=5.0, release=2e-4, engage=3e-3, follow=False)
    own = lq.QPController(robot, guide=task).guide
    assert own is not task and isinstance(own, lq.GuideTask)  # each controller's own copy
    assert (own.weight, own.gain, own.release, own.engage, own.follow) == (2.0, 5.0, 2e-4, 3e-3, False)
    with pytest.raises(lq.InvalidInputError, match=r"GuideTask\.gain cannot be assigned"):
        task.gain = float("nan")  # type: ignore[misc]
    for bad, message in (
        ({"gain": 0.0}, r"^guide gain must be > 0 \(QPController\(guide=False\) turns the guide off\)$"),
        ({"weight": 0.0}, r"^guide weight must be > 0"),
        (
            {"release": 2e-3, "engage": 1e-3},
            r"^guide release must be <= engage .*got release 0.002, engage 0.001 \[m\]$",
        ),
    ):
        with pytest.raises(lq.InvalidInputError, match=message):
            lq.GuideTask(**bad)  # type: ignore[arg-type]
    with pytest.raises(lq.InvalidInputError, match=r"^guide must be True, False or a GuideTask; got 'yes'$"):
        lq.QPController(robot, guide="yes")  # type: ignore[arg-type]
    with pytest.raises(lq.InvalidInputError, match=r"^guide weight must be a finite number from 0 to"):
        lq.GuideTask(weight=-1.0)
    with pytest.raises(lq.InvalidInputError, match=r"^guide release must be a finite number from 0 to 1 \[m\]"):
        lq.GuideTask(release=2.0)


def test_singular_start_leaves_no_later_than_mink_plus_0_15_s_through_the_followed_guide() -> None:
    from lynx_qp import bench

    path = Path(__file__).resolve().parents[1] / "tasks" / "singular_start.yaml"
    rows, _ = bench.run_scenario(path, controllers=("qp", "mink"))
    qp, mink = (row["recovery_s"] for row in rows)
    assert rows[0]["velocity_limit_violations"] == rows[0]["position_limit_violations"] == 0
    assert isinstance(qp, float) and isinstance(mink, float) and qp <= mink + 0.15
    unfollowed = lq.QPController(lq.lynx(), 0.01, weights=POSITION, rest=np.zeros(5), guide=lq.GuideTask(follow=False))
    followed = lq.QPController(lq.lynx(), 0.01, weights=POSITION, rest=np.zeros(5))
    robot = lq.lynx()
    times = []
    for controller in (followed, unfollowed):  # the same line, by hand: 1 mm after how long?
        q = np.array([0.0, 0.0, -np.pi / 2, 0.0, 0.0])
        start = robot.fk(q)[:3, 3]
        end = np.array([0.1, 0.1, 0.40])
        last_above = 0.0
        for k in range(150):
            t = k * 0.01
            target = np.eye(4)
            target[:3, 3] = start + (end - start) * t / 4.0
            error = np.linalg.norm(robot.fk(q)[:3, 3] - target[:3, 3])
            if error >= 1e-3:
                last_above = t
            q = q + controller.track(q, target, np.r_[(end - start) / 4.0, 0, 0, 0]).dq * 0.01
        times.append(last_above)
    assert times[0] + 0.15 < times[1]  # without following, the base yaw is damped and slow


def test_sweep_run_120_recovers_because_the_guide_picks_the_configuration_reached_soonest() -> None:
    from lynx_qp import bench

    (row,) = bench.sweep_run(120, controllers=("qp",))  # pressed against the elbow limit at the hold
    assert row["recovery_s"] != "never" and row["final_error_m"] < 1e-3 and not row["violation"]


def test_one_guide_task_given_to_two_controllers_guides_each_on_its_own(robot: lq.LynxArm) -> None:
    task = lq.GuideTask()
    first = lq.QPController(robot, 0.01, weights=POSITION, guide=task)
    second = lq.QPController(robot, 0.01, weights=POSITION, guide=task)
    rng = np.random.default_rng(5)
    for _ in range(4):
        (q1, goal1), (q2, goal2) = robot.random_configurations(2, rng), robot.random_configurations(2, rng)
        t1, t2 = robot.fk(goal1), robot.fk(goal2)
        first.reset()
        second.reset()
        for _ in range(300):  # interleaved, toward different targets
            q1 = q1 + first.track(q1, t1).dq * 0.01
            q2 = q2 + second.track(q2, t2).dq * 0.01
        assert np.linalg.norm(robot.fk(q1)[:3, 3] - t1[:3, 3]) < 1e-3
        assert np.linalg.norm(robot.fk(q2)[:3, 3] - t2[:3, 3]) < 1e-3


@pytest.mark.parametrize("jitter", [1e-12, 1e-6, 3e-5])
def test_a_held_target_with_jitter_is_still_held(robot: lq.LynxArm, jitter: float) -> None:
    rng = np.random.default_rng(1)
    missed_without = 0
    for _ in range(20):
        q0, goal = robot.random_configurations(2, rng)
        target = robot.fk(goal)
        for guide in (True, False):
            controller = lq.QPController(robot, 0.01, weights=POSITION, guide=guide)
            noise = np.random.default_rng(2)
            q = q0.copy()
            for _ in range(300):
                shaken = target.copy()
                shaken[:3, 3] += noise.normal(0.0, jitter, 3)
                q = q + controller.track(q, shaken).dq * 0.01
            error = np.linalg.norm(robot.fk(q)[:3, 3] - target[:3, 3])
            if guide:
                assert error < 1e-3
            else:
                missed_without += error >= 1e-3
    assert missed_without > 0  # the set has targets the plain descent misses


def test_a_slowly_drifting_target_is_reached_and_followed(robot: lq.LynxArm) -> None:
    rng = np.random.default_rng(1)
    for _ in range(12):
        q, goal = robot.random_configurations(2, rng)
        base = robot.fk(goal)
        controller = lq.QPController(robot, 0.01, weights=POSITION)
        for k in range(400):  # 1e-4 m/s along x: 1e-6 m a call
            target = base.copy()
            target[0, 3] += 1e-6 * k
            q = q + controller.track(q, target).dq * 0.01
        assert np.linalg.norm(robot.fk(q)[:3, 3] - target[:3, 3]) < 1e-3


# -- the guide's rules, one at a time ------------------------------------------------------------


def test_axis_error_counts_an_angle_at_0_1_m_per_rad() -> None:
    from lynx_qp.qp.guide import ANGLE_LENGTH
    from lynx_qp.qp.guide import axis_error as _axis

    def _axis_error(T: np.ndarray, target: np.ndarray, weights: np.ndarray) -> float:
        return _axis(T, target, weights, False)

    assert ANGLE_LENGTH == 0.1
    T = np.eye(4)
    target = np.eye(4)
    target[:3, :3] = [[1.0, 0.0, 0.0], [0.0, np.cos(2e-3), -np.sin(2e-3)], [0.0, np.sin(2e-3), np.cos(2e-3)]]
    target[1, 3] = 5e-5
    weights = np.array([1.0, 1.0, 1.0, 1.0, 0.0, 0.0])
    assert _axis_error(T, target, weights) == pytest.approx(2e-4, rel=1e-9)  # 2 mrad x 0.1 m beats 0.05 mm
    assert _axis_error(T, target, POSITION_ARRAY) == pytest.approx(5e-5, rel=1e-12)  # angles unweighted


POSITION_ARRAY = np.array(POSITION)


def test_remember_is_tolerant_in_position_and_rotation_and_exact_in_weights() -> None:
    from lynx_qp.qp import guide as g

    state = np.zeros(g.STATE_SIZE)
    state[g.HELD_TARGET : g.HELD_TARGET + 16] = np.nan
    held = state[g.HELD_TARGET : g.HELD_TARGET + 16].reshape(4, 4)

    def _remember(target: np.ndarray, w: np.ndarray, held: object, held_w: object, tolerance: float) -> bool:
        state[g.TOLERANCE] = tolerance
        return g.remember(target, w, state)

    held_w = None
    target = np.eye(4)
    assert not _remember(target, POSITION_ARRAY, held, held_w, 1e-4)  # NaN held: new, copied in
    moved = target.copy()
    moved[0, 3] += 0.9e-4
    assert _remember(moved, POSITION_ARRAY, held, held_w, 1e-4)  # within release: held, anchor kept
    assert held[0, 3] == 0.0
    moved[0, 3] += 0.2e-4  # 1.1e-4 from the anchor
    assert not _remember(moved, POSITION_ARRAY, held, held_w, 1e-4)
    turned = moved.copy()
    turned[1, 2] += 0.9e-3  # a rotation entry: 1e-4 / 0.1 allowed
    assert _remember(turned, POSITION_ARRAY, held, held_w, 1e-4)
    turned[1, 2] += 0.2e-3
    assert not _remember(turned, POSITION_ARRAY, held, held_w, 1e-4)
    assert not _remember(turned, np.ones(6), held, held_w, 1e-4)  # other weights: a new target


def test_the_guides_pull_is_capped_at_half_the_way_a_step() -> None:
    task = lq.GuideTask(gain=40.0)
    task.set_guide(np.ones(5), np.full(5, 0.1))
    state = lq.StepState(np.zeros(5), np.eye(4), np.zeros((6, 5)), 0.05, np.zeros(5))
    weight, c = task.compute_objective(state)
    assert weight == 1.0
    np.testing.assert_allclose(c, -(0.5 / 0.05 * 1.0 + 0.1))  # gain 40 > 0.5 / dt = 10: capped
    state.dt = 0.01
    np.testing.assert_allclose(task.compute_objective(state)[1], -(40.0 + 0.1))


def test_travel_is_the_slowest_joints_time_at_its_speed_limit(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, 0.01)
    q = np.zeros(5)
    goal = np.array([0.2, -0.8, 0.1, 0.0, 0.5])
    assert controller._guide._travel(q, goal) == pytest.approx(0.8 / robot.dq_max[1])
    assert controller._guide._travel(q, goal) == pytest.approx(0.4)  # the Lynx: 2 rad/s everywhere


def test_reset_forgets_the_held_target_the_search_and_the_wait(
    robot: lq.LynxArm, monkeypatch: pytest.MonkeyPatch
) -> None:
    searches: list[int] = []
    real = ik.IKSearch.__init__

    def counted(self: ik.IKSearch, *args: object, **kwargs: object) -> None:
        searches.append(1)
        real(self, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(ik.IKSearch, "__init__", counted)
    controller = lq.QPController(robot, 0.01, weights=POSITION)
    q = np.zeros(5)
    target = robot.fk(np.array([1.0, 0.5, -0.5, 0.5, 0.0]))
    for _ in range(3):
        controller.track(q, target)  # q never moves: the error stays large
    assert searches == [1]
    guide = controller._guide
    guide.follow_wait = 7
    controller.reset()
    assert (
        guide.search is None
        and guide.follow_wait == 0
        and np.isnan(guide.state[g.HELD_TARGET : g.HELD_TARGET + 16]).all()
    )
    for _ in range(3):
        controller.track(q, target)
    assert searches == [1, 1]  # the same target after a reset: searched again


def test_a_failed_follow_waits_ten_calls_before_trying_again(
    robot: lq.LynxArm, monkeypatch: pytest.MonkeyPatch
) -> None:
    runs: list[int] = []
    real = ik.bounded_lm

    def counted(*args: object) -> object:
        runs.append(1)
        return real(*args)

    monkeypatch.setattr(ik, "bounded_lm", counted)
    controller = lq.QPController(robot, 0.01, weights=POSITION)
    q = np.array([0.0, 0.0, -np.pi / 2, 0.0, 0.0])  # singular: following is allowed
    far = np.eye(4)
    calls = []
    for k in range(25):
        controller._guide.state[g.NEAR] = 1.0  # stay "near a singularity" whatever the step did
        far[:3, 3] = [2.0 + 0.01 * k, 0.0, 0.5]  # out of reach and moving: every follow run fails
        before = len(runs)
        controller.track(q, far)
        calls.append(len(runs) - before)
    assert calls[0] == 1 and calls[1:11] == [0] * 10 and calls[11] == 1


def test_the_compiled_quiet_test_never_skips_a_rule_that_would_act(robot: lq.LynxArm) -> None:
    """track skips the Python guide rules when the compiled _guide_quiet says they would change
    nothing: over random guide states and calls, whenever it says so, running the rules indeed
    changes nothing (guide, velocity, search, searched flag, wait)."""
    from lynx_qp.qp import guide as g

    rng = np.random.default_rng(5)
    q = np.array([0.1, 0.2, -0.3, 0.2, 0.0])
    target = robot.fk(np.array([0.4, -0.1, 0.2, -0.3, 0.5]))
    w = np.ones(6)
    quiet_count = 0
    for _ in range(400):
        controller = lq.QPController(robot, 0.01)
        rules = controller._guide
        task = rules.task
        if rng.random() < 0.3:
            task.set_guide(rng.uniform(robot.q_min, robot.q_max))
        if rng.random() < 0.2:
            rules.search = ik.IKSearch(robot, target, w, q, 1e-9, ik.STARTS, first=False)
        rules.searched = bool(rng.random() < 0.3)
        rules.follow_wait = int(rng.choice([0, 0, 3]))
        rules.state[g.NEAR] = float(rng.choice([0.0, 0.5]))
        rules.state[g.HELD_TARGET : g.HELD_TARGET + 16] = target.reshape(16)  # as track's held-target test leaves it
        rules.state[g.HELD_WEIGHTS : g.HELD_WEIGHTS + 6] = w
        rules._publish()
        error = float(rng.choice([0.0, 5e-5, 5e-4, 0.01]))
        same = bool(rng.random() < 0.5)
        quiet = g.quiet(rules.state, error, same)
        before = (task.q_guide, task.velocity, rules.search, rules.searched, rules.follow_wait)
        rules._rules(q, target, w, error, same)
        after = (task.q_guide, task.velocity, rules.search, rules.searched, rules.follow_wait)
        if quiet:
            quiet_count += 1
            assert all(a is b or a == b for a, b in zip(before, after, strict=True)), (error, same, before, after)
    assert quiet_count > 40  # the quiet case is common, so the test saw it


@pytest.mark.parametrize("solver", ["compiled", "daqp"])
def test_after_reset_a_used_controller_steps_exactly_as_a_new_one(robot: lq.LynxArm, solver: str) -> None:
    """reset forgets everything a run leaves behind: the previous dq, the held target and its
    search, the follow wait and the nearness to a singularity (here built up by a far target
    at full stretch)."""
    used = lq.QPController(robot, dt=0.01, ddq_max=np.full(5, 20.0), solver=solver)
    q = np.zeros(5)
    far = robot.fk(np.zeros(5))
    far[:3, 3] = [0.6, 0.0, 0.1]  # out of reach, straight ahead: the arm stretches
    for _ in range(120):
        q = q + used.track(q, far).dq * 0.01
    assert used._guide.state[g.NEAR] > 0.0 and used._guide.searched  # what reset must forget
    used.reset()
    assert used._guide.state[g.NEAR] == 0.0 and not used._guide.searched
    new = lq.QPController(robot, dt=0.01, ddq_max=np.full(5, 20.0), solver=solver)
    start = np.array([0.2, -0.3, 0.6, 0.1, 0.4])
    target = robot.fk(np.array([0.5, -0.2, 0.3, 0.2, 0.1]))
    q_used, q_new = start.copy(), start.copy()
    for step in range(160):  # the same far target again first (held before the reset), then another
        goal = far if step < 80 else target
        a, b = used.track(q_used, goal), new.track(q_new, goal)
        np.testing.assert_array_equal(a.dq, b.dq)
        assert a.status == b.status
        q_used, q_new = q_used + a.dq * 0.01, q_new + b.dq * 0.01


def test_the_per_call_check_skips_the_error_only_where_the_rules_ignore_it(robot: lq.LynxArm) -> None:
    """guide_check's shortcut (a new target, nothing to follow or search: quiet without the error)
    decides as the full rule (quiet on the computed error) over every state flag combination."""
    rng = np.random.default_rng(3)
    T = robot.fk(np.array([0.2, 0.3, -0.4, 0.5, 0.1]))
    w = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
    seen = set()
    for _ in range(400):
        state = np.zeros(g.STATE_SIZE)
        state[g.ON] = 1.0
        state[g.ENGAGE], state[g.RELEASE], state[g.TOLERANCE] = 1e-3, 1e-4, 1e-4
        state[g.IDLE], state[g.SEARCHED], state[g.FOLLOW] = rng.integers(0, 2, size=3)
        state[g.NEAR] = rng.choice([0.0, 0.5])
        target = T.copy()
        target[:3, 3] += rng.choice([0.0, 5e-5, 5e-4, 5e-3]) * rng.normal(size=3)
        held = rng.random() < 0.5
        state[g.HELD_TARGET : g.HELD_TARGET + 16] = target.reshape(16) if held else np.nan
        state[g.HELD_WEIGHTS : g.HELD_WEIGHTS + 6] = w
        full = state.copy()
        same = g.remember(target, w, full)
        expected = not g.quiet(full, g.axis_error(T, target, w, False), same)
        assert g.guide_check(T, target, w, state) == expected
        seen.add((same, expected))
    assert seen == {(True, True), (True, False), (False, True), (False, False)}
