"""A task file's limits: each key reaches the robot, each wrong length or order is an error in
the file's words, and the notes for options a controller or a reference does not use."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import numpy as np
import pytest

from lynx_qp.controllers import CONTROLLER_TYPES, ControllerType
from lynx_qp.controllers.qp import QPOptions
from lynx_qp.exceptions import TaskFileError
from lynx_qp.lynx import lynx
from lynx_qp.taskfile import load_task

HOLD = "duration: 1\nreference: {type: hold}\n"


def _load_error(tmp_path: Path, text: str) -> str:
    path = tmp_path / "t.yaml"
    path.write_text(text)
    with pytest.raises(TaskFileError) as raised:
        load_task(path)
    message = str(raised.value)
    assert message.startswith(f"{path}: "), message
    return message[len(f"{path}: ") :]


@pytest.mark.parametrize(
    ("limits", "message"),
    [
        ("{q_min: [-1, -1]}", "limits.q_min: must hold 5 entries ([rad]); got 2: [-1.0, -1.0]"),
        ("{q_max: [1, 1, 1]}", "limits.q_max: must hold 5 entries ([rad]); got 3: [1.0, 1.0, 1.0]"),
        ("{dq_max: [1]}", "limits.dq_max: must hold 5 entries ([rad/s], one per joint); got 1: [1.0]"),
        (
            "{q_min: [0, 0, 0, 0, 0], q_max: [1, 1, -1, 1, 1]}",
            "limits: q_min must be below q_max for every joint; joint 2 (elbow_pitch) has q_min=0.0 >= q_max=-1.0",
        ),
    ],
)
def test_wrong_limits_are_named_in_the_files_words(limits: str, message: str, tmp_path: Path) -> None:
    assert _load_error(tmp_path, HOLD + f"limits: {limits}\n") == message


def test_each_limit_key_replaces_the_arms_own(tmp_path: Path) -> None:
    arm = lynx()
    path = tmp_path / "t.yaml"
    path.write_text(HOLD + "limits: {q_min: [-1, -1, -1, -1, -1], q_max: [1, 1, 1, 1, 2]}\n")
    robot = load_task(path)[0].robot
    assert list(robot.q_min) == [-1.0] * 5 and list(robot.q_max) == [1.0, 1.0, 1.0, 1.0, 2.0]
    np.testing.assert_array_equal(robot.dq_max, arm.dq_max)
    path.write_text(HOLD + "limits: {dq_max: 0.5}\n")
    robot = load_task(path)[0].robot
    assert list(robot.dq_max) == [0.5] * 5
    np.testing.assert_array_equal(robot.q_min, arm.q_min)
    np.testing.assert_array_equal(robot.q_max, arm.q_max)


def test_a_start_outside_a_files_own_limits_names_them(tmp_path: Path) -> None:
    text = "start: [0, 0, 0.5, 0, 0]\n" + HOLD + "limits: {q_max: [1, 1, 0.4, 1, 1]}\n"
    assert _load_error(tmp_path, text) == (
        "start[2]: 0.5 is outside joint 2 (elbow_pitch)'s limits [-1.8, 0.4] [rad]; give a start inside them"
    )


def test_a_controller_override_on_a_joint_velocity_file_is_noted(tmp_path: Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_text("duration: 1\nreference: {type: joint_velocity, dq: [0.1, 0, 0, 0, 0]}\n")
    assert load_task(path, controller="dls")[1] == [
        "note: --controller: a joint_velocity reference drives the joints itself; no controller is used"
    ]
    assert load_task(path)[1] == []


class SecondQPOptions(QPOptions):
    type: Literal["qp2"] = "qp2"  # type: ignore[assignment]


def test_the_acceleration_note_names_every_controller_that_takes_one(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    qp = CONTROLLER_TYPES["qp"]
    monkeypatch.setitem(CONTROLLER_TYPES, "qp2", ControllerType(qp.factory, SecondQPOptions, "a second qp"))
    path = tmp_path / "t.yaml"
    path.write_text(HOLD + "controller: {type: pinv}\nlimits: {ddq_max: 20}\n")
    assert load_task(path)[1] == [
        "note: limits.ddq_max: only the qp and qp2 controller has an acceleration limit; pinv runs without it"
    ]
