"""A task file's qp options become QPController's keyword arguments exactly: each key only when
written (left out, the library's default stands), rest as the zero configuration clipped into
the limits, the objects built from their mappings, errors in the file's words."""

from __future__ import annotations

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp.controllers.qp import QPOptions
from lynx_qp.exceptions import TaskFileError
from lynx_qp.qp import AdaptiveDamping, GuideTask, PostureTask

ROBOT = lq.lynx()


def test_left_out_keys_pass_nothing_but_the_clipped_rest() -> None:
    shifted = ROBOT.with_limits(q_min=np.full(5, 0.1), q_max=np.full(5, 1.0))
    options = QPOptions(type="qp").factory_options(shifted, "t.yaml")
    assert list(options) == ["rest"]
    np.testing.assert_array_equal(options["rest"], np.full(5, 0.1))
    assert list(QPOptions(type="qp", rest=False).factory_options(ROBOT, "t.yaml")) == []


def test_every_written_key_reaches_the_controller() -> None:
    options = QPOptions(
        type="qp", damping={"floor": 0.002, "lambda_max": 0.03}, solver="osqp", position_gain=0.5,
        rest=[0.1, 0, 0, 0, 0.2], guide={"weight": 2.0, "release": 0.001, "engage": 0.002}, frame="tool",
        posture={"q": [0.1, 0.2, 0.3, 0.4, 0.5], "weight": 0.5},
    ).factory_options(ROBOT, "t.yaml")  # fmt: skip
    assert list(options) == ["rest", "damping", "solver", "position_gain", "guide", "frame", "posture"]
    np.testing.assert_array_equal(options["rest"], [0.1, 0, 0, 0, 0.2])
    damping = options["damping"]
    assert isinstance(damping, AdaptiveDamping)
    assert (damping.floor, damping.lambda_max, damping.threshold) == (0.002, 0.03, AdaptiveDamping().threshold)
    assert (options["solver"], options["position_gain"], options["frame"]) == ("osqp", 0.5, "tool")
    guide = options["guide"]
    assert isinstance(guide, GuideTask)
    default = GuideTask()
    assert (guide._weight, guide._release, guide._engage) == (2.0, 0.001, 0.002)
    assert (guide._gain, guide._follow) == (default._gain, default._follow)
    posture = options["posture"]
    assert isinstance(posture, PostureTask)
    np.testing.assert_array_equal(posture.q_rest, [0.1, 0.2, 0.3, 0.4, 0.5])
    assert (posture.weight, posture.gain) == (0.5, PostureTask(np.zeros(5)).gain)


@pytest.mark.parametrize(
    ("damping", "guide", "expected"),
    [(0.02, None, {"damping": 0.02}), ("adaptive", False, {"guide": False}), (None, True, {"guide": True})],
)
def test_a_constant_damping_and_the_guide_switch(damping: object, guide: object, expected: dict[str, object]) -> None:
    given = {"damping": damping} | ({} if guide is None else {"guide": guide})
    options = QPOptions(type="qp", rest=False, **given).factory_options(ROBOT, "t.yaml")
    assert options == expected


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"rest": [0, 0]}, "t.yaml: controller.rest: must hold 5 entries ([rad]); got 2: [0.0, 0.0]"),
        ({"posture": {"q": [0, 0]}}, "t.yaml: controller.posture.q: must hold 5 entries ([rad]); got 2: [0.0, 0.0]"),
        (
            {"guide": {"release": 0.5, "engage": 0.1}},
            "t.yaml: controller.guide: guide release must be <= engage (let go closer than it takes hold); "
            "got release 0.5, engage 0.1 [m]",
        ),
    ],
)
def test_option_errors_name_the_file_and_key(options: dict[str, object], message: str) -> None:
    with pytest.raises(TaskFileError) as raised:
        QPOptions(type="qp", **options).factory_options(ROBOT, "t.yaml")  # type: ignore[arg-type]
    assert str(raised.value) == message


def test_the_constant_damping_note() -> None:
    assert QPOptions(type="qp", damping=0.02).notes() == [
        "note: controller.damping: with a constant damping the rest pull is off (it acts near singularities, "
        "which only the adaptive damping measures); write damping: adaptive to keep it, or rest: false"
    ]
    assert QPOptions(type="qp", damping=0.02, rest=False).notes() == []
    assert QPOptions(type="qp", damping="adaptive").notes() == []
