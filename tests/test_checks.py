"""lynx_qp._checks, the boundary's checks: each message word for word (the value pictured on
one line, at most 120 characters), and what each check lets through unchanged."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp._checks import (
    _describe,
    as_bounded,
    as_configuration,
    as_float_array,
    as_index,
    as_non_negative,
    as_vector,
    check_finite,
)
from lynx_qp.exceptions import InvalidInputError


@pytest.mark.parametrize(
    ("value", "picture"),
    [
        ([1 + 2j, 3], "[1.+2.j 3.+0.j]"),
        ([[1, 2], [3]], "[[1, 2], [3]]"),  # ragged: numpy cannot picture it, repr does
        (np.arange(13.0), "[ 0. 1. 2. ... 10. 11. 12.]"),  # over 12 entries: summarized
        ([0.1234567891, 2], "[0.123457 2. ]"),  # six digits
        (np.eye(3), "[[1. 0. 0.] [0. 1. 0.] [0. 0. 1.]]"),  # one line
        ((1, "a"), "['1' 'a']"),
        ({"a": 1}, "{'a': 1}"),
        ("x" * 118, "'" + "x" * 118 + "'"),  # 120 characters: kept whole
        ("x" * 119, "'" + "x" * 116 + "..."),  # 121: cut to 120
    ],
)
def test_a_value_is_pictured_on_one_short_line(value: object, picture: str) -> None:
    assert _describe(value) == picture


CASES: list[tuple[Callable[[], object], str]] = [
    (lambda: as_float_array("q", [1 + 2j]), "q must be real numbers; got complex values [1.+2.j]"),
    (lambda: as_float_array("q", ["a"]), "q must be an array of numbers; got ['a']"),
    (lambda: as_float_array("q", None), "q must be an array of numbers; got None"),
    (
        lambda: check_finite("J", np.array([[1.0, 2.0], [np.nan, 1.0]])),
        "J must be finite; entry (1, 0) is nan (in [[ 1. 2.] [nan 1.]])",
    ),
    (lambda: check_finite("q", np.array([1.0, np.inf])), "q must be finite; entry 1 is inf (in [ 1. inf])"),
    (lambda: as_non_negative("tol", True, " [1/s]"), "tol must be a finite number >= 0 [1/s]; got True"),
    (lambda: as_non_negative("tol", -1.0), "tol must be a finite number >= 0; got -1.0"),
    (lambda: as_non_negative("tol", float("inf")), "tol must be a finite number >= 0; got inf"),
    (lambda: as_non_negative("tol", "1"), "tol must be a finite number >= 0; got '1'"),
    (lambda: as_index("frame", 5, 5), "frame must be an integer from 0 to 4; got 5"),
    (lambda: as_index("frame", -1, 5), "frame must be an integer from 0 to 4; got -1"),
    (lambda: as_index("joint", 1.0, 5, optional=True), "joint must be an integer from 0 to 4 or None; got 1.0"),
    (
        lambda: as_index("joint", np.True_, 5, optional=True),
        "joint must be an integer from 0 to 4 or None; got np.True_",
    ),
    (lambda: as_bounded("w", 2.0, 1.5, " [m]"), "w must be a finite number from 0 to 1.5 [m]; got 2.0"),
    (lambda: as_bounded("w", -0.1, 1.5), "w must be a finite number from 0 to 1.5; got -0.1"),
    (lambda: as_bounded("w", True, 1.5), "w must be a finite number from 0 to 1.5; got True"),
    (lambda: as_bounded("w", float("nan"), 1.5), "w must be a finite number from 0 to 1.5; got nan"),
    (lambda: as_bounded("w", "1", 1.5), "w must be a finite number from 0 to 1.5; got '1'"),
    (
        lambda: as_configuration("q", [1, 2, 3], 5, gripper=True),
        "q must have shape (5,) or (6,), or (N, 5) / (N, 6) for a batch; got shape (3,)",
    ),
    (
        lambda: as_configuration("q", [1, 2, 3], 5, allow_batch=False, gripper=True),
        "q must have shape (5,) or (6,); got shape (3,)",
    ),
    (
        lambda: as_configuration("q", np.zeros((2, 5)), 5, allow_batch=False, gripper=True),
        "q must have shape (5,) or (6,); got shape (2, 5)",
    ),
    (
        lambda: as_configuration("q", np.array([0, 0, 0, 0, np.nan]), 5),
        "q must be finite; entry 4 is nan (in [ 0. 0. 0. 0. nan])",
    ),
    (
        lambda: as_configuration("q", np.array([0, 0, 0, 0, np.inf]), 5),
        "q must be finite; entry 4 is inf (in [ 0. 0. 0. 0. inf])",
    ),
    (lambda: as_vector("v", [1, np.nan, 3], 3), "v must be finite; entry 1 is nan (in [ 1. nan 3.])"),
    (lambda: as_vector("v", [1, np.inf, 3], 3, allow_nan=True), "v must be finite; entry 1 is inf (in [ 1. inf 3.])"),
    (lambda: as_vector("v", [1, 2], 3), "v must have shape (3,); got shape (2,)"),
]


@pytest.mark.parametrize(("call", "message"), CASES)
def test_each_check_says_what_is_wrong(call: Callable[[], object], message: str) -> None:
    with pytest.raises(InvalidInputError) as raised:
        call()
    assert str(raised.value) == message


def test_what_the_checks_let_through() -> None:
    q = np.array([0.1, 0.2, 0.3, 0.4, 0.5])
    assert as_configuration("q", q, 5) is q  # the fast path returns the caller's array itself
    np.testing.assert_array_equal(as_configuration("q", [1, 2, 3, 4, 5, 6], 5, gripper=True), [1, 2, 3, 4, 5])
    np.testing.assert_array_equal(as_configuration("q", np.ones((3, 6)), 5, gripper=True), np.ones((3, 5)))
    np.testing.assert_array_equal(as_vector("v", [1, np.nan, 3], 3, allow_nan=True), [1, np.nan, 3])
    assert as_non_negative("t", 0) == 0.0 and type(as_non_negative("t", 2)) is float
    assert as_bounded("w", 1.5, 1.5) == 1.5 and as_bounded("w", 0, 1.5) == 0.0
    assert as_index("f", np.int64(4), 5) == 4 and as_index("f", 0, 5) == 0
    assert as_float_array("q", [1, 2]).dtype == np.float64


def test_only_an_arm_with_a_gripper_entry_takes_n_plus_1_values(robot: lq.LynxArm) -> None:
    """The Lynx declares the course's 6th (gripper) entry; any other arm refuses a 6th value
    rather than dropping it silently."""
    q6 = [0.1, 0.2, -0.3, 0.2, 0.0, 15.0]
    np.testing.assert_array_equal(robot.fk(q6), robot.fk(q6[:5]))
    np.testing.assert_array_equal(lq.QPController(robot).solve(q6, [0.01, 0, 0]).dq.shape, (5,))
    plain = lq.SerialArm(robot.dh, robot.q_min, robot.q_max)
    assert robot.gripper and not plain.gripper
    with pytest.raises(
        lq.InvalidInputError, match=r"q must have shape \(5,\), or \(N, 5\) for a batch; got shape \(6,\)"
    ):
        plain.fk(q6)
    with pytest.raises(lq.InvalidInputError, match=r"q must have shape \(5,\)"):
        lq.QPController(plain).solve(q6, [0.01, 0, 0])


@pytest.mark.parametrize("bad", [["0.1", "0.2", "0", "0", "0"], [True, False, True, False, True], "0.1 0.2"])
def test_q_as_strings_or_bools_is_refused(robot: lq.LynxArm, bad: object) -> None:
    with pytest.raises(lq.InvalidInputError, match="q must be"):
        robot.fk(bad)  # type: ignore[arg-type]
    with pytest.raises(lq.InvalidInputError, match="q must be"):
        lq.QPController(robot).solve(bad, [0.01, 0.0, 0.0])  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ([[1, 2], [3]], "of one shape (rows of equal length)"),
        ([True, 0.1, 0.2], "not True or False; got [True, 0.1, 0.2]"),
        ([[0.0, False]], "not True or False"),
        ((1.0, np.True_), "not True or False"),
    ],
)
def test_ragged_lists_and_bools_among_numbers_are_refused_by_name(value: object, message: str) -> None:
    with pytest.raises(InvalidInputError, match=r"^q must") as caught:
        as_float_array("q", value)
    assert message in str(caught.value)
