"""The defects a review of the core found, each pinned by a test that failed before its fix."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import lynx_qp as lq
from lynx_qp.qp import orientation_error

Q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])


def test_absurd_posture_weight_and_gain_are_refused(robot: lq.LynxArm) -> None:
    with pytest.raises(
        lq.InvalidInputError, match=r"posture weight must be a finite number from 0 to 1e\+06; got 1e\+200"
    ):
        lq.PostureTask(np.zeros(5), weight=1e200, gain=1.0)
    with pytest.raises(
        lq.InvalidInputError, match=r"posture gain must be a finite number from 0 to 1e\+06 \[1/s\]; got 1e\+200"
    ):
        lq.PostureTask(np.zeros(5), weight=1e-4, gain=1e200)


def test_absurd_weights_are_refused_at_construction_and_per_call(robot: lq.LynxArm) -> None:
    message = r"weights must be finite, from 0 \(unconstrained\) to 1e\+06; got \[1.e\+200"
    with pytest.raises(lq.InvalidInputError, match=message):
        lq.QPController(robot, weights=[1e200] * 6)
    controller = lq.QPController(robot)
    with pytest.raises(lq.InvalidInputError, match=message):
        controller.solve(Q, [0.01, 0, 0], weights=[1e200] * 6)


def test_huge_but_finite_command_never_gives_nan(robot: lq.LynxArm) -> None:
    for solver in ("daqp", "osqp"):
        controller = lq.QPController(robot, solver=solver)
        for v in ([999.0, 0, 0], [999.0, -999.0, 999.0], [1e-300, 0, 0]):  # the largest accepted, and a tiny one
            sol = controller.solve(Q, v)
            assert np.isfinite(sol.dq).all()
            assert np.all(sol.dq >= sol.lb - 1e-12) and np.all(sol.dq <= sol.ub + 1e-12)
        with pytest.raises(lq.InvalidInputError, match="v must be within 1000 m/s"):
            controller.solve(Q, [1e300, 0, 0])


def test_daqp_answer_is_checked(robot: lq.LynxArm, monkeypatch: pytest.MonkeyPatch) -> None:
    class NanModel:  # daqp reporting "optimal" with a NaN answer
        def setup(self, *args: object) -> tuple[int, float]:
            return 1, 0.0

        def update(self, **kwargs: object) -> int:
            return 1

        def solve(self) -> tuple[np.ndarray, float, int, dict[str, float]]:
            return np.full(5, np.nan), 0.0, 1, {}

    controller = lq.QPController(robot, try_unconstrained=False, solver="daqp")  # the daqp backend's path
    monkeypatch.setattr(controller._backend, "_daqp", type("daqp", (), {"Model": NanModel}), raising=False)
    monkeypatch.setattr(controller._backend, "_model", NanModel())
    sol = controller.solve(Q, [0.01, 0, 0])
    assert sol.status == "solver_fallback" and np.isfinite(sol.dq).all()


def test_solution_dq_is_the_callers_own(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, ddq_max=5.0)
    first = controller.solve(Q, [0.02, 0, 0])
    kept = first.dq.copy()
    first.dq[:] = 1.0  # a caller editing the result must not move the acceleration reference
    second = controller.solve(Q, [0.02, 0, 0])
    assert np.all(np.abs(second.dq - kept) <= 5.0 * 0.01 + 1e-12)


def test_acceleration_limit_holds_when_driving_into_a_position_limit(robot: lq.LynxArm) -> None:
    dt, ddq_max = 0.01, 5.0
    controller = lq.QPController(robot, dt, ddq_max=ddq_max)
    q = np.zeros(5)
    previous = np.zeros(5)
    worst = 0.0
    for _ in range(300):  # the base turning at full speed toward +1.4 rad
        sol = controller.solve(q, [0.0, 0.5, 0.0], weights=[1, 1, 0, 0, 0, 0])
        worst = max(worst, float(np.max(np.abs(sol.dq - previous))) / dt)
        previous = sol.dq
        q = q + sol.dq * dt
        assert np.all(q <= robot.q_max + 1e-9) and np.all(q >= robot.q_min - 1e-9)
        assert "acceleration_relaxed" not in sol.status
    assert worst <= ddq_max + 1e-7


def test_osqp_agrees_with_daqp_on_position_only_tasks(robot: lq.LynxArm) -> None:
    rng = np.random.default_rng(11)
    exact = lq.QPController(robot, try_unconstrained=False)
    osqp = lq.QPController(robot, solver="osqp", try_unconstrained=False)
    worst = 0.0
    for q in robot.random_configurations(300, rng, margin=0.05):
        v = rng.normal(size=3) * rng.choice([0.05, 1.0])
        a, b = exact.solve(q, v), osqp.solve(q, v)
        if b.status == "optimal":
            worst = max(worst, float(np.max(np.abs(a.dq - b.dq))))
        else:
            assert b.status == "solver_inaccurate"
    assert worst <= 1e-6


def test_binary_arm_file_is_a_clear_error(tmp_path: Path) -> None:
    path = tmp_path / "arm.yaml"
    path.write_bytes(b"\x89PNG\r\n\x1a\n\x00\xff\xfe")
    with pytest.raises(lq.ArmFileError) as caught:
        lq.load_arm(path)
    assert str(caught.value) == f"{path}: not a text file (invalid UTF-8); an arm file is YAML text"


def test_orientation_error_is_exact_near_a_half_turn() -> None:
    rng = np.random.default_rng(2)
    worst = 0.0
    for _ in range(500):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = np.pi - 10 ** rng.uniform(-9, -2)
        R = Rotation.from_rotvec(rng.normal(size=3)).as_matrix()
        R_target = Rotation.from_rotvec(axis * angle).as_matrix() @ R
        worst = max(worst, float(np.linalg.norm(orientation_error(R_target, R) - axis * angle)))
    assert worst < 1e-9


@pytest.mark.parametrize(
    ("rotation", "what"),
    [
        (np.diag([1.0, 1.0, 2.0]), "is not a rotation"),
        (np.diag([1.0, 1.0, -1.0]), "is not a rotation"),
    ],
)
def test_track_refuses_a_target_that_is_not_a_pose(robot: lq.LynxArm, rotation: np.ndarray, what: str) -> None:
    target = np.eye(4)
    target[:3, :3] = rotation
    with pytest.raises(lq.InvalidInputError, match=f"target's rotation {what}"):
        lq.QPController(robot).track(Q, target)
    bottom = np.eye(4)
    bottom[3, 0] = 1.0
    with pytest.raises(lq.InvalidInputError, match=r"target's last row must be \[0, 0, 0, 1\]"):
        lq.QPController(robot).track(Q, bottom)


def test_solvers_and_mink_run_quietly(robot: lq.LynxArm, capfd: pytest.CaptureFixture[str]) -> None:
    """No solver prints or warns (qpsolvers' dense-to-sparse note, OSQP's polisher): the
    sparse-only solvers are handed sparse matrices, mink's call filters that one warning."""
    import warnings

    from lynx_qp.controllers import make_controller

    q = np.array([0.1, 0.2, -0.3, 0.2, 0.0])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for solver in lq.available_solvers():
            controller = lq.QPController(robot, solver=solver, try_unconstrained=False)
            for start in (q, np.zeros(5)):  # away from and at the stretch
                controller.solve(start, np.array([0.05, 0.0, 0.0]))
        for solver in ("daqp", "osqp"):
            mink = make_controller("mink", robot, 0.01, np.ones(6), options={"solver": solver})
            mink.step(q, robot.fk(q), np.full(6, 0.01))
    shown = [w for w in caught if not issubclass(w.category, (DeprecationWarning, PendingDeprecationWarning))]
    assert shown == [], [str(w.message) for w in shown]
    out, err = capfd.readouterr()
    assert out == "" and err == ""
