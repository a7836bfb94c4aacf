"""Your own arm: read a URDF (or an MJCF), then drive its tool to a target with the QP.

For every shipped test arm (examples/arms/: a 7-joint Franka-kinematics URDF, a 5-joint
SO-100/101-style URDF, a gantry URDF with a prismatic and a continuous joint, a 6-joint MJCF)
it prints the arm's joints and limits, then tracks a reachable target (the tool's pose at a
configuration 0.3 rad away in every joint) for 2 s at dt = 0.01 s and reports how far it was,
the final error [m] and whether every limit of the file held.
Run: python examples/own_arm.py [ARM_FILE [END_EFFECTOR]] (the end effector may be left out
when the file has a single tip).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import lynx_qp as lq

ARMS = Path(__file__).resolve().parent / "arms"
SHIPPED = {"panda.urdf": "panda_hand_tcp", "so_arm.urdf": "gripper_tip", "gantry.urdf": "tool", "mixed_arm.xml": "tool"}


def drive(arm: lq.SerialArm, seed: int = 0) -> tuple[float, float, bool]:
    """(target distance [m], final position error [m], limits held) of 2 s of `track`."""
    rng = np.random.default_rng(seed)
    q = arm.random_configurations(1, rng, margin=0.1)[0]
    goal = np.clip(q + rng.choice([-0.3, 0.3], arm.n), arm.q_min, arm.q_max)
    target = arm.fk(goal)
    distance = float(np.linalg.norm(target[:3, 3] - arm.fk(q)[:3, 3]))
    controller = lq.QPController(arm, dt=0.01)  # position rows only, by default
    held = True
    for _ in range(200):
        dq = controller.track(q, target).dq
        q = q + dq * controller.dt
        held &= bool(np.all(np.abs(dq) <= arm.dq_max + 1e-9) and arm.within_limits(q, tol=1e-9))
    return distance, float(np.linalg.norm(arm.fk(q)[:3, 3] - target[:3, 3])), held


def main() -> int:
    if len(sys.argv) > 3:
        print("usage: python examples/own_arm.py [ARM_FILE [END_EFFECTOR]]", file=sys.stderr)
        return 2
    if len(sys.argv) > 1:
        files: dict[Path, str | None] = {Path(sys.argv[1]): sys.argv[2] if len(sys.argv) == 3 else None}
    else:
        files = {ARMS / name: tip for name, tip in SHIPPED.items()}
    for path, tip in files.items():
        try:
            arm = lq.load_arm(path, end_effector=tip)
        except lq.LynxQPError as error:
            print(f"error: {error}", file=sys.stderr)
            return 2
        tool = arm.source.end_effector if arm.source is not None else tip
        print(f"{path.name}: {arm.n} joint{'s' if arm.n > 1 else ''} to {tool!r}")
        for name, low, high, speed, slide in zip(
            arm.joint_names, arm.q_min, arm.q_max, arm.dq_max, arm.prismatic, strict=True
        ):
            unit = "m" if slide else "rad"
            print(f"  {name:16s} [{low:+.4g}, {high:+.4g}] {unit}, {speed:g} {unit}/s")
        distance, error, held = drive(arm)
        print(f"  track a target {distance * 100:.1f} cm away for 2 s: final error {error:.2e} m, limits held: {held}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
