"""The reachability guide's state and rules: when `track` searches solve_ik for a held target,
follows a moving one near a singularity, or lets go (the pull itself is tasks.GuideTask).

The per-call test (is the target the held one, is anything to decide) is compiled
(`guide_check`), so a tracked target that moves, or a held one that is met, costs no Python.
The state lives in one small array (`Guide.state`, layout below) that the track kernel reads
and writes, plus the search in progress.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .. import ik
from .._jit import R1, R2, W1, boolean, f8, njit
from ..arm import SerialArm
from ..lie import pose_error_into
from .tasks import GuideTask

FloatArray = NDArray[np.float64]

# Guide.state's layout
ON, IDLE, SEARCHED, FOLLOW, ENGAGE, RELEASE, NEAR, ERROR, SAME, TOLERANCE, LOCAL = range(11)
HELD_TARGET, HELD_WEIGHTS = 11, 27
STATE_SIZE = 33
ANGLE_LENGTH = 0.1
"""[m/rad]: the guide weighs an angular error as this lever arm times the angle (1 mrad = 0.1 mm)."""
FOLLOW_TRAVEL = 1.0
"""[s] at the speed limits: a followed guide farther off is another branch, not a way out."""
FOLLOW_WAIT = 10
"""Calls to wait after a follow run that did not reach the target."""


def axis_error(T: FloatArray, target: FloatArray, w: FloatArray, local: bool) -> float:
    """The largest error on an axis of weight > 0 from pose T (4, 4) to target (4, 4): [m] on the
    position axes, [rad] x ANGLE_LENGTH on the angular ones; in T's own axes when `local`."""
    error = np.empty(6)
    pose_error_into(T, target, 1.0, error)
    if local:
        e0, e1, e2, e3, e4, e5 = error[0], error[1], error[2], error[3], error[4], error[5]
        for r in range(3):
            error[r] = T[0, r] * e0 + T[1, r] * e1 + T[2, r] * e2
            error[3 + r] = T[0, r] * e3 + T[1, r] * e4 + T[2, r] * e5
    worst = 0.0
    for i in range(6):
        if w[i] > 0.0:
            worst = max(worst, abs(error[i]) * (1.0 if i < 3 else ANGLE_LENGTH))
    return worst


axis_error = njit(R2, R2, R1, boolean)(axis_error)


def remember(target: FloatArray, w: FloatArray, state: FloatArray) -> bool:
    """Whether target (4, 4) is within state[TOLERANCE] [m] of the held one (rotation entries within
    tolerance / ANGLE_LENGTH) and w (6,) equals the held weights; if not, both are copied in."""
    tolerance = state[TOLERANCE]
    same = True
    for i in range(3):  # "not <=": a NaN held target (after a reset) is never the same
        if not abs(target[i, 3] - state[HELD_TARGET + 4 * i + 3]) <= tolerance:
            same = False
        for j in range(3):
            if not abs(target[i, j] - state[HELD_TARGET + 4 * i + j]) <= tolerance / ANGLE_LENGTH:
                same = False
    for i in range(6):
        if w[i] != state[HELD_WEIGHTS + i]:
            same = False
    if not same:
        for i in range(4):
            for j in range(4):
                state[HELD_TARGET + 4 * i + j] = target[i, j]
        for i in range(6):
            state[HELD_WEIGHTS + i] = w[i]
    return same


remember = njit(R2, R1, W1)(remember)


def quiet(state: FloatArray, error: float, same: bool) -> bool:
    """Whether the guide's rules would change nothing this call (no guide, no search, no wait,
    no rule firing): the common case of a target that moves and is tracked, or one that is met."""
    if state[ON] == 0.0:
        return True
    if state[IDLE] == 0.0:
        return False
    searched = state[SEARCHED] != 0.0
    if not same:
        follow = error > state[ENGAGE] and state[FOLLOW] != 0.0 and state[NEAR] > 0.0
        return not searched and not follow
    if error <= state[RELEASE]:
        return not searched
    return searched or error <= state[ENGAGE]


quiet = njit(R1, f8, boolean)(quiet)


def guide_check(T: FloatArray, target: FloatArray, w: FloatArray, state: FloatArray) -> bool:
    """The per-call test: the axis error and whether the target is held (kept in state[ERROR],
    state[SAME]; a new target remembered); True when the rules have something to decide. A new
    target with nothing to follow or search is quiet whatever the error (the common call: a
    moving reference away from singularities), so its error is not computed (ERROR: NaN)."""
    same = remember(target, w, state)
    state[SAME] = 1.0 if same else 0.0
    if not same and state[IDLE] != 0.0 and state[SEARCHED] == 0.0 and not (state[FOLLOW] != 0.0 and state[NEAR] > 0.0):
        state[ERROR] = math.nan
        return False
    error = axis_error(T, target, w, state[LOCAL] != 0.0)
    state[ERROR] = error
    return not quiet(state, error, same)


guide_check = njit(R2, R2, R1, W1)(guide_check)


class Guide:
    """One controller's guide: the pull (a GuideTask of its own), the state array, the search.

    robot: the arm; task: the GuideTask whose parameters it uses; dt: the control period [s];
    local: whether the weights apply in the end effector's own axes (frame="tool").
    """

    def __init__(self, robot: SerialArm, task: GuideTask, dt: float, local: bool) -> None:
        self.robot = robot
        self.task = task
        object.__setattr__(task, "_owned", True)  # its pull is written by the controller, not repacked
        self.dt = dt
        self.state = np.zeros(STATE_SIZE)
        self.state[ON] = 1.0
        self.state[FOLLOW] = 1.0 if task.follow else 0.0
        self.state[ENGAGE] = task.engage
        self.state[RELEASE] = task.release
        self.state[TOLERANCE] = task.release
        self.state[LOCAL] = 1.0 if local else 0.0
        self.search: ik.IKSearch | None = None
        self.searched = False
        self.follow_wait = 0
        ik.unit_samples(robot.n, ik.STARTS)  # made now, not in the first guided step
        self.reset()

    def reset(self) -> None:
        """Forget the held target, any search and the guide configuration."""
        self.state[HELD_TARGET : HELD_TARGET + 16] = np.nan  # NaN equals nothing: the next target is new
        self.state[NEAR] = 0.0
        self.search = None
        self.searched = False
        self.follow_wait = 0
        self.task.set_guide(None)
        self._publish()

    def _publish(self) -> None:
        idle = self.task.q_guide is None and self.search is None and self.follow_wait == 0
        self.state[IDLE] = 1.0 if idle else 0.0
        self.state[SEARCHED] = 1.0 if self.searched else 0.0

    def decide(self, q: FloatArray, target: FloatArray, w: FloatArray) -> None:
        """Set, move or drop the guide for this call's target, given state[ERROR] and state[SAME]."""
        self._rules(q, target, w, float(self.state[ERROR]), self.state[SAME] != 0.0)
        self._publish()

    def _rules(self, q: FloatArray, target: FloatArray, w: FloatArray, error: float, same: bool) -> None:
        task = self.task
        if not same:  # a new target
            self.search = None
            self.searched = False
            if error > task.engage and task.follow and self.follow_wait == 0 and self.state[NEAR] > 0.0:
                self._follow(q, target, w)
            else:
                self.follow_wait = max(0, self.follow_wait - 1)
                task.set_guide(None)
            return
        if error <= task.release:
            self.search = None
            self.searched = False  # should the error grow past engage again, search again
            task.set_guide(None)
            return
        if self.search is None:
            if self.searched or (task.q_guide is None and error <= task.engage):
                return
            if task.q_guide is not None:
                task.set_guide(task.q_guide)  # a followed guide, now still
            held = self.state[HELD_TARGET : HELD_TARGET + 16].reshape(4, 4).copy()
            weights = self.state[HELD_WEIGHTS : HELD_WEIGHTS + 6].copy()
            self.search = ik.IKSearch(
                self.robot,
                held,
                weights,
                q,
                1e-9,
                ik.STARTS,
                first=False,
                local=self.state[LOCAL] != 0.0,
            )
            self.searched = True
        search = self.search
        search.advance(1)
        found = search.last_q if search.last_residual <= 1e-9 else None
        if found is not None and (task.q_guide is None or self._free_travel(q, found) < self._travel(q, task.q_guide)):
            task.set_guide(self._free_axes_of(q, found))
        if search.done:
            if task.q_guide is None:  # out of reach: the closest point found
                task.set_guide(self._free_axes_of(q, search.best_q))
            self.search = None

    def _follow(self, q: FloatArray, target: FloatArray, w: FloatArray) -> None:
        """A moving target the arm is more than `engage` off: one bounded LM run from the last
        guide (or q); the guide moves with it (its velocity fed forward), or is dropped where the
        run does not reach it."""
        task = self.task
        robot = self.robot
        previous = task.q_guide
        start = q if previous is None else previous
        found, residual = ik.bounded_lm(
            robot.chain.table,
            start,
            target,
            w,
            robot.q_min,
            robot.q_max,
            1e-9,
            ik.ITERATIONS,
            self.state[LOCAL] != 0.0,
        )
        if residual > 1e-9 or self._travel(q, found) > FOLLOW_TRAVEL:  # out of reach, or far: wait, retry
            task.set_guide(None)
            self.follow_wait = FOLLOW_WAIT
            return
        velocity = None
        if previous is not None:
            velocity = (found - previous) / self.dt
            if np.any(np.abs(velocity) > robot.dq_max):  # a jump to another branch
                velocity = None
        task.set_guide(found, velocity)

    def _free_axes_of(self, q: FloatArray, answer: FloatArray | None) -> FloatArray | None:
        """A search's answer with the axes its weights leave free brought back to q's
        (ik.toward_free_axes; run only for the answer taken: it costs a few LM runs)."""
        search = self.search
        if answer is None or search is None:
            return answer
        return ik.toward_free_axes(self.robot, answer, q, search.target, search.w, 1e-9, search.local)

    def _free_travel(self, q: FloatArray, answer: FloatArray) -> float:
        """_travel to a search's answer as it would be with its free axes brought back to q's
        (to first order: ik.free_step), so a random start's free axes do not rank it."""
        search = self.search
        assert search is not None
        step, _ = ik.free_step(self.robot, answer, q, search.target, search.w, search.local)
        return self._travel(q, np.clip(answer + step, self.robot.q_min, self.robot.q_max))

    def _travel(self, q: FloatArray, q_goal: FloatArray) -> float:
        """Seconds from q to q_goal at the joints' speed limits (the slowest joint's)."""
        return float(np.max(np.abs(q_goal - q) / self.robot.dq_max))
