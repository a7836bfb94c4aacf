"""Tests written to kill mutmut's surviving mutants in lynx_qp.qp (controller, tasks, limits,
damping, solvers) and the other kernel modules. Each pins one exact, observable behaviour that
a mutant changes: an error message naming the right argument, a boundary value accepted, a
kernel's exact output. The second part (from INF on): box_qp's optimality tolerance (1e-12
relative, the scale its docstring names) on problems built to sit just inside or just outside
it and its status for a zero or a tiny pivot; the compiled step against the general path where
the damping ramp, the rest posture or a hand-over decide; Chain.make's conversions and
refusals; trace against FK and numpy; solve_ik's residual and success. It lives here because
run B of the mutation test (benchmarks/mutation_run.sh) selects this module.
See benchmarks/results/mutation.md.
"""

from __future__ import annotations

import itertools
import math
import re

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp.exceptions import InvalidInputError
from lynx_qp.kinematics import Chain, frame_pose_jacobian_into, frames_into
from lynx_qp.qp import controller as qc
from lynx_qp.qp import solvers as qs
from lynx_qp.qp import tasks as qt
from lynx_qp.qp.boxqp import NOT_POSITIVE_DEFINITE, OPTIMAL, box_qp
from lynx_qp.qp.controller import QPController
from lynx_qp.qp.limits import JointLimits
from lynx_qp.qp.linalg import kth_singular_value
from lynx_qp.qp.tasks import PoseTask, RestPostureTask, _twist_objective
from lynx_qp.sim_kernels import trace

Q = np.array([0.3, -0.4, 0.7, 0.2, -0.5])


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """exp([angle a]x) by Rodrigues, a unit; entries with a zero axis component stay exact."""
    a = np.asarray(axis, dtype=float)
    K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    c, s = math.cos(angle), math.sin(angle)
    return c * np.eye(3) + s * K + (1.0 - c) * np.outer(a, a)


def _pose(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


# -- controller: _pose_defects, track's target checks -----------------------------------------


def test_pose_defects_are_exact_for_a_general_matrix() -> None:
    T = np.array(
        [
            [0.9, -0.3, 0.2, 0.1],
            [0.25, 1.1, -0.4, 0.2],
            [-0.15, 0.35, 0.8, 0.3],
            [0.01, -0.02, 0.04, 1.03],
        ]
    )
    finite, bottom, worst, det = qc._pose_defects(T)
    assert finite
    R = T[:3, :3]
    assert bottom == pytest.approx(0.04, abs=1e-15)
    assert worst == pytest.approx(np.abs(R.T @ R - np.eye(3)).max(), abs=1e-15)
    assert det == pytest.approx(np.linalg.det(R), abs=1e-14)
    for k, value in enumerate([0.07, -0.08, 0.09]):  # each entry of the last row counts
        U = np.eye(4)
        U[3, k] = value
        assert qc._pose_defects(U)[1] == pytest.approx(abs(value), abs=1e-16)
    U = np.eye(4)
    U[3, 3] = 0.95
    assert qc._pose_defects(U)[1] == pytest.approx(0.05, abs=1e-15)


def test_track_accepts_defects_exactly_at_the_tolerances(robot: lq.LynxArm) -> None:
    controller = QPController(robot)
    target = robot.fk(Q + 0.05)
    bottom = target.copy()
    bottom[3, 0] = 1e-9  # bottom defect exactly 1e-9: allowed
    controller.track(Q, bottom)
    skew = np.eye(4)
    skew[:3, 3] = target[:3, 3]
    skew[0, 1] = 1e-6  # columns 0, 1 have dot exactly 1e-6; det 1: allowed
    assert qc._pose_defects(skew)[2] == 1e-6
    controller.track(Q, skew)
    shrunk = target.copy()
    shrunk[:3, :3] *= 1.0 - 1e-7  # det ~ 1 - 3e-7 < 1, |R^T R - I| ~ 2e-7: allowed
    assert qc._pose_defects(shrunk)[3] < 1.0
    controller.track(Q, shrunk)


def test_track_refuses_a_rotation_off_by_1e_3(robot: lq.LynxArm) -> None:
    target = robot.fk(Q)
    target[:3, 0] *= 1.001
    with pytest.raises(InvalidInputError, match=r"^target's rotation is not a rotation: max \|R\^T R - I\| = 0.002"):
        QPController(robot).track(Q, target)


def test_track_names_its_arguments_in_errors(robot: lq.LynxArm) -> None:
    controller = QPController(robot)
    target = robot.fk(Q)
    with pytest.raises(InvalidInputError, match=r"^q must be an array of numbers"):
        controller.track(["a"] * 5, target)
    with pytest.raises(InvalidInputError, match=r"^q must have shape \(5,\) or \(6,\); got shape \(2, 5\)$"):
        controller.track(np.zeros((2, 5)), target)
    with pytest.raises(InvalidInputError, match=r"^target must be an array of numbers"):
        controller.track(Q, "abc")
    with pytest.raises(InvalidInputError, match=r"^twist_ff must be an array of numbers"):
        controller.track(Q, target, twist_ff="abc")
    with pytest.raises(InvalidInputError, match=r"^twist_ff must have shape \(6,\); got shape \(5,\)$"):
        controller.track(Q, target, twist_ff=np.zeros(5))
    with pytest.raises(InvalidInputError, match=r"^twist_ff must be finite; entry 2 is nan"):
        controller.track(Q, target, twist_ff=[0, 0, np.nan, 0, 0, 0])
    with pytest.raises(InvalidInputError, match=r"^target must be finite; entry \(1, 3\) is nan"):
        nan_target = target.copy()
        nan_target[1, 3] = np.nan
        controller.track(Q, nan_target)


def test_track_without_weights_uses_the_controllers(robot: lq.LynxArm) -> None:
    target = robot.fk(Q + 0.1)
    a = QPController(robot, weights=[1, 1, 1, 0.5, 0.5, 0.5]).track(Q, target)
    b = QPController(robot).track(Q, target, weights=[1, 1, 1, 0.5, 0.5, 0.5])
    np.testing.assert_allclose(a.dq, b.dq, rtol=0, atol=1e-14)


def test_track_in_the_tool_frame_equals_the_base_frame(robot: lq.LynxArm) -> None:
    # Weights equal within the position and within the angular block: rotating J and xi*
    # into the tool frame leaves the QP unchanged, so dq is the same.
    target = robot.fk(Q + np.array([0.1, -0.05, 0.08, 0.1, 0.2]))
    ff = np.array([0.01, -0.02, 0.03, 0.1, -0.2, 0.05])
    weights = [1.0, 1.0, 1.0, 0.3, 0.3, 0.3]
    base = QPController(robot, weights=weights, frame="base", tracking_gain=5.0).track(Q, target, ff)
    tool = QPController(robot, weights=weights, frame="tool", tracking_gain=5.0).track(Q, target, ff)
    assert np.abs(base.dq).max() > 0.05
    np.testing.assert_allclose(tool.dq, base.dq, rtol=0, atol=1e-10)


# -- controller: solve's command checks ----------------------------------------------------------


def test_solve_refuses_a_batch_of_q(robot: lq.LynxArm) -> None:
    with pytest.raises(InvalidInputError, match=r"^q must have shape \(5,\) or \(6,\); got shape \(2, 5\)$"):
        QPController(robot).solve(np.zeros((2, 5)), [0.1, 0, 0])


@pytest.mark.parametrize(
    ("v", "omega", "message"),
    [
        (np.zeros(4), None, r"^v must have shape \(3,\); got shape \(4,\)$"),
        (np.array(["a", "b", "c"]), None, r"^v must be an array of numbers"),
        (np.array(["a", "b", "c"], dtype=object), None, r"^v must be an array of numbers"),
        (["a", "b", "c"], None, r"^v must be an array of numbers"),
        ([0.1, 0, 0], "abc", r"^omega must be an array of numbers"),
        ([0.1, 0, 0], np.zeros(4), r"^omega must have shape \(3,\); got shape \(4,\)$"),
        ([0.0, math.inf, 0.0], [0, 0, 0], r"^v must be finite or NaN \(unconstrained\); entry 1 is inf$"),
        ([0.0, 0.0, 0.0], [-math.inf, 0, 0], r"^omega must be finite or NaN \(unconstrained\); entry 0 is -inf$"),
        ([0.0, 0.0, 0.0], [0, 0, math.inf], r"^omega must be finite or NaN \(unconstrained\); entry 2 is inf$"),
    ],
)
def test_solve_names_the_bad_part_of_the_command(robot: lq.LynxArm, v: object, omega: object, message: str) -> None:
    with pytest.raises(InvalidInputError, match=message):
        QPController(robot).solve(Q, v, omega)


def test_per_call_weights_apply_when_omega_is_none(robot: lq.LynxArm) -> None:
    controller = QPController(robot)
    v = [0.05, -0.03, 0.02]
    only_x = controller.solve(Q, v, None, weights=[1, 0, 0, 1, 1, 1])  # omega None: angular weights dropped
    reference = controller.solve(Q, [0.05, np.nan, np.nan], [np.nan] * 3)
    np.testing.assert_allclose(only_x.dq, reference.dq, rtol=0, atol=1e-14)
    full = controller.solve(Q, v, None)
    assert np.abs(only_x.dq - full.dq).max() > 1e-3


# -- controller: further limits' boxes and rows ---------------------------------------------------


class _Box:
    """A duck-typed limit with only compute_bounds (no compute_inequalities attribute)."""

    def __init__(self, lb: np.ndarray, ub: np.ndarray) -> None:
        self.lb, self.ub = lb, ub
        self.states: list[lq.StepState] = []

    def compute_bounds(self, state: lq.StepState) -> tuple[np.ndarray, np.ndarray]:
        self.states.append(state)
        return self.lb, self.ub


def test_a_further_box_is_intersected_with_the_joint_limits(robot: lq.LynxArm) -> None:
    box_lb = np.array([-0.01, -5.0, -0.02, -5.0, 0.3])
    box_ub = np.array([0.02, 5.0, 0.01, 5.0, 0.4])
    box = _Box(box_lb, box_ub)
    plain = QPController(robot).solve(Q, [0.2, -0.1, 0.1], [0.5, 0.5, 0.5])
    sol = QPController(robot, limits=[box]).solve(Q, [0.2, -0.1, 0.1], [0.5, 0.5, 0.5])
    np.testing.assert_array_equal(sol.lb, np.maximum(plain.lb, box_lb))
    np.testing.assert_array_equal(sol.ub, np.minimum(plain.ub, box_ub))
    assert np.all(sol.dq >= sol.lb) and np.all(sol.dq <= sol.ub)
    assert sol.dq[4] >= 0.3
    assert len(box.states) == 1 and box.states[0].q is not None
    np.testing.assert_array_equal(box.states[0].q, Q)


# -- controller: the fallback -----------------------------------------------------------------


def test_fallback_of_a_non_finite_qp_is_the_box_point_nearest_zero() -> None:
    H = np.array([[np.nan, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    got = QPController._fallback(H, np.zeros(3), np.array([0.1, -1.0, -2.0]), np.array([1.0, 1.0, -1.0]))
    assert got.tolist() == [0.1, 0.0, -1.0]


def test_fallback_drops_singular_values_below_1e_10_relative() -> None:
    H = np.diag([1.0, 1e-12])
    got = QPController._fallback(H, np.array([-1.0, -1.0]), np.full(2, -10.0), np.full(2, 10.0))
    np.testing.assert_allclose(got, [1.0, 0.0], rtol=1e-14, atol=1e-14)


@pytest.mark.parametrize(("c", "expected"), [(-1e10, 0.0), (1e10, 0.0)])
def test_fallback_maps_an_overflowing_minimiser_to_zero(c: float, expected: float) -> None:
    # lstsq of 1e-300 x = -c overflows to +-inf: it becomes 0, then clipped into [-2, 3].
    got = QPController._fallback(np.array([[1e-300]]), np.array([c]), np.array([-2.0]), np.array([3.0]))
    assert got.tolist() == [expected]


# -- controller: _refine on small box QPs with known optima ----------------------------------------


def _box_qp_optimum(H: np.ndarray, c: np.ndarray, lb: np.ndarray, ub: np.ndarray) -> np.ndarray:
    """The exact optimum by trying every active set (n <= 3) and keeping the KKT point."""
    n = len(c)
    for states in itertools.product((-1, 0, 1), repeat=n):
        s = np.array(states)
        y = np.where(s < 0, lb, np.where(s > 0, ub, 0.0))
        free = np.flatnonzero(s == 0)
        if free.size:
            fixed = np.flatnonzero(s != 0)
            rhs = -c[free] - H[np.ix_(free, fixed)] @ y[fixed]
            y[free] = np.linalg.solve(H[np.ix_(free, free)], rhs)
        g = H @ y + c
        if (
            np.all(y >= lb - 1e-12)
            and np.all(y <= ub + 1e-12)
            and np.all(g[s < 0] >= -1e-12)
            and np.all(g[s > 0] <= 1e-12)
        ):
            return y
    raise AssertionError("no KKT point")


def _refine(H: list, c: list, lb: list, ub: list, x: list) -> tuple[bool, np.ndarray]:
    x_array = np.array(x, dtype=float)
    ok = qc._refine(np.array(H, dtype=float), np.array(c, dtype=float), np.array(lb, dtype=float),
                    np.array(ub, dtype=float), x_array)  # fmt: skip
    return bool(ok), x_array


# Problems found by a differential search over mutants of _refine: (H, c, lb, ub, x0).
_REFINE_SOLVABLE = [
    (
        [[1.6144735089198459, -1.0686489141484736], [-1.0686489141484736, 0.7959425115117661]],
        [0.25344651620814146, 0.8958830707775604],
        [-0.30569550763707287, -1.3121801129621653],
        [0.34262651417565226, 0.5958495368927752],
        [0.0, 0.0],
    ),
    (
        [[0.8342450350469157, -0.7715344798319425], [-0.7715344798319425, 2.567888015602174]],
        [-0.5369532353602852, 0.5811181041963531],
        [-0.2747100795871931, -0.22163269191718754],
        [0.4310442111823221, 0.5806415409492736],
        [0.0, 0.0],
    ),
    (
        [[2.0388456179438483, 0.9927529802033567], [0.9927529802033567, 1.8191865703541308]],
        [0.7820845225598966, 0.13462193534445818],
        [-0.14654341724901615, -0.4364505495657816],
        [1.027460006166838, 0.17828872380424982],
        [1.027460006166838, -0.4364505495657816],
    ),
    (
        [[0.6689153643145147, 1.0555427995528024], [1.0555427995528024, 3.8171845869930836]],
        [0.9187788841678789, 0.9341444187912877],
        [-0.20142719557295458, -0.3945271317471031],
        [0.3746145586020911, 0.07774290414254334],
        [0.3746145586020911, -0.3945271317471031],
    ),
]


@pytest.mark.parametrize("problem", _REFINE_SOLVABLE)
def test_refine_reaches_the_exact_box_qp_optimum(problem: tuple) -> None:
    H, c, lb, ub, x0 = problem
    ok, x = _refine(H, c, lb, ub, x0)
    assert ok
    expected = _box_qp_optimum(np.array(H), np.array(c), np.array(lb), np.array(ub))
    np.testing.assert_allclose(x, expected, rtol=0, atol=1e-13)


# Problems on which the primal-dual active-set iteration cycles from this start: False, x unchanged.
_REFINE_CYCLING = [
    (
        [[9.46078320640905, -6.039539183101945, 6.272910834431136],
         [-6.039539183101945, 5.770062129086929, -3.525751622434719],
         [6.272910834431136, -3.525751622434719, 4.422681494652741]],
        [-0.9217258035630004, 1.922462125375138, 0.2463615118560494],
        [-0.1641662101205289, -0.20095765368140012, -0.05902108421412231],
        [1.3774053654602096, 0.6814741074397105, 0.29304939953646814],
        [0.0, 0.0, 0.0],
    ),
    (
        [[2.9471289019259075, -3.71870469080148, -2.907867953256453],
         [-3.71870469080148, 5.585831224621465, 3.437470569160095],
         [-2.907867953256453, 3.437470569160095, 3.0861372422188826]],
        [0.44770147522126913, -1.9600870012392968, 1.4512635392175701],
        [-0.5578461762515742, -1.0981993669860248, -0.13621864504434802],
        [1.1918444751474884, 0.21731371236388744, 1.219707481246331],
        [0.6227058539552813, 0.21731371236388744, 1.219707481246331],
    ),
]  # fmt: skip


_REFINE_CYCLING += [
    (
        [[4.139658428592261, -1.5662723523335238, -6.582205458126356, -2.364808838214685], [-1.5662723523335238, 2.3109791911090323, 3.2460650973848826, 0.08514045394389003], [-6.582205458126356, 3.2460650973848826, 11.118470848841676, 3.3658680062900475], [-2.364808838214685, 0.08514045394389003, 3.3658680062900475, 2.0542179252417077]],
        [0.17745065392198642, 1.6166784103617002, -0.6480748279149439, -0.3034401235051153],
        [-0.3684627902025268, -0.9908445756576595, -0.2471895076686743, -0.1482728678053048],
        [0.837606746763883, 0.8981444012276689, 0.4030409517445448, 0.3212532292558048],
        [0.8376068386442204, -0.8524668367746533, -0.24718826047916664, -0.012812110439827273],
    ),
    (
        [[2.121469612304609, 1.9395692036600487, -2.2486024785538583, -1.1596563716194819], [1.9395692036600487, 3.0286555155885546, -1.8804301837059774, -1.7293969286958495], [-2.2486024785538583, -1.8804301837059774, 6.0713071412398945, -1.9351342497076751], [-1.1596563716194819, -1.7293969286958495, -1.9351342497076751, 4.432787284367819]],
        [0.6880202439908158, -2.6171014107235644, 1.9607587310786523, -1.2342951011711258],
        [-0.5754985247897476, -0.9290811103454976, -0.8746187268471283, -0.8017833476293551],
        [0.7683877133415091, 0.5141211835347539, 0.39531995642361695, 0.60631296393192],
        [-0.5754986035646739, 0.5141196694135703, -0.8746184456543192, -0.8017828971835183],
    ),
    (
        [[1.366613556078143, -2.6079212537447196, 1.74790213875332, 0.6426211531885591], [-2.6079212537447196, 6.933948867615248, -3.658734956522137, -0.6321322309735252], [1.74790213875332, -3.658734956522137, 2.9497492452371983, 1.3467052022803663], [0.6426211531885591, -0.6321322309735252, 1.3467052022803663, 2.1753876283614]],
        [-1.1421163547019308, 1.7533964546700627, 0.8997894311745372, -0.2704080746192887],
        [-0.5714429565894528, -0.8474245592778843, -0.5179862553578756, -0.8524384208694559],
        [0.1821896754279695, 0.12004261160254903, 0.6720994794133809, 0.8622137562911006],
        [-0.5714427208730093, 0.12004266760467962, -0.5179862553578756, 0.8622136631804128],
    ),
    (
        [[4.527615425588548, -1.5505991141548003, -1.162480135227339, 5.384999481828581], [-1.5505991141548003, 3.28422428584603, 4.067998223583587, -1.3384514610673885], [-1.162480135227339, 4.067998223583587, 5.377698772014299, -0.7278009401381816], [5.384999481828581, -1.3384514610673885, -0.7278009401381816, 6.836615232378354]],
        [-2.247995380566767, -2.121577816708384, 0.4657373058952197, 1.524576376925459],
        [-0.302395543723629, -0.9490556739844582, -0.5908793054701245, -0.6913329530691871],
        [0.8507337147510379, 0.9602819660146715, 0.29834981275405725, 0.8076097519615114],
        [-0.30239534836429743, -0.9490555765316745, 0.29834981275405725, 0.8076094808200486],
    ),
    (
        [[3.9852973631496806, 3.489875120699573, 2.6068069329100947, -0.9113595111064302], [3.489875120699573, 5.024629217433526, 3.288741071634996, -2.162271554906436], [2.6068069329100947, 3.288741071634996, 3.1332868745976445, -2.8287379899920917], [-0.9113595111064302, -2.162271554906436, -2.8287379899920917, 7.537714002190141]],
        [-1.8228352629426938, -0.32410908791575255, 0.9471389657020072, 0.7427040013006427],
        [-0.0842309314038, -0.17865106214866322, -0.9497092567822645, -0.43016400333632643],
        [0.39427597059009445, 0.7396971032130082, 0.59342325774637, 0.8305698229914892],
        [0.39427590087629594, -0.1786510032161101, -0.9497073070730077, -0.1528149995885164],
    ),
]  # fmt: skip


@pytest.mark.parametrize("problem", _REFINE_CYCLING)
def test_refine_now_solves_the_problems_the_old_primal_dual_iteration_cycled_on(problem: tuple) -> None:
    H, c, lb, ub, x0 = problem
    ok, x = _refine(H, c, lb, ub, x0)
    assert ok
    expected = _box_qp_optimum(np.array(H), np.array(c), np.array(lb), np.array(ub))
    np.testing.assert_allclose(x, expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    ("H", "c", "lb", "ub", "expected"),
    [
        # the unconstrained optimum 5e-10 past ub: the answer is ub, exactly (never outside the box)
        (1.0, -(1000.0 + 5e-10), -1.0, 1000.0, 1000.0),
        (1000.0, -1000.0 * (1e-3 + 5e-10), -1.0, 1e-3, 1e-3),
        (0.5, -0.5 * 7e-13, -1.0, 0.0, 0.0),
        (1.0, -1.5e-12, -1.0, 0.0, 0.0),
        # inside the box by 5e-13 or 1e-12: the unconstrained optimum itself, exactly
        (1.0, -5e-13, 0.0, 1.0, 5e-13),
        (1.0, 5e-13, -1.0, 0.0, -5e-13),
        (1.0, 1e-12, -1.0, 1.0, -1e-12),
        # past lb by 1e-12: lb
        (1.0, 1e-12, 0.0, 1.0, 0.0),
    ],
)
def test_refine_answers_are_in_the_box_exactly(H: float, c: float, lb: float, ub: float, expected: float) -> None:
    ok, x = _refine([[H]], [c], [lb], [ub], [0.5 * (lb + ub)])
    assert ok
    assert x[0] == expected


@pytest.mark.parametrize(
    ("H", "lb", "ub"),
    [([[1.0, 2.0], [2.0, 1.0]], [-1.0, -1.0], [1.0, 1.0]), ([[1.0, 0.0], [0.0, 1.0]], [1.0, 0.0], [0.0, 1.0])],
)
def test_refine_that_box_qp_cannot_end_reports_false_and_keeps_x(H: list, lb: list, ub: list) -> None:
    """An indefinite H, or a box with lb > ub: box_qp is not OPTIMAL, _refine says so (the step
    is then reported solver_inaccurate) and leaves the solver's x as it was."""
    ok, x = _refine(H, [1.0, -1.0], lb, ub, [0.25, 0.5])
    assert not ok
    np.testing.assert_array_equal(x, [0.25, 0.5])


# -- tasks: rotation vectors, weights, posture ---------------------------------------------------


@pytest.mark.parametrize("angle", [0.5, 2.0])
def test_orientation_error_is_angle_times_axis(angle: float) -> None:
    axis = np.array([2.0, -1.0, 2.0]) / 3.0
    got = qt.orientation_error(_rotation(axis, angle), np.eye(3))
    np.testing.assert_allclose(got, angle * axis, rtol=0, atol=1e-14)


@pytest.mark.parametrize("axis", [[0.0, 0.6, 0.8], [0.6, 0.0, 0.8], [0.6, 0.8, 0.0], [0.0, -0.6, -0.8]])
def test_orientation_error_near_a_half_turn_with_a_zero_axis_component(axis: list) -> None:
    a = np.array(axis)
    got = qt.orientation_error(_rotation(a, 3.0), np.eye(3))
    np.testing.assert_allclose(got, 3.0 * a, rtol=0, atol=1e-12)


def test_orientation_error_of_an_exact_half_turn_is_plus_pi_about_x() -> None:
    got = qt.orientation_error(np.diag([1.0, -1.0, -1.0]), np.eye(3))
    assert got.tolist() == [math.pi, 0.0, 0.0]


def test_weights_up_to_exactly_the_maximum_are_accepted() -> None:
    assert qt.as_weights([qt.MAX_WEIGHT] * 6).tolist() == [1e6] * 6
    with pytest.raises(InvalidInputError, match="weights must be finite"):
        qt.as_weights([qt.MAX_WEIGHT * (1 + 1e-15)] + [1.0] * 5)


def test_posture_task_defaults_and_objective() -> None:
    task = qt.PostureTask(np.array([0.1, 0.2, 0.3, 0.4, 0.5]))
    assert (task.weight, task.gain) == (1e-4, 1.0)
    task = qt.PostureTask(np.array([0.1, 0.2, 0.3, 0.4, 0.5]), weight=0.5, gain=4.0)
    q = np.array([0.3, 0.2, -0.1, 0.4, 1.5])
    state = lq.StepState(q, np.eye(4), np.zeros((6, 5)), 0.01, np.zeros(5))
    weight, c = task.compute_objective(state)
    assert weight == 0.5
    np.testing.assert_allclose(c, -0.5 * 4.0 * (task.q_rest - q), rtol=1e-15, atol=1e-16)
    assert c[1] == 0.0


def test_posture_task_names_q_rest_in_its_errors() -> None:
    with pytest.raises(InvalidInputError, match=r"^q_rest must be an array of numbers"):
        qt.PostureTask("abc")
    with pytest.raises(InvalidInputError, match=r"^q_rest must be a 1-D configuration; got shape \(2, 2\)$"):
        qt.PostureTask(np.zeros((2, 2)))
    with pytest.raises(InvalidInputError, match=r"^q_rest must be finite; entry 1 is nan"):
        qt.PostureTask([0.0, np.nan, 0.0])


# -- solvers ------------------------------------------------------------------------------------------


def _row_qp(shift: float) -> tuple[np.ndarray, ...]:
    """min 1/2 x^T H x + c^T x, -1 <= x <= 1 (lb tighter on x0), x0 + x1 <= 0.5: two variables, one row."""
    H = np.array([[2.0 + shift, 0.5], [0.5, 1.0]])
    c = np.array([-2.0, -1.0 - shift])
    lb = np.array([-0.2 + 0.3 * shift, -1.0])
    ub = np.ones(2)
    G = np.array([[1.0, 1.0]])
    h = np.array([0.5])
    return H, c, lb, ub, G, h


def _reference(
    H: np.ndarray, c: np.ndarray, lb: np.ndarray, ub: np.ndarray, G: np.ndarray, h: np.ndarray
) -> np.ndarray:
    import qpsolvers

    return qpsolvers.solve_qp(H, c, G=G, h=h, lb=lb, ub=ub, solver="quadprog")


@pytest.mark.parametrize("name", ["daqp", "osqp"])
def test_persistent_backends_solve_successive_qps_with_rows(name: str) -> None:
    backend = qs.make_backend(name, 2)
    for shift in (1.5, 0.0, 0.7, 0.7):  # same row count: the workspace is updated, not set up
        problem = _row_qp(shift)
        got = backend.solve(*problem)
        assert got is not None
        np.testing.assert_allclose(got, _reference(*problem), rtol=0, atol=1e-7)


@pytest.mark.parametrize("name", ["daqp", "osqp"])
def test_persistent_backends_update_box_only_qps(name: str) -> None:
    backend = qs.make_backend(name, 2)
    for shift in (1.5, 0.0, 0.7):  # the first (set-up) one has its lower bound active
        H, c, lb, ub, _, _ = _row_qp(shift)
        got = backend.solve(H, c, lb, ub, None, None)
        assert got is not None
        np.testing.assert_allclose(got, _reference(H, c, lb, ub, None, None), rtol=0, atol=1e-7)


def test_osqp_backend_is_silent(capfd: pytest.CaptureFixture[str]) -> None:
    backend = qs.make_backend("osqp", 2)
    backend.solve(*_row_qp(0.0))
    assert capfd.readouterr().out == ""


def test_daqp_backend_requires_both_rows_and_their_bounds() -> None:
    H, c, lb, ub, G, _ = _row_qp(0.0)
    with pytest.raises(AssertionError):
        qs.DaqpBackend(2).solve(H, c, lb, ub, G, None)


@pytest.mark.parametrize(("solver", "exact"), [("quadprog", True), ("clarabel", False)])
def test_qpsolvers_backend_name_and_exactness(solver: str, exact: bool) -> None:
    backend = qs.QpsolversBackend(solver)
    assert backend.name == f"qpsolvers:{solver}"
    assert backend.exact is exact


def test_daqp_backend_refuses_an_infeasible_box() -> None:
    backend = qs.DaqpBackend(2)
    assert backend.solve(np.eye(2), np.zeros(2), np.array([1.0, 0.0]), np.array([0.0, 1.0]), None, None) is None


# -- controller: _finite_sum, the objective stacking, the row check, the status ----------------------


def test_finite_sum_sees_an_overflowing_total() -> None:
    assert qc._finite_sum(np.array([[1e308]]), np.array([1e308])) is False
    assert qc._finite_sum(np.array([[-1e308]]), np.array([1e308])) is True


class _MatrixTask(lq.Task):
    def __init__(self, H: np.ndarray, c: np.ndarray) -> None:
        self.H, self.c = H, c

    def compute_objective(self, state: lq.StepState) -> tuple[np.ndarray, np.ndarray]:
        return self.H.copy(), self.c.copy()


def _unconstrained_dq(robot: lq.LynxArm, xi: np.ndarray, extra_H: np.ndarray, extra_c: np.ndarray) -> np.ndarray:
    J = robot.jacobian(Q)
    return np.linalg.solve(J.T @ J + extra_H, J.T @ xi - extra_c)


def test_a_float_task_term_adds_to_the_damping(robot: lq.LynxArm) -> None:
    rest = np.zeros(5)
    posture = qt.PostureTask(rest, weight=0.02, gain=2.0)
    xi = np.array([0.01, -0.01, 0.005, 0.02, 0.0, -0.01])
    sol = QPController(robot, damping=0.1, posture=posture).solve(Q, xi[:3], xi[3:])
    assert sol.solver == "unconstrained"
    expected = _unconstrained_dq(robot, xi, (0.01 + 0.02) * np.eye(5), -0.02 * 2.0 * (rest - Q))
    np.testing.assert_allclose(sol.dq, expected, rtol=1e-10, atol=1e-13)


def test_a_matrix_task_term_adds_to_the_hessian(robot: lq.LynxArm) -> None:
    H_task = np.diag([0.05, 0.01, 0.02, 0.03, 0.04])
    c_task = np.array([0.001, -0.002, 0.0, 0.003, 0.001])
    xi = np.array([0.01, -0.01, 0.005, 0.02, 0.0, -0.01])
    sol = QPController(robot, damping=0.1, tasks=[_MatrixTask(H_task, c_task)]).solve(Q, xi[:3], xi[3:])
    assert sol.solver == "unconstrained"
    expected = _unconstrained_dq(robot, xi, H_task + 0.01 * np.eye(5), c_task)
    np.testing.assert_allclose(sol.dq, expected, rtol=1e-10, atol=1e-13)


class _Row(lq.Limit):
    def __init__(self, G: np.ndarray, h: np.ndarray) -> None:
        self.G, self.h = G, h

    def compute_inequalities(self, state: lq.StepState) -> tuple[np.ndarray, np.ndarray]:
        return self.G, self.h


def test_a_row_met_to_1e_9_needs_no_solver_call(robot: lq.LynxArm) -> None:
    v, omega = [0.02, -0.01, 0.01], [0.0, 0.1, 0.0]
    free = QPController(robot).solve(Q, v, omega)
    assert free.solver == "unconstrained"
    G = np.array([[1.0, 0.0, 0.0, 0.0, 0.0]])
    for h in (free.dq[0] + 1.0, free.dq[0] - 0.5e-9):  # loose, and broken by less than 1e-9
        sol = QPController(robot, limits=[_Row(G, np.array([h]))]).solve(Q, v, omega)
        assert sol.solver == "unconstrained"
        np.testing.assert_array_equal(sol.dq, free.dq)
    sol = QPController(robot, limits=[_Row(G, np.array([free.dq[0] - 1e-3]))]).solve(Q, v, omega)
    assert sol.solver == "daqp"
    assert sol.dq[0] <= free.dq[0] - 1e-3 + 1e-9


def test_status_reports_an_inaccurate_iterative_answer(robot: lq.LynxArm, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(qc, "_refine", lambda H, c, lb, ub, x: False)
    sol = QPController(robot, solver="osqp", try_unconstrained=False).solve(Q, [0.02, 0.0, 0.01])
    assert sol.status == "solver_inaccurate"
    assert sol.solver == "osqp"


def test_solve_time_is_the_steps_duration(robot: lq.LynxArm) -> None:
    sol = QPController(robot).solve(Q, [0.02, 0.0, 0.01])
    assert isinstance(sol.solve_time_s, float)
    assert 0.0 < sol.solve_time_s < 5.0


# -- damping --------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["threshold", "lambda_max", "floor"])
def test_adaptive_damping_names_the_bad_argument(name: str) -> None:
    with pytest.raises(InvalidInputError, match=rf"^{name} must be a finite number from 0 to 1000; got -1$"):
        lq.AdaptiveDamping(**{name: -1})


# -- limits: the kernel _box_bounds and the acceleration touch ---------------------------------------


def test_box_bounds_at_exactly_a_limit_are_not_outside(robot: lq.LynxArm) -> None:
    limits = JointLimits(robot, 0.01)
    q = robot.q_max.copy()
    q[1] = robot.q_min[1]
    state = lq.StepState(q, np.eye(4), np.zeros((6, 5)), 0.01, np.zeros(5))
    lb, ub = limits.compute_bounds(state)
    assert limits.outside is not None and not limits.outside  # a bool (numpy's when not compiled)
    assert limits.relaxed is False
    assert ub[0] == 0.0 and lb[1] == 0.0


@pytest.mark.parametrize("a", [0.5, 40.0])
def test_braking_bounds_follow_the_formula(robot: lq.LynxArm, a: float) -> None:
    dt = 0.01
    limits = JointLimits(robot, dt, ddq_max=a)
    q = robot.q_max - np.array([0.0, 1e-4, 0.01, 0.3, 0.05])
    q[4] = robot.q_min[4] + 0.002
    state = lq.StepState(q, np.eye(4), np.zeros((6, 5)), dt, np.zeros(5))
    lb, ub = limits.compute_bounds(state)
    high = np.sqrt(2 * a * (robot.q_max - q)) - 0.5 * a * dt
    low = 0.5 * a * dt - np.sqrt(2 * a * (q - robot.q_min))
    dv = a * dt
    np.testing.assert_allclose(ub, np.minimum(np.clip(high, -robot.dq_max, robot.dq_max), dv), rtol=0, atol=1e-15)
    np.testing.assert_allclose(lb, np.maximum(np.clip(low, -robot.dq_max, robot.dq_max), -dv), rtol=0, atol=1e-15)
    assert ub[0] == -0.5 * a * dt  # at the limit: sqrt(0) - a dt / 2


def test_acceleration_and_braking_bounds_that_touch_are_joined(robot: lq.LynxArm) -> None:
    dt, a = 0.01, 10.0
    limits = JointLimits(robot, dt, ddq_max=a)
    q = robot.q_max - 0.01
    brake = math.sqrt(2.0 * a * (robot.q_max[2] - q[2])) - 0.5 * a * dt  # joint 2's braking bound, as computed
    dq_prev = np.zeros(5)
    dq_prev[2] = brake + a * dt + 5e-10  # its acceleration box starts 5e-10 above its braking bound
    lb, ub = limits.compute_bounds(lq.StepState(q, np.eye(4), np.zeros((6, 5)), dt, dq_prev))
    assert limits.relaxed is False
    assert lb[2] == ub[2] == brake
    others = [0, 1, 3, 4]
    np.testing.assert_array_equal(lb[others], np.full(4, -a * dt))
    assert np.all(ub[others] > lb[others])


def test_daqp_backend_refuses_an_infeasible_update_and_recovers() -> None:
    backend = qs.DaqpBackend(2)
    H, c, lb, ub, G, h = _row_qp(0.0)
    assert backend.solve(H, c, lb, ub, None, None) is not None
    assert backend.solve(H, c, np.array([1.0, 0.0]), np.array([0.0, 1.0]), None, None) is None  # lb > ub
    got = backend.solve(H, c, lb, ub, G, h)
    assert got is not None
    np.testing.assert_allclose(got, _reference(H, c, lb, ub, G, h), rtol=0, atol=1e-9)


@pytest.mark.parametrize(("name", "kind", "exact"), [("daqp", qs.DaqpBackend, True), ("osqp", qs.OsqpBackend, False)])
def test_make_backend_gives_the_persistent_backends(name: str, kind: type, exact: bool) -> None:
    backend = qs.make_backend(name, 3)
    assert type(backend) is kind
    assert (backend.name, backend.exact) == (name, exact)


@pytest.mark.parametrize(
    ("name", "exact"), [("quadprog", True), ("qpsolvers:daqp", True), ("clarabel", False), ("qpsolvers:osqp", False)]
)
def test_make_backend_exactness_of_qpsolvers_backends(name: str, exact: bool) -> None:
    backend = qs.make_backend(name, 3)
    assert type(backend) is qs.QpsolversBackend
    assert backend.name == name
    assert backend.exact is exact


class _RowsOnly:
    """A duck-typed limit with only compute_inequalities (no compute_bounds attribute): dq_0 <= cap."""

    def __init__(self, cap: float) -> None:
        self.cap = cap

    def compute_inequalities(self, state: lq.StepState) -> tuple[np.ndarray, np.ndarray]:
        return np.array([[1.0, 0.0, 0.0, 0.0, 0.0]]), np.array([self.cap])


def test_a_rows_only_duck_typed_limit_is_applied(robot: lq.LynxArm) -> None:
    free = QPController(robot).solve(Q, [0.02, 0.0, 0.01])
    cap = free.dq[0] - 1e-3
    sol = QPController(robot, limits=[_RowsOnly(cap)]).solve(Q, [0.02, 0.0, 0.01])
    assert sol.solver == "daqp"
    assert sol.dq[0] <= cap + 1e-9


def test_minimiser_exactly_on_a_bound_is_within(robot: lq.LynxArm) -> None:
    q = Q.copy()
    q[0], q[1] = robot.q_min[0], robot.q_max[1]  # lb[0] = -0.0, ub[1] = 0.0
    sol = QPController(robot).solve(q, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])  # minimiser 0
    assert sol.lb[0] == 0.0 and sol.ub[1] == 0.0
    assert sol.solver == "unconstrained"
    assert sol.dq.tolist() == [0.0] * 5


@pytest.mark.parametrize("x0", [1.0, 1.0 + 1.5e-7, 1.0 + 3e-7, 2.0])
def test_refine_from_any_warm_start_ends_at_lb_when_the_optimum_is_below_it(x0: float) -> None:
    # min 1/2 x^2 - (1 - 5e-13) x on [1, 2]: unconstrained optimum 5e-13 below lb
    ok, x = _refine([[1.0]], [-(1.0 - 5e-13)], [1.0], [2.0], [x0])
    assert ok
    assert x[0] == 1.0


@pytest.mark.parametrize("x0", [-1.0, -1.0 - 1.5e-7, -1.0 - 3e-7, -2.0])
def test_refine_from_any_warm_start_ends_at_ub_when_the_optimum_is_above_it(x0: float) -> None:
    ok, x = _refine([[1.0]], [1.0 - 5e-13], [-2.0], [-1.0], [x0])
    assert ok
    assert x[0] == -1.0


def test_pose_task_default_gain_and_its_message() -> None:
    assert qt.PoseTask().gain == 10.0
    with pytest.raises(InvalidInputError, match=r"^gain must be a finite number from 0 to 1e\+06 \[1/s\]; got -1$"):
        qt.PoseTask(-1)


def test_twist_task_weights_are_read_only() -> None:
    task = qt.TwistTask([1, 1, 1, 0.5, 0.5, 0.5])
    with pytest.raises(ValueError, match="read-only"):
        task.weights[0] = 2.0


def test_joint_limits_gain_and_acceleration_checks(robot: lq.LynxArm) -> None:
    limits = JointLimits(robot, 0.01)
    assert limits.gain == 0.5 and type(limits.gain) is float
    assert limits.ddq_max is None
    assert limits.outside is False and limits.relaxed is False
    assert JointLimits(robot, 0.01, gain=1).gain == 1.0
    for gain in (True, 0.0, 0, 1.5):
        with pytest.raises(InvalidInputError, match=r"^position_gain must be a number in \(0, 1\]"):
            JointLimits(robot, 0.01, gain=gain)
    accel = JointLimits(robot, 0.01, ddq_max=[1.0, 2.0, 3.0, 4.0, 1e6])
    assert accel.ddq_max is not None
    assert accel.ddq_max.tolist() == [1.0, 2.0, 3.0, 4.0, 1e6]
    with pytest.raises(InvalidInputError, match=r"^ddq_max must be an array of numbers"):
        JointLimits(robot, 0.01, ddq_max="abc")
    for bad in (-1.0, 0.0, 2e6, 1e6 + 0.5, np.inf):
        with pytest.raises(InvalidInputError, match=r"^ddq_max must be a positive finite scalar"):
            JointLimits(robot, 0.01, ddq_max=bad)


def test_braking_lower_bound_near_and_at_the_lower_limit(robot: lq.LynxArm) -> None:
    dt, a = 0.01, 0.5  # a <= 1 and rooms below 1.125 a dt^2: the braking bound is the binding one
    limits = JointLimits(robot, dt, ddq_max=a)
    q = robot.q_min + np.array([0.0, 1e-5, 2e-5, 0.3, 0.05])
    lb, _ = limits.compute_bounds(lq.StepState(q, np.eye(4), np.zeros((6, 5)), dt, np.zeros(5)))
    assert lb[0] == 0.5 * a * dt  # at the limit: a dt / 2 - sqrt(0)
    for i in (1, 2):
        assert lb[i] == 0.5 * a * dt - math.sqrt(2.0 * a * (q[i] - robot.q_min[i]))
    assert lb[3] == lb[4] == -a * dt


def test_controller_defaults_and_bookkeeping(robot: lq.LynxArm) -> None:
    posture = qt.PostureTask(np.zeros(5))
    extra = _RowsOnly(1.0)
    controller = QPController(robot, posture=posture, limits=[extra])
    assert controller.dt == 0.01
    assert controller.pose_task.gain == 10.0
    assert controller.posture is posture
    assert controller.tasks == [posture, controller.guide]
    assert isinstance(controller.guide, qt.GuideTask)  # on by default
    assert controller.limits == [controller.joint_limits, extra]
    task = qt.TwistTask()
    assert task.frame == "base" and task.weights.tolist() == [1.0] * 6


def test_controller_refuses_a_robot_that_is_not_an_arm() -> None:
    with pytest.raises(InvalidInputError, match=r"^robot must be a SerialArm \(e.g. lynx_qp.lynx\(\)\); got str$"):
        QPController("lynx")  # type: ignore[arg-type]


@pytest.mark.parametrize("dt", [math.inf, math.nan, True, "0.01", 0.0, -0.01, 1.0000001, 1e6])
def test_controller_refuses_a_bad_dt(robot: lq.LynxArm, dt: object) -> None:
    with pytest.raises(InvalidInputError, match=r"^dt must be a number > 0 and at most 1 \[s\]; got "):
        QPController(robot, dt)  # type: ignore[arg-type]


INF = math.inf
Q_ROWS = ([0.3, -0.4, 0.7, 0.2, -0.5], [-1.0, 0.8, -1.2, 1.1, 1.3], [0.2, 0.3, -1.55, 0.0, 0.3])

# (H diagonal, c, lb, ub, start, the minimiser) for a diagonal H. The multiplier of a variable at a
# bound is its gradient entry c_i + H_ii x_i; box_qp frees it when it has the wrong sign by more
# than 1e-12 max(1, |c_j|, |H_jj|, |finite lb_j|, |finite ub_j|) over every j.
TOLERANCE_CASES = {
    "a wrong-signed multiplier of 1.5e-12 at scale 1 frees the variable": (
        [1.0], [-1.5e-12], [0.0], [1.0], [0.0], [1.5e-12],
    ),
    "a multiplier of -7e-13 at scale 1 (H_ii = ub = 0.5) is within the tolerance": (
        [0.5], [-7e-13], [0.0], [0.5], [0.0], [0.0],
    ),
    "a multiplier of -1e-12 exactly at the tolerance stays at the lower bound": (
        [1.0], [-1e-12], [0.0], [1.0], [0.0], [0.0],
    ),
    "a multiplier of +1e-12 exactly at the tolerance stays at the upper bound": (
        [1.0], [1e-12], [-1.0], [0.0], [0.0], [0.0],
    ),
    "|c| = 10 sets the scale: -5e-12 is within it": (
        [1.0, 1.0], [-10.0, -5e-12], [-1.0, 0.0], [1.0, 1.0], [0.0, 0.0], [1.0, 0.0],
    ),
    "H_ii = 10 sets the scale: -5e-12 is within it": (
        [10.0, 1.0], [0.0, -5e-12], [-1.0, 0.0], [1.0, 1.0], [0.0, 0.0], [0.0, 0.0],
    ),
    "a lower bound of -10 sets the scale: -5e-12 is within it": (
        [1.0, 1.0], [0.0, -5e-12], [-10.0, 0.0], [1.0, 1.0], [0.0, 0.0], [0.0, 0.0],
    ),
    "an upper bound of 10 sets the scale: -5e-12 is within it": (
        [1.0, 1.0], [0.0, -5e-12], [-1.0, 0.0], [10.0, 1.0], [0.0, 0.0], [0.0, 0.0],
    ),
    "an infinite lower bound does not set the scale": (
        [1.0, 1.0], [0.0, -0.5], [-INF, 0.0], [1.0, 1.0], [0.0, 0.0], [0.0, 0.5],
    ),
    "an infinite upper bound does not set the scale": (
        [1.0, 1.0], [0.0, -0.5], [-1.0, 0.0], [INF, 1.0], [0.0, 0.0], [0.0, 0.5],
    ),
    "a full step of exactly 1 reaches the minimiser": (
        [1.0], [-1.0], [-5.0], [5.0], [0.0], [1.0],
    ),
}  # fmt: skip


@pytest.mark.parametrize("case", list(TOLERANCE_CASES), ids=list(TOLERANCE_CASES))
def test_box_qp_frees_a_bound_exactly_when_its_multiplier_is_outside_the_tolerance(case: str) -> None:
    diagonal, c, lb, ub, start, expected = TOLERANCE_CASES[case]
    x = np.array(start)
    status = box_qp(np.diag(diagonal), np.array(c), np.array(lb), np.array(ub), x)
    assert status == OPTIMAL
    assert x.tolist() == expected


def test_box_qp_refuses_a_free_variable_whose_h_diagonal_is_zero() -> None:
    """A zero pivot is not above 1e-12 of a zero diagonal entry: no answer made of 0 / 0."""
    x = np.array([0.5])
    assert box_qp(np.zeros((1, 1)), np.zeros(1), np.array([-1.0]), np.array([1.0]), x) == NOT_POSITIVE_DEFINITE


def test_box_qp_solves_a_tiny_but_well_conditioned_h() -> None:
    """The pivot test is relative to the diagonal: H = 1e-8 is a fine H, whatever its size."""
    x = np.array([0.0])
    assert box_qp(np.array([[1e-8]]), np.array([-1e-9]), np.array([-1.0]), np.array([1.0]), x) == OPTIMAL
    assert x[0] == pytest.approx(0.1, rel=1e-14)


# (weights, q, damping options): sigma_min of W J below the adaptive threshold, where a wrong
# "no damping needed" test would leave the damping at its floor.
NEAR_THRESHOLD_CASES = {
    "one weighted axis (z) whose Jacobian row is short": (
        [0, 0, 1, 0, 0, 0], [-0.44, -0.08, 1.58, 0.12, -1.09], {},
    ),
    "position weights of 0.5: sigma_min of 0.5 J_p under 0.02, of J_p over it": (
        [0.5, 0.5, 0.5, 0, 0, 0], [0.53, -0.19, -1.33, 0.7, -0.16], {},
    ),
    "a threshold above 1: sigma_min 1.66 under it": (
        [0, 0, 0, 2, 2, 2], [-0.91, 1.04, 0.1, -0.82, -0.52], {"threshold": 5.0, "lambda_max": 0.5},
    ),
}  # fmt: skip


@pytest.mark.parametrize("case", list(NEAR_THRESHOLD_CASES), ids=list(NEAR_THRESHOLD_CASES))
def test_the_compiled_path_damps_where_sigma_min_is_under_the_threshold(robot: lq.LynxArm, case: str) -> None:
    weights, q, options = NEAR_THRESHOLD_CASES[case]
    damping = lq.AdaptiveDamping(**options)
    fast = lq.QPController(robot, weights=weights, damping=damping, guide=False)
    general = lq.QPController(robot, weights=weights, damping=damping, guide=False, fast=False)
    assert fast._fast is not None
    v, omega = np.array([0.0, 0.0, 0.01]), np.array([0.01, 0.0, 0.0])
    a, b = fast.solve(np.array(q), v, omega), general.solve(np.array(q), v, omega)
    assert b.sigma_min < damping.threshold and b.damping > 1.01 * damping.floor  # the damping ramp is on
    assert a.sigma_min == pytest.approx(b.sigma_min, rel=1e-12)
    assert a.damping == pytest.approx(b.damping, rel=1e-12)
    np.testing.assert_allclose(a.dq, b.dq, rtol=1e-9, atol=1e-12)


def test_a_singular_track_step_handed_to_the_general_path_is_the_general_paths_step(robot: lq.LynxArm) -> None:
    """No damping and 3 weighted axes of 5 joints: H is singular, the compiled step hands over."""
    options = {"damping": 0.0, "weights": [1, 1, 1, 0, 0, 0], "guide": False}
    fast = lq.QPController(robot, **options)  # type: ignore[arg-type]
    general = lq.QPController(robot, fast=False, **options)  # type: ignore[arg-type]
    assert fast._fast is not None
    target = robot.fk(Q + np.array([0.05, -0.04, 0.03, 0.02, 0.01]))
    ff = np.array([0.01, -0.02, 0.005, 0.1, 0.0, -0.1])
    a, b = fast.track(Q, target, ff), general.track(Q, target, ff)
    assert a.solver == b.solver == "daqp"
    assert a.status == b.status == "optimal"
    np.testing.assert_allclose(a.dq, b.dq, rtol=1e-12, atol=1e-15)
    assert a.sigma_min == pytest.approx(b.sigma_min, rel=1e-12)
    assert a.damping == b.damping == 0.0
    assert isinstance(a.solve_time_s, float) and 0.0 < a.solve_time_s < 10.0
    np.testing.assert_array_equal(fast._dq_prev, a.dq)


@pytest.mark.parametrize("shape", [(5, 4), (4, 5)])
def test_track_refuses_a_float_array_target_of_another_shape(robot: lq.LynxArm, shape: tuple[int, int]) -> None:
    target = np.zeros(shape)
    target[:4, :4] = robot.fk(Q)
    controller = lq.QPController(robot, guide=False)
    with pytest.raises(InvalidInputError, match=re.escape(f"target must be a (4, 4) pose; got shape {shape}")):
        controller.track(Q, target)


@pytest.mark.parametrize("fast", [True, False])
def test_track_on_the_general_path_names_q_and_twist_ff_in_its_errors(robot: lq.LynxArm, fast: bool) -> None:
    """A target given as a list (or fast=False) takes the general path's checks and their words."""
    controller = lq.QPController(robot, guide=False, fast=fast)
    target = robot.fk(Q).tolist()
    with pytest.raises(InvalidInputError, match=r"^q must have shape \(5,\) or \(6,\); got shape \(2, 5\)$"):
        controller.track(np.zeros((2, 5)), target)
    with pytest.raises(InvalidInputError, match=r"^twist_ff must have shape \(6,\); got shape \(2,\)$"):
        controller.track(Q, target, [0.0, 0.0])
    with pytest.raises(InvalidInputError, match=r"^twist_ff"):
        controller.track(Q, target, [0.0, 0.0, 0.0, 0.0, 0.0, math.inf])


STRETCH = np.array([0.2, 0.3, -np.pi / 2, 0.0, 0.3])
"""The Lynx at full stretch (elbow straight): sigma_min exactly 0."""


@pytest.mark.parametrize("elbow", [0.0, 0.01, 0.03], ids=["at the stretch", "1 cm off", "3 cm off"])
@pytest.mark.parametrize("v", [[0.02, 0.0, 0.01], [0.2, -0.1, 0.1]], ids=["slower than the rest speed", "faster"])
@pytest.mark.parametrize("weights", [None, [1, 1, 1, 0, 0, 0]], ids=["six axes", "position"])
def test_near_the_stretch_the_compiled_path_damps_and_rests_as_the_general_path(
    robot: lq.LynxArm, elbow: float, v: list[float], weights: list[float] | None
) -> None:
    """The adaptive damping and the rest posture (its weight p^4 min(1, |v| / 0.1)^2) at and near
    a singularity, sigma_min 0 included, on both paths."""
    q = STRETCH + np.array([0.0, 0.0, elbow, 0.0, 0.0])
    options = {"weights": weights, "guide": False, "rest": np.array([0.0, 0.2, -1.0, 0.5, 0.0])}
    fast = lq.QPController(robot, **options)  # type: ignore[arg-type]
    general = lq.QPController(robot, fast=False, **options)  # type: ignore[arg-type]
    omega = None if weights else np.zeros(3)
    a, b = fast.solve(q, v, omega), general.solve(q, v, omega)
    assert b.sigma_min < 0.01 and (b.sigma_min == 0.0) == (elbow == 0.0)
    assert a.sigma_min == pytest.approx(b.sigma_min, rel=1e-12, abs=1e-15)
    assert a.damping == pytest.approx(b.damping, rel=1e-12)
    np.testing.assert_allclose(a.dq, b.dq, rtol=1e-12, atol=1e-15)
    assert fast._near_singular == pytest.approx(general._near_singular, rel=1e-12)


@pytest.mark.parametrize(
    ("H", "expected"),
    [
        ([[2.0, 1.0], [1.0, 2.0]], [math.sqrt(3.0), 1.0]),  # an off-diagonal entry of exactly 1
        ([[1.0, 0.0, 0.5], [0.0, 2.0, 0.0], [0.5, 0.0, 3.0]], None),  # exact zeros before a non-zero
        ([[100.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 5e-13]], [10.0, 1.0, 0.0]),  # 5e-15 of the largest: 0
        ([[1.0, 0.0], [0.0, 0.0]], [1.0, 0.0]),
        ([[4.0, 0.0], [0.0, 2e-11]], [2.0, math.sqrt(2e-11)]),  # 5e-12 of the largest: kept
    ],
)
def test_kth_singular_value_is_numpys_with_rounding_noise_cut_at_1e_13_of_the_largest(
    H: list[list[float]], expected: list[float] | None
) -> None:
    A = np.array(H)
    if expected is None:
        expected = np.sqrt(np.linalg.eigvalsh(A)[::-1]).tolist()
    for k, value in enumerate(expected, start=1):
        assert kth_singular_value(A, k) == pytest.approx(value, rel=1e-13, abs=0.0)


def test_kth_singular_value_of_a_tiny_h_is_scaled_not_cut() -> None:
    """The Jacobi stop and the zero cut are relative: 1e-16 H gives 1e-8 times H's values."""
    H = np.array([[2.0, 1.0, 0.0], [1.0, 2.0, 0.3], [0.0, 0.3, 1.0]])
    for k in (1, 2, 3):
        assert kth_singular_value(1e-16 * H, k) == pytest.approx(1e-8 * kth_singular_value(H, k), rel=1e-12)


def test_the_general_path_takes_the_unconstrained_minimiser_with_a_joint_damped_only_by_the_floor(
    robot: lq.LynxArm,
) -> None:
    """Position weights: the wrist roll does not move the tool point, its H entry is the damping
    floor^2 (1e-6) alone, a fine pivot; the Cholesky shortcut holds and no solver is called."""
    general = lq.QPController(robot, weights=[1, 1, 1, 0, 0, 0], guide=False, fast=False)
    fast = lq.QPController(robot, weights=[1, 1, 1, 0, 0, 0], guide=False)
    a, b = fast.solve(Q, [0.01, 0.0, 0.0]), general.solve(Q, [0.01, 0.0, 0.0])
    assert general.last_qp[0][4, 4] == pytest.approx(1e-6, rel=1e-9)
    assert a.solver == b.solver == "unconstrained"
    np.testing.assert_allclose(a.dq, b.dq, rtol=1e-12, atol=1e-15)


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
def test_a_finite_q_whose_sum_overflows_is_tracked_as_on_the_general_path(robot: lq.LynxArm) -> None:
    """The compiled step's finiteness test is a float sum: 2e308 overflows it though every entry
    is finite. The Python checks then pass and the general path takes the step, from the pose of
    this q (not a stale one)."""
    q = np.array([1e308, 1e308, 0.7, 0.2, -0.5])
    target = robot.fk(Q)
    a = lq.QPController(robot, guide=False).track(q, target)
    b = lq.QPController(robot, guide=False, fast=False).track(q, target)
    assert a.status == b.status == "outside_limits"
    np.testing.assert_allclose(a.dq, b.dq, rtol=1e-12, atol=1e-12)  # box_qp against daqp
    assert a.sigma_min == pytest.approx(b.sigma_min, rel=1e-12) and a.damping == pytest.approx(b.damping, rel=1e-12)


def test_track_refuses_a_twist_ff_of_seven_entries_on_the_compiled_path(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, guide=False)
    with pytest.raises(InvalidInputError, match=r"^twist_ff must have shape \(6,\); got shape \(7,\)$"):
        controller.track(Q, robot.fk(Q), np.zeros(7))


def test_track_takes_float32_inputs_as_their_float64_values(robot: lq.LynxArm) -> None:
    """q, target and twist_ff as float32 arrays: converted, then the same step as in float64."""
    q32 = (Q + 0.01).astype(np.float32)
    target32 = robot.fk(Q).astype(np.float32)
    ff32 = np.array([0.01, -0.02, 0.03, 0.1, -0.1, 0.05], dtype=np.float32)
    a = lq.QPController(robot, guide=False).track(q32, target32, ff32)
    b = lq.QPController(robot, guide=False).track(q32.astype(float), target32.astype(float), ff32.astype(float))
    np.testing.assert_array_equal(a.dq, b.dq)
    assert a.dq.dtype == np.float64


def test_after_a_clean_compiled_step_the_limits_flags_are_false(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, guide=False)
    controller.solve(robot.q_max + 0.1, [0.0, 0.0, 0.0])  # outside: both flags may be set
    controller.solve(Q, [0.01, 0.0, 0.0])
    assert controller.joint_limits.outside is False
    assert controller.joint_limits.relaxed is False


def _placements(count: int) -> np.ndarray:
    """count placements as integers: identities with the joints 1 m apart along z."""
    P = np.tile(np.eye(4, dtype=np.int64), (count, 1, 1))
    P[:, 2, 3] = 1
    return P


def test_chain_make_stores_float_placements_bool_flags_flattened_and_read_only() -> None:
    chain = Chain.make(_placements(3), [[0, 0, 2], [0, 3, 0]], [[0], [1]])
    assert chain.placements.dtype == np.float64 and chain.placements[1, 2, 3] == 1.0
    assert chain.axes.tolist() == [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]
    assert chain.prismatic.dtype == np.bool_ and chain.prismatic.tolist() == [False, True]
    for array in (chain.placements, chain.axes, chain.prismatic, chain.table):
        assert not array.flags.writeable


@pytest.mark.parametrize(
    ("placements", "axes", "prismatic", "message"),
    [
        (2, [[0, 0, 1], [0, 0, 1]], [0, 0], "got (2, 4, 4), (2, 3), (2,)"),
        (3, [[0, 0, 1], [0, 0, 1]], [0], "got (3, 4, 4), (2, 3), (1,)"),
        (3, [[0, 0, 1], [0, 0, math.nan]], [0, 0], "a chain's placements and axes must be finite"),
        (3, [[0, 0, 1], [0, 0, 0]], [0, 0], "joint axes must be non-zero; axis 1 is [0.0, 0.0, 0.0]"),
        (3, [[0, 0, 1], [1e-12, 0, 0]], [0, 0], "joint axes must be non-zero; axis 1 is [1e-12, 0.0, 0.0]"),
    ],
    ids=["one placement short", "one flag short", "a NaN axis", "a zero axis", "an axis of length 1e-12"],
)
def test_chain_make_refuses_what_is_not_a_chain_in_its_words(
    placements: int, axes: list[list[float]], prismatic: list[int], message: str
) -> None:
    with pytest.raises(InvalidInputError) as raised:
        Chain.make(_placements(placements), axes, prismatic)
    text = str(raised.value)
    if message.startswith("got"):
        expected = "a chain of n >= 1 joints needs placements (n + 1, 4, 4), axes (n, 3), flags (n,); " + message
        assert text == expected
    else:
        assert text == message


def _rotation_vector(R: np.ndarray) -> np.ndarray:
    """log(R) as a rotation vector (angle under pi), by Rodrigues' formula."""
    angle = math.acos(max(-1.0, min(1.0, (np.trace(R) - 1.0) / 2.0)))
    skew = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return skew * (0.5 if angle < 1e-12 else angle / (2.0 * math.sin(angle)))


@pytest.mark.parametrize(
    "weights",
    [
        [1, 1, 1, 0, 0, 0],
        [2, 1, 1, 0.5, 0.5, 1],
        [1, 1, 1, 0.5, 0, 0],
        [1, 0, 0, 0, 0.5, 0],
        [0, 0, 1, 0, 0, 0.5],
        [0, 0, 0, 0, 2, 0],
    ],
)
def test_trace_gives_positions_weighted_orientation_errors_and_numpys_sigma_min(
    robot: lq.LynxArm, weights: list[float]
) -> None:
    Q = np.array([Q_ROWS[0], Q_ROWS[1], Q_ROWS[2]])
    R0 = robot.fk(np.array([0.1, 0.2, -0.3, 0.4, 0.5]))[:3, :3].copy()
    w = np.array(weights, dtype=float)
    p, angle, sigma = np.empty((3, 3)), np.empty(3), np.empty(3)
    trace(robot._table, Q, R0, w, p, angle, sigma)
    for row, q in enumerate(Q):
        T = robot.fk(q)
        np.testing.assert_allclose(p[row], T[:3, 3], rtol=0, atol=1e-15)
        rotation = _rotation_vector(R0 @ T[:3, :3].T)
        assert angle[row] == pytest.approx(float(np.linalg.norm(rotation[w[3:] > 0])), rel=1e-9, abs=1e-15)
        k = int(np.count_nonzero(w))
        WJ = w[:, None] * robot.jacobian(q)
        assert sigma[row] == pytest.approx(np.linalg.svd(WJ, compute_uv=False)[min(k, 5) - 1], rel=1e-10)


def test_frames_after_a_prismatic_joint_on_a_skew_axis_end_at_the_forward_kinematics() -> None:
    """A prismatic joint along (1, 2, 3) / |.|, then a revolute one: frames_into's last frame is
    the pose frame_pose_jacobian_into computes (another kernel, the same chain)."""
    placements = np.tile(np.eye(4), (3, 1, 1))
    placements[0, :3, 3] = [0.05, 0.1, -0.02]  # the joint's origin off the base, x != y != z
    placements[1, :3, 3] = [0.1, -0.2, 0.3]
    placements[2, :3, 3] = [0.0, 0.05, 0.2]
    chain = Chain.make(placements, [[1.0, 2.0, 3.0], [0.0, 0.0, 1.0]], [True, False])
    q = np.array([0.4, 0.7])
    F = np.empty((3, 4, 4))
    frames_into(chain.table, q, F)
    T, J = np.empty((4, 4)), np.empty((6, 2))
    frame_pose_jacobian_into(chain.table, q, 2, np.zeros(3), T, J, np.empty((8, 3)))
    np.testing.assert_allclose(F[2], T, rtol=0, atol=1e-15)
    expected = np.array([0.15, -0.1, 0.28]) + 0.4 * np.array([1.0, 2.0, 3.0]) / math.sqrt(14.0)
    np.testing.assert_allclose(F[1, :3, 3], expected, rtol=0, atol=1e-15)


def test_solve_ik_from_the_answer_reports_a_zero_residual_after_one_start(robot: lq.LynxArm) -> None:
    result = lq.solve_ik(robot, robot.fk(Q), q0=Q)
    assert result.success and result.starts == 1
    assert isinstance(result.residual, float) and result.residual == 0.0
    np.testing.assert_array_equal(result.q, Q)


class _FixedPoseTask(lq.Task):
    """A PoseTask's objective toward a target and feed-forward fixed here, not read from the step."""

    def __init__(self, target: np.ndarray, ff: np.ndarray) -> None:
        self.target, self.ff = target, ff

    def compute_objective(self, state: lq.StepState) -> tuple[np.ndarray, np.ndarray]:
        xi = PoseTask(10.0).command_at(state.T, self.target, self.ff)
        assert state.weights is not None
        H, c, _ = _twist_objective(state.J, state.T, xi, state.weights, "base")
        return H, c


def test_a_user_pose_task_gets_the_calls_target_and_feed_forward(robot: lq.LynxArm) -> None:
    """A user PoseTask reads the call's target and twist_ff from the step (the general path)."""
    target = robot.fk(Q + 0.05)
    ff = np.array([0.02, -0.01, 0.03, 0.2, -0.1, 0.1])
    a = lq.QPController(robot, guide=False, tasks=[PoseTask(10.0)]).track(Q, target, ff)
    b = lq.QPController(robot, guide=False, tasks=[_FixedPoseTask(target, ff)]).track(Q, target, ff)
    np.testing.assert_allclose(a.dq, b.dq, rtol=1e-12, atol=1e-15)
    assert isinstance(a.solve_time_s, float)


def test_track_with_a_list_target_in_the_tool_frame_is_the_same_step(robot: lq.LynxArm) -> None:
    """A list target takes the Python checks, then the same compiled core, with the pose T."""
    target = robot.fk(Q + 0.05)
    a = lq.QPController(robot, guide=False, frame="tool").track(Q, target.tolist())
    b = lq.QPController(robot, guide=False, frame="tool").track(Q, target)
    np.testing.assert_allclose(a.dq, b.dq, rtol=1e-12, atol=1e-15)  # the command rotated in another order


def test_solve_on_the_general_path_checks_the_command_in_its_words(robot: lq.LynxArm) -> None:
    controller = lq.QPController(robot, guide=False, fast=False)
    with pytest.raises(InvalidInputError, match=r"^v must have shape \(3,\); got shape \(2,\)$"):
        controller.solve(Q, [0.1, 0.2])
    with pytest.raises(InvalidInputError, match=r"^omega must have shape \(3,\); got shape \(2,\)$"):
        controller.solve(Q, [0.0, 0.0, 0.0], [0.1, 0.2])
    message = "v must be within 1000 m/s of 0 on each axis (as task files); entry 2 is 1000.5"
    with pytest.raises(InvalidInputError, match=f"^{re.escape(message)}$"):
        controller.solve(Q, [1000.0, 0.0, 1000.5])  # 1000 itself is allowed: the entry named is 2
    message = "omega must be within 1000 rad/s of 0 on each axis (as task files); entry 0 is 1000.5"
    with pytest.raises(InvalidInputError, match=f"^{re.escape(message)}$"):
        controller.solve(Q, [0.0, 0.0, 0.0], [1000.5, 0.0, 0.0])
    solution = controller.solve(Q, [1000.0, 0.0, -1000.0], [0.0, 0.0, 1000.0])
    assert np.all(np.isfinite(solution.dq))
    assert isinstance(solution.solve_time_s, float) and 0.0 < solution.solve_time_s < 10.0
    with pytest.raises(InvalidInputError, match=r"^q must have shape \(5,\) or \(6,\); got shape \(2, 5\)$"):
        controller.solve(np.zeros((2, 5)), [0.0, 0.0, 0.0])


@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("as_list", [False, True], ids=["array (compiled checks)", "list (Python checks)"])
def test_track_refuses_a_target_over_1000_m_away_on_any_axis(robot: lq.LynxArm, axis: int, as_list: bool) -> None:
    target = robot.fk(Q)
    target[axis, 3] = 1000.5
    controller = lq.QPController(robot, guide=False)
    position = target[:3, 3].tolist()
    message = f"target's position must be within 1000 m of the base on each axis; got {position}"
    with pytest.raises(InvalidInputError, match=f"^{re.escape(message)}$"):
        controller.track(Q, target.tolist() if as_list else target)
    target[axis, 3] = 1000.0  # at the bound: a target (far out of reach, but a pose)
    assert np.all(np.isfinite(controller.track(Q, target.tolist() if as_list else target).dq))


def test_a_held_target_the_arm_is_far_from_starts_the_guides_search(robot: lq.LynxArm) -> None:
    """The second call with the same target (held, over engage off): one IK start is run."""
    controller = lq.QPController(robot)
    target = robot.fk(Q + np.array([0.4, -0.3, 0.3, 0.2, 0.1]))
    controller.track(Q, target)
    assert not controller._searched
    controller.track(Q, target)
    assert controller._searched
    assert controller.guide is not None and controller.guide.q_guide is not None


def test_solve_ik_counts_a_residual_equal_to_tol_as_reached(robot: lq.LynxArm) -> None:
    """success is residual <= tol: a tol set to the closest point's own residual is met."""
    q0 = np.array([0.0, 0.3, -1.5, 0.0, 0.0])
    target = robot.fk(q0)
    target[0, 3] += 0.2  # out of reach
    closest = lq.solve_ik(robot, target, q0=q0)  # every start run: the best is returned
    assert not closest.success and 0.0 < closest.residual < 1.0
    again = lq.solve_ik(robot, target, q0=q0, tol=closest.residual)  # stops at the first that meets it
    assert again.residual == closest.residual  # the same descents: the best start, stopped at the same point
    assert again.success


def test_a_rest_posture_keeps_its_configuration_read_only() -> None:
    rest = RestPostureTask(np.array([0.0, 0.2, -1.0, 0.5, 0.0]))
    assert not rest.q_rest.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        rest.q_rest[0] = 1.0


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_a_qp_that_is_not_finite_never_reaches_the_solver(robot: lq.LynxArm) -> None:
    """A q of 1e308 with a posture of weight and gain 1e6 overflows c: the step falls back without
    calling OSQP, whose warm-started workspace would not solve again after such data."""
    posture = lq.PostureTask(np.zeros(5), 1e6, 1e6)
    controller = lq.QPController(robot, solver="osqp", posture=posture, guide=False, try_unconstrained=False)
    first = controller.solve(np.array([1e308, -0.4, 0.7, 0.2, -0.5]), [0.01, 0.0, 0.0])
    assert first.solver == "fallback" and "solver_fallback" in first.status
    second = controller.solve(Q, [0.01, 0.0, 0.0])
    assert second.solver == "osqp" and np.all(np.isfinite(second.dq))


def test_a_moving_guide_is_stilled_when_the_target_is_held(robot: lq.LynxArm) -> None:
    """A guide set with a velocity (as the follow rule does) and then a held target: the search
    starts, the guide stays where it is (nothing found is nearer than q itself) without velocity."""
    controller = lq.QPController(robot)
    target = robot.fk(Q + np.array([0.4, -0.3, 0.3, 0.2, 0.1]))
    controller.track(Q, target)
    guide = controller.guide
    assert guide is not None
    guide.set_guide(Q.copy(), np.full(5, 0.1))
    controller.track(Q, target)
    assert controller._searched
    assert guide.q_guide is not None and guide.q_guide.tolist() == Q.tolist()
    assert guide.velocity is None


def test_an_iterative_answer_that_box_qp_cannot_refine_is_reported_inaccurate(robot: lq.LynxArm) -> None:
    """No damping and 3 weighted axes of 5 joints: H is singular, box_qp refuses it, and OSQP's
    answer is used as it came: the status says so."""
    controller = lq.QPController(robot, solver="osqp", damping=0.0, weights=[1, 1, 1, 0, 0, 0], guide=False)
    solution = controller.solve(Q, [0.01, 0.0, 0.0])
    assert solution.solver == "osqp"
    assert solution.status == "solver_inaccurate"


def test_trace_with_no_axis_weighted_still_gives_every_rows_position(robot: lq.LynxArm) -> None:
    """A joint-velocity Scenario built in Python needs no weights: sigma_min is NaN, angle 0."""
    Q = np.array([Q_ROWS[0], Q_ROWS[1]])
    p, angle, sigma = np.full((2, 3), -1.0), np.full(2, -1.0), np.full(2, -1.0)
    trace(robot._table, Q, np.eye(3), np.zeros(6), p, angle, sigma)
    np.testing.assert_allclose(p, [robot.fk(q)[:3, 3] for q in Q], rtol=0, atol=1e-15)
    assert angle.tolist() == [0.0, 0.0] and np.isnan(sigma).all()


@pytest.mark.parametrize("angle", [0.5, 1.5, 2.6, 2.7, 3.0, 3.1, math.pi - 1e-7])
def test_rotation_vector_is_the_log_of_a_rotation_up_to_a_half_turn(angle: float) -> None:
    """log(exp([v]x)) = v for |v| below pi, on both sides of the half-turn branch (cos < -0.9)
    and about axes whose largest component is x, y or z (the column the branch picks)."""
    from scipy.spatial.transform import Rotation

    for axis in ([0.9, 0.3, -0.3], [0.2, -0.95, 0.25], [-0.1, 0.3, 0.95], [0.6, 0.6, 0.52]):
        v = angle * np.array(axis) / np.linalg.norm(axis)
        E = Rotation.from_rotvec(v).as_matrix()
        np.testing.assert_allclose(qt._rotation_vector(E), v, rtol=0, atol=1e-6 if angle > 3.14 else 1e-12)


def test_a_guide_tasks_options_are_named_with_their_units_and_bounds() -> None:
    for options, message in [
        ({"gain": -1.0}, "guide gain must be a finite number from 0 to 1e+06 [1/s]; got -1.0"),
        ({"engage": 1.5}, "guide engage must be a finite number from 0 to 1 [m]; got 1.5"),
        ({"follow": 1}, "guide follow must be True or False; got 1"),
    ]:
        with pytest.raises(InvalidInputError) as caught:
            lq.GuideTask(**options)  # type: ignore[arg-type]
        assert str(caught.value) == message
    assert lq.GuideTask().gain == 40.0 and lq.GuideTask(engage=1.0).engage == 1.0
    assert lq.GuideTask(release=1e-3, engage=1e-3).release == 1e-3  # release may equal engage


def test_tasks_or_limits_that_are_not_a_list_are_named() -> None:
    robot = lq.lynx()
    for name in ("tasks", "limits"):
        with pytest.raises(InvalidInputError) as caught:
            QPController(robot, **{name: 5})  # type: ignore[arg-type]
        assert str(caught.value) == f"{name} must be a list of objects; got 5 (write {name}=[...])"


def test_a_pose_task_names_a_bad_frame() -> None:
    with pytest.raises(InvalidInputError) as caught:
        qt.PoseTask(frame="world")
    assert str(caught.value) == "frame must be one of ['base', 'tool']; got 'world'"
