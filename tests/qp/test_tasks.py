"""qp/tasks.py, damping.py, limits.py: the built-in terms' parameters are checked, live, or refused."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import lynx_qp as lq

ARMS = Path(__file__).resolve().parent.parent.parent / "examples" / "arms"


@pytest.mark.parametrize(
    "term",
    [
        lq.ConstantDamping(0.1),
        lq.AdaptiveDamping(),
        lq.PostureTask(np.zeros(5)),
        lq.RestPostureTask(np.zeros(5)),
        lq.FrameTask(),
        lq.JointLimits(lq.lynx()),
    ],
    ids=lambda term: type(term).__name__,
)
def test_a_misspelt_parameter_is_refused_not_silently_added(term: object) -> None:
    with pytest.raises(lq.InvalidInputError, match=r"has no parameter 'lam'"):
        term.lam = 0.5  # type: ignore[attr-defined]
    assert not hasattr(term, "lam")


def test_posture_weight_defaults_to_the_lynxs_figure_scaled_with_the_arms_reach(robot: lq.LynxArm) -> None:
    panda = lq.load_arm(ARMS / "panda.urdf", end_effector="panda_hand_tcp")
    default = lq.PostureTask(np.zeros(5))
    assert default.weight is None  # the arm decides
    assert default.pack(robot, 0.01)[0] == 1e-4  # the Lynx: exactly its old default
    scale = panda.reach / robot.reach
    assert lq.PostureTask(np.zeros(7)).pack(panda, 0.01)[0] == pytest.approx(1e-4 * scale**2, rel=1e-9)
    assert lq.PostureTask(np.zeros(7), weight=3e-3).pack(panda, 0.01)[0] == 3e-3  # given: as given


def test_frame_task_weights_and_gain_are_checked() -> None:
    with pytest.raises(lq.InvalidInputError, match="position_weight"):
        lq.FrameTask(position_weight=[1.0, -1.0, 0.0])
    with pytest.raises(lq.InvalidInputError, match="axes must be one of"):
        lq.FrameTask(axes="tool")
    with pytest.raises(lq.InvalidInputError, match="gain"):
        lq.FrameTask(gain=float("nan"))
    with pytest.raises(lq.InvalidInputError, match="target"):
        lq.FrameTask(target=np.zeros((4, 4)))
    task = lq.FrameTask(position_weight=2.0, orientation_weight=[0.0, 1.0, 0.5])
    np.testing.assert_array_equal(task.weights, [2.0, 2.0, 2.0, 0.0, 1.0, 0.5])
    with pytest.raises(ValueError, match="read-only"):
        task.position_weight[0] = 5.0
