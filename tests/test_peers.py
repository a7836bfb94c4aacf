"""The optional benchmark peers (pink, Drake's DiffIK), when installed: wired to the same arm,
twist, weights and limits as lynx-qp's controllers. Skipped where they are not installed."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp.peers import available_peers, make_peer

Q = np.array([0.3, 0.2, -0.6, 0.4, 0.1])
POSITION = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])


@pytest.mark.parametrize("kind", ["pink", "drake"])
def test_a_peer_step_on_an_easy_state_moves_the_hand_as_asked(kind: str) -> None:
    if kind not in available_peers():
        pytest.skip(f"{kind} is not installed (the optional extra 'peers')")
    robot = lq.lynx()
    peer = make_peer(kind, robot, 0.01, POSITION)
    target = robot.fk(Q)
    target[:3, 3] += [0.002, -0.001, 0.0015]  # 2.7 mm away: the command is gain x error
    feed_forward = np.array([0.01, 0.0, -0.005, 0.0, 0.0, 0.0])  # the reference's own twist, added
    for twist_ff in (np.zeros(6), feed_forward):
        dq, status = peer.step(Q, target, twist_ff)
        assert status == "ok"
        hand = robot.jacobian(Q)[:3] @ dq
        # within 1e-4 of 0.027 m/s: a wrong frame, sign or unit is off by the whole command; pink's
        # damping and SE3-log error leave about 1e-5 m/s, Drake's answer is exact
        np.testing.assert_allclose(hand, twist_ff[:3] + 10.0 * (target[:3, 3] - robot.fk(Q)[:3, 3]), atol=1e-4)
        assert np.all(np.abs(dq) <= robot.dq_max + 1e-9)


def test_pink_takes_only_arms_of_limited_revolute_joints() -> None:
    if "pink" not in available_peers():
        pytest.skip("pink is not installed (the optional extra 'peers')")
    robot = lq.lynx()
    unlimited = robot.with_limits(q_min=np.r_[-np.inf, robot.q_min[1:]])
    gantry = lq.load_arm(Path(__file__).parents[1] / "examples" / "arms" / "gantry.urdf", "tool")
    gantry = gantry.with_limits(q_min=np.full(4, -1.0), q_max=np.full(4, 1.0))  # limited, joint 0 prismatic
    assert gantry.prismatic[0]
    for arm in (unlimited, gantry):
        with pytest.raises(lq.InvalidInputError) as caught:
            make_peer("pink", arm, 0.01, POSITION)
        assert str(caught.value) == "pink peer: only arms of limited revolute joints (the exported URDF's)"


def test_asking_for_a_missing_or_unknown_peer_is_a_clear_error() -> None:
    with pytest.raises(lq.InvalidInputError, match=r"^peer must be 'pink' or 'drake'; got 'pinocchio'$"):
        make_peer("pinocchio", lq.lynx(), 0.01, POSITION)


def test_drakes_other_statuses_are_passed_on_and_no_velocities_is_a_zero_step() -> None:
    """Drake's answer stood in for (a real kStuck or kNoSolutionFound needs a contrived state):
    its status's own name is passed on, its velocities flattened, none at all gives zeros."""
    if "drake" not in available_peers():
        pytest.skip("drake is not installed (the optional extra 'peers')")
    from types import SimpleNamespace

    from pydrake.multibody.inverse_kinematics import DifferentialInverseKinematicsStatus as Status

    robot = lq.lynx()
    peer = make_peer("drake", robot, 0.01, POSITION)
    asked: list[np.ndarray] = []

    def answer(status: Any, velocities: Any) -> Any:
        def solve(plant: Any, context: Any, twist: np.ndarray, frame: Any, parameters: Any) -> Any:
            asked.append(twist)
            return SimpleNamespace(status=status, joint_velocities=velocities)

        return solve

    peer._solve = answer(Status.kStuck, np.arange(5.0).reshape(5, 1))  # type: ignore[attr-defined]
    dq, status = peer.step(Q, robot.fk(Q), np.zeros(6))
    assert status == "kStuck" and dq.shape == (5,) and dq.dtype == np.float64
    np.testing.assert_array_equal(dq, np.arange(5.0))
    peer._solve = answer(Status.kNoSolutionFound, None)  # type: ignore[attr-defined]
    dq, status = peer.step(Q, robot.fk(Q), np.array([0.01, 0.0, 0.0, 0.0, 0.0, 0.02]))
    assert status == "kNoSolutionFound"
    np.testing.assert_array_equal(dq, np.zeros(5))
    np.testing.assert_allclose(asked[1], [0.0, 0.0, 0.02, 0.01, 0.0, 0.0], atol=1e-12)  # (omega, v), Drake's order


def test_pink_turns_the_hand_toward_a_rotated_target_as_asked() -> None:
    """All six axes weighted, a target 2 mrad of joint motion away: the hand's twist is the
    gain times the pose error, rotation included (the orientation half of the wiring). Drake
    is left out: its DiffIK keeps the twist's direction exactly and reports kStuck for one a
    5-joint arm can make only to first order."""
    kind = "pink"
    if kind not in available_peers():
        pytest.skip("pink is not installed (the optional extra 'peers')")
    from scipy.spatial.transform import Rotation

    robot = lq.lynx()
    peer = make_peer(kind, robot, 0.01, np.ones(6))
    target = robot.fk(Q + 0.002 * np.array([1.0, -1.0, 1.0, 1.0, -1.0]))
    here = robot.fk(Q)
    dq, status = peer.step(Q, target, np.zeros(6))
    assert status == "ok"
    turn = Rotation.from_matrix(target[:3, :3] @ here[:3, :3].T).as_rotvec()
    wanted = 10.0 * np.concatenate([target[:3, 3] - here[:3, 3], turn])
    np.testing.assert_allclose(robot.jacobian(Q) @ dq, wanted, atol=2e-4)  # the command is ~0.03 rad/s


def test_pinks_failure_to_solve_is_a_zero_step_named_no_solution(monkeypatch: pytest.MonkeyPatch) -> None:
    if "pink" not in available_peers():
        pytest.skip("pink is not installed (the optional extra 'peers')")
    import pink

    robot = lq.lynx()
    peer = make_peer("pink", robot, 0.01, POSITION)

    def fail(*args: Any, **kwargs: Any) -> Any:
        raise pink.exceptions.PinkError("stand-in")

    monkeypatch.setattr(pink, "solve_ik", fail)
    dq, status = peer.step(Q, robot.fk(Q), np.zeros(6))
    assert status == "no_solution"
    np.testing.assert_array_equal(dq, np.zeros(5))


def test_pink_is_asked_with_lynx_qps_damping_its_limits_and_daqp(monkeypatch: pytest.MonkeyPatch) -> None:
    if "pink" not in available_peers():
        pytest.skip("pink is not installed (the optional extra 'peers')")
    import pink

    robot = lq.lynx()
    peer = make_peer("pink", robot, 0.01, POSITION)
    real, asked = pink.solve_ik, []

    def recording(configuration: Any, tasks: Any, dt: float, solver: str, **options: Any) -> Any:
        asked.append((dt, solver, options))
        return real(configuration, tasks, dt, solver, **options)

    monkeypatch.setattr(pink, "solve_ik", recording)
    peer.step(Q, robot.fk(Q), np.zeros(6))
    ((dt, solver, options),) = asked
    assert (dt, solver, options["damping"]) == (0.01, "daqp", 1e-6)
    assert [type(limit).__name__ for limit in options["limits"]] == ["ConfigurationLimit", "VelocityLimit"]
