"""The compiled whole-step path (lynx_qp.qp.fast) against the general Task / Limit path.

Every built-in option, drawn at random, on states inside, at and outside the limits: the two
paths give the same dq (to 1e-12 relative), bounds, sigma_min, damping and status; the only
difference is who solved a bound-active QP (box_qp against daqp).
"""

from __future__ import annotations

import numpy as np
import pytest
import quadprog

import lynx_qp as lq


def _options(rng: np.random.Generator, n: int) -> dict[str, object]:
    options: dict[str, object] = {}
    weights = rng.choice([0.0, 0.5, 1.0, 2.0], size=6)
    weights[rng.integers(0, 3)] = 1.0  # at least one axis
    options["weights"] = weights
    options["frame"] = str(rng.choice(["base", "tool"]))
    kind = rng.integers(0, 3)
    if kind == 1:
        options["damping"] = float(rng.choice([0.0, 1e-3, 0.05]))
    elif kind == 2:
        options["damping"] = lq.AdaptiveDamping(rng.uniform(0.01, 0.1), rng.uniform(0.0, 0.1), rng.uniform(0, 0.01))
    if rng.random() < 0.5:
        options["posture"] = lq.PostureTask(rng.uniform(-1, 1, n), rng.uniform(0, 1e-2), rng.uniform(0, 5))
    if rng.random() < 0.5:
        options["rest"] = rng.uniform(-1, 1, n)
    if rng.random() < 0.5:
        options["ddq_max"] = rng.uniform(1.0, 50.0)
    options["position_gain"] = float(rng.uniform(0.1, 1.0))
    options["try_unconstrained"] = bool(rng.random() < 0.8)
    options["guide"] = bool(rng.random() < 0.7)
    return options


def _state(rng: np.random.Generator, robot: lq.SerialArm) -> np.ndarray:
    """A configuration inside the limits, at one, or outside one (a little or far)."""
    q = robot.random_configurations(1, rng)[0]
    kind = rng.integers(0, 4)
    j = rng.integers(0, robot.n)
    if kind == 1:
        q[j] = robot.q_max[j] + rng.choice([0.0, 1e-3, 0.5])
    elif kind == 2:
        q[j] = robot.q_min[j] - rng.choice([0.0, 1e-3, 0.5])
    return q


def _command(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """(v, omega or None, per-call weights or None), some entries NaN (unconstrained)."""
    size = rng.choice([0.003, 0.3])  # small commands leave every bound inactive
    v, omega = rng.normal(0, size, 3), rng.normal(0, size, 3)
    if rng.random() < 0.3:
        v[rng.integers(0, 3)] = np.nan
    if rng.random() < 0.3:
        omega[rng.integers(0, 3)] = np.nan
    weights = None
    if rng.random() < 0.3:
        weights = rng.choice([0.0, 1.0, 2.0], size=6)
        weights[rng.integers(0, 3)] = 1.0
    return v, (None if rng.random() < 0.3 else omega), weights


def _compare_paths(seed: int, draws: int) -> tuple[dict[str, int], dict[str, int]]:
    """`draws` random option sets, 3 steps each, on both paths; asserts they agree. Returns
    (who solved how many steps, how many steps saw each case)."""
    robot = lq.lynx()
    rng = np.random.default_rng(seed)
    solved_by = {"box_qp": 0, "unconstrained": 0, "daqp": 0}
    seen = {"outside": 0, "relaxed": 0, "tool": 0, "track": 0, "handed_over": 0}
    for _ in range(draws):
        options = _options(rng, robot.n)
        if options["guide"] and rng.random() < 0.3:
            options["guide"] = lq.GuideTask(gain=100.0)  # above 0.5 / dt: the cap binds
        fast = lq.QPController(robot, 0.01, **options)  # type: ignore[arg-type]
        general = lq.QPController(robot, 0.01, fast=False, **options)  # type: ignore[arg-type]
        assert fast._fast is not None and general._fast is None
        q = _state(rng, robot)
        if rng.random() < 0.5 and fast.guide is not None:  # a guide set, moving or not
            q_guide = robot.random_configurations(1, rng)[0]
            velocity = rng.normal(0, 0.5, robot.n) if rng.random() < 0.5 else None
            for controller in (fast, general):
                assert controller.guide is not None
                controller.guide.set_guide(q_guide, velocity)
        for _ in range(3):  # a few steps: the acceleration reference moves
            if rng.random() < 0.5:  # any previous dq: acceleration bounds relaxed or touching
                fast._dq_prev = rng.uniform(-1.0, 1.0, robot.n) * robot.dq_max
            general._dq_prev = fast._dq_prev.copy()  # the same reference: each step compared alone
            if rng.random() < 0.5:
                v, omega, weights = _command(rng)
                a, b = fast.solve(q, v, omega, weights), general.solve(q, v, omega, weights)
            else:
                near = np.clip(q + rng.normal(0, 1e-3, robot.n), robot.q_min, robot.q_max)
                target = robot.fk(near if rng.random() < 0.5 else robot.random_configurations(1, rng)[0])
                ff = rng.normal(0, 0.05, 6) if rng.random() < 0.5 else None
                a, b = fast.track(q, target, ff), general.track(q, target, ff)
                seen["track"] += 1
            np.testing.assert_array_equal(fast._dq_prev, a.dq)  # the acceleration reference is dq
            np.testing.assert_array_equal(a.lb, b.lb)
            np.testing.assert_array_equal(a.ub, b.ub)
            assert a.status == b.status
            seen["outside"] += "outside_limits" in a.status
            seen["relaxed"] += "acceleration_relaxed" in a.status
            seen["tool"] += options["frame"] == "tool"
            # sigma_min: the square root of an eigenvalue rounded in another order (the tool frame's
            # rotated Jacobian): near 0 its error is sqrt-amplified, up to ~1e-9 (an exact 0 is 0 on both)
            np.testing.assert_allclose(a.sigma_min, b.sigma_min, rtol=1e-12, atol=1e-9)
            assert (a.sigma_min == 0.0) == (b.sigma_min == 0.0)
            np.testing.assert_allclose(a.damping, b.damping, rtol=1e-9, atol=1e-12)
            H, c, lb, ub = general.last_qp  # the general path's QP: H damped, the same bounds
            eigenvalues = np.linalg.eigvalsh(H)
            if (a.solver, b.solver) == ("daqp", "daqp"):  # handed over: only an H singular to rounding
                assert eigenvalues[0] <= 1e-10 * eigenvalues[-1]
                seen["handed_over"] += 1
            else:
                assert (a.solver, b.solver) in (("box_qp", "daqp"), ("unconstrained", "unconstrained"))
            solved_by[a.solver] += 1
            assert np.all(a.dq >= lb) and np.all(a.dq <= ub)
            value_a, value_b = (0.5 * x @ H @ x + c @ x for x in (a.dq, b.dq))
            assert value_a <= value_b + 1e-11 * (1.0 + abs(value_b))  # never worse than daqp
            cond = eigenvalues[-1] / max(eigenvalues[0], 1e-300)
            scale = 1.0 + float(np.abs(b.dq).max())
            if a.solver == "unconstrained":  # the same Cholesky solve, rounded alike
                np.testing.assert_allclose(a.dq, b.dq, rtol=0, atol=1e-15 * cond * scale + 1e-15)
            elif a.solver == "box_qp":  # against quadprog (Goldfarb-Idnani) on the same QP
                eye = np.eye(len(c))
                try:
                    reference = quadprog.solve_qp(H, -c, np.hstack([eye, -eye]), np.concatenate([lb, -ub]))[0]
                except ValueError:  # quadprog: "constraints are inconsistent" (some lb = ub)
                    reference = None
                if reference is not None:
                    tolerance = 1e-9 if cond < 1e5 else 1e-13 * cond * scale
                    np.testing.assert_allclose(a.dq, reference, rtol=0, atol=tolerance)
            q = q + a.dq * 0.01
    return solved_by, seen


@pytest.mark.parametrize("seed", range(4))
def test_the_compiled_path_equals_the_general_path_over_every_option(seed: int) -> None:
    solved_by, seen = _compare_paths(seed, 150)
    assert solved_by["box_qp"] > 100 and solved_by["unconstrained"] > 30  # both kinds were compared
    assert min(seen.values()) > 0 and seen["outside"] > 20 and seen["relaxed"] > 5, seen


@pytest.mark.parametrize("seed", range(10, 18))
def test_the_paths_agree_in_quick_pieces(seed: int) -> None:
    """The comparison above in pieces of 20 draws (each under half a second as plain Python, so
    a mutation run tries them on every mutant first)."""
    solved_by, seen = _compare_paths(seed, 20)
    assert solved_by["box_qp"] + solved_by["unconstrained"] > 0 and seen["track"] > 0


def test_inf_in_a_command_is_refused_on_both_paths_even_on_an_unweighted_axis() -> None:
    robot = lq.lynx()
    q = np.array([0.3, 0.2, -0.6, 0.4, 0.1])
    for fast in (True, False):
        controller = lq.QPController(robot, fast=fast, weights=[1, 1, 1, 0, 0, 0])
        with pytest.raises(
            lq.InvalidInputError, match=r"^omega must be finite or NaN \(unconstrained\); entry 1 is inf$"
        ):
            controller.solve(q, [0.01, 0.0, 0.0], [0.0, np.inf, 0.0])
        with pytest.raises(lq.InvalidInputError, match=r"^v must be finite or NaN \(unconstrained\); entry 0 is -inf$"):
            controller.solve(q, [-np.inf, 0.0, 0.0])


def test_options_are_the_controllers_own() -> None:
    rest = np.zeros(5)
    posture = lq.PostureTask(rest)
    rest[:] = 1.0  # the caller's array changed afterwards: the task kept its own
    assert not posture.q_rest.any() and not posture.q_rest.flags.writeable


def test_user_terms_or_another_solver_take_the_general_path() -> None:
    robot = lq.lynx()

    class Nothing(lq.Task):
        def compute_objective(self, state: lq.StepState) -> tuple[float, np.ndarray]:
            return 0.0, np.zeros(5)

    assert lq.QPController(robot)._fast is not None
    assert lq.QPController(robot, tasks=[Nothing()])._fast is None
    assert lq.QPController(robot, solver="osqp")._fast is None
    with pytest.raises(lq.InvalidInputError, match=r"^fast must be True or False; got 1$"):
        lq.QPController(robot, fast=1)  # type: ignore[arg-type]


def test_sigma_min_is_left_lazy_only_where_it_is_at_least_the_threshold() -> None:
    """twist_sigma_min returns LAZY (computed when read) only where the damping cannot depend on
    it; elsewhere, and when read, it is the min(k, n)-th singular value of W Jt (numpy's SVD)."""
    from lynx_qp.qp.fast import LAZY, twist_sigma_min
    from lynx_qp.qp.linalg import kth_singular_value

    rng = np.random.default_rng(7)
    lazy = eager = 0
    for trial in range(3000):
        n = int(rng.integers(2, 8))
        Jt = rng.normal(size=(6, n)) * rng.uniform(0.01, 1.0)
        if trial % 3 == 0:  # rank-deficient: a sigma of 0 among the weighted ones
            Jt[:, -1] = Jt[:, 0]
            Jt[rng.integers(6)] = 0.0
        w = rng.uniform(0.1, 2.0, 6) * (rng.random(6) < 0.7)
        k = int(np.count_nonzero(w))
        WJ = w[:, None] * Jt
        H = WJ.T @ WJ
        exact = np.linalg.svd(WJ, compute_uv=False)[min(k, n) - 1] if k else np.nan
        threshold = float(exact * rng.uniform(0.9, 1.1)) if k and exact > 1e-10 else 0.02
        value = twist_sigma_min(Jt, w, H, k, threshold)
        if k == 0:
            assert np.isnan(value)
            continue
        if value == LAZY:
            lazy += 1
            assert exact >= threshold * (1 - 1e-9)
            value = kth_singular_value(H, min(k, n))
        else:
            eager += 1
        assert abs(value - exact) <= 1e-9 * np.linalg.norm(H) ** 0.5 + 1e-12, (value, exact)
    assert lazy > 500 and eager > 500  # both branches ran
    assert twist_sigma_min(np.ones((6, 3)), np.ones(6), np.ones((3, 3)) * 6, 6, 0.0) == LAZY  # constant damping


def test_the_pose_gain_is_read_only_so_the_paths_cannot_disagree(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot)
    with pytest.raises(lq.InvalidInputError, match=r"PoseTask\.gain is read-only"):
        controller.pose_task.gain = 2.0
    assert controller.pose_task.gain == 10.0


def test_the_limits_flags_reset_after_a_clean_step(robot: lq.LynxArm) -> None:
    """joint_limits.outside / .relaxed tell about the last step: set by a start outside the
    limits (with an acceleration limit, relaxed too), cleared by the next clean step."""
    for fast in (True, False):
        controller = lq.QPController(robot, ddq_max=5.0, fast=fast)
        outside = robot.q_max + 0.2  # far outside: the bound back in exceeds the acceleration step
        sol = controller.solve(outside, np.zeros(3))
        assert sol.status == "outside_limits+acceleration_relaxed", (fast, sol.status)
        assert controller.joint_limits.outside and controller.joint_limits.relaxed
        controller.reset()
        sol = controller.solve(np.full(5, 0.1), np.zeros(3))
        assert sol.status == "optimal"
        assert not controller.joint_limits.outside and not controller.joint_limits.relaxed, fast


def test_a_guided_closed_loop_is_the_same_on_both_paths_step_by_step(robot: lq.LynxArm) -> None:
    """The compiled track (the guide's quiet case decided in the kernel, the rules in Python
    otherwise) against the general path along whole guided loops: a held target far from
    the start (searched, then met: released), one that moves (never held), then a held one
    again: every dq equal, and the guide in the same state, at every step. (Targets away from
    singularities: at one, solve_ik's answer from starts 1e-14 apart may differ by 0.03 rad.)"""
    fast, general = lq.QPController(robot), lq.QPController(robot, fast=False)
    q_fast = q_general = np.array([0.3, 0.6, 0.4, 0.2, 0.0])
    far = robot.fk(np.array([-1.2, -0.6, -1.0, 0.8, 0.5]))
    moving = robot.fk(np.array([0.5, 0.3, -0.5, 0.4, 0.0]))
    w = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
    busy = 0
    for k in range(600):
        if k < 250:
            target = far
        else:
            target = moving.copy()
            target[:3, 3] += [0.0, 0.001 * min(k - 250, 150), 0.0]  # 0.1 m/s for 1.5 s, then held
        a = fast.track(q_fast, target, weights=w)
        b = general.track(q_general, target, weights=w)
        np.testing.assert_allclose(a.dq, b.dq, rtol=1e-9, atol=1e-9, err_msg=f"step {k}")
        ga, gb = fast.guide, general.guide
        assert ga is not None and gb is not None
        assert (ga.q_guide is None) == (gb.q_guide is None), k
        assert fast._searched == general._searched and (fast._search is None) == (general._search is None), k
        busy += fast._search is not None or ga.q_guide is not None
        q_fast = q_fast + a.dq * 0.01
        q_general = q_general + b.dq * 0.01
    assert busy > 20  # the guide did act: the test went through its rules, not only the quiet case
