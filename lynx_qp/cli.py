"""The lynx-qp command line: `lynx-qp pose` prints the arm's pose, Jacobian and singular values."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from typing import NoReturn

import numpy as np

from .arm import SerialArm, load_arm
from .exceptions import LynxQPError
from .lynx import lynx
from .singularity import condition_number, manipulability, numerical_rank, singular_values


def _matrix(rows: np.ndarray, labels: Sequence[str] | None = None) -> str:
    lines = []
    for i, row in enumerate(np.atleast_2d(rows)):
        label = f"{labels[i]:>3} " if labels else "  "
        lines.append(label + " ".join(f"{x:+10.6f}" for x in row))
    return "\n".join(lines)


def _pose_report(robot: SerialArm, q: np.ndarray, joint: int | None, as_json: bool) -> str:
    J = robot.jacobian(q, joint)
    point = robot.joint_positions(q)[robot.n_points - 1 if joint is None else joint]
    T = robot.fk(q)
    sigma = singular_values(J)
    measures = {
        "manipulability": manipulability(J),
        "condition_number": condition_number(J),
        "rank": numerical_rank(J),
        "position_rank": numerical_rank(J, "position"),
    }
    if as_json:
        return json.dumps(
            {
                "arm": robot.name,
                "q_rad": q.tolist(),
                "joint": joint,
                "end_effector_pose": T.tolist(),
                "point_position_m": point.tolist(),
                "jacobian": J.tolist(),
                "singular_values": sigma.tolist(),
                **{k: (None if not np.isfinite(v) else float(v)) for k, v in measures.items()},
            },
            indent=2,
        )
    name = "end effector" if joint is None else f"joint point {joint}"
    return "\n".join(
        [
            f"arm: {robot.name} (n = {robot.n})",
            "q [rad]: " + " ".join(f"{x:+.6f}" for x in q),
            "",
            "end-effector pose T0e (rotation | position [m]):",
            _matrix(T),
            "",
            f"{name} position [m]: " + " ".join(f"{x:+.6f}" for x in point),
            f"geometric Jacobian of the {name} (base frame; rows [m/s] then [rad/s] per rad/s):",
            _matrix(J, ["vx", "vy", "vz", "wx", "wy", "wz"]),
            "",
            "singular values: " + " ".join(f"{x:.6g}" for x in sigma),
            f"manipulability: {measures['manipulability']:.6g}   condition number: "
            f"{measures['condition_number']:.6g}   rank: {measures['rank']} (position rows: "
            f"{measures['position_rank']})",
        ]
    )


class _Parser(argparse.ArgumentParser):
    """argparse with bad input reported as one line `error: ...` and exit code 2."""

    def error(self, message: str) -> NoReturn:
        print(f"error: {self.prog}: {message} (see {self.prog} --help)", file=sys.stderr)
        sys.exit(2)


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="lynx-qp", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    pose = commands.add_parser("pose", help="print the pose, Jacobian and singular values at q")
    pose.add_argument("q", nargs="*", type=float, help="joint angles [rad] (default: all zero)")
    pose.add_argument("--joint", type=int, default=None, help="joint point index (default: end effector)")
    pose.add_argument("--arm", default=None, help="arm file (YAML; default: the built-in Lynx)")
    pose.add_argument("--json", action="store_true", help="print JSON instead of tables")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of `lynx-qp`; returns the exit code (2 on bad input)."""
    args = _parser().parse_args(argv)
    try:
        robot = lynx() if args.arm is None else load_arm(args.arm)
        q = np.array(args.q if args.q else [0.0] * robot.n, dtype=float)
        print(_pose_report(robot, q, args.joint, args.json))
    except LynxQPError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
