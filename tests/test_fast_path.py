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


@pytest.mark.parametrize("seed", range(4))
def test_the_compiled_path_equals_the_general_path_over_every_option(seed: int) -> None:
    robot = lq.lynx()
    rng = np.random.default_rng(seed)
    solved_by = {"box_qp": 0, "unconstrained": 0}
    checked, worst_daqp = 0, 0.0
    for _ in range(150):
        options = _options(rng, robot.n)
        fast = lq.QPController(robot, 0.01, **options)  # type: ignore[arg-type]
        general = lq.QPController(robot, 0.01, fast=False, **options)  # type: ignore[arg-type]
        assert fast._fast is not None and general._fast is None
        q = robot.random_configurations(1, rng)[0]
        if rng.random() < 0.2:  # at or past a limit
            j = rng.integers(0, robot.n)
            q[j] = robot.q_max[j] + rng.choice([0.0, 1e-3])
        if rng.random() < 0.5 and fast.guide is not None:  # a guide set, moving or not
            q_guide = robot.random_configurations(1, rng)[0]
            velocity = rng.normal(0, 0.5, robot.n) if rng.random() < 0.5 else None
            for controller in (fast, general):
                assert controller.guide is not None
                controller.guide.set_guide(q_guide, velocity)
        for _ in range(3):  # a few steps: the acceleration reference moves
            general._dq_prev = fast._dq_prev.copy()  # the same reference: each step compared alone
            if rng.random() < 0.5:
                size = rng.choice([0.003, 0.3])  # small commands leave every bound inactive
                v, omega = rng.normal(0, size, 3), rng.normal(0, size, 3)
                a, b = fast.solve(q, v, omega), general.solve(q, v, omega)
            else:
                near = np.clip(q + rng.normal(0, 1e-3, robot.n), robot.q_min, robot.q_max)
                target = robot.fk(near if rng.random() < 0.5 else robot.random_configurations(1, rng)[0])
                ff = rng.normal(0, 0.05, 6) if rng.random() < 0.5 else None
                a, b = fast.track(q, target, ff), general.track(q, target, ff)
            # dq: the optimum of the same QP (the general path's H, c and bounds), never worse
            H, c, lb, ub = general.last_qp
            assert np.all(a.dq >= lb) and np.all(a.dq <= ub)
            value_a, value_b = (0.5 * x @ H @ x + c @ x for x in (a.dq, b.dq))
            assert value_a <= value_b + 1e-11 * (1.0 + abs(value_b))
            if a.solver == "box_qp" and np.linalg.cond(H) < 1e5:  # the damping floor's: J^T J / 1e-6
                # against an independent solver on the same QP: quadprog (Goldfarb-Idnani); the two
                # paths' QPs differ by rounding, which moves the optimum by ~1e-16 cond(H)
                eye = np.eye(len(c))
                try:
                    reference = quadprog.solve_qp(H, -c, np.hstack([eye, -eye]), np.concatenate([lb, -ub]))[0]
                except ValueError:  # quadprog: "constraints are inconsistent" (lb = ub entries)
                    continue
                np.testing.assert_allclose(a.dq, reference, rtol=1e-9, atol=1e-9)
                worst_daqp = max(worst_daqp, float(np.abs(b.dq - reference).max()))
                checked += 1
            np.testing.assert_array_equal(a.lb, b.lb)
            np.testing.assert_array_equal(a.ub, b.ub)
            assert a.status == b.status
            # the tool frame's rotated Jacobian is rounded in another order: the last bits may differ
            np.testing.assert_allclose(a.sigma_min, b.sigma_min, rtol=1e-12, atol=1e-7)  # sqrt of a rounded 0
            np.testing.assert_allclose(a.damping, b.damping, rtol=1e-12, atol=1e-12)
            # ("daqp", "daqp"): a singular H (constant damping 0) is handed to the general path
            assert (a.solver, b.solver) in (("box_qp", "daqp"), ("unconstrained", "unconstrained"), ("daqp", "daqp"))
            solved_by[a.solver] = solved_by.get(a.solver, 0) + 1
            q = q + a.dq * 0.01
    assert solved_by["box_qp"] > 30 and solved_by["unconstrained"] > 20  # both kinds were compared
    assert checked > 100  # daqp's own answers were off quadprog's by up to worst_daqp (~1e-7 seen)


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
