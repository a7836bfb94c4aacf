"""The Lynx (Lynxmotion AL5D as in UPenn MEAM520): DH table, limits, joint points, closed forms."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .arm import DEFAULT_DQ_MAX, SerialArm
from .kinematics import BATCH_CHUNK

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

ARM_FILE = Path(__file__).with_name("arms") / "lynx.yaml"
"""The Lynx written as an arm file: a template for describing another arm."""

_L45 = L4 + L5
_HALF_PI = math.pi / 2


class LynxArm(SerialArm):
    """The Lynx: a SerialArm whose batched end-effector path is closed form (1.6x the DH chain).

    The arm is planar but for the base yaw q0: q1, q2, q3 pitch in the vertical plane at
    angles (from the vertical) psi1 = q1, psi2 = q1 + q2 + pi/2, psi3 = psi2 + q3 of the
    upper arm, forearm and approach axis; q4 rolls about the approach axis.
    """

    def _batch_fk_jacobian(self, batch: FloatArray) -> tuple[FloatArray, FloatArray]:
        count = batch.shape[0]
        T = np.empty((count, 4, 4))
        J = np.empty((count, 6, 5))
        flat_T, flat_J = T.reshape(count, 16), J.reshape(count, 30)
        # Chunks keep the ~60 temporaries in cache: about twice as fast as one pass at N = 1e5.
        for start in range(0, count, BATCH_CHUNK):
            rows = slice(start, start + BATCH_CHUNK)
            entries = _pose_jacobian_entries(batch[rows].T, np.sin, np.cos)
            for k in range(16):
                flat_T[rows, k] = entries[k]
            for k in range(30):
                flat_J[rows, k] = entries[16 + k]
        return T, J


def _pose_jacobian_entries(q: Any, sin: Any, cos: Any) -> list[Any]:
    """The 16 entries of the end-effector pose then the 30 of its Jacobian, row by row.

    Written for q as a (5, N) array with numpy's sin and cos (or 5 floats with math's).
    """
    q0, q1, q2, q3, q4 = q
    c0, s0 = cos(q0), sin(q0)
    psi2 = q1 + q2 + _HALF_PI
    psi3 = psi2 + q3
    s1, c1 = sin(q1), cos(q1)
    s2, c2 = sin(psi2), cos(psi2)
    s3, c3 = sin(psi3), cos(psi3)
    c4, s4 = cos(q4), sin(q4)
    # Radial (r) and vertical (h) reach of the chain from joint k on, in the arm plane.
    r3, h3 = _L45 * s3, _L45 * c3
    r2, h2 = L3 * s2 + r3, L3 * c2 + h3
    r1, h1 = L2 * s1 + r2, L2 * c1 + h2
    # Frame 4 axes: x4 = dir(psi3 - pi/2), y4 = -(plane normal), z4 = dir(psi3) (approach).
    x4x, x4y, x4z = -c3 * c0, -c3 * s0, s3
    zx, zy = s3 * c0, s3 * s0
    return [
        c4 * x4x + s4 * s0, c4 * s0 - s4 * x4x, zx, r1 * c0,
        c4 * x4y - s4 * c0, -s4 * x4y - c4 * c0, zy, r1 * s0,
        c4 * x4z, -s4 * x4z, c3, L1 + h1,
        0.0, 0.0, 0.0, 1.0,
        -r1 * s0, h1 * c0, h2 * c0, h3 * c0, 0.0,
        r1 * c0, h1 * s0, h2 * s0, h3 * s0, 0.0,
        0.0, -r1, -r2, -r3, 0.0,
        0.0, -s0, -s0, -s0, zx,
        0.0, c0, c0, c0, zy,
        1.0, 0.0, 0.0, 0.0, c3,
    ]  # fmt: skip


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
