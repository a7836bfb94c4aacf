"""Tests that pin behaviour of the core modules a mutation run found unpinned.

Covered: the singularity measures (batches, one-row Jacobians, rank-deficient and all-zero
Jacobians, return types, no floating-point warnings), SerialArm.fk_jacobian, the checks
`lynx_qp.qp.base.stack` runs on a user's tasks and limits (word-for-word messages, values
that must be accepted), and the options the OSQP and qpsolvers backends pass to their
solvers (recorded by monkeypatching the solver entry point).
"""

from __future__ import annotations

import warnings
from fractions import Fraction
from pathlib import Path
from typing import Any, ClassVar

import daqp
import numpy as np
import osqp
import pytest

import lynx_qp as lq
from lynx_qp.exceptions import InvalidInputError
from lynx_qp.kinematics import Chain
from lynx_qp.qp import base as qp_base
from lynx_qp.qp import solvers as qs
from lynx_qp.qp.base import Constraints, StepState, stack
from lynx_qp.qp.limits import JointLimits

N = 5


def _state() -> StepState:
    return StepState(np.zeros(N), np.eye(4), np.zeros((6, N)), 0.01, np.zeros(N))


def _jacobian_with_singular_values(values: list[float]) -> np.ndarray:
    """A (6, 5) Jacobian whose singular values are exactly `values` (5 of them, descending)."""
    J = np.zeros((6, N))
    J[np.arange(N), np.arange(N)] = values
    return J


# -- singularity measures ----------------------------------------------------------------------


def test_manipulability_of_a_batch_is_one_product_per_jacobian(robot: lq.LynxArm) -> None:
    Q = np.array([[0.1, 0.2, 0.3, 0.4, 0.5], [0.3, -0.4, 0.7, 0.2, -0.5], [0.0, 0.5, 0.5, -0.5, 0.0]])
    J = robot.jacobian(Q)
    value = lq.manipulability(J)
    assert isinstance(value, np.ndarray) and value.shape == (3,)
    expected = [np.prod(np.linalg.svd(Jk, compute_uv=False)) for Jk in J]
    np.testing.assert_allclose(value, expected, rtol=1e-12)
    position = lq.manipulability(J, "position")
    assert isinstance(position, np.ndarray) and position.shape == (3,)


def test_manipulability_of_one_jacobian_is_a_python_float() -> None:
    value = lq.manipulability(_jacobian_with_singular_values([4.0, 3.0, 2.0, 1.0, 0.5]))
    assert type(value) is float
    assert value == 12.0


def test_condition_number_of_one_row_is_one() -> None:
    J = _jacobian_with_singular_values([4.0, 3.0, 2.0, 1.0, 0.5])
    assert lq.condition_number(J, [2]) == 1.0  # one singular value: sigma_max = sigma_min
    assert lq.condition_number(np.array([[0.0, 3.0, 4.0]])) == 1.0


def test_condition_number_of_a_zero_jacobian_is_inf_without_a_warning() -> None:
    with np.errstate(all="raise"), warnings.catch_warnings():
        warnings.simplefilter("error")
        assert lq.condition_number(np.zeros((6, N))) == np.inf  # 0 / 0, not NaN


def test_numerical_rank_of_a_zero_jacobian_is_zero() -> None:
    assert lq.numerical_rank(np.zeros((6, N))) == 0
    assert lq.numerical_rank(np.zeros((6, N)), tol=0.0) == 0


def test_numerical_rank_default_tolerance_scales_with_the_largest_singular_value() -> None:
    # limit = max(6, 5) * eps * 1e3 = 1.3e-12: the singular value 1e-14 is below it
    J = _jacobian_with_singular_values([1e3, 1.0, 1.0, 1.0, 1e-14])
    assert lq.numerical_rank(J) == 4
    # limit = 6 * eps * 1 = 1.3e-15: now 1e-14 counts
    assert lq.numerical_rank(_jacobian_with_singular_values([1.0, 1.0, 1.0, 1.0, 1e-14])) == 5


def test_numerical_rank_of_a_batch_uses_each_jacobians_shape_not_the_batch_size() -> None:
    # limit 6 * eps = 1.3e-15 per Jacobian; with the batch size 100 it would be 2.2e-14
    J = np.broadcast_to(_jacobian_with_singular_values([1.0, 1.0, 1.0, 1.0, 1e-14]), (100, 6, N))
    rank = lq.numerical_rank(J)
    np.testing.assert_array_equal(rank, np.full(100, 5))


def test_numerical_rank_is_a_python_int_and_raises_no_warning(robot: lq.LynxArm) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rank = lq.numerical_rank(robot.jacobian(np.full(N, 0.3)))
    assert type(rank) is int
    assert rank == 5


@pytest.mark.parametrize(
    ("J", "rows", "message"),
    [
        (np.zeros(3), None, "J must have shape (..., m, n); got shape (3,)"),
        ([["a"]], None, "J must be an array of numbers; got [['a']]"),
        ([[1.0, np.nan]], None, "J must be finite; entry (0, 1) is nan (in [[ 1. nan]])"),
        (np.zeros((6, 5)), "wrist", "rows must be one of ['all', 'orientation', 'position']; got 'wrist'"),
        (np.zeros((3, 5)), "position", "rows must be None for a Jacobian without 6 rows; got 'position'"),
        (
            np.zeros((6, 5)),
            [[0, 1]],
            "rows must be None, 'all', 'position', 'orientation', a list of row indices or a mask of 6 booleans; "
            "got [[0, 1]]",
        ),
        (
            np.zeros((6, 5)),
            np.array([], dtype=int),
            "rows must be None, 'all', 'position', 'orientation', a list of row indices or a mask of 6 booleans; "
            "got array([], dtype=int64)",
        ),
        (
            np.zeros((6, 5)),
            [0.0, 1.0],
            "rows must be None, 'all', 'position', 'orientation', a list of row indices or a mask of 6 booleans; "
            "got [0.0, 1.0]",
        ),
        (np.zeros((6, 5)), [-1], "rows indices must be from 0 to 5; got [-1]"),
    ],
)
def test_bad_jacobian_or_rows_word_for_word(J: np.ndarray, rows: Any, message: str) -> None:
    with pytest.raises(InvalidInputError) as info:
        lq.singular_values(J, rows)
    assert str(info.value) == message


@pytest.mark.parametrize("row", [0, 2, 5])
def test_one_row_index_selects_that_row(row: int) -> None:
    J = np.zeros((6, N))
    J[row] = [0.0, 3.0, 0.0, 4.0, 0.0]
    np.testing.assert_array_equal(lq.singular_values(J, [row]), [5.0])
    mask = np.zeros(6, dtype=bool)
    mask[row] = True
    np.testing.assert_array_equal(lq.singular_values(J, mask), [5.0])


# -- SerialArm.fk_jacobian -------------------------------------------------------------------


def test_fk_jacobian_gives_fk_and_jacobian_in_one_call(robot: lq.LynxArm) -> None:
    q = [0.3, -0.4, 0.7, 0.2, -0.5]
    T, J = robot.fk_jacobian(q)
    np.testing.assert_allclose(T, robot.fk(q), rtol=0, atol=1e-15)
    np.testing.assert_allclose(J, robot.jacobian(q), rtol=0, atol=1e-15)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"joint_names": ["a", "b"]}, "joint_names must hold 5 names; got 2"),
        ({"points": [(0, [0, 0, 0]), 3]}, "points[1] must be (frame index, offset (3,)); got 3"),
        ({"points": [(0, [0, 0])]}, "points[0] offset must have shape (3,); got shape (2,)"),
        ({"points": [(5, [0, np.inf, 0])]}, "points[0] offset must be finite; entry 1 is inf (in [ 0. inf 0.])"),
        ({"points": []}, "points must hold at least one point"),
        ({"points": [(0, ["a", "b", "c"])]}, "points[0] offset must be an array of numbers; got ['a' 'b' 'c']"),
        ({"q_min": np.zeros(4)}, "q_min must be a scalar or have shape (5,); got shape (4,)"),
        ({"q_max": np.zeros((5, 1))}, "q_max must be a scalar or have shape (5,); got shape (5, 1)"),
        ({"dq_max": [1, 2]}, "dq_max must be a scalar or have shape (5,); got shape (2,)"),
        (
            {"q_min": [-1.4, -1.2, 1.7, -1.9, -2.0]},
            "q_min must be below q_max for every joint; joint 2 (q2) has q_min=1.7 >= q_max=1.7",
        ),
        ({"dq_max": 0.0}, "dq_max must be positive and finite [rad/s]; got [0. 0. 0. 0. 0.]"),
        ({"dq_max": np.inf}, "dq_max must be positive and finite [rad/s]; got [inf inf inf inf inf]"),
        (
            {"q_min": [np.nan, 0, 0, 0, 0]},
            "q_min and q_max must not hold NaN; got q_min=[nan  0.  0.  0.  0.], q_max=[1.4 1.4 1.7 1.7 1.5]",
        ),
        (
            {"q_max": [np.nan, 1, 1, 1, 1]},
            "q_min and q_max must not hold NaN; got q_min=[-1.4 -1.2 -1.8 -1.9 -2. ], q_max=[nan  1.  1.  1.  1.]",
        ),
    ],
)
def test_bad_arm_description_word_for_word(robot: lq.LynxArm, options: dict[str, Any], message: str) -> None:
    arguments = {"q_min": robot.q_min, "q_max": robot.q_max, **options}
    with pytest.raises(InvalidInputError) as info:
        lq.SerialArm(robot.dh, **arguments)
    assert str(info.value) == message


def test_an_arm_keeps_its_joint_names_points_and_default_speed(robot: lq.LynxArm) -> None:
    arm = lq.SerialArm(
        robot.dh, robot.q_min, robot.q_max, joint_names=("a", "b", "c", "d", "e"), points=[(2, [0.0, 0.0, 0.5])]
    )
    assert arm.joint_names == ("a", "b", "c", "d", "e")
    assert arm.n_points == 1 and arm.point_frames.tolist() == [2]
    np.testing.assert_array_equal(arm.point_offsets, [[0.0, 0.0, 0.5]])
    np.testing.assert_array_equal(arm.dq_max, np.full(N, 2.0))
    q = np.full(N, 0.2)
    F = robot.frames(q)
    np.testing.assert_allclose(arm.joint_positions(q), [F[2, :3, 3] + 0.5 * F[2, :3, 2]], atol=1e-15)
    np.testing.assert_allclose(arm.jacobian(q), arm.jacobian(q, joint=0), atol=0)


def test_a_point_frame_out_of_range_names_the_range(robot: lq.LynxArm) -> None:
    with pytest.raises(InvalidInputError) as info:
        lq.SerialArm(robot.dh, robot.q_min, robot.q_max, points=[(6, [0, 0, 0])])
    assert str(info.value) == "points[0] frame must be an integer from 0 to 5; got 6"  # not "or None"


def test_within_limits_includes_the_limits_and_widens_by_tol(robot: lq.LynxArm) -> None:
    assert robot.within_limits(robot.q_min) is True and robot.within_limits(robot.q_max) is True
    below, above = robot.q_min.copy(), robot.q_max.copy()
    below[0] -= 0.01
    above[4] += 0.01
    assert robot.within_limits(below) is False and robot.within_limits(above) is False
    assert robot.within_limits(below, tol=0.02) is True and robot.within_limits(above, tol=0.02) is True
    inside = np.all([robot.within_limits(q, tol=0.005) for q in (below, above)])
    assert not inside
    np.testing.assert_array_equal(robot.within_limits(np.stack([robot.q_min, below, above, robot.q_max])), [1, 0, 0, 1])


def test_random_configurations_stay_inside_the_limits_less_the_margin(rng: np.random.Generator) -> None:
    # a joint of range 2, an unlimited one (drawn within +-pi), a joint of range 0.5
    arm = lq.SerialArm([[0.1, 0.0, 0.0, 0.0]] * 3, [-0.5, -np.inf, 0.25], [1.5, np.inf, 0.75])
    lower, upper = np.array([-0.5, -np.pi, 0.25]), np.array([1.5, np.pi, 0.75])
    span = upper - lower
    assert arm.random_configurations(0, rng).shape == (0, 3)
    for margin, low, high in [
        (0.0, lower, upper),
        (0.1, lower + 0.1, upper - 0.1),
        (10.0, lower + 0.45 * span, upper - 0.45 * span),  # at most 45 % of a range from each end
    ]:
        Q = arm.random_configurations(2000, rng, margin=margin) if margin else arm.random_configurations(2000, rng)
        assert Q.shape == (2000, 3)
        assert np.all(Q >= low) and np.all(Q <= high)
        width = high - low  # and they fill that range: within 5 % of both ends
        assert np.all(Q.min(axis=0) < low + 0.05 * width) and np.all(Q.max(axis=0) > high - 0.05 * width)


def test_random_configurations_refuse_an_infinite_margin(robot: lq.LynxArm, rng: np.random.Generator) -> None:
    with pytest.raises(InvalidInputError) as info:
        robot.random_configurations(3, rng, margin=np.inf)
    assert str(info.value) == "margin must be a finite number >= 0 [rad]; got inf"
    assert robot.random_configurations(3, rng, margin=0).shape == (3, N)
    with pytest.raises(InvalidInputError) as info:
        robot.random_configurations(3, rng, margin=True)  # type: ignore[arg-type]
    assert str(info.value) == "margin must be a finite number >= 0 [rad]; got True"
    with pytest.raises(InvalidInputError) as info:
        robot.random_configurations(3, None)
    assert str(info.value) == "rng must be a numpy.random.Generator (np.random.default_rng(seed)); got None"


@pytest.mark.parametrize("count", [2.5, True, -1])
def test_random_configurations_refuse_a_count_not_a_whole_number(
    robot: lq.LynxArm, rng: np.random.Generator, count: Any
) -> None:
    with pytest.raises(InvalidInputError) as info:
        robot.random_configurations(count, rng)
    assert str(info.value) == f"count must be an integer >= 0; got {count!r}"


def test_a_slow_speed_limit_below_one_is_kept(robot: lq.LynxArm) -> None:
    arm = lq.SerialArm(robot.dh, robot.q_min, robot.q_max, dq_max=0.5)
    np.testing.assert_array_equal(arm.dq_max, np.full(N, 0.5))


# -- stack: a user's tasks and limits ----------------------------------------------------------


class WrongLengthC(lq.Task):
    def compute_objective(self, state: StepState) -> tuple[float, np.ndarray]:
        return 1.0, np.zeros(3)


class ExactFractions(lq.Task):
    """H and c written with fractions.Fraction: numbers, so taken as floats."""

    def compute_objective(self, state: StepState) -> tuple[list[list[Fraction]], list[Fraction]]:
        H = [[Fraction(int(i == j), 2) for j in range(N)] for i in range(N)]
        return H, [Fraction(1, 4)] * N


class GivesConstraints(lq.Limit):
    """A user limit that hands back a fixed Constraints."""

    def __init__(self, constraints: Constraints) -> None:
        self.constraints = constraints

    def compute_constraints(self, state: StepState) -> Constraints:
        return self.constraints


class BoundsOnly(lq.Limit):
    def compute_bounds(self, state: StepState) -> tuple[np.ndarray, np.ndarray]:
        return -np.full(N, 0.5), np.full(N, 0.25)


def _stack_error(limit: object) -> str:
    with pytest.raises(InvalidInputError) as info:
        stack([], [limit], _state())  # type: ignore[list-item]
    return str(info.value)


def test_a_task_giving_c_of_the_wrong_length_is_named_with_the_shape_only() -> None:
    with pytest.raises(InvalidInputError) as info:
        stack([WrongLengthC()], [], _state())
    assert str(info.value) == "task WrongLengthC gave c of shape (3,); c must be a finite (5,) vector"


def test_a_task_of_fractions_is_summed_as_floats() -> None:
    qp = stack([ExactFractions()], [], _state())
    assert qp.H.dtype == np.float64 and qp.c.dtype == np.float64
    np.testing.assert_array_equal(qp.H, 0.5 * np.eye(N))
    np.testing.assert_array_equal(qp.c, np.full(N, 0.25))


def test_a_limit_with_bounds_only_stacks_without_rows() -> None:
    qp = stack([], [BoundsOnly()], _state())
    np.testing.assert_array_equal(qp.lb, -np.full(N, 0.5))
    np.testing.assert_array_equal(qp.ub, np.full(N, 0.25))
    assert qp.G is None and qp.h is None and qp.flags == ()


def test_a_limit_giving_lb_of_the_wrong_length_is_named_word_for_word() -> None:
    message = _stack_error(GivesConstraints(Constraints(lb=np.zeros(3))))
    assert message == (
        "limit GivesConstraints gave lb = [0.0, 0.0, 0.0]; it must be (5,) [rad/s] without NaN (+-inf: unbounded)"
    )


def test_a_limit_giving_h_without_g_is_named_word_for_word() -> None:
    message = _stack_error(GivesConstraints(Constraints(h=np.zeros(2))))
    assert message == "limit GivesConstraints gave h alone; rows G dq <= h need both"


@pytest.mark.parametrize(
    ("h", "shape"),
    [(np.float64(1.0), "()"), (np.ones((1, 1)), "(1, 1)")],
)
def test_a_limit_giving_h_not_a_vector_is_refused(h: np.ndarray, shape: str) -> None:
    message = _stack_error(GivesConstraints(Constraints(G=np.ones((1, N)), h=h)))
    assert message == (
        f"limit GivesConstraints gave G of shape (1, 5) and h of shape {shape}; they must be (m, 5) "
        "and (m,), G finite, h without NaN"
    )


def test_a_limit_giving_an_empty_flag_name_is_refused() -> None:
    message = _stack_error(GivesConstraints(Constraints(flags=("",))))
    assert message == "limit GivesConstraints gave flags ('',); flags must be a tuple of names (strings)"


class EqualBounds(lq.Limit):
    """Pins joint 1's speed (lb == ub) and leaves the others free."""

    def compute_bounds(self, state: StepState) -> tuple[np.ndarray, np.ndarray]:
        lb, ub = np.full(N, -np.inf), np.full(N, np.inf)
        lb[1] = ub[1] = 0.125
        return lb, ub


def test_a_limit_may_pin_a_joint_speed_with_equal_bounds() -> None:
    qp = stack([], [EqualBounds()], _state())
    assert qp.lb[1] == qp.ub[1] == 0.125


def test_a_limit_leaving_no_dq_names_the_first_joint_with_lower_above_upper() -> None:
    lb, ub = np.full(N, -1.0), np.full(N, 1.0)
    lb[0] = ub[0] = 0.5  # equal bounds: a pinned joint, not a conflict
    lb[3], ub[3] = 0.75, 0.25
    message = _stack_error(GivesConstraints(Constraints(lb=lb, ub=ub)))
    assert message == (
        "limit GivesConstraints leaves no dq: with it, joint 3's bounds are [0.75, 0.25] [rad/s] (lower above upper)"
    )


def test_stack_checks_a_users_terms_each_step_and_trusts_the_packages_own(
    robot: lq.LynxArm, monkeypatch: pytest.MonkeyPatch
) -> None:
    checked: list[str] = []

    def record_objective(task: object, H: Any, c: Any, n: int) -> Any:
        checked.append(type(task).__name__)
        return original_objective(task, H, c, n)

    def record_constraints(limit: object, constraints: Constraints, n: int) -> None:
        checked.append(type(limit).__name__)
        original_constraints(limit, constraints, n)

    original_objective, original_constraints = qp_base.check_objective, qp_base.check_constraints
    monkeypatch.setattr(qp_base, "check_objective", record_objective)
    monkeypatch.setattr(qp_base, "check_constraints", record_constraints)
    state = StepState(np.full(N, 0.1), np.eye(4), robot.jacobian(np.full(N, 0.1)), 0.01, np.zeros(N))
    tasks = [lq.ConstantDamping(0.1), lq.PostureTask(np.zeros(N)), ExactFractions()]
    qp = stack(tasks, [JointLimits(robot), BoundsOnly()], state)  # type: ignore[list-item]
    assert checked == ["ExactFractions", "BoundsOnly"]
    assert np.all(qp.ub <= 0.25)


# -- solver backends: the options passed on ----------------------------------------------------


class RecordingOSQP(osqp.OSQP):
    """The real OSQP, recording each setup's settings and each update."""

    setups: ClassVar[list[dict[str, Any]]] = []
    updates: ClassVar[list[set[str]]] = []

    def setup(self, P: Any, q: Any, A: Any, l: Any, u: Any, **settings: Any) -> Any:  # noqa: E741
        RecordingOSQP.setups.append(settings)
        return super().setup(P, q, A, l, u, **settings)

    def update(self, **kwargs: Any) -> Any:
        RecordingOSQP.updates.append(set(kwargs))
        return super().update(**kwargs)


@pytest.fixture
def recording_osqp(monkeypatch: pytest.MonkeyPatch) -> type[RecordingOSQP]:
    RecordingOSQP.setups = []
    RecordingOSQP.updates = []
    monkeypatch.setattr(osqp, "OSQP", RecordingOSQP)
    return RecordingOSQP


def _box_qp() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    H = np.diag([2.0, 1.0, 4.0])
    c = np.array([-2.0, 1.0, 0.0])
    return H, c, -np.ones(3), np.ones(3)


def test_osqp_backend_sets_up_tight_silent_warm_started_unpolished(recording_osqp: type[RecordingOSQP]) -> None:
    backend = qs.make_backend("osqp", 3)
    x = backend.solve(*_box_qp(), None, None)
    assert x is not None
    np.testing.assert_allclose(x, [1.0, -1.0, 0.0], atol=1e-8)
    assert recording_osqp.setups == [
        {
            "eps_abs": 1e-10,
            "eps_rel": 1e-10,
            "max_iter": 20000,
            "polishing": False,
            "verbose": False,
            "warm_starting": True,
        }
    ]


def test_osqp_backend_keeps_its_workspace_while_the_row_count_stays(recording_osqp: type[RecordingOSQP]) -> None:
    backend = qs.make_backend("osqp", 3)
    H, c, lb, ub = _box_qp()
    for scale in (1.0, 0.5, 0.25):
        assert backend.solve(H, scale * c, lb, ub, None, None) is not None
    assert len(recording_osqp.setups) == 1
    assert recording_osqp.updates == [{"Px", "q", "l", "u"}] * 2
    G, h = np.ones((1, 3)), np.array([0.5])
    for _ in range(2):
        x = backend.solve(H, c, lb, ub, G, h)
        assert x is not None and x.sum() <= 0.5 + 1e-8
    assert len(recording_osqp.setups) == 2  # set up anew once for the new row count, then updated
    assert recording_osqp.updates[-1] == {"Px", "q", "l", "u", "Ax"}


class RecordingSolveQP:
    """Stands in for qpsolvers.solve_qp: records the arguments, answers zeros."""

    def __init__(self) -> None:
        self.calls: list[tuple[tuple[Any, ...], dict[str, Any]]] = []

    def __call__(self, *args: Any, **kwargs: Any) -> np.ndarray:
        self.calls.append((args, kwargs))
        return np.zeros(len(args[1]))


def test_qpsolvers_backend_passes_the_tight_settings_of_an_iterative_solver() -> None:
    backend = qs.QpsolversBackend("osqp")
    recorder = RecordingSolveQP()
    backend._solve_qp = recorder
    H, c, lb, ub = _box_qp()
    backend.solve(H, c, lb, ub, None, None)
    ((_, kwargs),) = recorder.calls
    assert {key: kwargs[key] for key in ("eps_abs", "eps_rel", "max_iter", "solver")} == {
        "eps_abs": 1e-10,
        "eps_rel": 1e-10,
        "max_iter": 20000,
        "solver": "osqp",
    }


def test_qpsolvers_backend_gives_a_solver_that_takes_dense_matrices_dense_ones() -> None:
    backend = qs.QpsolversBackend("proxqp")  # proxqp takes both: it gets numpy arrays
    recorder = RecordingSolveQP()
    backend._solve_qp = recorder
    H, c, lb, ub = _box_qp()
    backend.solve(H, c, lb, ub, np.ones((1, 3)), np.array([0.5]))
    ((args, kwargs),) = recorder.calls
    assert type(args[0]) is np.ndarray and type(kwargs["G"]) is np.ndarray


def test_qpsolvers_backend_keeps_the_rows_of_a_sparse_only_solver() -> None:
    backend = qs.QpsolversBackend("clarabel")
    H, c = np.diag([2.0, 1.0, 4.0]), np.array([-2.0, 0.5, 0.0])  # unconstrained minimiser (1, -0.5, 0)
    x = backend.solve(H, c, -np.full(3, 2.0), np.full(3, 2.0), np.array([[1.0, 0.0, 0.0]]), np.array([0.5]))
    assert x is not None
    np.testing.assert_allclose(x, [0.5, -0.5, 0.0], atol=1e-7)  # the row x0 <= 0.5 binds


class RecordingDaqpModel(daqp.Model):
    """The real daqp.Model, counting setups."""

    setups: ClassVar[int] = 0

    def setup(self, *args: Any, **kwargs: Any) -> Any:
        RecordingDaqpModel.setups += 1
        return super().setup(*args, **kwargs)


def test_daqp_backend_sets_up_once_per_row_count(monkeypatch: pytest.MonkeyPatch) -> None:
    RecordingDaqpModel.setups = 0
    monkeypatch.setattr(daqp, "Model", RecordingDaqpModel)
    backend = qs.make_backend("daqp", 3)
    H, c, lb, ub = _box_qp()
    for scale in (1.0, 0.5):
        x = backend.solve(H, scale * c, lb, ub, None, None)
        assert x is not None
    np.testing.assert_allclose(x, [0.5, -0.5, 0.0], atol=1e-12)
    assert RecordingDaqpModel.setups == 1
    G, h = np.ones((1, 3)), np.array([0.25])
    for _ in range(2):
        x = backend.solve(H, c, lb, ub, G, h)
        assert x is not None and x.sum() <= 0.25 + 1e-12
    assert RecordingDaqpModel.setups == 2


def test_daqp_backend_answers_none_for_an_infeasible_qp() -> None:
    backend = qs.make_backend("daqp", 3)
    H, c, lb, ub = _box_qp()
    # x0 + x1 + x2 <= -5 cannot hold inside the box [-1, 1]^3
    assert backend.solve(H, c, lb, ub, np.ones((1, 3)), np.array([-5.0])) is None


def test_available_solvers_lists_the_persistent_ones_first_then_qpsolvers() -> None:
    import qpsolvers

    others = sorted(qpsolvers.available_solvers)
    expected = ["compiled", "daqp", "osqp", *[s for s in others if s not in ("daqp", "osqp")]]
    expected += [f"qpsolvers:{s}" for s in ("daqp", "osqp") if s in others]
    assert qs.available_solvers() == expected


# -- SerialArm.from_chain and batched fk -----------------------------------------------------


def _lifted_chain() -> Chain:
    """Two revolute z joints; the first joint frame sits 0.5 m above the base origin."""
    P = np.tile(np.eye(4), (3, 1, 1))
    P[0, :3, 3] = [0.0, 0.0, 0.5]
    P[1, :3, 3] = [0.25, 0.0, 0.0]
    P[2, :3, 3] = [0.125, 0.0, 0.0]
    return Chain.make(P, [[0, 0, 1], [0, 0, 1]], [False, False])


def test_an_arm_from_a_chain_draws_from_the_base_origin_and_keeps_its_arguments() -> None:
    source = lq.ArmSource(Path("two.urdf"), "urdf", "tip", "link")
    arm = lq.SerialArm.from_chain(_lifted_chain(), [-1, -2], [1, 2], source=source)
    assert arm.name == "arm" and arm.dh is None and arm.source is source
    assert arm.joint_names == ("q0", "q1")
    np.testing.assert_array_equal(arm.dq_max, [2.0, 2.0])
    np.testing.assert_array_equal(arm.q_min, [-1, -2])
    np.testing.assert_array_equal(arm.q_max, [1, 2])
    assert arm.point_frames.tolist() == [0, 0, 1, 2]  # the base origin first
    np.testing.assert_allclose(
        arm.joint_positions([0.0, 0.0]), [[0, 0, 0], [0, 0, 0.5], [0.25, 0, 0.5], [0.375, 0, 0.5]]
    )
    named = lq.SerialArm.from_chain(
        _lifted_chain(), -1, 1, 0.5, name="two", joint_names=["a", "b"], points=[(2, [0.0, 0.0, 0.0])]
    )
    assert named.name == "two" and named.joint_names == ("a", "b") and named.n_points == 1
    np.testing.assert_array_equal(named.dq_max, [0.5, 0.5])
    np.testing.assert_allclose(named.joint_positions([0.0, np.pi / 2]), [[0.25, 0.125, 0.5]], atol=1e-15)


def test_fk_of_a_batch_is_the_fk_of_each_configuration(robot: lq.LynxArm) -> None:
    Q = np.array([[0.1, 0.2, 0.3, 0.4, 0.5], [0.3, -0.4, 0.7, 0.2, -0.5]])
    T = robot.fk(Q)
    assert T.shape == (2, 4, 4)
    for k in range(2):
        np.testing.assert_allclose(T[k], robot.fk(Q[k]), atol=1e-15)
    np.testing.assert_allclose(robot.frames(Q)[:, -1], T, atol=1e-15)
    P = robot.joint_positions(Q)
    assert P.shape == (2, 6, 3)
    np.testing.assert_allclose(P[:, -1], T[:, :3, 3], atol=1e-15)
