"""Every downstream part on arms from URDF and MJCF files: the QP, self-motion, runs, plants, CLI."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp.cli import main
from lynx_qp.plants import MujocoPlant

ROOT = Path(__file__).resolve().parents[1]
ARMS = ROOT / "examples" / "arms"
TEST_ARMS = {
    "panda.urdf": "panda_hand_tcp",
    "so_arm.urdf": "gripper_tip",
    "gantry.urdf": "tool",
    "mixed_arm.xml": "tool",
}
READY = np.array([0, -0.785, 0, -2.356, 0, 1.571, 0.785])  # Franka's ready pose [rad]


def _arm(name: str) -> lq.SerialArm:
    return lq.load_arm(ARMS / name, end_effector=TEST_ARMS[name])


@pytest.mark.parametrize("name", sorted(TEST_ARMS))
def test_qp_keeps_the_files_limits_and_reaches_near_targets(name: str) -> None:
    arm = _arm(name)
    rng = np.random.default_rng(7)
    controller = lq.QPController(arm, dt=0.01)
    lower, upper = np.maximum(arm.q_min, -np.pi), np.minimum(arm.q_max, np.pi)
    for trial in range(16):
        q = arm.random_configurations(1, rng, margin=0.05)[0]
        near = trial < 8  # the first half: targets close by (reached); then anywhere (limits met)
        goal = (
            np.clip(q + rng.uniform(-0.3, 0.3, arm.n), lower, upper) if near else arm.random_configurations(1, rng)[0]
        )
        target = arm.fk(goal)
        controller.reset()
        for _ in range(300):
            dq = controller.track(q, target).dq
            assert np.all(np.abs(dq) <= arm.dq_max + 1e-9)
            q = q + dq * 0.01
            assert np.all(q >= arm.q_min - 1e-9) and np.all(q <= arm.q_max + 1e-9)
        if near:  # within 0.1 mm in 3 s (near a singularity the adaptive damping slows the last of it)
            assert np.linalg.norm(arm.fk(q)[:3, 3] - target[:3, 3]) < 1e-4


def test_seven_joint_self_motion_holds_the_hand_while_the_posture_error_falls() -> None:
    arm = _arm("panda.urdf")
    rest = READY.copy()
    rest[0], rest[2] = -0.5, 0.8  # the elbow swung sideways
    target = arm.fk(READY)
    dt = 0.002
    controller = lq.QPController(
        arm, dt=dt, weights=[1.0] * 6, damping=0.0, posture=lq.PostureTask(rest, weight=1e-10, gain=0.01)
    )
    q = READY.copy()
    worst_position = worst_rotation = 0.0
    for _ in range(5000):  # 10 s
        q = q + controller.track(q, target).dq * dt
        T = arm.fk(q)
        worst_position = max(worst_position, float(np.linalg.norm(T[:3, 3] - target[:3, 3])))
        worst_rotation = max(worst_rotation, float(np.abs(T[:3, :3] - target[:3, :3]).max()))
    assert worst_position < 1e-9 and worst_rotation < 1e-9
    assert np.linalg.norm(rest - q) < 0.95 * np.linalg.norm(rest - READY)  # the posture error falls
    elbow = 4  # the point at joint 4's origin (panda_joint4, the elbow)
    assert np.linalg.norm(arm.joint_positions(q)[elbow] - arm.joint_positions(READY)[elbow]) > 0.01
    # At full posture speed the commanded hand velocity J dq stays within 1e-9 m/s (the motion
    # is in the null space; the plant's Euler step then drifts at second order, 1e-5 m here).
    fast = lq.QPController(arm, dt=0.01, weights=[1.0] * 6, damping=0.0, posture=lq.PostureTask(rest, 1e-10, 1.0))
    q = READY.copy()
    for _ in range(100):
        dq = fast.solve(q, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]).dq
        assert np.linalg.norm(arm.jacobian(q) @ dq) < 1e-9 and np.linalg.norm(dq) > 0.01
        q = q + dq * 0.01


@pytest.mark.parametrize("controller", ["qp", "mink"])
def test_run_of_a_circle_on_the_seven_joint_urdf_arm_stays_within_10_micrometres(
    controller: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / controller
    task = ROOT / "tasks" / "panda_circle.yaml"
    assert main(["run", str(task), "--controller", controller, "--out", str(out), "--no-plots"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["steps"] == 1000
    assert summary["max_position_error_m"] < 1e-5
    assert summary["velocity_limit_violations"] == 0 and summary["position_limit_violations"] == 0
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert "q6" in header and "dq6" in header and "q7" not in header


def test_a_users_mjcf_arm_runs_on_its_own_mujoco_model(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    assert main(["run", str(ROOT / "tasks" / "mixed_arm_mujoco.yaml"), "--out", str(out), "--no-plots"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["plant"] == "mujoco" and summary["statuses"] == {"optimal": 400}
    assert 1e-5 < summary["max_position_error_m"] < 5e-3  # the dynamics add error; it stays small
    arm = _arm("mixed_arm.xml")
    plant = MujocoPlant(arm, 0.01)
    names = [plant.model.joint(j).name for j in range(plant.model.njnt)]
    assert names == list(arm.joint_names)  # the finger (off the chain) is held still: no joint
    assert plant.model.body("finger").mass[0] > 0  # the file's own bodies and masses
    q = plant.reset(np.array([0.1, 0.0, 0.5, 0.8, 0.5, 0.0]))
    for _ in range(50):
        q = plant.step(q, np.full(6, 0.1))
    np.testing.assert_allclose(q, [0.15, 0.05, 0.55, 0.85, 0.55, 0.05], atol=1e-2)  # the command is followed


def test_pose_of_a_urdf_arm_through_the_command(tmp_path: Path) -> None:
    result = subprocess.run(
        [sys.executable, "-m", "lynx_qp.cli", "pose", *map(str, READY), "--arm", str(ARMS / "panda.urdf"),
         "--end-effector", "panda_hand_tcp", "--json"],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    np.testing.assert_allclose(report["end_effector_pose"], _arm("panda.urdf").fk(READY), atol=1e-9)
    assert report["arm"] == "panda"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--arm", "ARMS/panda.urdf"], "end_effector: must be given, the file has 3 tip links; candidates: "
         "['panda_hand_tcp', 'panda_leftfinger', 'panda_rightfinger']"),
        (["--arm", "ARMS/panda.urdf", "--end-effector", "hand"], "end_effector: no link 'hand' in the file"),
        (["--end-effector", "tool"], "--end-effector: needs --arm FILE"),
        (["--arm", "ARMS/mixed_arm.xml", "--end-effector", "nope"], "end_effector: no body or site 'nope'"),
    ],
)  # fmt: skip
def test_pose_bad_arm_input_is_one_line(args: list[str], message: str, capsys: pytest.CaptureFixture[str]) -> None:
    args = [a.replace("ARMS", str(ARMS)) for a in args]
    assert main(["pose", *args]) == 2
    captured = capsys.readouterr()
    assert captured.err.startswith("error: ") and message in captured.err and captured.err.count("\n") == 1


ROBOT_CASES = {
    "unknown key": ("{file: arm.urdf, tip: x}", "robot: unknown key 'tip'; accepted keys: ['file', 'end_effector']"),
    "no file": ("{end_effector: x}", "robot: missing key 'file'"),
    "not a name": ("{file: arm.urdf, end_effector: 3}", "robot: end_effector: must be a string (a path or a name); got 3"),
    "bad end effector": ("{file: arm.urdf, end_effector: nope}", "robot: {folder}/arm.urdf: end_effector: no link 'nope'"),
    "broken urdf": ("{file: broken.urdf, end_effector: b}", "robot: {folder}/broken.urdf: not well-formed XML"),
    "missing file": ("missing.xml", "robot: {folder}/missing.xml: cannot read arm file (No such file or directory)"),
}  # fmt: skip


@pytest.mark.parametrize("case", sorted(ROBOT_CASES))
def test_bad_robot_in_a_task_file_is_one_line_and_writes_nothing(case: str, tmp_path: Path) -> None:
    robot, message = ROBOT_CASES[case]
    (tmp_path / "arm.urdf").write_text((ARMS / "gantry.urdf").read_text())
    (tmp_path / "broken.urdf").write_text("<robot><link name='a'>")
    task = tmp_path / "task.yaml"
    task.write_text(f"robot: {robot}\nstart: [0, 0, 0, 0]\nduration: 0.1\nreference: {{type: hold}}\n")
    out = tmp_path / "out"
    result = subprocess.run(
        [sys.executable, "-m", "lynx_qp.cli", "run", str(task), "--out", str(out)],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert result.returncode == 2
    assert result.stderr.startswith(f"error: {task}: ") and result.stderr.count("\n") == 1
    assert message.format(folder=tmp_path) in result.stderr
    assert not out.exists() and result.stdout == ""


def test_a_task_file_on_a_urdf_arm_checks_start_and_limits_against_its_joints(tmp_path: Path) -> None:
    (tmp_path / "arm.urdf").write_text((ARMS / "gantry.urdf").read_text())
    task = tmp_path / "task.yaml"
    task.write_text(
        "robot: {file: arm.urdf, end_effector: tool}\nstart: [0, 0, 0]\nduration: 0.1\nreference: {type: hold}\n"
    )
    with pytest.raises(
        lq.TaskFileError, match=r"start: must hold 4 or 5 entries \(\[rad\], \[m\] for a prismatic joint\); got 3"
    ):
        from lynx_qp.taskfile import load_task

        load_task(task)
    task.write_text(
        "robot: {file: arm.urdf, end_effector: tool}\nstart: [0, 0, 0, 0]\nduration: 0.1\n"
        "reference: {type: hold}\nlimits: {dq_max: [0.2, 1, 1, 1]}\n"
    )
    from lynx_qp.taskfile import load_task

    scenario, _ = load_task(task)
    assert scenario.robot.joint_names == ("rail", "turn", "lift", "bend")
    np.testing.assert_array_equal(scenario.robot.dq_max, [0.2, 1, 1, 1])
    np.testing.assert_array_equal(scenario.robot.q_min, [-0.4, -np.inf, -1.5, -2.0])  # the file's, kept


def test_the_own_arm_example_reaches_its_targets_on_every_shipped_arm() -> None:
    sys.path.insert(0, str(ROOT / "examples"))
    try:
        import own_arm
    finally:
        sys.path.pop(0)
    assert set(own_arm.SHIPPED) == set(TEST_ARMS) and set(TEST_ARMS) <= {p.name for p in ARMS.iterdir()}
    for name, tip in own_arm.SHIPPED.items():
        distance, error, held = own_arm.drive(lq.load_arm(ARMS / name, end_effector=tip))
        assert distance > 0.1 and error < 1e-4 and held


def test_random_configurations_checks_its_arguments_and_keeps_a_margin_inside_small_ranges() -> None:
    arm = _arm("mixed_arm.xml")  # the lift slides over 0.3 m only
    rng = np.random.default_rng(0)
    Q = arm.random_configurations(1000, rng, margin=0.2)
    assert np.all(Q[:, 0] >= 0.135 - 1e-12) and np.all(Q[:, 0] <= 0.165 + 1e-12)  # 45 % of the range kept off
    assert np.all(Q[:, 1] >= -2.3) and np.all(Q[:, 1] <= 2.3)
    with pytest.raises(lq.InvalidInputError, match=r"^count must be an integer >= 0; got -1$"):
        arm.random_configurations(-1, rng)
    with pytest.raises(lq.InvalidInputError, match=r"^rng must be a numpy.random.Generator"):
        arm.random_configurations(3, 0)  # type: ignore[arg-type]
    with pytest.raises(lq.InvalidInputError, match=r"^margin must be a finite number >= 0 \[rad\]; got -0.1$"):
        arm.random_configurations(3, rng, margin=-0.1)


@pytest.mark.parametrize(
    ("start", "message"),
    [
        ("start: [0.5, 0, 0, 0]\n", "start[0]: 0.5 is outside joint 0 (rail)'s limits [-0.4, 0.4] [m]; give a start inside them"),
        ("start: [0, 0, 0, 2.5]\n", "start[3]: 2.5 is outside joint 3 (bend)'s limits [-2, 2] [rad]; give a start inside them"),
    ],
)  # fmt: skip
def test_a_start_outside_the_limits_is_an_error_naming_the_joint(start: str, message: str, tmp_path: Path) -> None:
    from lynx_qp.taskfile import load_task

    (tmp_path / "arm.urdf").write_text((ARMS / "gantry.urdf").read_text())
    task = tmp_path / "task.yaml"
    task.write_text(f"robot: {{file: arm.urdf, end_effector: tool}}\n{start}duration: 0.1\nreference: {{type: hold}}\n")
    with pytest.raises(lq.TaskFileError) as caught:
        load_task(task)
    assert str(caught.value) == f"{task}: {message}"
    task.write_text(
        "robot: {file: ../arms/panda.urdf, end_effector: panda_hand_tcp}\nduration: 0.1\nreference: {type: hold}\n"
    )
    (tmp_path.parent / "arms").mkdir(exist_ok=True)
    (tmp_path.parent / "arms" / "panda.urdf").write_text((ARMS / "panda.urdf").read_text())
    with pytest.raises(lq.TaskFileError) as caught:
        load_task(task)
    assert str(caught.value) == (
        f"{task}: start: not given, and the default 0 of joint 3 is outside joint 3 (panda_joint4)'s limits "
        "[-3.0718, -0.0698] [rad]; give a start inside them"
    )


def test_robot_names_a_file_by_its_own_ending_even_through_a_link(tmp_path: Path) -> None:
    from lynx_qp.taskfile import load_task

    (tmp_path / "real_file").write_text((ARMS / "gantry.urdf").read_text())
    (tmp_path / "arm.urdf").symlink_to(tmp_path / "real_file")
    task = tmp_path / "task.yaml"
    task.write_text(
        "robot: {file: arm.urdf, end_effector: tool}\nstart: [0, 0, 0, 0]\nduration: 0.1\nreference: {type: hold}\n"
    )
    assert load_task(task)[0].robot.n == 4
    task.write_text("robot: Lynx\nduration: 0.1\nreference: {type: hold}\n")
    with pytest.raises(lq.TaskFileError) as caught:
        load_task(task)
    assert str(caught.value) == (
        f"{task}: robot: must be 'lynx' (the built-in arm) or an arm file's path ending in "
        "['.yaml', '.yml', '.urdf', '.xml']; got 'Lynx'"
    )


def test_load_arm_refuses_what_is_not_a_path() -> None:
    for value in (None, 123):
        with pytest.raises(lq.InvalidInputError, match=r"^path must be a file path \(str or os.PathLike\); got "):
            lq.load_arm(value)  # type: ignore[arg-type]
