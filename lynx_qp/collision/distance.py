"""Signed distances and witness points between a capsule (a link) and a convex shape, compiled.

`segment_distance(row, a, b, radius, pa, pb, normal)`: the signed distance [m] between the
capsule of segment a -> b and `radius` and the shape of `row` (collision/shapes.py), negative
when they overlap (minus the depth along `normal`); pa on the capsule's surface, pb on the
shape's, normal (3,) the unit normal at pb out of the shape (toward the capsule). Sphere,
capsule and half-space pairs are closed forms; box and cylinder pairs minimise the point's
signed distance along the segment (convex in t: a golden-section search to 3e-13 in t, the
ends compared). `point_distance` is the signed distance of one point.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._jit import R1, W1, f8, njit
from .shapes import BOX, CAPSULE, HALFSPACE, OFFSET, POSITION, ROTATION, SECOND, SHAPE_SIZE, SIZE, SPHERE, Shape

FloatArray = NDArray[np.float64]
GOLDEN_STEPS = 60
"""Golden-section steps on [0, 1] (0.618^60 = 3e-13 in t)."""


def _closest_on_segment(p: FloatArray, q: FloatArray, x: FloatArray) -> float:
    """t in [0, 1] of the point of segment p -> q nearest to x."""
    dd, dx = 0.0, 0.0
    for i in range(3):
        d = q[i] - p[i]
        dd += d * d
        dx += d * (x[i] - p[i])
    if dd <= 0.0:
        return 0.0
    return min(max(dx / dd, 0.0), 1.0)


_closest_on_segment = njit(R1, R1, R1)(_closest_on_segment)


def _segments(a: FloatArray, b: FloatArray, c: FloatArray, e: FloatArray) -> tuple[float, float]:
    """(s, t): parameters of the closest points a + s (b - a) and c + t (e - c) of two segments
    (a point each where one is degenerate; the smallest s where they are parallel)."""
    d1, d2, r = np.empty(3), np.empty(3), np.empty(3)
    for i in range(3):
        d1[i], d2[i], r[i] = b[i] - a[i], e[i] - c[i], a[i] - c[i]
    A, E, F, B, C = 0.0, 0.0, 0.0, 0.0, 0.0
    for i in range(3):
        A += d1[i] * d1[i]
        E += d2[i] * d2[i]
        F += d2[i] * r[i]
        B += d1[i] * d2[i]
        C += d1[i] * r[i]
    tiny = 1e-30
    if A <= tiny and E <= tiny:
        return 0.0, 0.0
    if A <= tiny:
        return 0.0, min(max(F / E, 0.0), 1.0)
    if E <= tiny:
        return min(max(-C / A, 0.0), 1.0), 0.0
    denominator = A * E - B * B
    s = min(max((B * F - C * E) / denominator, 0.0), 1.0) if denominator > 1e-14 * A * E else 0.0
    t = (B * s + F) / E
    if t < 0.0:
        t, s = 0.0, min(max(-C / A, 0.0), 1.0)
    elif t > 1.0:
        t, s = 1.0, min(max((B - C) / A, 0.0), 1.0)
    return s, t


_segments = njit(R1, R1, R1, R1)(_segments)


def point_distance(row: FloatArray, x: FloatArray, closest: FloatArray, normal: FloatArray) -> float:
    """Signed distance [m] of point x (3,) to the shape of `row` (negative inside); closest
    (3,) receives the nearest point of its surface, normal (3,) the unit outward normal there."""
    kind = int(row[0])
    p = row[POSITION : POSITION + 3]
    if kind == SPHERE or kind == CAPSULE:
        centre = np.empty(3)
        t = _closest_on_segment(p, row[SECOND : SECOND + 3], x) if kind == CAPSULE else 0.0
        length = 0.0
        for i in range(3):
            centre[i] = p[i] + t * (row[SECOND + i] - p[i]) if kind == CAPSULE else p[i]
            length += (x[i] - centre[i]) ** 2
        length = math.sqrt(length)
        for i in range(3):
            normal[i] = (x[i] - centre[i]) / length if length > 0.0 else (1.0 if i == 2 else 0.0)
            closest[i] = centre[i] + row[SIZE] * normal[i]
        return length - row[SIZE]
    if kind == HALFSPACE:
        d = -row[OFFSET]
        for i in range(3):
            d += row[SECOND + i] * x[i]
        for i in range(3):
            normal[i] = row[SECOND + i]
            closest[i] = x[i] - d * normal[i]
        return d
    R = row[ROTATION : ROTATION + 9]
    u = np.empty(3)  # x in the shape's own axes
    for i in range(3):
        u[i] = R[i] * (x[0] - p[0]) + R[3 + i] * (x[1] - p[1]) + R[6 + i] * (x[2] - p[2])
    c = u.copy()  # the nearest surface point, in those axes
    m = np.zeros(3)  # the outward normal there
    if kind == BOX:
        outside = False
        for i in range(3):
            if abs(u[i]) > row[SIZE + i]:
                outside = True
                c[i] = min(max(u[i], -row[SIZE + i]), row[SIZE + i])
        if outside:
            length = math.sqrt((u[0] - c[0]) ** 2 + (u[1] - c[1]) ** 2 + (u[2] - c[2]) ** 2)
            for i in range(3):
                m[i] = (u[i] - c[i]) / length
            d = length
        else:  # inside: out through the nearest face
            k, d = 0, -math.inf
            for i in range(3):
                if abs(u[i]) - row[SIZE + i] > d:
                    k, d = i, abs(u[i]) - row[SIZE + i]
            side = 1.0 if u[k] >= 0.0 else -1.0
            c[k] = side * row[SIZE + k]
            m[k] = side
    else:  # CYLINDER: radius size[0], half length size[1], axis z
        radius, half = row[SIZE], row[SIZE + 1]
        rho = math.sqrt(u[0] * u[0] + u[1] * u[1])
        ex, ey = (u[0] / rho, u[1] / rho) if rho > 0.0 else (1.0, 0.0)
        dr, dz = rho - radius, abs(u[2]) - half
        side = 1.0 if u[2] >= 0.0 else -1.0
        if dr > 0.0 or dz > 0.0:
            if dr > 0.0:
                c[0], c[1] = ex * radius, ey * radius
            if dz > 0.0:
                c[2] = side * half
            length = math.sqrt((u[0] - c[0]) ** 2 + (u[1] - c[1]) ** 2 + (u[2] - c[2]) ** 2)
            for i in range(3):
                m[i] = (u[i] - c[i]) / length
            d = length
        elif dr > dz:  # inside, nearer the side wall
            c[0], c[1] = ex * radius, ey * radius
            m[0], m[1] = ex, ey
            d = dr
        else:  # inside, nearer an end cap
            c[2] = side * half
            m[2] = side
            d = dz
    for i in range(3):
        closest[i] = p[i] + R[3 * i] * c[0] + R[3 * i + 1] * c[1] + R[3 * i + 2] * c[2]
        normal[i] = R[3 * i] * m[0] + R[3 * i + 1] * m[1] + R[3 * i + 2] * m[2]
    return d


point_distance = njit(R1, R1, W1, W1)(point_distance)


def segment_distance(
    row: FloatArray, a: FloatArray, b: FloatArray, radius: float, pa: FloatArray, pb: FloatArray, normal: FloatArray
) -> float:
    """The signed distance [m] between the capsule a -> b of `radius` and the shape of `row`,
    its witness points pa (on the capsule), pb (on the shape) and the normal at pb (see the
    module docstring)."""
    kind = int(row[0])
    x = np.empty(3)
    if kind == SPHERE or kind == CAPSULE:
        centre = np.empty(3)
        p = row[POSITION : POSITION + 3]
        if kind == CAPSULE:
            s, t = _segments(a, b, p, row[SECOND : SECOND + 3])
        else:
            s, t = _closest_on_segment(a, b, p), 0.0
        for i in range(3):
            x[i] = a[i] + s * (b[i] - a[i])
            centre[i] = p[i] + t * (row[SECOND + i] - p[i]) if kind == CAPSULE else p[i]
        sphere = np.zeros(SHAPE_SIZE)  # the shape's nearest sphere: centre, its radius
        sphere[0] = SPHERE
        for i in range(3):
            sphere[POSITION + i] = centre[i]
        sphere[SIZE] = row[SIZE]
        d = point_distance(sphere, x, pb, normal)
    elif kind == HALFSPACE:
        da, db = -row[OFFSET], -row[OFFSET]
        for i in range(3):
            da += row[SECOND + i] * a[i]
            db += row[SECOND + i] * b[i]
        for i in range(3):
            x[i] = a[i] if da <= db else b[i]
        d = point_distance(row, x, pb, normal)
    else:  # BOX, CYLINDER: the point's signed distance is convex along the segment
        scratch, m = np.empty(3), np.empty(3)
        g = (math.sqrt(5.0) - 1.0) / 2.0
        lo, hi = 0.0, 1.0
        t1, t2 = hi - g, lo + g
        f1 = point_distance(row, _along(a, b, t1, x), scratch, m)
        f2 = point_distance(row, _along(a, b, t2, x), scratch, m)
        for _ in range(GOLDEN_STEPS):
            if f1 <= f2:
                hi, t2, f2 = t2, t1, f1
                t1 = hi - g * (hi - lo)
                f1 = point_distance(row, _along(a, b, t1, x), scratch, m)
            else:
                lo, t1, f1 = t1, t2, f2
                t2 = lo + g * (hi - lo)
                f2 = point_distance(row, _along(a, b, t2, x), scratch, m)
        best_t = 0.5 * (lo + hi)
        best = point_distance(row, _along(a, b, best_t, x), scratch, m)
        for end in (0.0, 1.0):
            value = point_distance(row, _along(a, b, end, x), scratch, m)
            if value < best:
                best, best_t = value, end
        d = point_distance(row, _along(a, b, best_t, x), pb, normal)
    for i in range(3):
        pa[i] = x[i] - radius * normal[i]
    return d - radius


def _along(a: FloatArray, b: FloatArray, t: float, out: FloatArray) -> FloatArray:
    """out = a + t (b - a); out."""
    for i in range(3):
        out[i] = a[i] + t * (b[i] - a[i])
    return out


_along = njit(R1, R1, f8, W1)(_along)
segment_distance = njit(R1, R1, R1, f8, W1, W1, W1)(segment_distance)


def capsule_distance(
    shape: Shape, p0: ArrayLike, p1: ArrayLike, radius: float
) -> tuple[float, FloatArray, FloatArray, FloatArray]:
    """(signed distance [m], the capsule's witness point (3,), the shape's (3,), the unit normal
    (3,) at the shape's out of it) between the capsule p0 -> p1 of `radius` [m] and `shape`."""
    a = np.asarray(p0, dtype=np.float64)
    b = np.asarray(p1, dtype=np.float64)
    pa, pb, normal = np.empty(3), np.empty(3), np.empty(3)
    d = segment_distance(shape.row, a, b, float(radius), pa, pb, normal)
    return d, pa, pb, normal
