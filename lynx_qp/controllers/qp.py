"""lynx-qp's QPController behind the controller step interface, and its task-file keys."""

from __future__ import annotations

import math
from typing import Annotated, Any, ClassVar, Literal

import numpy as np
from numpy.typing import ArrayLike
from pydantic import Field, field_validator

from .._checks import MAX_WEIGHT
from .._fields import Angle, FileModel, show, sized
from ..arm import SerialArm
from ..exceptions import LynxQPError, TaskFileError
from ..qp import AdaptiveDamping, GuideTask, PostureTask, QPController
from ..qp.damping import MAX_DAMPING
from ..qp.solvers import available_solvers
from ..qp.tasks import MAX_GAIN
from .base import Controller, ControllerOptions, FloatArray


class QPStepController(Controller):
    """lynx-qp's QPController (damping, hard velocity and position limits) with the same
    weights; closed loop through `track`, open loop through `solve`. Options (damping,
    solver, position_gain, ddq_max, posture, rest, guide, frame, scaling) go to QPController."""

    name = "qp"

    def __init__(
        self,
        robot: SerialArm,
        dt: float,
        weights: ArrayLike,
        closed_loop: bool,
        gain: float,
        **options: Any,
    ) -> None:
        super().__init__(robot, dt, weights, closed_loop, gain)
        self.qp = QPController(robot, dt, weights=self.weights, tracking_gain=self.gain, **options)

    def step(self, q: FloatArray, target: FloatArray, twist_ff: FloatArray) -> tuple[FloatArray, str]:
        if self.closed_loop:
            solution = self.qp.track(q, target, twist_ff)
        else:
            solution = self.qp.solve(q, twist_ff[:3], twist_ff[3:])
        return solution.dq, solution.label

    def reset(self) -> None:
        self.qp.reset()


class AdaptiveDampingModel(FileModel):
    """lambda rising from `floor` to `lambda_max` as sigma_min falls below `threshold`; a key
    left out takes AdaptiveDamping's own default (the one definition)."""

    threshold: Annotated[float, Field(ge=0, le=MAX_DAMPING)] | None = None
    lambda_max: Annotated[float, Field(ge=0, le=MAX_DAMPING)] | None = None
    floor: Annotated[float, Field(ge=0, le=MAX_DAMPING)] | None = None


class PostureModel(FileModel):
    """A PostureTask: pull toward `q` [rad] with `weight` and `gain` [1/s] (left out: its defaults)."""

    q: list[Angle]
    weight: Annotated[float, Field(ge=0, le=MAX_WEIGHT)] | None = None
    gain: Annotated[float, Field(ge=0, le=MAX_GAIN)] | None = None


class GuideModel(FileModel):
    """A GuideTask's parameters (left out: its defaults): weight, gain [1/s] > 0, release <=
    engage [m], follow."""

    weight: Annotated[float, Field(gt=0, le=MAX_WEIGHT)] | None = None
    gain: Annotated[float, Field(gt=0, le=MAX_GAIN)] | None = None
    release: Annotated[float, Field(ge=0, le=1.0)] | None = None
    engage: Annotated[float, Field(ge=0, le=1.0)] | None = None
    follow: bool | None = None


class QPOptions(ControllerOptions):
    """qp: damping (a constant lambda, 'adaptive' or AdaptiveDamping's keys), solver,
    position_gain, rest (false: off; left out: the zero configuration clipped into the
    limits), guide (true, false or GuideTask's keys), frame, posture, scaling (least_squares, or
    direction: a command beyond the limits is scaled along its direction); and limits.ddq_max.
    A key left out takes QPController's default."""

    type: Literal["qp"] = "qp"
    damping: Any = None
    solver: str | None = None
    position_gain: Annotated[float, Field(gt=0, le=1)] | None = None
    rest: list[Angle] | Literal[False] | None = None
    guide: bool | GuideModel | None = None  # None: the library's default (on)
    frame: Literal["base", "tool"] | None = None
    posture: PostureModel | None = None
    scaling: Literal["least_squares", "direction"] | None = None

    accelerations: ClassVar[bool] = True

    @field_validator("guide", mode="before")
    @classmethod
    def _guide_given(cls, value: Any) -> Any:
        """Absent means the library's default; written, it must be true, false or a mapping of
        GuideModel's keys (not null)."""
        if isinstance(value, dict):
            accepted = list(GuideModel.model_fields)
            for key in value:
                if key not in accepted:
                    raise ValueError(f"unknown key {key!r}; accepted keys: {accepted}")
            return GuideModel(**value)
        if not isinstance(value, bool):
            raise ValueError(
                f"must be true, false or a mapping with keys {list(GuideModel.model_fields)}; got {show(value)}"
            )
        return value

    @field_validator("rest", mode="before")
    @classmethod
    def _rest_given(cls, value: Any) -> Any:
        """false (no rest pull) or a list of angles; absent: the library's default."""
        if value is False or isinstance(value, list):
            return value
        raise ValueError(
            f"must be false (no rest pull) or a list of joint angles [rad], one per joint; got {show(value)}"
        )

    @field_validator("solver")
    @classmethod
    def _known_solver(cls, value: str | None) -> str | None:
        if value is not None and value not in available_solvers():
            raise ValueError(f"must be one of {available_solvers()}")
        return value

    @field_validator("damping", mode="before")
    @classmethod
    def _damping(cls, value: Any) -> Any:
        """A number >= 0 (constant lambda), 'adaptive', or a mapping of AdaptiveDampingModel's keys."""
        if value is None or value == "adaptive":
            return value
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if not (math.isfinite(value) and 0 <= value <= MAX_DAMPING):
                raise ValueError(f"must be a finite number from 0 to {MAX_DAMPING:g}; got {value!r}")
            return float(value)
        if isinstance(value, dict):
            accepted = list(AdaptiveDampingModel.model_fields)
            for key, entry in value.items():
                if key not in accepted:
                    raise ValueError(f"unknown key {key!r}; accepted keys: {accepted}")
                if isinstance(entry, bool) or not isinstance(entry, (int, float)) or not 0 <= entry <= MAX_DAMPING:
                    raise ValueError(f"{key}: must be a finite number from 0 to {MAX_DAMPING:g}; got {entry!r}")
            return AdaptiveDampingModel(**value)
        raise ValueError(
            f"must be a number >= 0 (constant lambda), 'adaptive' or a mapping with keys "
            f"{list(AdaptiveDampingModel.model_fields)}; got {show(value)}"
        )

    def factory_options(self, robot: SerialArm, source: str) -> dict[str, Any]:
        options: dict[str, Any] = {}
        if self.rest is None:  # the zero configuration, clipped into the limits
            options["rest"] = np.clip(np.zeros(robot.n), robot.q_min, robot.q_max)
        elif self.rest is not False:
            options["rest"] = sized(source, "controller.rest", self.rest, (robot.n,), "[rad]")
        if isinstance(self.damping, AdaptiveDampingModel):
            options["damping"] = AdaptiveDamping(**self.damping.model_dump(exclude_none=True))
        elif isinstance(self.damping, float):
            options["damping"] = self.damping
        if self.solver is not None:
            options["solver"] = self.solver
        if self.position_gain is not None:
            options["position_gain"] = self.position_gain
        if isinstance(self.guide, GuideModel):
            try:
                options["guide"] = GuideTask(**self.guide.model_dump(exclude_none=True))
            except LynxQPError as error:
                raise TaskFileError(f"{source}: controller.guide: {error}") from None
        elif self.guide is not None:
            options["guide"] = self.guide
        if self.frame is not None:
            options["frame"] = self.frame
        if self.scaling is not None:
            if self.scaling == "direction" and self.solver not in (None, "compiled"):
                raise TaskFileError(
                    f"{source}: controller.scaling: 'direction' is solved by the compiled step alone; "
                    f"controller.solver is {self.solver!r} (leave it out or write compiled)"
                )
            options["scaling"] = self.scaling
        if self.posture is not None:
            q_rest = sized(source, "controller.posture.q", self.posture.q, (robot.n,), "[rad]")
            options["posture"] = PostureTask(q_rest, **self.posture.model_dump(exclude_none=True, exclude={"q"}))
        return options

    def notes(self) -> list[str]:
        if isinstance(self.damping, float) and self.rest is not False:
            return [
                "note: controller.damping: with a constant damping the rest pull is off (it acts near singularities, "
                "which only the adaptive damping measures); write damping: adaptive to keep it, or rest: false"
            ]
        return []
