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
