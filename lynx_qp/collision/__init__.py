"""Collision avoidance: shapes (shapes.py) and their signed distances (distance.py)."""

from .distance import capsule_distance, point_distance, segment_distance
from .shapes import Box, Capsule, Cylinder, HalfSpace, Shape, Sphere

__all__ = [
    "Box",
    "Capsule",
    "Cylinder",
    "HalfSpace",
    "Shape",
    "Sphere",
    "capsule_distance",
    "point_distance",
    "segment_distance",
]
