"""QPController's options: each a property that checks its value, stores it and marks the packed
program stale (live), or refuses assignment; and TermList, the live, checked lists of further
tasks and limits. qp/controller.py holds the program and the steps."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any, SupportsIndex

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_bounded, as_weights
from ..arm import SerialArm
from ..exceptions import InvalidInputError
from . import step as core
from .base import Limit, Parameters, Task, check_terms, reach_scale
from .damping import AdaptiveDamping, ConstantDamping
from .guide import Guide
from .limits import JointLimits, as_ddq_max, as_position_gain, check_dt
from .solvers import make_backend
from .tasks import MAX_GAIN, FrameTask, GuideTask, PostureTask, RestPostureTask

FloatArray = NDArray[np.float64]
FRAMES = ("base", "tool")


class TermList(list):
    """A controller's list of extra tasks or limits (kind "tasks" or "limits"): every addition is
    checked as the constructor checks it, and any change counts as a parameter change."""

    def __init__(self, items: Iterable[Any] = (), kind: str = "tasks") -> None:
        self._kind = kind
        items = list(items)
        self._check(items)
        super().__init__(items)

    def _check(self, items: list[Any]) -> None:
        check_terms(items, ()) if self._kind == "tasks" else check_terms((), items)

    def _changed(self) -> None:
        Parameters.generation += 1

    def append(self, item: Any) -> None:
        self._check([item])
        super().append(item)
        self._changed()

    def extend(self, items: Iterable[Any]) -> None:
        items = list(items)
        self._check(items)
        super().extend(items)
        self._changed()

    def insert(self, index: SupportsIndex, item: Any) -> None:
        self._check([item])
        super().insert(index, item)
        self._changed()

    def remove(self, item: Any) -> None:
        super().remove(item)
        self._changed()

    def pop(self, index: SupportsIndex = -1) -> Any:
        item = super().pop(index)
        self._changed()
        return item

    def clear(self) -> None:
        super().clear()
        self._changed()

    def __setitem__(self, index: Any, item: Any) -> None:
        self._check(list(item) if isinstance(index, slice) else [item])
        super().__setitem__(index, item)
        self._changed()

    def __delitem__(self, index: Any) -> None:
        super().__delitem__(index)
        self._changed()

    def __iadd__(self, items: Iterable[Any]) -> TermList:  # type: ignore[misc]
        items = list(items)
        self._check(items)
        super().__iadd__(items)
        self._changed()
        return self


class Options:
    """The options of QPController (see its docstring): robot, dt, damping, solver, weights,
    frame, position_gain, ddq_max, posture, tracking_gain, try_unconstrained, tasks, limits,
    rest, guide, strict, scaling. Any other public name is refused."""

    _robot: SerialArm
    _n: int
    _dt: float
    _guide: Guide | None
    _primary: FrameTask
    _joint_limits: JointLimits
    _generation: int
    _scaling: str
    _solver: str

    def __setattr__(self, name: str, value: object) -> None:
        if not name.startswith("_") and not isinstance(getattr(type(self), name, None), property):
            raise InvalidInputError(f"QPController has no option {name!r}; its options: {', '.join(OPTIONS)}")
        object.__setattr__(self, name, value)

    @property
    def robot(self) -> SerialArm:
        """The arm (fixed: build a controller per arm)."""
        return self._robot

    @robot.setter
    def robot(self, value: SerialArm) -> None:
        raise InvalidInputError("QPController.robot cannot be assigned: build a new QPController for another arm")

    @property
    def dt(self) -> float:
        """Control period [s]."""
        return self._dt

    @dt.setter
    def dt(self, value: float) -> None:
        self._dt = check_dt(value)
        if self._guide is not None:
            self._guide.dt = self._dt
        self._stale()

    @property
    def damping(self) -> ConstantDamping | AdaptiveDamping:
        """The damping (a float assigned becomes ConstantDamping; None the arm's adaptive default)."""
        return self._damping

    @damping.setter
    def damping(self, value: float | ConstantDamping | AdaptiveDamping | None) -> None:
        adaptive = value is None or (isinstance(value, str) and value == "adaptive")
        self._damping = AdaptiveDamping.for_reach(self._robot.reach) if adaptive else core.as_damping(value)
        self._stale()

    @property
    def solver(self) -> str:
        """The QP solver's name ("compiled", or one of available_solvers())."""
        return self._solver

    @solver.setter
    def solver(self, value: str) -> None:
        backend = make_backend(value, self._n)
        if backend is not None and getattr(self, "_scaling", None) == "direction":
            raise InvalidInputError(
                f"solver {value!r} cannot take scaling='direction', which the compiled step alone solves; "
                "set scaling='least_squares' first"
            )
        self._backend = backend
        self._solver = value
        self._stale()

    @property
    def weights(self) -> FloatArray:
        """(6,) default per-axis weights (read-only copy)."""
        return self._weights

    @weights.setter
    def weights(self, value: ArrayLike | None) -> None:
        weights = np.ones(6) if value is None else as_weights(value).copy()
        weights.flags.writeable = False
        self._weights = weights
        self._stale()

    @property
    def frame(self) -> str:
        """ "base" or "tool": the axes of the weights and of solve's command."""
        return self._frame

    @frame.setter
    def frame(self, value: str) -> None:
        if value not in FRAMES:
            raise InvalidInputError(f"frame must be one of {list(FRAMES)}; got {value!r}")
        self._frame = value
        self._primary.axes = "local" if value == "tool" else "base"
        if getattr(self, "_guide", None) is not None:
            self._guide.state[10] = 1.0 if value == "tool" else 0.0  # type: ignore[union-attr]
        self._stale()

    @property
    def position_gain(self) -> float:
        """Fraction (0, 1] of the distance to a position limit one step may cover."""
        return self._position_gain

    @position_gain.setter
    def position_gain(self, value: float) -> None:
        self._position_gain = as_position_gain(value)
        self._joint_limits.gain = self._position_gain
        self._stale()

    @property
    def ddq_max(self) -> FloatArray | None:
        """(n,) acceleration limit [rad/s^2] or None."""
        return self._ddq_max

    @ddq_max.setter
    def ddq_max(self, value: ArrayLike | None) -> None:
        self._ddq_max = as_ddq_max(value, self._n)
        self._joint_limits.ddq_max = self._ddq_max
        self._stale()

    @property
    def posture(self) -> PostureTask | None:
        """The posture task or None (its own parameters are live too)."""
        return self._posture

    @posture.setter
    def posture(self, value: PostureTask | None) -> None:
        if value is not None and not isinstance(value, PostureTask):
            raise InvalidInputError(f"posture must be a PostureTask (lq.PostureTask(q_rest)) or None; got {value!r}")
        if value is not None and value.q_rest.shape != (self._n,):
            raise InvalidInputError(f"posture q_rest must have shape ({self._n},); got {value.q_rest.shape}")
        self._posture = value
        self._stale()

    @property
    def tracking_gain(self) -> float:
        """track's gain on the pose error [1/s]."""
        return self._tracking_gain

    @tracking_gain.setter
    def tracking_gain(self, value: float) -> None:

        self._tracking_gain = as_bounded("tracking_gain", value, MAX_GAIN, " [1/s]")
        self._primary.gain = self._tracking_gain
        self._stale()

    @property
    def try_unconstrained(self) -> bool:
        """Whether a step first tries the unconstrained minimiser (the same optimum either way)."""
        return self._try_unconstrained

    @try_unconstrained.setter
    def try_unconstrained(self, value: bool) -> None:
        if not isinstance(value, (bool, np.bool_)):
            raise InvalidInputError(f"try_unconstrained must be True or False; got {value!r}")
        self._try_unconstrained = bool(value)
        self._stale()

    @property
    def tasks(self) -> TermList:
        """The further tasks (a live list)."""
        return self._tasks

    @tasks.setter
    def tasks(self, value: Sequence[Task]) -> None:
        check_terms(value, ())
        self._tasks = TermList(value, "tasks")
        self._stale()

    @property
    def limits(self) -> TermList:
        """The further limits (a live list; the joint limits are always on)."""
        return self._limits

    @limits.setter
    def limits(self, value: Sequence[Limit]) -> None:
        check_terms((), value)
        self._limits = TermList(value, "limits")
        self._stale()

    @property
    def rest(self) -> RestPostureTask | None:
        """The rest pull near singularities (RestPostureTask, scaled with the arm's reach), or None
        (off: the default; None or False turns it off)."""
        return self._rest

    @rest.setter
    def rest(self, value: ArrayLike | RestPostureTask | bool | None) -> None:
        if value is None or value is False or isinstance(value, RestPostureTask):
            task = None if value is False else value
        else:
            scale = reach_scale(self._robot.reach)  # 1 for the Lynx, exactly
            task = RestPostureTask(value, weight=float(f"{2.5e-3 * scale * scale:.12g}"), speed=0.1 * scale)
        if task is not None and task.q_rest.shape != (self._n,):
            raise InvalidInputError(f"rest must have shape ({self._n},) [rad]; got {task.q_rest.shape}")
        self._rest = task
        self._stale()

    @property
    def guide(self) -> GuideTask | None:
        """The guide's GuideTask (its parameters frozen), or None when the guide is off; assign
        True, False or a GuideTask (the guide's state starts anew)."""
        return None if self._guide is None else self._guide.task

    @guide.setter
    def guide(self, value: bool | GuideTask) -> None:
        if isinstance(value, GuideTask):
            task: GuideTask | None = GuideTask(value.weight, value.gain, value.release, value.engage, value.follow)
        elif isinstance(value, bool):
            task = GuideTask() if value else None
        else:
            raise InvalidInputError(f"guide must be True, False or a GuideTask; got {value!r}")
        self._guide = None if task is None else Guide(self._robot, task, self._dt, self._frame == "tool")
        self._stale()

    @property
    def scaling(self) -> str:
        """ "least_squares" (the default: a command the limits cannot meet is met in the
        least-squares sense, which may bend its direction) or "direction": the largest fraction
        alpha <= 1 of the command that the limits allow is met exactly along its direction
        (Solution.scale; statuses "scaled" and "stuck"), the other terms in what is left. Needs
        solver="compiled" and at most n weighted axes in a step (more are refused by name)."""
        return self._scaling

    @scaling.setter
    def scaling(self, value: str) -> None:
        if not (isinstance(value, str) and value in SCALINGS):
            raise InvalidInputError(f"scaling must be one of {list(SCALINGS)}; got {value!r}")
        if value == "direction" and getattr(self, "_backend", None) is not None:
            raise InvalidInputError(
                f"scaling={value!r} is solved by the compiled step alone; the controller's solver is "
                f"{self._solver!r} (use solver='compiled')"
            )
        self._scaling = value
        self._stale()

    @property
    def strict(self) -> bool:
        """Whether a step whose rows cannot all hold raises InfeasibleError."""
        return self._strict

    @strict.setter
    def strict(self, value: bool) -> None:
        if not isinstance(value, bool):
            raise InvalidInputError(f"strict must be True or False; got {value!r}")
        self._strict = value

    def _stale(self) -> None:
        self._generation = -1


OPTIONS = (
    "dt", "damping", "solver", "weights", "frame", "position_gain", "ddq_max", "posture", "tracking_gain",
    "try_unconstrained", "tasks", "limits", "rest", "guide", "strict", "scaling",
)  # fmt: skip
SCALINGS = ("least_squares", "direction")
