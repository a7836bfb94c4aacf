"""lynx_qp/collision/distance.py: signed distances and witness points between a link's capsule
and every obstacle shape, against MuJoCo's mj_geomDistance (an independent implementation)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from lynx_qp.collision import Box, Capsule, Cylinder, HalfSpace, Sphere, capsule_distance, point_distance
from lynx_qp.exceptions import InvalidInputError

KINDS = ("sphere", "capsule", "box", "cylinder", "halfspace")


def _random_shape(kind: str, rng: np.random.Generator) -> tuple[object, str]:
    """A shape near the origin and its MJCF geom."""
    centre = rng.uniform(-0.15, 0.15, size=3)
    R = Rotation.random(random_state=rng)
    w, x, y, z = R.as_quat(scalar_first=True)
    quat = f'quat="{w} {x} {y} {z}"'
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = R.as_matrix(), centre
    if kind == "sphere":
        r = rng.uniform(0.02, 0.1)
        return Sphere(centre, r), f'<geom type="sphere" pos="{" ".join(map(str, centre))}" size="{r}"/>'
    if kind == "capsule":
        a, b, r = centre, centre + rng.normal(scale=0.1, size=3), rng.uniform(0.01, 0.06)
        fromto = " ".join(map(str, np.r_[a, b]))
        return Capsule(a, b, r), f'<geom type="capsule" fromto="{fromto}" size="{r}"/>'
    if kind == "box":
        h = rng.uniform(0.02, 0.12, size=3)
        return Box(
            pose, h
        ), f'<geom type="box" pos="{" ".join(map(str, centre))}" {quat} size="{" ".join(map(str, h))}"/>'
    if kind == "cylinder":
        r, half = rng.uniform(0.02, 0.1), rng.uniform(0.02, 0.12)
        return Cylinder(
            pose, r, half
        ), f'<geom type="cylinder" pos="{" ".join(map(str, centre))}" {quat} size="{r} {half}"/>'
    normal = R.as_matrix()[:, 2]
    offset = float(rng.uniform(-0.1, 0.1))
    position = " ".join(map(str, normal * offset))
    return HalfSpace(normal, offset), f'<geom type="plane" pos="{position}" {quat} size="0 0 1"/>'


def _mujoco_distance(capsule_xml: str, shape_xml: str) -> float:
    xml = f"<mujoco><worldbody><body>{capsule_xml}</body><body>{shape_xml}</body></worldbody></mujoco>"
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return float(mujoco.mj_geomDistance(model, data, 0, 1, 10.0, np.zeros(6)))


@pytest.mark.parametrize("kind", KINDS)
def test_capsule_distances_equal_mujocos_and_their_witness_points_lie_on_both_surfaces(kind: str) -> None:
    rng = np.random.default_rng(KINDS.index(kind))
    signs = set()
    for _ in range(60):
        shape, shape_xml = _random_shape(kind, rng)
        a, b = rng.uniform(-0.3, 0.3, size=3), rng.uniform(-0.3, 0.3, size=3)
        radius = float(rng.uniform(0.01, 0.05))
        capsule_xml = f'<geom type="capsule" fromto="{" ".join(map(str, np.r_[a, b]))}" size="{radius}"/>'
        d, pa, pb, normal = capsule_distance(shape, a, b, radius)
        expected = _mujoco_distance(capsule_xml, shape_xml)
        if expected < 0.0 and kind in ("box", "cylinder"):
            continue  # MuJoCo's depth there is its contact's (not the signed distance); checked below
        assert d == pytest.approx(expected, abs=1e-6), (kind, d, expected)
        signs.add(d > 0)
        np.testing.assert_allclose(np.linalg.norm(normal), 1.0, atol=1e-12)
        scratch = np.empty(3)
        assert abs(point_distance(shape.row, pb, scratch, np.empty(3))) < 1e-9  # pb on the shape's surface
        t = np.clip(np.dot(pa - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
        assert np.linalg.norm(pa - (a + t * (b - a))) == pytest.approx(radius, abs=1e-9)  # pa on the capsule's
        np.testing.assert_allclose(pa - pb, d * normal, atol=1e-9)  # apart by d along the normal
    assert signs == {True, False} or kind in ("box", "cylinder"), "both apart and overlapping pairs were drawn"


@pytest.mark.parametrize("kind", ["box", "cylinder"])
def test_a_capsule_inside_a_box_or_cylinder_is_as_deep_as_its_nearest_face(kind: str) -> None:
    pose = np.eye(4)
    pose[:3, 3] = [0.1, 0.0, 0.2]
    shape = Box(pose, [0.1, 0.2, 0.3]) if kind == "box" else Cylinder(pose, 0.1, 0.3)
    a, b = np.array([0.1, -0.05, 0.2]), np.array([0.1, 0.05, 0.2])  # through the centre, along y
    d, pa, pb, normal = capsule_distance(shape, a, b, 0.01)
    assert d == pytest.approx(-0.1 - 0.01, abs=1e-12)  # the nearest face: x, 0.1 away (the radius's too)
    assert abs(normal[0]) == pytest.approx(1.0, abs=1e-12)
    assert min(abs(pb[0] - 0.0), abs(pb[0] - 0.2)) < 1e-12  # on that face
    np.testing.assert_allclose(pa - pb, d * normal, atol=1e-12)


def test_shapes_refuse_what_is_not_a_shape() -> None:
    with pytest.raises(InvalidInputError, match=r"radius must be > 0 and at most 1000 m; got -0.1"):
        Sphere([0, 0, 0], -0.1)
    with pytest.raises(InvalidInputError, match=r"center must have shape \(3,\) \[m\]; got shape \(2,\)"):
        Sphere([0, 0], 0.1)
    with pytest.raises(InvalidInputError, match="half_extents must all be > 0"):
        Box(np.eye(4), [0.1, 0.0, 0.1])
    with pytest.raises(InvalidInputError, match="normal must not be zero"):
        HalfSpace([0, 0, 0], 0.0)
    with pytest.raises(InvalidInputError, match=r"pose must be a \(4, 4\) pose"):
        Cylinder(np.eye(3), 0.1, 0.1)
    with pytest.raises(InvalidInputError, match="p1 must be finite"):
        Capsule([0, 0, 0], [0, np.nan, 0], 0.1)


def test_a_shape_is_built_once() -> None:
    """Its packed row is made from its attributes: an assignment or an in-place edit is refused."""
    sphere = Sphere([0.1, 0.0, 0.2], 0.05)
    with pytest.raises(InvalidInputError, match=r"Sphere\.radius cannot be assigned: a shape is built once"):
        sphere.radius = 0.1
    with pytest.raises(ValueError, match="read-only"):
        sphere.center[0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        sphere.row[0] = 1.0
    box = Box(np.eye(4), [0.1, 0.1, 0.1])
    with pytest.raises(ValueError, match="read-only"):
        box.pose[0, 3] = 1.0
    assert sphere.radius == 0.05 and sphere.center[0] == 0.1
