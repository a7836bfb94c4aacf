"""Singularity measures of the full Jacobian and of chosen rows."""

from __future__ import annotations

import re

import numpy as np
import pytest

import lynx_qp as lq

SINGULAR_Q = np.array([0.0, 0.0, -np.pi / 2, 0.0, 0.0])


def test_measures_agree(robot: lq.LynxArm, rng: np.random.Generator) -> None:
    for q in robot.random_configurations(10, rng):
        J = robot.jacobian(q)
        sigma = lq.singular_values(J)
        assert sigma.shape == (5,) and np.all(np.diff(sigma) <= 0)
        assert lq.manipulability(J) == pytest.approx(np.sqrt(np.linalg.det(J.T @ J)), rel=1e-9)
        Jp = J[:3]
        assert lq.manipulability(J, "position") == pytest.approx(np.sqrt(np.linalg.det(Jp @ Jp.T)), rel=1e-9)
        assert lq.condition_number(J) == pytest.approx(sigma[0] / sigma[-1], rel=1e-12)
        assert lq.numerical_rank(J) == 5


def test_row_selection_forms(robot: lq.LynxArm) -> None:
    J = robot.jacobian(np.zeros(5))
    np.testing.assert_array_equal(lq.select_rows(J, "position"), J[:3])
    np.testing.assert_array_equal(lq.select_rows(J, "orientation"), J[3:])
    np.testing.assert_array_equal(lq.select_rows(J, [0, 2, 5]), J[[0, 2, 5]])
    np.testing.assert_array_equal(lq.select_rows(J, [True, False, True, False, False, True]), J[[0, 2, 5]])


def test_at_the_vertical_singularity(robot: lq.LynxArm) -> None:
    J = robot.jacobian(SINGULAR_Q)
    assert lq.numerical_rank(J) == 3
    assert lq.numerical_rank(J, "position") == 1
    assert lq.manipulability(J, "position") < 1e-15
    assert lq.condition_number(J, "position") > 1e12


def test_batched_measures(robot: lq.LynxArm, rng: np.random.Generator) -> None:
    Q = robot.random_configurations(4, rng)
    J = robot.jacobian(Q)
    assert lq.singular_values(J).shape == (4, 5)
    np.testing.assert_array_equal(lq.numerical_rank(J), [5, 5, 5, 5])


@pytest.mark.parametrize(
    ("rows", "message"),
    [
        ("wrist", "rows must be one of ['all', 'orientation', 'position']; got 'wrist'"),
        ([0, 6], "rows indices must be from 0 to 5; got [0, 6]"),
        ([True, False], "rows as a mask must have 6 entries; got shape (2,)"),
        ([False] * 6, "rows selects no row; keep at least one"),
    ],
)
def test_bad_rows(robot: lq.LynxArm, rows: object, message: str) -> None:
    with pytest.raises(lq.InvalidInputError, match=re.escape(message)):
        lq.singular_values(robot.jacobian(np.zeros(5)), rows)  # type: ignore[arg-type]


def test_bad_tolerance(robot: lq.LynxArm) -> None:
    with pytest.raises(lq.InvalidInputError, match=re.escape("tol must be a finite number >= 0; got -1")):
        lq.numerical_rank(robot.jacobian(np.zeros(5)), tol=-1)


def test_condition_number_is_inf_at_an_exact_singularity_and_batches(robot: lq.LynxArm) -> None:
    J = np.zeros((6, 5))
    J[0, 0], J[1, 1] = 2.0, 0.5  # rank 2: sigma_min exactly 0
    with np.errstate(all="raise"):  # no division warning on the way to inf
        assert lq.condition_number(J) == np.inf
    assert lq.condition_number(J, [0, 1]) == 4.0 and type(lq.condition_number(J, [0, 1])) is float
    stack = np.stack([J, robot.jacobian(np.full(5, 0.3))])
    sigma = np.linalg.svd(stack[1], compute_uv=False)
    np.testing.assert_allclose(lq.condition_number(stack), [np.inf, sigma[0] / sigma[-1]], rtol=1e-12)
