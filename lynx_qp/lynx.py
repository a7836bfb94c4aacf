"""The Lynx (Lynxmotion AL5D as in UPenn MEAM520): DH table, limits, joint points, joint points."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .arm import DEFAULT_DQ_MAX, SerialArm

FloatArray = NDArray[np.float64]

# Link lengths [m] (the course's 76.2, 146.05, 187.325, 34, 34 mm).
L1 = 0.0762
L2 = 0.14605
L3 = 0.187325
L4 = 0.034
L5 = 0.034

LYNX_DH = np.array(
    [
        [0.0, -math.pi / 2, L1, 0.0],
        [L2, 0.0, 0.0, -math.pi / 2],
        [L3, 0.0, 0.0, math.pi / 2],
        [0.0, -math.pi / 2, 0.0, -math.pi / 2],
        [0.0, 0.0, L4 + L5, 0.0],
    ]
)
"""Standard DH rows [a m, alpha rad, d m, theta offset rad] of the Lynx."""

LYNX_Q_MIN = np.array([-1.4, -1.2, -1.8, -1.9, -2.0])
LYNX_Q_MAX = np.array([1.4, 1.4, 1.7, 1.7, 1.5])
LYNX_JOINT_NAMES = ("base_yaw", "shoulder_pitch", "elbow_pitch", "wrist_pitch", "wrist_roll")

# The course's 6 joint points: base, shoulder, elbow, wrist, wrist-roll servo (L4 along the
# approach axis z4 from the wrist), end effector.
LYNX_POINTS: list[tuple[int, ArrayLike]] = [
    (0, [0, 0, 0]),
    (1, [0, 0, 0]),
    (2, [0, 0, 0]),
    (3, [0, 0, 0]),
    (4, [0, 0, L4]),
    (5, [0, 0, 0]),
]

ARMS = Path(__file__).with_name("arms")
ARM_FILE = ARMS / "lynx.yaml"
"""The Lynx written as an arm file: a template for describing another arm."""
URDF_FILE = ARMS / "lynx.urdf"
"""The Lynx as a URDF, generated from its DH table (lynx_qp.robots.export)."""
MJCF_FILE = ARMS / "lynx.xml"
"""The Lynx as an MJCF, generated from its DH table (lynx_qp.robots.export)."""


class LynxArm(SerialArm):
    """The Lynx: a SerialArm of the LYNX.md DH table, with the course's six joint points.

    The arm is planar but for the base yaw q0: q1, q2, q3 pitch in the vertical plane and
    q4 rolls about the approach axis. Its kinematics is the chain of every arm (one kernel).
    q may carry the course's 6th entry, the gripper opening, which the chain ignores.
    """

    gripper = True


def lynx(dq_max: ArrayLike = DEFAULT_DQ_MAX) -> LynxArm:
    """The Lynx arm in SI units: 5 joints, LYNX.md limits, joint speed limit dq_max [rad/s].

    dq_max: a scalar or (5,) joint velocity limit [rad/s], default 2.0 for every joint.
    """
    return LynxArm(
        LYNX_DH,
        LYNX_Q_MIN,
        LYNX_Q_MAX,
        dq_max,
        name="lynx",
        joint_names=LYNX_JOINT_NAMES,
        points=LYNX_POINTS,
    )
