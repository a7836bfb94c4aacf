"""The rollout engine: a scenario's control loop, its per-step record and the record's metrics.

Each step k: the controller sees q_k and the reference at t_k = k dt (pose and feed-forward
twist; a poses.PoseReference gives the orientation too, else the start orientation is held)
and returns dq_k; the plant turns it into q_{k+1}. The loop records only what it cannot
recompute (q, dq, status, step time); poses, errors and singular values come afterwards from
the recorded q, batched, so the loop stays lean.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .arm import SerialArm
from .controllers import Controller, make_controller
from .lie import quaternions, rotation_steps
from .plants import make_plant
from .poses import PoseReference
from .sim_kernels import trace
from .trajectories import JointVelocity, Reference

FloatArray = NDArray[np.float64]

LIMIT_TOLERANCE = 1e-9
"""Tolerance of the limit-violation counts [rad, rad/s]."""
FEEDFORWARDS = ("secant", "analytic")
OUT_OF_REACH = "+out_of_reach"
WARM_UP_STEPS = 2
"""Untimed steps toward the first target before the run (then reset): what a first call or a
first held target compiles stays out of the step times."""
"""Added to a step's status when its reference position is farther from the base origin than
the arm's reach (robot.reach, the sum of its chain's offsets): no configuration gets there."""


@dataclass(frozen=True)
class ControllerSpec:
    """Which controller and how: type (pinv | dls | qp | mink), closed_loop, gain [1/s],
    feedforward ("secant": the reference's displacement over the period / dt, so a curved
    reference is not cut short; "analytic": its velocity at t_k, the course's), and the
    type-specific options passed to `make_controller`."""

    type: str = "qp"
    closed_loop: bool = True
    gain: float = 10.0
    feedforward: str = "secant"
    options: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class BenchmarkSpec:
    """A scenario of the singularity benchmark: singular (crosses or starts at a singularity, or
    leaves the reachable region) or an accuracy reference; returns_at [s]: when the reference
    is back in the reachable, non-singular region (recovery is timed from there); note: what
    the scenario shows."""

    singular: bool = True
    returns_at: float | None = None
    note: str = ""


@dataclass
class Scenario:
    """One run: robot, start q (n,) [rad], control period dt [s], duration [s], reference,
    6 per-axis weights, controller and plant ("kinematic" or "mujoco")."""

    name: str
    robot: SerialArm
    start: FloatArray
    dt: float
    duration: float
    reference: Reference
    weights: FloatArray
    controller: ControllerSpec = field(default_factory=ControllerSpec)
    plant: str = "kinematic"
    benchmark: BenchmarkSpec | None = None

    @property
    def steps(self) -> int:
        """Control steps: duration / dt, rounded to the nearest whole step (at least 1)."""
        return max(1, round(self.duration / self.dt))

    @property
    def controller_name(self) -> str:
        """The controller's type, or "joint_velocity" when the reference drives the joints."""
        return "joint_velocity" if isinstance(self.reference, JointVelocity) else self.controller.type


@dataclass
class Record:
    """A rollout, one row per step k = 0..N (row 0: the start; row k: after step k's motion).

    t (N+1,) [s]; q (N+1, n) [rad] ([m] for a prismatic joint); dq (N+1, n) [rad/s] ([m/s]),
    the command applied during step k
    (row 0 zero); p, p_ref (N+1, 3) [m] end effector and reference; position_error (N+1,) [m];
    orientation_error (N+1,) [rad], the reference orientation's error (the start orientation's
    when the reference has none) over the weighted angular axes; sigma_min (N+1,), the smallest
    of the min(k, n) singular values of W J (k weighted axes); step_time_s (N+1,) [s], the
    controller's time (row 0 NaN); status: N+1 strings (row 0 "start").
    """

    scenario: str
    controller: str
    plant: str
    dt: float
    t: FloatArray
    q: FloatArray
    dq: FloatArray
    p: FloatArray
    p_ref: FloatArray
    position_error: FloatArray
    orientation_error: FloatArray
    sigma_min: FloatArray
    step_time_s: FloatArray
    status: list[str]
    dq_max: FloatArray
    q_min: FloatArray
    q_max: FloatArray
    weights: FloatArray
    prismatic: NDArray[np.bool_] | None = None
    """(n,) True for a prismatic joint, whose q is [m] and dq [m/s] (None: all revolute)."""
    joint_names: tuple[str, ...] | None = None
    """The robot's joint names (None: q0, q1, ...)."""
    quaternion: FloatArray | None = None
    """(N+1, 4) the end effector's orientation as a unit quaternion (w, x, y, z), w >= 0 (None:
    not recorded)."""
    quaternion_ref: FloatArray | None = None
    """(N+1, 4) the reference's orientation, as `quaternion` (None: the start orientation held)."""


def rollout(scenario: Scenario, progress: bool = False, controller: Controller | None = None) -> Record:
    """Run `scenario` and return its record; `progress`: a bar on stderr for runs over 1 s;
    `controller`: one built by the caller (a benchmark's peer, lynx_qp.peers; for the
    scenario's dt) to run instead of the scenario's controller spec, recorded under its name
    (a joint-velocity reference runs no controller: the record says "joint_velocity")."""
    robot, dt, steps = scenario.robot, scenario.dt, scenario.steps
    n = robot.n
    t: FloatArray = np.arange(steps + 1, dtype=np.float64) * dt
    reference = scenario.reference
    p_ref = reference.positions(t)
    q = np.array(scenario.start[:n], dtype=np.float64)
    R_ref = (
        reference.rotations(t)
        if isinstance(reference, PoseReference)
        else np.broadcast_to(robot.fk(q)[:3, :3], (steps + 1, 3, 3))
    )
    Q = np.empty((steps + 1, n))
    DQ = np.zeros((steps + 1, n))
    times = np.full(steps + 1, np.nan)
    status = ["start"] * (steps + 1)
    plant = make_plant(scenario.plant, robot, dt)
    q = plant.reset(q)
    Q[0] = q
    given = None if isinstance(scenario.reference, JointVelocity) else controller  # no controller moves the joints
    name = scenario.controller_name if given is None else given.name
    label = f"{scenario.name} ({name})"
    perf = time.perf_counter
    if isinstance(scenario.reference, JointVelocity):
        dq = np.asarray(scenario.reference.dq, dtype=np.float64)
        advance = plant.advance
        for k in _progress(range(steps), progress, label):
            advance(Q, DQ, k + 1, dq)
            times[k + 1] = 0.0
            status[k + 1] = "joint_velocity" + "+plant_unstable" * plant.unstable
    else:
        spec = scenario.controller
        if given is None:
            controller = make_controller(
                spec.type, robot, dt, scenario.weights, closed_loop=spec.closed_loop, gain=spec.gain,
                options=spec.options,
            )  # fmt: skip
        else:
            controller = given
        targets = np.tile(np.eye(4), (steps, 1, 1))
        targets[:, :3, :3] = R_ref[:-1]
        targets[:, :3, 3] = p_ref[:-1]
        feedforward = np.zeros((steps, 6))
        if spec.feedforward == "analytic":
            feedforward[:, :3] = reference.velocities(t[:-1])
            if isinstance(reference, PoseReference):
                feedforward[:, 3:] = reference.angular_velocities(t[:-1])
        else:
            feedforward[:, :3] = np.diff(p_ref, axis=0) / dt
            if isinstance(reference, PoseReference):
                feedforward[:, 3:] = rotation_steps(R_ref) / dt
        step = controller.step
        for _ in range(WARM_UP_STEPS):  # first-call caches; the second: a held target (the guide's search)
            step(q, targets[0], feedforward[0])
        controller.reset()
        advance = plant.advance
        for k in _progress(range(steps), progress, label):
            start = perf()
            dq, state = step(q, targets[k], feedforward[k])
            times[k + 1] = perf() - start
            if not advance(Q, DQ, k + 1, dq):
                state = "nan"  # recorded as a NaN step; the plant got no motion
            q = Q[k + 1]
            status[k + 1] = state + "+plant_unstable" if plant.unstable else state
        for k in np.flatnonzero(np.linalg.norm(p_ref[:-1], axis=1) > robot.reach):  # after the loop: lean
            status[k + 1] += OUT_OF_REACH
    tool_axes = given is None and scenario.controller.options.get("frame") == "tool"  # the qp's weights on the tool's
    return _record(scenario, name, tool_axes, t, Q, DQ, p_ref, R_ref, times, status)


def _progress(steps: range, enabled: bool, label: str) -> Any:
    """A progress bar on stderr for a run that lasts over a second, if stderr is a terminal."""
    import sys

    if not enabled or not sys.stderr.isatty():
        return steps
    from tqdm import tqdm

    return tqdm(steps, desc=label, unit="step", delay=1.0, mininterval=0.5, leave=False)


def _record(
    scenario: Scenario,
    controller: str,
    tool_axes: bool,
    t: FloatArray,
    Q: FloatArray,
    DQ: FloatArray,
    p_ref: FloatArray,
    R_ref: FloatArray,
    times: FloatArray,
    status: list[str],
) -> Record:
    robot = scenario.robot
    finite: NDArray[np.bool_] = np.all(np.isfinite(Q), axis=1)
    Q_safe = np.where(finite[:, None], Q, 0.0)
    weights = np.asarray(scenario.weights, dtype=np.float64)
    positions = np.empty((len(t), 3))
    orientation = np.empty((len(t), 4))
    orientation_error = np.empty(len(t))
    sigma = np.empty(len(t))
    trace(robot.chain.table, Q_safe, R_ref, weights, tool_axes, positions, orientation, orientation_error, sigma)
    p = np.where(finite[:, None], positions, np.nan)
    return Record(
        scenario=scenario.name,
        controller=controller,
        plant=scenario.plant,
        dt=scenario.dt,
        t=t,
        q=Q,
        dq=DQ,
        p=p,
        p_ref=p_ref,
        position_error=np.linalg.norm(p - p_ref, axis=1),
        orientation_error=np.where(finite, orientation_error, np.nan),
        sigma_min=np.where(finite, sigma, np.nan),
        step_time_s=times,
        status=status,
        dq_max=robot.dq_max,
        q_min=robot.q_min,
        q_max=robot.q_max,
        weights=weights,
        prismatic=robot.prismatic,
        joint_names=robot.joint_names,
        quaternion=np.where(finite[:, None], orientation, np.nan),
        quaternion_ref=quaternions(np.ascontiguousarray(R_ref))
        if isinstance(scenario.reference, PoseReference)
        else None,
    )


def _nan_max(values: FloatArray) -> float | None:
    finite = values[np.isfinite(values)]
    return float(finite.max()) if len(finite) else None


def _nan_rms(values: FloatArray) -> float:
    finite = values[np.isfinite(values)]
    return float(np.sqrt(np.mean(finite**2))) if len(finite) else 0.0


def _nan_min(values: FloatArray) -> float | None:
    finite = values[np.isfinite(values)]
    return float(finite.min()) if len(finite) else None


AT_LIMIT = 1e-6
"""A joint within this distance of a position limit [rad or m] (or past it) is at that limit."""


def summarize(record: Record) -> dict[str, Any]:
    """The metrics of summary.json, from the record (steps 1..N for commands and limits).

    steps_at_position_limit: steps after which some joint was at a position limit (within
    AT_LIMIT, or past it): a run pressed against its limits says so; joints_at_position_limit:
    those steps per joint, by name (only joints that were there).

    The position-error figures are null when the error was not finite at some step (a command
    that blew up); nan_steps counts the steps with a non-finite dq, q or error.

    steps_out_of_reach: the steps whose reference position was beyond the arm's reach (their
    status ends in "+out_of_reach"); out_of_reach: null, or when the reference first left
    (first_t_s [s], the reference's time of that step), where (reference_m (3,) [m], distance_m
    from the base origin [m]) and the last such step's time (last_t_s [s]).
    """
    dq, q = record.dq[1:], record.q[1:]
    finite_steps = np.isfinite(dq).all(axis=1) & np.isfinite(q).all(axis=1)
    speed_ratio = np.abs(dq) / record.dq_max
    velocity_violations = np.any(np.abs(dq) > record.dq_max + LIMIT_TOLERANCE, axis=1)
    position_violations = np.any((q < record.q_min - LIMIT_TOLERANCE) | (q > record.q_max + LIMIT_TOLERANCE), axis=1)
    times_us = record.step_time_s[1:] * 1e6
    error = record.position_error
    finite_steps &= np.isfinite(error[1:])
    all_finite = bool(np.isfinite(error).all())
    sigma = record.sigma_min
    at_limit = (q <= record.q_min + AT_LIMIT) | (q >= record.q_max - AT_LIMIT)  # (N, n)
    names = record.joint_names or tuple(f"q{i}" for i in range(q.shape[1]))
    pressed = {names[i]: int(count) for i, count in enumerate(at_limit.sum(axis=0)) if count}
    beyond = [k for k, state in enumerate(record.status) if state.endswith(OUT_OF_REACH)]  # steps k >= 1
    return {
        "task": record.scenario,
        "controller": record.controller,
        "plant": record.plant,
        "steps": len(record.t) - 1,
        "dt": record.dt,
        "duration_s": float(record.t[-1]),
        "max_position_error_m": float(error.max()) if all_finite else None,
        "rms_position_error_m": float(np.sqrt(np.mean(error**2))) if all_finite else None,
        "final_position_error_m": float(error[-1]) if math.isfinite(error[-1]) else None,
        "max_orientation_error_rad": _nan_max(record.orientation_error) or 0.0,
        "rms_orientation_error_rad": _nan_rms(record.orientation_error),
        "peak_joint_speed_ratio": _nan_max(speed_ratio.max(axis=1)) if len(dq) else 0.0,
        "velocity_limit_violations": int(np.count_nonzero(velocity_violations)),
        "position_limit_violations": int(np.count_nonzero(position_violations)),
        "min_singular_value": _nan_min(sigma),
        "step_time_us_median": float(np.median(times_us)),
        "step_time_us_p99": float(np.percentile(times_us, 99)),
        "nan_steps": int(np.count_nonzero(~finite_steps)),
        "statuses": dict(Counter(record.status[1:])),
        "steps_at_position_limit": int(np.count_nonzero(at_limit.any(axis=1))),
        "joints_at_position_limit": pressed,
        "steps_out_of_reach": len(beyond),
        "out_of_reach": None
        if not len(beyond)
        else {
            "first_t_s": float(record.t[beyond[0] - 1]),
            "reference_m": [float(x) for x in record.p_ref[beyond[0] - 1]],
            "distance_m": float(np.linalg.norm(record.p_ref[beyond[0] - 1])),
            "last_t_s": float(record.t[beyond[-1] - 1]),
        },
    }


def csv_columns(record: Record) -> dict[str, Any]:
    """trajectory.csv's columns in order: name -> (N+1,) values (the last, status, strings)."""
    n = record.q.shape[1]
    columns: dict[str, Any] = {"t": record.t}
    columns.update({f"q{i}": record.q[:, i] for i in range(n)})
    columns.update({f"dq{i}": record.dq[:, i] for i in range(n)})
    for i, axis in enumerate("xyz"):
        columns[axis] = record.p[:, i]
    for i, axis in enumerate("xyz"):
        columns[f"{axis}_ref"] = record.p_ref[:, i]
    for suffix, values in (("", record.quaternion), ("_ref", record.quaternion_ref)):
        if values is not None:  # qw qx qy qz: a pose file's columns, so a run plays back as one
            for i, part in enumerate("wxyz"):
                columns[f"q{part}{suffix}"] = values[:, i]
    columns["position_error"] = record.position_error
    columns["orientation_error"] = record.orientation_error
    columns["sigma_min"] = record.sigma_min
    columns["step_time_us"] = record.step_time_s * 1e6
    columns["status"] = record.status
    return columns


def _csv_bytes(record: Record) -> bytes:
    """trajectory.csv: a header, then one row per step (row 0 the start). Floats are written
    by Arrow's CSV writer in their shortest form that reads back to the same double (exact;
    NaN as "nan"), fast for long runs."""
    import pyarrow as pa
    import pyarrow.csv as pa_csv

    columns = csv_columns(record)
    table = pa.table({name: pa.array(values) for name, values in columns.items()})
    buffer = pa.BufferOutputStream()
    pa_csv.write_csv(table, buffer, pa_csv.WriteOptions(include_header=False, quoting_style="none"))
    return (",".join(columns) + "\n").encode() + buffer.getvalue().to_pybytes()


def csv_text(record: Record) -> str:
    """trajectory.csv's text (see _csv_bytes)."""
    return _csv_bytes(record).decode()


def write_record(record: Record, summary: dict[str, Any], folder: Path) -> None:
    """summary.json and trajectory.csv into `folder` (which must exist)."""
    import json

    (folder / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    (folder / "trajectory.csv").write_bytes(_csv_bytes(record))
