"""Every kind of schema error, in the task file's own words: the key path as written, what is
allowed, the value received (one line, the first problem, how many more)."""

from __future__ import annotations

from pathlib import Path

import pytest

from lynx_qp.exceptions import TaskFileError
from lynx_qp.taskfile import load_task

HOLD = "duration: 1\nreference: {type: hold}\n"
KINDS = "['hold', 'line', 'circle', 'waypoints', 'pose_waypoints', 'pose_file', 'joint_velocity']"

CASES = {
    "a controller list": (HOLD + "controller: [1, 2]\n", "controller: must be a mapping; got [1, 2]"),
    "a controller number": (HOLD + "controller: 5\n", "controller: must be a mapping; got 5"),
    "a controller type number": (
        HOLD + "controller: {type: 5}\n",
        "controller.type: must be one of ['pinv', 'dls', 'qp', 'mink']; got 5",
    ),
    "a reference number": ("duration: 1\nreference: 5\n", "reference: must be a mapping; got 5"),
    "a reference type list": (
        "duration: 1\nreference: {type: [1]}\n",
        f"reference.type: must be one of {KINDS}; got [1]",
    ),
    "no reference type": ("duration: 1\nreference: {radius: 1}\n", f"reference.type: must be one of {KINDS}; got None"),
    "a short center": (
        "duration: 1\nreference: {type: circle, center: [0.2, 0], radius: 0.05, period: 2}\n",
        "reference.center: must hold exactly 3 entries; got [0.2, 0]",
    ),
    "a long center": (
        "duration: 1\nreference: {type: circle, center: [0.2, 0, 0, 1], radius: 0.05, period: 2}\n",
        "reference.center: must hold exactly 3 entries; got [0.2, 0, 0, 1]",
    ),
    "no points": (
        "duration: 1\nreference: {type: waypoints, points: [], times: []}\n",
        "reference.points: must hold at least 1 entry; got [] (and 1 more problem)",
    ),
    "a short point": (
        "duration: 1\nreference: {type: waypoints, points: [[0.2, 0]], times: [1]}\n",
        "reference.points[0]: must hold exactly 3 entries; got [0.2, 0]",
    ),
    "short weights": (HOLD + "weights: [1, 1]\n", "weights: must hold exactly 6 entries; got [1, 1]"),
    "long weights": (
        HOLD + "weights: [1, 1, 1, 1, 1, 1, 1]\n",
        "weights: must hold exactly 6 entries; got [1, 1, 1, 1, 1, 1, 1]",
    ),
    "a plant": (HOLD + "plant: real\n", "plant: must be one of ['kinematic', 'mujoco']; got 'real'"),
    "an interpolation": (
        "duration: 1\nreference: {type: waypoints, points: [[0.2, 0, 0.2]], times: [1], interpolation: cubic}\n",
        "reference.interpolation: must be one of ['linear', 'smooth']; got 'cubic'",
    ),
    "a string dt": ("duration: 1\ndt: fast\nreference: {type: hold}\n", "dt: must be a number; got 'fast'"),
    "a number name": ("duration: 1\nname: 5\nreference: {type: hold}\n", "name: must be a string; got 5"),
    "a string bool": (
        HOLD + "controller: {closed_loop: yes please}\n",
        "controller.closed_loop: must be true or false; got 'yes please'",
    ),
    "a posture without q": (
        HOLD + "controller: {posture: {weight: 1}}\n",
        "controller.posture.q: missing required key; required keys here: ['q']",
    ),
    "a posture key": (
        HOLD + "controller: {posture: {q: [0, 0, 0, 0, 0], speed: 1}}\n",
        "controller.posture.speed: unknown key; accepted keys: ['q', 'weight', 'gain']",
    ),
    "a limits key": (
        HOLD + "limits: {speed: 1}\n",
        "limits.speed: unknown key; accepted keys: ['dq_max', 'q_min', 'q_max', 'ddq_max']",
    ),
    "a benchmark key": (
        HOLD + "benchmark: {foo: 1}\n",
        "benchmark.foo: unknown key; accepted keys: ['singular', 'returns_at', 'note']",
    ),
    "a top-level key": (
        HOLD + "foo: 1\n",
        "foo: unknown key; accepted keys: ['name', 'robot', 'tool', 'start', 'dt', 'duration', 'reference', 'weights', "
        "'controller', 'limits', 'plant', 'benchmark']",
    ),
    "a dls key": (
        HOLD + "controller: {type: dls, frame: tool}\n",
        "controller.frame: not an option of controller type 'dls'; its keys: ['type', 'closed_loop', 'gain', "
        "'feedforward', 'damping']",
    ),
    "an unknown controller key": (
        HOLD + "controller: {type: dls, speed: 1}\n",
        "controller.speed: unknown key; accepted keys: ['type', 'closed_loop', 'gain', 'feedforward', 'damping']",
    ),
    "an unknown key of a bad type": (
        HOLD + "controller: {type: lqr, speed: 1}\n",
        "controller.type: must be one of ['pinv', 'dls', 'qp', 'mink']; got 'lqr'",
    ),
    "an unknown reference key": (
        "duration: 1\nreference: {type: hold, speed: 1}\n",
        "reference.speed: unknown key; accepted keys: ['type', 'orientation']",
    ),
    "an unknown key of a bad reference": (
        "duration: 1\nreference: {type: spiral, speed: 1}\n",
        f"reference.type: must be one of {KINDS}; got 'spiral'",
    ),
    "no duration": (
        "reference: {type: hold}\n",
        "duration: missing required key; required keys here: ['duration', 'reference']",
    ),
    "a circle's keys": (
        "duration: 1\nreference: {type: circle}\n",
        "reference.center: missing required key; required keys here: ['type', 'center', 'radius', 'period'] (and 2 more problems)",
    ),
    "two problems": ("duration: -1\ndt: -1\nreference: {type: hold}\n", "dt: must be > 0; got -1 (and 1 more problem)"),
    "three problems": (
        "duration: -1\ndt: -1\nplant: x\nreference: {type: hold}\n",
        "dt: must be > 0; got -1 (and 2 more problems)",
    ),
    "a start word": (
        HOLD + "start: [a, 0, 0, 0, 0]\n",
        "start[0]: must be a number or an expression like 'pi/2'; got 'a'",
    ),
    "an infinite speed": (
        "duration: 1\nreference: {type: joint_velocity, dq: [.inf, 0, 0, 0, 0]}\n",
        "reference.dq[0]: must be a finite number; got inf",
    ),
    "a big gain": (HOLD + "controller: {gain: 1e7}\n", "controller.gain: must be <= 1e+06; got 10000000.0"),
    "a zero radius": (
        "duration: 1\nreference: {type: circle, center: [0.2, 0, 0.2], radius: 0, period: 2}\n",
        "reference.radius: must be > 0; got 0",
    ),
    "a negative gain": (HOLD + "controller: {gain: -1}\n", "controller.gain: must be >= 0; got -1"),
    "a mapping for a number": (
        "duration: {a: 1}\nreference: {type: hold}\n",
        "duration: must be a number; got {'a': 1}",
    ),
    "a guide key": (
        HOLD + "controller: {guide: {speed: 1}}\n",
        "controller.guide: unknown key 'speed'; accepted keys: ['weight', 'gain', 'release', 'engage', 'follow']",
    ),
    "a damping entry": (
        HOLD + "controller: {damping: {floor: -1}}\n",
        "controller.damping: floor: must be a finite number from 0 to 1000; got -1",
    ),
    "a dls damping word": (
        HOLD + "controller: {type: dls, damping: adaptive}\n",
        "controller.damping: must be a number; got 'adaptive'",
    ),
    "a mink damping": (HOLD + "controller: {type: mink, damping: -1}\n", "controller.damping: must be >= 0; got -1"),
    "a mink solver": (HOLD + "controller: {type: mink, solver: magic}\n", "controller.solver: must be one of"),
    "a controller type list": (
        HOLD + "controller: {type: [1]}\n",
        "controller.type: must be one of ['pinv', 'dls', 'qp', 'mink']; got [1]",
    ),
    "a rest word": (
        HOLD + "controller: {rest: up}\n",
        "controller.rest: must be false (no rest pull) or a list of joint angles [rad], one per joint; got 'up'",
    ),
    "a rest entry": (
        HOLD + "controller: {rest: [0, 0, x, 0, 0]}\n",
        "controller.rest[2]: must be a number or an expression like 'pi/2'; got 'x' (and 1 more problem)",
    ),
    "a posture entry": (
        HOLD + "controller: {posture: {q: [0, y, 0, 0, 0]}}\n",
        "controller.posture.q[1]: must be a number or an expression like 'pi/2'; got 'y'",
    ),
    "a line with both": (
        "duration: 1\nreference: {type: line, velocity: [0, 0, 0], to: [0, 0, 0]}\n",
        "reference: give exactly one of 'velocity' [m/s] or 'to' [m]",
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_each_kind_of_error_reads_in_the_files_words(case: str, tmp_path: Path) -> None:
    text, message = CASES[case]
    path = tmp_path / "t.yaml"
    path.write_text(text)
    with pytest.raises(TaskFileError) as raised:
        load_task(path)
    if message.endswith("one of"):  # the solvers installed here follow
        assert str(raised.value).startswith(f"{path}: {message} [")
    else:
        assert str(raised.value) == f"{path}: {message}"


@pytest.mark.parametrize("value", ["[]", "false", "0", "null", '""'])
def test_a_controller_that_is_no_mapping_is_refused_with_an_override_too(value: str, tmp_path: Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_text(HOLD + f"controller: {value}\n")
    for override in (None, "pinv"):
        with pytest.raises(TaskFileError, match=r"t\.yaml: controller: must be a mapping; got "):
            load_task(path, controller=override)


@pytest.mark.parametrize(
    ("error", "message"),
    [  # kinds the schema does not raise today, translated all the same
        ({"loc": ("reference", "times"), "type": "too_long", "input": [1, 2, 3], "ctx": {"max_length": 2}},
         "must hold at most 2 entries; got [1, 2, 3]"),
        ({"loc": ("reference", "times"), "type": "too_long", "input": [1, 2], "ctx": {"max_length": 1}},
         "must hold at most 1 entry; got [1, 2]"),
        ({"loc": ("dt",), "type": "int_from_float", "input": 0.5, "msg": "Input should be a valid integer"},
         "must be a valid integer; got 0.5"),
        ({"loc": ("dt",), "type": "less_than", "input": 5, "msg": "Input should be less than 1", "ctx": {"lt": 1}},
         "must be less than 1; got 5"),
        ({"loc": ("plant",), "type": "literal_error", "input": "x", "ctx": {"expected": "'a' or 'b'"}},
         "must be one of ['a', 'b']; got 'x'"),
        ({"loc": ("dt",), "type": "value_error", "input": 3, "msg": "Value error, odd", "ctx": {"error": "odd"}},
         "odd; got 3"),
    ],
)  # fmt: skip
def test_the_translation_of_other_kinds(error: dict[str, object], message: str) -> None:
    from lynx_qp.taskfile.errors import _message

    assert _message(error, {"reference": {"type": "waypoints"}})[1] == message


@pytest.mark.parametrize(
    ("limits", "message"),
    [
        ("{ddq_max: 0}", "limits.ddq_max: must be a number > 0 and <= 1e6 [rad/s^2] (one, or one per joint); got 0"),
        (
            "{ddq_max: true}",
            "limits.ddq_max: must be a number > 0 and <= 1e6 [rad/s^2] (one, or one per joint); got True",
        ),
        (
            "{ddq_max: 1000001}",
            "limits.ddq_max: must be a number > 0 and <= 1e6 [rad/s^2] (one, or one per joint); got 1000001",
        ),
        (
            "{dq_max: [1, 0, 1, 1, 1]}",
            "limits.dq_max: entry 1 must be a number > 0 and <= 1000 [rad/s] (one, or one per joint); got 0",
        ),
        ("{dq_max: x}", "limits.dq_max: must be a number > 0 and <= 1000 [rad/s] (one, or one per joint); got 'x'"),
    ],
)
def test_positive_limits_and_their_bounds(limits: str, message: str, tmp_path: Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_text(HOLD + f"limits: {limits}\n")
    with pytest.raises(TaskFileError) as raised:
        load_task(path)
    assert str(raised.value) == f"{path}: {message}"


def test_positive_limits_at_their_bounds_are_taken(tmp_path: Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_text(HOLD + "limits: {ddq_max: 1000000, dq_max: [1000, 1, 1, 1, 1e-9]}\n")
    scenario, _ = load_task(path)
    assert scenario.controller.options["ddq_max"] == 1e6
    assert list(scenario.robot.dq_max) == [1000.0, 1.0, 1.0, 1.0, 1e-9]


@pytest.mark.parametrize(
    ("text", "wanted"),
    [
        (
            "controller: {type: qp, closed-loop: false}",
            "controller.closed-loop: unknown key; accepted keys: ['type', 'closed_loop'",
        ),
        ("controller: {type: qp, Gain: 3}", "controller.Gain: unknown key"),
        ("limits: {DQ_max: 3}", "limits.DQ_max: unknown key; accepted keys: ['dq_max'"),
        ("Name: circle", "Name: unknown key; accepted keys: ['name'"),
    ],
)
def test_a_key_with_capitals_or_hyphens_is_named_where_it_is(tmp_path: Path, text: str, wanted: str) -> None:
    path = tmp_path / "task.yaml"
    path.write_text(f"duration: 1\nreference: {{type: hold}}\n{text}\n")
    with pytest.raises(TaskFileError) as caught:
        load_task(path)
    assert str(caught.value).startswith(f"{path}: {wanted}"), str(caught.value)


def test_a_misspelt_required_key_is_named_before_the_key_it_leaves_missing(tmp_path: Path) -> None:
    path = tmp_path / "task.yaml"
    path.write_text("duration: 1\nreference: {type: circle, center: [0.2, 0, 0.2], radus: 0.03, period: 5}\n")
    with pytest.raises(TaskFileError, match=r"reference\.radus: unknown key.*\(and 1 more problem\)"):
        load_task(path)
