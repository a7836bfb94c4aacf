"""The lynx-qp command line: `lynx-qp run` runs a task file, `lynx-qp bench` the singularity
benchmark, `lynx-qp map` the workspace singularity map; `lynx-qp pose` prints the arm's pose,
Jacobian and singular values."""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from . import __version__, _interrupt
from ._interrupt import INTERRUPTED
from .arm import SerialArm
from .controllers import CONTROLLER_TYPES
from .exceptions import LynxQPError
from .lynx import lynx
from .robots import load_arm
from .robots.dh import _number
from .singularity import condition_number, manipulability, numerical_rank, singular_values


def _matrix(rows: np.ndarray, labels: Sequence[str] | None = None) -> str:
    lines = []
    for i, row in enumerate(np.atleast_2d(rows)):
        label = f"{labels[i]:>3} " if labels else "  "
        lines.append(label + " ".join(f"{x:+10.6f}" for x in row))
    return "\n".join(lines)


def _units(robot: SerialArm) -> str:
    """q's unit: rad, or per joint when some joint is prismatic."""
    if not robot.prismatic.any():
        return "rad"
    return ", ".join("m" if slide else "rad" for slide in robot.prismatic)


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
            f"q [{_units(robot)}]: " + " ".join(f"{x:+.6f}" for x in q),
            "",
            "end-effector pose T0e (rotation | position [m]):",
            _matrix(T),
            "",
            f"{name} position [m]: " + " ".join(f"{x:+.6f}" for x in point),
            f"geometric Jacobian of the {name} (base frame; rows [m/s] then [rad/s] per unit joint speed"
            f"{', rad/s or m/s' if robot.prismatic.any() else ' [rad/s]'}):",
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


def _angle(text: str) -> float:
    """A joint position from the command line: a number, or an angle like -pi/2 (as task files)."""
    try:
        return float(text)
    except ValueError:
        pass
    try:
        return _number("", text, angle=True)
    except LynxQPError:
        raise argparse.ArgumentTypeError(
            f"invalid joint position: {text!r} (a number, or like -pi/2, 0.5*pi)"
        ) from None


def _negative_angle(word: str) -> str:
    """'-pi/2' (an angle argparse would take for an option) as its number; any other word as is."""
    if word.startswith("-") and "pi" in word and not word.startswith("--"):
        try:
            return repr(_number("", word, angle=True))
        except LynxQPError:
            return word
    return word


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="lynx-qp", description=__doc__)
    parser.add_argument("--version", action="version", version=f"lynx-qp {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)
    pose = commands.add_parser("pose", help="print the pose, Jacobian and singular values at q")
    pose.add_argument(
        "q",
        nargs="*",
        type=_angle,
        help="joint positions [rad, or m for a prismatic joint]; angles as in task files: 0.5, -pi/2, 0.25*pi "
        "(default: all zero)",
    )
    pose.add_argument("--joint", type=int, default=None, help="joint point index (default: end effector)")
    pose.add_argument(
        "--arm", default=None, help="arm file: .yaml (DH), .urdf or .xml (MJCF) (default: the built-in Lynx)"
    )
    pose.add_argument(
        "--end-effector", default=None, help="the arm file's end-effector link (URDF) or body / site (MJCF)"
    )
    pose.add_argument("--json", action="store_true", help="print JSON instead of tables")
    run = commands.add_parser("run", help="run a task file: summary table, summary.json, trajectory.csv, plots")
    run.add_argument("taskfile", help="the scenario (YAML, see tasks/)")
    types = "; ".join(f"{name}: {entry.description}" for name, entry in CONTROLLER_TYPES.items())
    run.add_argument("--controller", metavar="NAME", help=f"override the file's controller type ({types})")
    run.add_argument("--out", type=Path, default=None, help="output folder (default: runs/<task name>)")
    run.add_argument("--duration", type=float, default=None, help="override the file's duration [s]")
    run.add_argument("--no-plots", action="store_true", help="write summary.json and trajectory.csv only")
    run.add_argument("--no-animation", action="store_true", help="skip the GIF of the arm")
    bench = commands.add_parser("bench", help="the singularity-crossing benchmark: results.json, results.md, plots")
    bench.add_argument("--quick", action="store_true", help="a short sweep (24 runs), for CI")
    bench.add_argument("--out", type=Path, default=Path("runs") / "bench", help="output folder (default: runs/bench)")
    bench.add_argument("--tasks", type=Path, default=Path("tasks"), help="folder of task files (default: tasks)")
    bench.add_argument("--runs", type=int, default=300, help="random sweep runs (default 300)")
    bench.add_argument(
        "--targets", type=int, default=None, help="reachable-targets experiment size (default 300; --quick 50)"
    )
    bench.add_argument("--seed", type=int, default=0, help="first seed of the sweep and the targets (default 0)")
    bench.add_argument("--jobs", type=int, default=2, help="sweep processes (joblib; default 2)")
    bench.add_argument("--no-plots", action="store_true", help="results only")
    bench.add_argument(
        "--scheduler", default=None, metavar="ADDRESS",
        help="run the sweep and the reach experiment on a Dask cluster (e.g. tcp://host:8786; extra 'cluster')",
    )  # fmt: skip
    heat = commands.add_parser("map", help="the workspace singularity map (PNG and its data)")
    heat.add_argument("--out", type=Path, default=Path("runs") / "map", help="output folder (default: runs/map)")
    heat.add_argument("--resolution", type=int, default=120, help="pixels per side (default 120)")
    return parser


def _format(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, dict):
        return ", ".join(f"{k} {v}" for k, v in value.items())
    return str(value)


def _run(args: argparse.Namespace) -> int:
    from .runs import run_task_file

    began = time.perf_counter()
    if args.duration is not None and not 0 < args.duration < float("inf"):
        raise LynxQPError(f"--duration: must be a finite number > 0 [s]; got {args.duration}")
    done = run_task_file(
        args.taskfile, args.out, controller=args.controller, duration=args.duration, plots=not args.no_plots,
        animation=not args.no_animation, progress=True, say=lambda line: print(line, file=sys.stderr, flush=True),
    )  # fmt: skip
    summary = done.summary
    width = max(len(key) for key in summary)
    for key, value in summary.items():
        if key == "joints_at_position_limit":  # how long each joint was pressed against a limit
            dt = done.scenario.dt
            text = ", ".join(f"{name} {steps} steps ({steps * dt:.3g} s)" for name, steps in value.items())
            print(f"{key:<{width}}  {text or 'none'}")
        elif key == "out_of_reach":  # when and where the reference left what the arm can reach
            text = "never" if value is None else (
                f"from t = {value['first_t_s']:.3g} s to {value['last_t_s']:.3g} s, first at "
                f"({', '.join(f'{x:.3g}' for x in value['reference_m'])}) m, {value['distance_m']:.3g} m from the base "
                f"(reach {done.scenario.robot.reach:.3g} m)"
            )  # fmt: skip
            print(f"{key:<{width}}  {text}")
        else:
            print(f"{key:<{width}}  {_format(value)}")
    print(f"written to {done.out}/")
    elapsed = time.perf_counter() - began
    print(
        f"{summary['steps']:,} steps in {elapsed:.2f} s ({summary['steps'] / elapsed:,.0f} steps/s; "
        "task file, rollout, summary and files included, the interpreter's start and imports not)"
    )
    return 0


def _interrupted(error: BaseException) -> bool:
    """Whether a KeyboardInterrupt caused `error` (numba turns one raised inside a compiled call
    into a SystemError whose cause it is)."""
    seen: set[int] = set()
    cause: BaseException | None = error
    while cause is not None and id(cause) not in seen:
        if isinstance(cause, KeyboardInterrupt):
            return True
        seen.add(id(cause))
        if cause.__cause__ is not None:  # the chain Python would print: `from None` ends it
            cause = cause.__cause__
        else:
            cause = None if cause.__suppress_context__ else cause.__context__
    return False


def _one_line(error: BaseException) -> str:
    return " ".join(str(error).split())


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of `lynx-qp`; returns the exit code (2 on bad input)."""
    if signal.getsignal(signal.SIGINT) is _interrupt.while_starting:  # from here on, KeyboardInterrupt below
        signal.signal(signal.SIGINT, signal.default_int_handler)
    words = list(sys.argv[1:] if argv is None else argv)
    if words and words[0] == "pose":  # argparse takes '-pi/2' for an option: give it the number
        words = [_negative_angle(word) for word in words]
    try:
        return _command(_parser().parse_args(words))
    except LynxQPError as error:
        print(f"error: {_one_line(error)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(INTERRUPTED, file=sys.stderr)
        return 130
    except BrokenPipeError:  # `lynx-qp pose | head`: the reader left; say nothing more
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except OSError as error:  # a name too long for the file system, a full disk or stdout, ...
        where = f": {error.filename}" if error.filename else ""
        detail = " ".join(str(error.strerror or error).split())
        try:
            print(f"error: {detail}{where}", file=sys.stderr)
        except OSError:
            pass
        return 2
    except Exception as error:  # numba wraps a Ctrl-C inside a compiled call
        if not _interrupted(error):
            raise
        print(INTERRUPTED, file=sys.stderr)
        return 130


def _bench(args: argparse.Namespace) -> int:
    from .bench.run import run_bench

    if not args.tasks.exists():
        raise LynxQPError(f"--tasks: {args.tasks} does not exist (default: tasks, relative to the current folder)")
    if not args.tasks.is_dir():
        raise LynxQPError(f"--tasks: {args.tasks} is a file, not a folder of task files")
    if args.runs < 1:
        raise LynxQPError(f"--runs: must be >= 1; got {args.runs}")
    cpus = os.cpu_count() or 1
    if not 1 <= args.jobs <= 4 * cpus:
        raise LynxQPError(f"--jobs: must be from 1 to {4 * cpus} (4 x this machine's {cpus} CPUs); got {args.jobs}")
    if args.seed < 0:
        raise LynxQPError(f"--seed: must be >= 0; got {args.seed}")
    if args.targets is not None and not 1 <= args.targets <= 100_000:
        raise LynxQPError(f"--targets: must be from 1 to 100000; got {args.targets}")
    payload = run_bench(
        args.tasks, args.out, quick=args.quick, runs=args.runs, seed=args.seed, n_jobs=args.jobs,
        plots=not args.no_plots, targets=args.targets, scheduler=args.scheduler, progress=True,
    )  # fmt: skip
    for row in payload["sweep"]["statistics"]:
        print(
            f"sweep {row['controller']:5s}: violations {row['violation_fraction']:.1%}, NaN {row['nan_fraction']:.1%}, "
            f"never recover {row['never_recovers_fraction']:.1%}"
        )
    for row in payload["reach"]:
        median = row["time_to_1mm_median_s"]
        print(
            f"reach {row['controller']:13s}: {row['fraction_reached']:.1%} under 1 mm in 3 s, median "
            f"{'-' if median is None else f'{median:.2f} s'}, runs breaking a limit {row['runs_with_a_violation']}"
        )
    print(f"written to {args.out}/ (results.md, results.json{'' if args.no_plots else ', plots/'})")
    return 0


def _map(args: argparse.Namespace) -> int:
    from .bench.workspace_map import map_into

    if not 10 <= args.resolution <= 2000:
        raise LynxQPError(f"--resolution: must be from 10 to 2000 pixels; got {args.resolution}")
    for path in map_into(args.out, args.resolution):
        print(f"written {path}")
    return 0


def _command(args: argparse.Namespace) -> int:
    if args.command == "run":
        return _run(args)
    if args.command == "bench":
        return _bench(args)
    if args.command == "map":
        return _map(args)
    if args.arm is None and args.end_effector is not None:
        raise LynxQPError("--end-effector: needs --arm FILE (the built-in Lynx's end effector is fixed)")
    robot = lynx() if args.arm is None else load_arm(args.arm, args.end_effector)
    q = np.array(args.q if args.q else [0.0] * robot.n, dtype=float)
    print(_pose_report(robot, q, args.joint, args.json))
    return 0


if __name__ == "__main__":
    sys.exit(main())
