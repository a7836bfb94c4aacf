"""Serial-chain maths, compiled: frames, points, poses and geometric Jacobians of any chain.

One representation serves every arm (a DH table, a URDF, an MJCF): per joint i a fixed
placement P_i (4, 4) from the moving frame of joint i - 1 (the base for i = 0) to joint i's
frame, a unit axis a_i in that frame and a type (revolute: a turn q_i [rad] about a_i;
prismatic: a shift q_i [m] along a_i); a last placement P_n from the moving frame of the last
joint to the end effector. So

    T_ee(q) = P_0 M_0(q_0) P_1 M_1(q_1) ... P_{n-1} M_{n-1}(q_{n-1}) P_n.

"Frame k" below is joint k's frame before its own motion, F_k = P_0 M_0 ... M_{k-1} P_k
(frame n: the end effector): a point fixed in frame k is moved by joints 0..k-1 only. For a DH
arm, frame k is the DH frame k. The chain is packed into one table (n + 1, 16), row i =
[P_i rotation row-major (9), P_i translation (3) [m], a_i (3), 1.0 if prismatic else 0.0];
the kernels below read only that table.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._jit import R1, R2, R3, W2, W3, W4, i8, njit
from .exceptions import InvalidInputError

FloatArray = NDArray[np.float64]

ROTATION, TRANSLATION, AXIS, PRISMATIC = slice(0, 9), slice(9, 12), slice(12, 15), 15
"""Columns of a chain table row."""


def dh_transform(a: float, alpha: float, d: float, theta: float) -> FloatArray:
    """One DH link transform A = Rz(theta) Tz(d) Tx(a) Rx(alpha), (4, 4)."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


@dataclass(frozen=True)
class Chain:
    """A serial chain: placements (n + 1, 4, 4), unit axes (n, 3), prismatic flags (n,).

    Build it with `Chain.make` (checks and normalises) or `Chain.from_dh`; `table` is the
    packed form the kernels read (read-only).
    """

    placements: FloatArray
    axes: FloatArray
    prismatic: NDArray[np.bool_]
    table: FloatArray

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.axes.shape[0])

    @classmethod
    def make(cls, placements: ArrayLike, axes: ArrayLike, prismatic: ArrayLike) -> Chain:
        """A chain from placements (n + 1, 4, 4), axes (n, 3) (normalised here) and flags (n,)."""
        P = np.array(placements, dtype=np.float64)
        A = np.array(axes, dtype=np.float64).reshape(-1, 3)
        kinds = np.array(prismatic, dtype=bool).reshape(-1)
        n = A.shape[0]
        if P.shape != (n + 1, 4, 4) or kinds.shape != (n,) or n < 1:
            raise InvalidInputError(
                f"a chain of n >= 1 joints needs placements (n + 1, 4, 4), axes (n, 3), flags (n,); "
                f"got {P.shape}, {A.shape}, {kinds.shape}"
            )
        if not (np.all(np.isfinite(P)) and np.all(np.isfinite(A))):
            raise InvalidInputError("a chain's placements and axes must be finite")
        lengths = np.linalg.norm(A, axis=1)
        if not np.all(lengths > 1e-12):
            i = int(np.argmin(lengths))
            raise InvalidInputError(f"joint axes must be non-zero; axis {i} is {A[i].tolist()}")
        A = A / lengths[:, None]
        table = np.zeros((n + 1, 16))
        table[:, ROTATION] = P[:, :3, :3].reshape(n + 1, 9)
        table[:, TRANSLATION] = P[:, :3, 3]
        table[:n, AXIS] = A
        table[:n, PRISMATIC] = kinds
        for array in (P, A, kinds, table):
            array.flags.writeable = False
        return cls(P, A, kinds, table)

    @classmethod
    def from_dh(cls, dh: ArrayLike) -> Chain:
        """The chain of a standard DH table (n, 4) [a m, alpha rad, d m, theta offset rad].

        A_i = Rz(q_i) L_i with L_i = Rz(offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i), so P_0 = I,
        P_i = L_{i-1}, axes z, all revolute: chain frame k is DH frame k.
        """
        table = np.asarray(dh, dtype=np.float64)
        n = table.shape[0]
        placements = np.empty((n + 1, 4, 4))
        placements[0] = np.eye(4)
        for i, (a, alpha, d, offset) in enumerate(table):
            placements[i + 1] = dh_transform(a, alpha, d, offset)
        return cls.make(placements, np.tile([0.0, 0.0, 1.0], (n, 1)), np.zeros(n, dtype=bool))


# -- compiled kernels ------------------------------------------------------------------------


def frame_pose_jacobian_into(
    table: FloatArray, q: FloatArray, frame: int, offset: FloatArray, T: FloatArray, J: FloatArray, work: FloatArray
) -> None:
    """Pose T (4, 4) of the point at `offset` (3,) [m] in chain frame `frame` (0..n), with
    frame's rotation, and its geometric Jacobian J (6, n), for one q (n,); written in place.

    Column i < frame: revolute [w_i x (p - o_i); w_i], prismatic [w_i; 0], with w_i, o_i joint
    i's world axis and origin; columns i >= frame are zero. Rows vx vy vz, wx wy wz, base frame.
    work: (8, 3) scratch (its contents are overwritten), so that a batch allocates nothing.
    """
    n = table.shape[0] - 1
    R = work[0:3]  # the moving frame of the last joint passed (the base at first)
    S = work[3:6]  # frame i: R P_i
    o = work[6]
    s = work[7]
    for r in range(3):
        o[r] = 0.0
        for c in range(3):
            R[r, c] = 1.0 if r == c else 0.0
    for i in range(frame + 1):
        for r in range(3):
            for c in range(3):
                S[r, c] = R[r, 0] * table[i, c] + R[r, 1] * table[i, 3 + c] + R[r, 2] * table[i, 6 + c]
            s[r] = o[r] + R[r, 0] * table[i, 9] + R[r, 1] * table[i, 10] + R[r, 2] * table[i, 11]
        if i == frame:
            break
        ax, ay, az = table[i, 12], table[i, 13], table[i, 14]
        wx = S[0, 0] * ax + S[0, 1] * ay + S[0, 2] * az
        wy = S[1, 0] * ax + S[1, 1] * ay + S[1, 2] * az
        wz = S[2, 0] * ax + S[2, 1] * ay + S[2, 2] * az
        J[3, i], J[4, i], J[5, i] = wx, wy, wz
        if table[i, 15] != 0.0:  # prismatic: shift along w
            J[0, i], J[1, i], J[2, i] = s[0], s[1], s[2]  # origin kept here until p is known
            for r in range(3):
                o[r] = s[r] + q[i] * J[3 + r, i]
                for c in range(3):
                    R[r, c] = S[r, c]
        elif ax == 0.0 and ay == 0.0 and az == 1.0:  # revolute about the frame's own z (DH, most URDFs)
            J[0, i], J[1, i], J[2, i] = s[0], s[1], s[2]
            cq, sq = np.cos(q[i]), np.sin(q[i])
            for r in range(3):
                R[r, 0] = cq * S[r, 0] + sq * S[r, 1]
                R[r, 1] = cq * S[r, 1] - sq * S[r, 0]
                R[r, 2] = S[r, 2]
                o[r] = s[r]
        else:  # revolute: Rodrigues about the world axis w, column by column
            J[0, i], J[1, i], J[2, i] = s[0], s[1], s[2]
            cq, sq = np.cos(q[i]), np.sin(q[i])
            for c in range(3):
                x, y, z = S[0, c], S[1, c], S[2, c]
                along = (1.0 - cq) * (wx * x + wy * y + wz * z)
                R[0, c] = cq * x + sq * (wy * z - wz * y) + along * wx
                R[1, c] = cq * y + sq * (wz * x - wx * z) + along * wy
                R[2, c] = cq * z + sq * (wx * y - wy * x) + along * wz
            for r in range(3):
                o[r] = s[r]
    for r in range(3):
        p = s[r] + S[r, 0] * offset[0] + S[r, 1] * offset[1] + S[r, 2] * offset[2]
        T[r, 3] = p
        o[r] = p
        for c in range(3):
            T[r, c] = S[r, c]
    T[3, 0], T[3, 1], T[3, 2], T[3, 3] = 0.0, 0.0, 0.0, 1.0
    for i in range(frame):
        wx, wy, wz = J[3, i], J[4, i], J[5, i]
        if table[i, 15] != 0.0:
            J[0, i], J[1, i], J[2, i], J[3, i], J[4, i], J[5, i] = wx, wy, wz, 0.0, 0.0, 0.0
        else:
            rx, ry, rz = o[0] - J[0, i], o[1] - J[1, i], o[2] - J[2, i]
            J[0, i] = wy * rz - wz * ry
            J[1, i] = wz * rx - wx * rz
            J[2, i] = wx * ry - wy * rx
    for i in range(frame, n):
        for r in range(6):
            J[r, i] = 0.0


frame_pose_jacobian_into = njit(R2, R1, i8, R1, W2, W2, W2)(frame_pose_jacobian_into)


def frame_pose_jacobian(
    table: FloatArray, q: FloatArray, frame: int, offset: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """As `frame_pose_jacobian_into`, returning new T (4, 4) and J (6, n): the per-step call."""
    T = np.empty((4, 4))
    J = np.empty((6, table.shape[0] - 1))
    frame_pose_jacobian_into(table, q, frame, offset, T, J, np.empty((8, 3)))
    return T, J


frame_pose_jacobian = njit(R2, R1, i8, R1)(frame_pose_jacobian)


def batch_pose_jacobian(
    table: FloatArray, Q: FloatArray, frame: int, offset: FloatArray, T: FloatArray, J: FloatArray
) -> None:
    """`frame_pose_jacobian_into` for every row of Q (N, n), into T (N, 4, 4) and J (N, 6, n).

    T may instead be (1, 4, 4), a scratch pose overwritten per row, when only J is wanted.
    """
    work = np.empty((8, 3))
    last = T.shape[0] - 1
    for k in range(Q.shape[0]):
        frame_pose_jacobian_into(table, Q[k], frame, offset, T[min(k, last)], J[k], work)


batch_pose_jacobian = njit(R2, R2, i8, R1, W3, W3)(batch_pose_jacobian)


def frames_into(table: FloatArray, q: FloatArray, F: FloatArray) -> None:
    """Poses F (n + 1, 4, 4) of chain frames 0..n in the base frame for one q (n,)."""
    n = table.shape[0] - 1
    R = np.eye(3)
    o = np.zeros(3)
    for i in range(n + 1):
        for r in range(3):
            for c in range(3):
                F[i, r, c] = R[r, 0] * table[i, c] + R[r, 1] * table[i, 3 + c] + R[r, 2] * table[i, 6 + c]
            F[i, r, 3] = o[r] + R[r, 0] * table[i, 9] + R[r, 1] * table[i, 10] + R[r, 2] * table[i, 11]
        F[i, 3, 0], F[i, 3, 1], F[i, 3, 2], F[i, 3, 3] = 0.0, 0.0, 0.0, 1.0
        if i == n:
            break
        ax, ay, az = table[i, 12], table[i, 13], table[i, 14]
        wx = F[i, 0, 0] * ax + F[i, 0, 1] * ay + F[i, 0, 2] * az
        wy = F[i, 1, 0] * ax + F[i, 1, 1] * ay + F[i, 1, 2] * az
        wz = F[i, 2, 0] * ax + F[i, 2, 1] * ay + F[i, 2, 2] * az
        if table[i, 15] != 0.0:
            o[0], o[1], o[2] = F[i, 0, 3] + q[i] * wx, F[i, 1, 3] + q[i] * wy, F[i, 2, 3] + q[i] * wz
            for r in range(3):
                for c in range(3):
                    R[r, c] = F[i, r, c]
        elif ax == 0.0 and ay == 0.0 and az == 1.0:
            cq, sq = np.cos(q[i]), np.sin(q[i])
            for r in range(3):
                R[r, 0] = cq * F[i, r, 0] + sq * F[i, r, 1]
                R[r, 1] = cq * F[i, r, 1] - sq * F[i, r, 0]
                R[r, 2] = F[i, r, 2]
            o[0], o[1], o[2] = F[i, 0, 3], F[i, 1, 3], F[i, 2, 3]
        else:
            cq, sq = np.cos(q[i]), np.sin(q[i])
            for c in range(3):
                x, y, z = F[i, 0, c], F[i, 1, c], F[i, 2, c]
                along = (1.0 - cq) * (wx * x + wy * y + wz * z)
                R[0, c] = cq * x + sq * (wy * z - wz * y) + along * wx
                R[1, c] = cq * y + sq * (wz * x - wx * z) + along * wy
                R[2, c] = cq * z + sq * (wx * y - wy * x) + along * wz
            o[0], o[1], o[2] = F[i, 0, 3], F[i, 1, 3], F[i, 2, 3]


frames_into = njit(R2, R1, W3)(frames_into)


def batch_frames(table: FloatArray, Q: FloatArray, F: FloatArray) -> None:
    """`frames_into` for every row of Q (N, n), into F (N, n + 1, 4, 4)."""
    for k in range(Q.shape[0]):
        frames_into(table, Q[k], F[k])


batch_frames = njit(R2, R2, W4)(batch_frames)


def frame_from_frames(
    table: FloatArray, F: FloatArray, frame: int, X: FloatArray, T: FloatArray, J: FloatArray
) -> None:
    """Pose T (4, 4) = F[frame] X of a frame fixed at X (4, 4) in chain frame `frame` (0..n), and
    the geometric Jacobian J (6, n) of its origin, from the chain frames F (n + 1, 4, 4) of one q
    (`frames_into`); written in place.

    Column i < frame: revolute [w_i x (p - o_i); w_i], prismatic [w_i; 0], w_i the world axis
    of joint i and o_i the origin of chain frame i; columns i >= frame are zero. Rows vx vy vz,
    wx wy wz, base frame.
    """
    n = table.shape[0] - 1
    Ff = F[frame]
    for r in range(3):
        for c in range(4):
            T[r, c] = Ff[r, 0] * X[0, c] + Ff[r, 1] * X[1, c] + Ff[r, 2] * X[2, c] + (Ff[r, 3] if c == 3 else 0.0)
    T[3, 0], T[3, 1], T[3, 2], T[3, 3] = 0.0, 0.0, 0.0, 1.0
    px, py, pz = T[0, 3], T[1, 3], T[2, 3]
    for i in range(frame):
        Fi = F[i]
        ax, ay, az = table[i, 12], table[i, 13], table[i, 14]
        wx = Fi[0, 0] * ax + Fi[0, 1] * ay + Fi[0, 2] * az
        wy = Fi[1, 0] * ax + Fi[1, 1] * ay + Fi[1, 2] * az
        wz = Fi[2, 0] * ax + Fi[2, 1] * ay + Fi[2, 2] * az
        if table[i, 15] != 0.0:
            J[0, i], J[1, i], J[2, i], J[3, i], J[4, i], J[5, i] = wx, wy, wz, 0.0, 0.0, 0.0
        else:
            rx, ry, rz = px - Fi[0, 3], py - Fi[1, 3], pz - Fi[2, 3]
            J[0, i] = wy * rz - wz * ry
            J[1, i] = wz * rx - wx * rz
            J[2, i] = wx * ry - wy * rx
            J[3, i], J[4, i], J[5, i] = wx, wy, wz
    for i in range(frame, n):
        for r in range(6):
            J[r, i] = 0.0


frame_from_frames = njit(R2, R3, i8, R2, W2, W2)(frame_from_frames)
