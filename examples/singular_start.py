"""Start at the course's singular q = [0, 0, -pi/2, 0, 0] and ask for 0.05 m/s in a lost direction.

Prints, for the exact singular q and small offsets from it, the peak joint speed [rad/s] that
the course's pinv IK asks for and the one the QP controller returns (within dq_max = 2 rad/s).
Run: python examples/singular_start.py
"""

from __future__ import annotations

import numpy as np

import lynx_qp as lq

SINGULAR_Q = np.array([0.0, 0.0, -np.pi / 2, 0.0, 0.0])
LOST_DIRECTION = np.array([0.0, 0.05, 0.0])  # sideways [m/s]: base yaw cannot move a point on its axis
OFFSETS = [0.0, 1e-6, 1e-4, 1e-3, 1e-2]  # added to the shoulder angle q1 [rad]


def peak_speeds() -> list[tuple[float, float, float]]:
    """(offset [rad], pinv peak |dq| [rad/s], QP peak |dq| [rad/s]) for each offset."""
    robot = lq.lynx()
    controller = lq.QPController(robot, dt=0.01)
    rows = []
    for offset in OFFSETS:
        q = SINGULAR_Q + np.array([0.0, offset, 0.0, 0.0, 0.0])
        pinv = lq.ik_velocity(robot, q, LOST_DIRECTION, [np.nan] * 3)
        qp = controller.solve(q, LOST_DIRECTION).dq
        rows.append((offset, float(np.abs(pinv).max()), float(np.abs(qp).max())))
    return rows


def main() -> None:
    print("offset of q1 [rad] | pinv peak |dq| [rad/s] | QP peak |dq| [rad/s] (limit 2.0)")
    for offset, pinv, qp in peak_speeds():
        print(f"{offset:18.0e} | {pinv:23.4g} | {qp:.4g}")


if __name__ == "__main__":
    main()
