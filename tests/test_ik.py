"""solve_ik: a global IK within the joint limits, deterministic, closest point when out of reach."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp.lynx import L1, L2, L3, L4, L5

POSITION = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]

ARMS = Path(__file__).resolve().parents[1] / "examples" / "arms"


def test_reaches_199_of_200_random_reachable_lynx_targets_within_the_limits(robot: lq.LynxArm) -> None:
    rng = np.random.default_rng(12)
    reached = 0
    for _ in range(200):
        goal, start = robot.random_configurations(2, rng)
        result = lq.solve_ik(robot, robot.fk(goal), q0=start, weights=POSITION)
        assert robot.within_limits(result.q)
        assert result.residual == pytest.approx(result.error_m, abs=1e-15)  # position only: the same
        reached += result.success and result.error_m <= 1e-9
    assert reached >= 199


@pytest.mark.parametrize(("name", "tip"), [("panda.urdf", "panda_hand_tcp"), ("mixed_arm.xml", "tool")])
def test_full_poses_on_file_arms(name: str, tip: str) -> None:
    arm = lq.load_arm(ARMS / name, end_effector=tip)
    rng = np.random.default_rng(3)
    for _ in range(20):
        goal = arm.random_configurations(1, rng)[0]
        result = lq.solve_ik(arm, arm.fk(goal), weights=[1.0] * 6)
        assert result.success and arm.within_limits(result.q)
        assert result.error_m <= 1e-9 and result.orientation_error_rad <= 1e-9


def test_the_same_inputs_give_the_same_answer(robot: lq.LynxArm) -> None:
    target = robot.fk([0.4, -0.2, 0.9, 0.3, 0.0])
    first = lq.solve_ik(robot, target, q0=[1.2, 1.2, -1.5, 1.5, 1.0])
    second = lq.solve_ik(robot, target, q0=[1.2, 1.2, -1.5, 1.5, 1.0])
    np.testing.assert_array_equal(first.q, second.q)
    assert first.starts == second.starts


def test_a_target_out_of_reach_gives_the_closest_point_within_the_limits(robot: lq.LynxArm) -> None:
    shoulder = np.array([0.0, 0.0, L1])
    reach = L2 + L3 + L4 + L5  # the arm straight from the shoulder
    direction = np.array([np.sin(np.pi / 4), 0.0, np.cos(np.pi / 4)])  # 45 degrees up: within the limits
    target = np.eye(4)
    target[:3, 3] = shoulder + 1.0 * direction
    result = lq.solve_ik(robot, target, weights=POSITION)
    assert not result.success and robot.within_limits(result.q)
    assert result.error_m == pytest.approx(1.0 - reach, abs=1e-7)


def test_q0_is_the_first_start_and_a_met_target_costs_one_start(robot: lq.LynxArm) -> None:
    q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])
    result = lq.solve_ik(robot, robot.fk(q), q0=q)
    assert result.starts == 1 and result.success
    np.testing.assert_allclose(result.q, q, atol=0)  # already there: nothing moves


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"target": np.eye(3)}, "target must be a (4, 4) pose; got shape (3, 3)"),
        ({"target": np.full((4, 4), np.nan)}, "target must be finite; entry (0, 0) is nan"),
        ({"weights": [0.0] * 6}, "weights: at least one axis must have a weight > 0 (all 0 asks for nothing)"),
        ({"q0": [0.0, 0.0]}, "q0 must have shape (5,) or (6,); got shape (2,)"),
        ({"tol": 0.0}, "tol must be a number in (0, 1) [m, rad]; got 0.0"),
        ({"tol": 1.0}, "tol must be a number in (0, 1) [m, rad]; got 1.0"),
        ({"tol": "0.5"}, "tol must be a number in (0, 1) [m, rad]; got '0.5'"),
        ({"tol": True}, "tol must be a number in (0, 1) [m, rad]; got True"),
        ({"starts": 0}, "starts must be an integer from 1 to 10000; got 0"),
        ({"starts": 10_001}, "starts must be an integer from 1 to 10000; got 10001"),
        ({"starts": "3"}, "starts must be an integer from 1 to 10000; got '3'"),
        ({"starts": True}, "starts must be an integer from 1 to 10000; got True"),
        ({"robot": "lynx"}, "robot must be a SerialArm (e.g. lynx_qp.lynx()); got str"),
    ],
)
def test_bad_arguments(robot: lq.LynxArm, kwargs: dict[str, object], message: str) -> None:
    arguments: dict[str, object] = {"robot": robot, "target": robot.fk(np.zeros(5)), **kwargs}
    with pytest.raises(lq.InvalidInputError) as caught:
        lq.solve_ik(**arguments)  # type: ignore[arg-type]
    assert str(caught.value).startswith(message)


def test_one_start_and_ten_thousand_are_both_allowed_and_the_result_says_what_it_cost(robot: lq.LynxArm) -> None:
    q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])
    target = robot.fk(q)
    for starts in (1, 10_000):  # q0 meets the target: one start either way
        result = lq.solve_ik(robot, target, q0=q, starts=starts)
        assert result.starts == 1 and result.success
        assert 0.0 <= result.seconds < 60.0


def test_the_orientation_error_is_the_rotation_angle_whatever_the_weights(robot: lq.LynxArm) -> None:
    from scipy.spatial.transform import Rotation

    q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])
    target = robot.fk(q)
    target[:3, :3] = Rotation.from_rotvec([0.2, -0.1, 0.25]).as_matrix() @ target[:3, :3]
    result = lq.solve_ik(robot, target, q0=q, starts=1, weights=POSITION)  # the rotation stays
    R = robot.fk(result.q)[:3, :3]
    angle = np.linalg.norm(Rotation.from_matrix(target[:3, :3] @ R.T).as_rotvec())
    assert result.orientation_error_rad == pytest.approx(angle, abs=1e-9)
    assert result.orientation_error_rad > 0.1


def test_the_shipped_starts_are_scipys_sobol_points() -> None:
    """lynx_qp/data/sobol_starts.npz (shipped so that no controller imports scipy.stats) holds
    exactly scipy's scrambled Sobol points of the seed, for every n it covers."""
    from scipy.stats import qmc

    from lynx_qp import ik

    with np.load(ik._SHIPPED) as shipped:
        assert sorted(shipped.files, key=lambda name: int(name[1:])) == [f"n{n}" for n in range(1, 33)]
    for n in range(1, 33):
        ik._UNIT_SAMPLES.pop((n, ik.STARTS), None)
        expected = qmc.Sobol(d=n, scramble=True, seed=ik._SEED).random(ik.STARTS)
        np.testing.assert_array_equal(ik.unit_samples(n, ik.STARTS), expected)
    assert ik.unit_samples(3, 5).shape == (5, 3)  # other counts: made by scipy


def test_no_controller_imports_scipy_stats() -> None:
    """The shipped starts spare every controller (and a 32-joint arm's search) scipy.stats' ~1 s."""
    import subprocess
    import sys

    code = (
        "import sys, lynx_qp as lq\n"
        "from lynx_qp import ik\n"
        "lq.QPController(lq.lynx())\n"
        "ik.unit_samples(32, ik.STARTS); ik.unit_samples(1, ik.STARTS)\n"
        "print('scipy.stats' in sys.modules)\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True)
    assert result.stdout.strip() == "False"


def test_the_starts_lie_within_the_limits_also_for_unlimited_and_one_sided_joints(robot: lq.LynxArm) -> None:
    """q0 clipped into the limits, then the middle of each joint's range, then Sobol points;
    an unlimited joint is drawn in [-pi, pi], a one-sided one in the 2 pi next to its bound
    (the starts once left the limits when that bound lay beyond pi)."""
    from lynx_qp.ik import _starts

    q_min, q_max = robot.q_min.copy(), robot.q_max.copy()
    q_min[0], q_max[0] = -np.inf, np.inf
    q_min[1], q_max[1] = -np.inf, -5.0
    q_min[2], q_max[2] = 4.0, np.inf
    arm = robot.with_limits(q_min=q_min, q_max=q_max)
    q0 = np.array([10.0, 0.0, 0.0, -10.0, 10.0])
    starts = _starts(arm, q0, 64)
    assert starts.shape == (64, 5)
    assert np.all(starts >= q_min) and np.all(starts <= q_max)
    np.testing.assert_array_equal(starts[0], np.clip(q0, q_min, q_max))
    middle = 0.5 * (robot.q_min + robot.q_max)
    np.testing.assert_allclose(starts[1], [0.0, -5.0 - np.pi, 4.0 + np.pi, middle[3], middle[4]], atol=1e-12)
    for joint, (low, high) in enumerate([(-np.pi, np.pi), (-5.0 - 2 * np.pi, -5.0), (4.0, 4.0 + 2 * np.pi)]):
        drawn = starts[2:, joint]
        assert np.all(drawn >= low) and np.all(drawn <= high)
        assert drawn.min() < low + 0.2 * (high - low) and drawn.max() > high - 0.2 * (high - low)  # spread over it
    assert _starts(arm, None, 3).shape == (3, 5) and np.allclose(_starts(arm, None, 3)[0], starts[1])


def test_bounded_lm_reports_the_starts_error_with_no_iteration_and_nearly_solves_in_one(robot: lq.LynxArm) -> None:
    """No iteration: the start and its weighted error as they are. One iteration from 2 mrad
    of joint motion away: the Levenberg-Marquardt step (light damping at first) removes nearly
    all of the error."""
    from lynx_qp.ik import POSITION_ONLY, bounded_lm

    q_goal = np.array([0.3, -0.4, 0.5, -0.6, 0.7])
    goal = robot.fk(q_goal)
    start = q_goal + 0.002 * np.array([1.0, -1.0, 1.0, 1.0, -1.0])
    error = np.linalg.norm(robot.fk(start)[:3, 3] - goal[:3, 3])
    q, residual = bounded_lm(robot._table, start, goal, POSITION_ONLY, robot.q_min, robot.q_max, 1e-12, 0, False)
    np.testing.assert_array_equal(q, start)
    assert residual == pytest.approx(error, rel=1e-12)
    _, residual = bounded_lm(robot._table, start, goal, POSITION_ONLY, robot.q_min, robot.q_max, 1e-12, 1, False)
    assert residual < 0.1 * error


def test_the_default_is_the_full_pose_and_success_means_every_weighted_axis_met(robot: lq.LynxArm) -> None:
    """The Lynx (5 joints) cannot turn its tool about every axis: a target turned off what it can
    reach is met in position only when asked for the position, and fails by default (the full
    pose, as track's and FrameTask's default)."""
    from scipy.spatial.transform import Rotation

    q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])
    target = robot.fk(q)
    target[:3, :3] = Rotation.from_rotvec([0.0, 0.0, 0.5]).as_matrix() @ target[:3, :3]
    position = lq.solve_ik(robot, target, q0=q, weights=POSITION)
    assert position.success and position.error_m < 1e-9
    full = lq.solve_ik(robot, target, q0=q)
    assert not full.success and full.residual > 1e-3
    assert full.orientation_error_rad > 1e-3 or full.error_m > 1e-3  # the errors say what was missed


def test_success_means_every_weighted_axis_is_met_whatever_the_weights_scale() -> None:
    """Weights scaled down to 1e-9 give the same answer as weights 1 (the minimiser is the same),
    and success is True only when each weighted axis is within tol."""
    robot = lq.lynx()
    target = robot.fk([0.4, -0.1, 0.2, -0.3, 0.5])
    small = lq.solve_ik(robot, target, weights=[1e-9, 1e-9, 1e-9, 0, 0, 0], q0=[0.0] * 5)
    assert small.success and small.error_m < 1e-9
    far = robot.fk([0.0] * 5)
    far[:3, 3] = [2.0, 0.0, 0.0]  # out of reach
    missed = lq.solve_ik(robot, far, weights=[1, 1, 1, 0, 0, 0], starts=2)
    assert not missed.success and missed.error_m > 1.0


def test_bounded_lm_reaches_answers_with_a_joint_at_its_limit() -> None:
    """Targets whose answer presses one joint against a limit, from starts near it: the bounded
    LM frees only the joints that can move (a joint at a bound whose gradient points out is held)
    and converges within 30 steps in every case (freeing them all and clipping stalls in 18 of
    100: the clipped step is not the bounded problem's)."""
    from lynx_qp import ik

    robot = lq.lynx()
    rng = np.random.default_rng(5)
    worst = 0.0
    for _ in range(100):
        answer = robot.random_configurations(1, rng)[0]
        joint = rng.integers(0, 4)
        answer[joint] = robot.q_max[joint] if rng.random() < 0.5 else robot.q_min[joint]
        start = np.clip(answer + rng.normal(0.0, 0.3, 5), robot.q_min, robot.q_max)
        weights = np.array([1.0, 1, 1, 0, 0, 0])
        q, residual = ik.bounded_lm(
            robot.chain.table, start, robot.fk(answer), weights, robot.q_min, robot.q_max, 1e-10, 30, False
        )
        assert np.all(q >= robot.q_min) and np.all(q <= robot.q_max)
        worst = max(worst, residual)
    assert worst <= 1e-9
