"""Configuration: a robot at q, every chain frame computed once; any frame's pose and Jacobian."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._checks import as_configuration
from .arm import SerialArm
from .exceptions import InvalidInputError
from .kinematics import frame_from_frames, frames_into

FloatArray = NDArray[np.float64]


class Configuration:
    """The kinematics of `robot` at q (n,) [rad], shared by every term of a step.

    The chain frames (n + 1, 4, 4) are computed once (one compiled call, on first use);
    `pose(frame)` and `jacobian(frame)` of any frame (None: the end effector; a name of
    robot.frame_names; a chain frame index) are derived from them on first use and cached.
    Arrays returned are read-only.
    """

    def __init__(self, robot: Any, q: ArrayLike) -> None:
        if not isinstance(robot, SerialArm):
            raise InvalidInputError(f"robot must be a SerialArm (e.g. lynx_qp.lynx()); got {type(robot).__name__}")
        self.robot = robot
        array = as_configuration("q", q, robot.n, allow_batch=False, gripper=robot.gripper)
        self.q: FloatArray = np.array(array, dtype=np.float64)
        self.q.flags.writeable = False
        self._frames: FloatArray | None = None
        self._cache: dict[object, tuple[FloatArray, FloatArray]] = {}

    @classmethod
    def of_checked(cls, robot: Any, q: FloatArray) -> Configuration:
        """A Configuration of a q (n,) float64 already checked (the controller's step): copied,
        not checked again."""
        configuration = cls.__new__(cls)
        configuration.robot = robot
        configuration.q = q.copy()
        configuration.q.flags.writeable = False
        configuration._frames = None
        configuration._cache = {}
        return configuration

    @property
    def frames(self) -> FloatArray:
        """(n + 1, 4, 4) the chain frames at q (computed on first use, once)."""
        if self._frames is None:
            frames = np.empty((self.robot.n + 1, 4, 4))
            frames_into(self.robot.chain.table, self.q, frames)
            frames.flags.writeable = False
            self._frames = frames
        return self._frames

    def pose_jacobian(self, frame: str | int | None = None) -> tuple[FloatArray, FloatArray]:
        """(pose (4, 4) in the base frame [m], geometric Jacobian (6, n) of its origin, rows
        vx vy vz then wx wy wz in the base frame) of `frame`."""
        key = frame
        cached = self._cache.get(key)
        if cached is None:
            k, X = self.robot.frame_ref(frame)
            T = np.empty((4, 4))
            J = np.empty((6, self.robot.n))
            frame_from_frames(self.robot.chain.table, self.frames, k, X, T, J)
            T.flags.writeable = False
            J.flags.writeable = False
            cached = (T, J)
            self._cache[key] = cached
        return cached

    def pose(self, frame: str | int | None = None) -> FloatArray:
        """(4, 4) pose of `frame` in the base frame [m]."""
        return self.pose_jacobian(frame)[0]

    def jacobian(self, frame: str | int | None = None) -> FloatArray:
        """(6, n) geometric Jacobian of `frame`'s origin (rows v then omega, base frame)."""
        return self.pose_jacobian(frame)[1]

    def __repr__(self) -> str:
        return f"Configuration({self.robot!r}, q={self.q.tolist()})"
