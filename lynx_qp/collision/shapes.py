"""Collision shapes: obstacles (sphere, box, capsule, cylinder, half-space) and the links'
capsules, each checked once and packed into a row of floats that the compiled distance kernels
(collision/distance.py) read.

A shape's row (SHAPE_SIZE,): [kind, R (9, row-major), p (3), size (3), p1 (3), offset]:
sphere: p the center, size[0] the radius; capsule: the segment p -> p1, size[0] the radius;
box: pose (R, p), size the half extents; cylinder: pose (R, p), its axis R's z, size[0] the
radius, size[1] the half length; half-space: p1 the unit normal n, offset the plane's offset,
n . x >= offset the free side. All in metres, the base frame.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import as_float_array, as_pose, check_finite
from ..exceptions import InvalidInputError

FloatArray = NDArray[np.float64]
SPHERE, CAPSULE, BOX, CYLINDER, HALFSPACE = 1, 2, 3, 4, 5
SHAPE_SIZE = 20
ROTATION, POSITION, SIZE, SECOND, OFFSET = 1, 10, 13, 16, 19
"""Where a shape row's parts start."""
MAX_SIZE = 1e3
"""[m]: the largest radius, extent or distance from the base a shape may have."""


def _vector(name: str, value: ArrayLike) -> FloatArray:
    array = as_float_array(name, value)
    if array.shape != (3,):
        raise InvalidInputError(f"{name} must have shape (3,) [m]; got shape {array.shape}")
    check_finite(name, array)
    if np.max(np.abs(array)) > MAX_SIZE:
        raise InvalidInputError(f"{name} must be within {MAX_SIZE:g} m of the base on each axis; got {array.tolist()}")
    return array.copy()


def _length(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise InvalidInputError(f"{name} must be a number [m]; got {value!r}")
    length = float(value)
    if not 0.0 < length <= MAX_SIZE:
        raise InvalidInputError(f"{name} must be > 0 and at most {MAX_SIZE:g} m; got {value!r}")
    return length


class Shape:
    """A convex shape in the base frame; `row` its packed form (SHAPE_SIZE,). Built once: its
    attributes refuse assignment and its arrays are read-only (the row is made from them)."""

    kind: int
    row: FloatArray

    def __setattr__(self, name: str, value: object) -> None:
        if "row" in self.__dict__:
            raise InvalidInputError(
                f"{type(self).__name__}.{name} cannot be assigned: a shape is built once; make a new one"
            )
        if isinstance(value, np.ndarray):
            value.flags.writeable = False
        super().__setattr__(name, value)

    def _pack(self, R: FloatArray, p: FloatArray, size: ArrayLike, second: ArrayLike, offset: float) -> None:
        row = np.zeros(SHAPE_SIZE)
        row[0] = self.kind
        row[ROTATION : ROTATION + 9] = R.reshape(9)
        row[POSITION : POSITION + 3] = p
        row[SIZE : SIZE + 3] = size
        row[SECOND : SECOND + 3] = second
        row[OFFSET] = offset
        row.flags.writeable = False
        self.row = row


class Sphere(Shape):
    """A sphere: center (3,) [m], radius [m]."""

    kind = SPHERE

    def __init__(self, center: ArrayLike, radius: float) -> None:
        self.center = _vector("center", center)
        self.radius = _length("radius", radius)
        self._pack(np.eye(3), self.center, (self.radius, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0)

    def __repr__(self) -> str:
        return f"Sphere(center={self.center.tolist()}, radius={self.radius})"


class Capsule(Shape):
    """A capsule: the points within `radius` [m] of the segment p0 -> p1 (3,) [m]."""

    kind = CAPSULE

    def __init__(self, p0: ArrayLike, p1: ArrayLike, radius: float) -> None:
        self.p0 = _vector("p0", p0)
        self.p1 = _vector("p1", p1)
        self.radius = _length("radius", radius)
        self._pack(np.eye(3), self.p0, (self.radius, 0.0, 0.0), self.p1, 0.0)

    def __repr__(self) -> str:
        return f"Capsule(p0={self.p0.tolist()}, p1={self.p1.tolist()}, radius={self.radius})"


class Box(Shape):
    """A box: pose (4, 4) (its center and axes), half_extents (3,) [m] along its own axes."""

    kind = BOX

    def __init__(self, pose: ArrayLike, half_extents: ArrayLike) -> None:
        self.pose = as_pose("pose", pose).copy()
        extents = _vector("half_extents", half_extents)
        if not np.all(extents > 0.0):
            raise InvalidInputError(f"half_extents must all be > 0 [m]; got {extents.tolist()}")
        self.half_extents = extents
        self._pack(self.pose[:3, :3], self.pose[:3, 3], extents, (0.0, 0.0, 0.0), 0.0)

    def __repr__(self) -> str:
        return f"Box(center={self.pose[:3, 3].tolist()}, half_extents={self.half_extents.tolist()})"


class Cylinder(Shape):
    """A cylinder: pose (4, 4) (its center; its axis the pose's z), radius and half_length [m]."""

    kind = CYLINDER

    def __init__(self, pose: ArrayLike, radius: float, half_length: float) -> None:
        self.pose = as_pose("pose", pose).copy()
        self.radius = _length("radius", radius)
        self.half_length = _length("half_length", half_length)
        self._pack(self.pose[:3, :3], self.pose[:3, 3], (self.radius, self.half_length, 0.0), (0.0, 0.0, 0.0), 0.0)

    def __repr__(self) -> str:
        return f"Cylinder(center={self.pose[:3, 3].tolist()}, radius={self.radius}, half_length={self.half_length})"


class HalfSpace(Shape):
    """The half-space n . x <= offset (a table or a floor): normal (3,) (normalised here) points
    to the free side, n . x >= offset; offset [m]."""

    kind = HALFSPACE

    def __init__(self, normal: ArrayLike, offset: float) -> None:
        n = as_float_array("normal", normal)
        if n.shape != (3,):
            raise InvalidInputError(f"normal must have shape (3,); got shape {n.shape}")
        check_finite("normal", n)
        length = float(np.linalg.norm(n))
        if length < 1e-9:
            raise InvalidInputError(f"normal must not be zero; got {n.tolist()}")
        if isinstance(offset, bool) or not isinstance(offset, (int, float, np.floating, np.integer)):
            raise InvalidInputError(f"offset must be a number [m]; got {offset!r}")
        if not abs(float(offset)) <= MAX_SIZE:
            raise InvalidInputError(f"offset must be within {MAX_SIZE:g} m of 0; got {offset!r}")
        self.normal = n / length
        self.offset = float(offset)
        self._pack(np.eye(3), self.normal * self.offset, (0.0, 0.0, 0.0), self.normal, self.offset)

    def __repr__(self) -> str:
        return f"HalfSpace(normal={self.normal.tolist()}, offset={self.offset})"
