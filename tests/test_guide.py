"""The reachability guide of QPController.track (opt-in): solve_ik steers a static target home."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp import ik

ARMS = Path(__file__).resolve().parents[1] / "examples" / "arms"
POSITION = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]


def _reach(arm: lq.SerialArm, guide: bool, count: int, seed: int = 5) -> tuple[float, int]:
    """(fraction of random reachable targets under 1 mm after 3 s, limit violations)."""
    rng = np.random.default_rng(seed)
    controller = lq.QPController(arm, dt=0.01, weights=POSITION, guide=guide)
    reached = violations = 0
    for _ in range(count):
        q, goal = arm.random_configurations(2, rng)
        target = arm.fk(goal)
        controller.reset()
        for _ in range(300):
            dq = controller.track(q, target).dq
            q = q + dq * 0.01
            violations += bool(np.any(np.abs(dq) > arm.dq_max + 1e-9) or not arm.within_limits(q, tol=1e-9))
        reached += bool(np.linalg.norm(arm.fk(q)[:3, 3] - target[:3, 3]) < 1e-3)
    return reached / count, violations


def test_the_guide_reaches_99_percent_of_random_reachable_lynx_targets(robot: lq.LynxArm) -> None:
    with_guide, violations = _reach(robot, True, 200)
    assert with_guide >= 0.99 and violations == 0
    without, violations = _reach(robot, False, 200)
    assert without < 0.9 and violations == 0  # the local descent stops against joint limits


@pytest.mark.parametrize(("name", "tip"), [("so_arm.urdf", "gripper_tip"), ("panda.urdf", "panda_hand_tcp")])
def test_the_guide_on_the_5_and_7_joint_test_arms(name: str, tip: str) -> None:
    arm = lq.load_arm(ARMS / name, end_effector=tip)
    fraction, violations = _reach(arm, True, 50)
    assert fraction >= 0.98 and violations == 0


def test_a_moving_target_never_consults_solve_ik_and_a_static_one_once(
    robot: lq.LynxArm, monkeypatch: pytest.MonkeyPatch
) -> None:
    calls: list[int] = []
    real = ik.solve_ik

    def counted(*args: object, **kwargs: object) -> ik.IKResult:
        calls.append(1)
        return real(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(ik, "solve_ik", counted)
    controller = lq.QPController(robot, dt=0.01, weights=POSITION, guide=True)
    q = np.array([0.1, 0.2, 0.3, 0.1, 0.0])
    start = robot.fk(q)
    for k in range(100):  # a line: the target moves every call
        target = start.copy()
        target[:3, 3] += [0.0005 * k, 0.0, 0.0]
        q = q + controller.track(q, target).dq * 0.01
    assert calls == []
    for _ in range(50):  # then it holds still: one solve, on the second call
        q = q + controller.track(q, target).dq * 0.01
    assert calls == [1]
    assert controller.guide is not None and controller.guide.q_guide is not None
    controller.reset()
    assert controller.guide.q_guide is None


def test_out_of_reach_the_guide_ends_within_0_05_mm_of_the_closest_point(robot: lq.LynxArm) -> None:
    rng = np.random.default_rng(0)
    worst_guided, worst_plain = 0.0, 0.0
    for _ in range(6):  # targets 0.5 m from the shoulder (reach 0.40 m), in random upward directions
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        direction[2] = abs(direction[2])
        target = np.eye(4)
        target[:3, 3] = np.array([0.0, 0.0, 0.0762]) + 0.5 * direction
        closest = lq.solve_ik(robot, target)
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
    assert lq.QPController(robot).guide is None
    task = lq.GuideTask(weight=2.0, gain=5.0)
    assert lq.QPController(robot, guide=task).guide is task
    with pytest.raises(lq.InvalidInputError, match=r"^guide must be True, False or a GuideTask; got 'yes'$"):
        lq.QPController(robot, guide="yes")  # type: ignore[arg-type]
    with pytest.raises(lq.InvalidInputError, match=r"^guide weight must be a finite number from 0 to"):
        lq.GuideTask(weight=-1.0)
