"""SerialArm (lynx_qp/arm.py): an arm's attributes are frozen once it is built."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp.exceptions import InvalidInputError

ARMS = Path(__file__).resolve().parent.parent / "examples" / "arms"


@pytest.mark.parametrize("name", ["dq_max", "q_min", "q_max", "n", "joint_names", "prismatic", "gripper", "name"])
def test_an_arms_attributes_cannot_be_assigned(name: str) -> None:
    """A controller keeps what it read from the arm, so an assignment would not reach it: it is
    refused, naming the attribute and what to do instead; the arm is unchanged."""
    for arm in (lq.lynx(), lq.load_arm(ARMS / "panda.urdf", "panda_hand_tcp")):
        before = getattr(arm, name)
        with pytest.raises(InvalidInputError, match=rf"\.{name} cannot be assigned") as caught:
            setattr(arm, name, before)
        assert ("with_limits" in str(caught.value)) == (name in ("dq_max", "q_min", "q_max"))
        assert getattr(arm, name) is before


def test_with_limits_makes_a_new_arm_that_a_new_controller_obeys() -> None:
    arm = lq.lynx()
    slow = arm.with_limits(dq_max=0.5)
    np.testing.assert_array_equal(arm.dq_max, 2.0)
    np.testing.assert_array_equal(slow.dq_max, 0.5)
    q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])
    target = arm.fk([0.4, -0.1, 0.2, -0.3, 0.5])
    dq = lq.QPController(slow, 0.01, guide=False).track(q, target).dq
    assert (
        np.max(np.abs(dq)) <= 0.5 + 1e-12 < np.max(np.abs(lq.QPController(arm, 0.01, guide=False).track(q, target).dq))
    )
    with pytest.raises(InvalidInputError, match="dq_max cannot be assigned"):
        slow.dq_max = np.ones(5)


def _tool() -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = lq.lie.so3_exp(np.array([0.2, -0.3, 0.5]))
    T[:3, 3] = [0.01, -0.02, 0.05]
    return T


def _numeric_jacobian(arm: lq.SerialArm, q: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    J = np.empty((6, arm.n))
    for i in range(arm.n):
        step = np.zeros(arm.n)
        step[i] = eps
        after, before = arm.fk(q + step), arm.fk(q - step)
        J[:3, i] = (after[:3, 3] - before[:3, 3]) / (2 * eps)
        J[3:, i] = lq.lie.so3_log(after[:3, :3] @ before[:3, :3].T) / (2 * eps)
    return J


@pytest.mark.parametrize("which", ["lynx", "panda"])
def test_with_tool_moves_the_end_effector_to_the_tcp_and_leaves_the_arm_as_it_was(which: str) -> None:
    arm = lq.lynx() if which == "lynx" else lq.load_arm(ARMS / "panda.urdf", "panda_hand_tcp")
    tooled = arm.with_tool(_tool())
    assert type(tooled) is type(arm)
    np.testing.assert_array_equal(tooled.tool, _tool())
    np.testing.assert_array_equal(arm.tool, np.eye(4))  # the original keeps none
    for q in arm.random_configurations(4, np.random.default_rng(2)):
        np.testing.assert_allclose(tooled.fk(q), arm.fk(q) @ _tool(), rtol=0, atol=1e-12)
        np.testing.assert_allclose(tooled.jacobian(q), _numeric_jacobian(tooled, q), rtol=0, atol=1e-7)
        before, after = lq.Configuration(arm, q), lq.Configuration(tooled, q)
        for name in arm.frame_names:  # every named frame stays where it was on the arm
            np.testing.assert_allclose(after.pose(name), before.pose(name), rtol=0, atol=1e-12)
        points = tooled.joint_positions(q)
        np.testing.assert_allclose(points[: arm.n_points], arm.joint_positions(q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(points[-1], tooled.fk(q)[:3, 3], rtol=0, atol=1e-12)  # the TCP drawn last
    again = tooled.with_tool(np.eye(4))  # a tool replaces the one before: back to the bare arm
    q = arm.random_configurations(1, np.random.default_rng(3))[0]
    np.testing.assert_allclose(again.fk(q), arm.fk(q), rtol=0, atol=1e-12)
    assert again.n_points == arm.n_points


def test_a_controller_on_a_tooled_arm_drives_the_tcp() -> None:
    arm = lq.lynx().with_tool(_tool())
    q = np.array([0.1, 0.3, -0.6, 0.2, 0.1])
    v = np.array([0.01, -0.02, 0.005])
    s = lq.QPController(arm, 0.01, guide=False, weights=[1, 1, 1, 0, 0, 0]).solve(q, v)
    np.testing.assert_allclose(arm.jacobian(q)[:3] @ s.dq, v, rtol=1e-3, atol=0)  # (the damping floor: 1e-4)
    bare = lq.lynx()
    assert np.abs(bare.jacobian(q)[:3] @ s.dq - v).max() > 1e-3  # the flange moves otherwise


def test_with_tool_refuses_what_is_not_a_pose_and_its_tool_is_frozen() -> None:
    arm = lq.lynx()
    with pytest.raises(InvalidInputError, match=r"tool must be a \(4, 4\) pose; got shape \(3, 3\)"):
        arm.with_tool(np.eye(3))
    skewed = np.eye(4)
    skewed[0, 1] = 0.5
    with pytest.raises(InvalidInputError, match="tool's rotation is not a rotation"):
        arm.with_tool(skewed)
    with pytest.raises(InvalidInputError, match=r"tool cannot be assigned.*robot\.with_tool\(T\)"):
        arm.tool = _tool()
