"""The task file's reference keys (lynx_qp/taskfile/references.py): orientation along a path,
pose waypoints and pose files, and their faults named by file and key."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from lynx_qp.exceptions import TaskFileError
from lynx_qp.poses import PoseReference
from lynx_qp.rollout import rollout, summarize
from lynx_qp.taskfile import load_task

TASKS = Path(__file__).resolve().parents[2] / "tasks"
LYNX = "duration: 4\nweights: [1, 1, 1, 0, 1, 0]\n"


def _task(folder: Path, text: str, name: str = "task.yaml") -> Path:
    path = folder / name
    path.write_text(text)
    return path


def test_an_orientation_waypoint_relative_to_the_start_turns_the_tool(tmp_path: Path) -> None:
    """frame: start means R = R_start R_given: the key orientations are the start's turned in
    its own axes, and the scenario's reference is a PoseReference reaching them."""
    path = _task(
        tmp_path,
        LYNX + "reference:\n  type: line\n  to: [0.25, 0.0, 0.2]\n  orientation:\n    type: waypoints\n"
        "    rotations: [{rpy: [0, pi/12, 0]}, {quaternion: [1, 0, 0, 0]}]\n    times: [2, 4]\n",
    )
    scenario, _ = load_task(path)
    reference = scenario.reference
    assert isinstance(reference, PoseReference)
    R0 = scenario.robot.fk(scenario.start)[:3, :3]
    R = reference.rotations(np.array([0.0, 2.0, 4.0]))
    np.testing.assert_allclose(R[0], R0, atol=1e-12)
    np.testing.assert_allclose(R[1], R0 @ Rotation.from_rotvec([0.0, np.pi / 12, 0.0]).as_matrix(), atol=1e-12)
    np.testing.assert_allclose(R[2], R0, atol=1e-12)
    np.testing.assert_allclose(reference.positions(np.array([4.0]))[0], [0.25, 0.0, 0.2], atol=1e-12)


def test_a_fixed_orientation_in_the_base_frame_is_taken_as_given(tmp_path: Path) -> None:
    matrix = Rotation.from_euler("xyz", [0.1, -0.2, 0.3]).as_matrix()
    rows = ", ".join("[" + ", ".join(repr(float(x)) for x in row) + "]" for row in matrix)
    path = _task(
        tmp_path,
        LYNX
        + f"reference: {{type: hold, orientation: {{type: fixed, frame: base, rotation: {{matrix: [{rows}]}}}}}}\n",
    )
    reference = load_task(path)[0].reference
    assert isinstance(reference, PoseReference)
    np.testing.assert_allclose(reference.rotations(np.array([1.0]))[0], matrix, atol=1e-12)


def test_a_circle_with_the_tool_normal_to_it(tmp_path: Path) -> None:
    path = _task(
        tmp_path,
        LYNX + "reference: {type: circle, center: [0.255325, 0, 0.19225], radius: 0.03, normal: [1, 0, 0], period: 4,"
        " orientation: {type: normal, axis: z, sign: -1}}\n",
    )
    reference = load_task(path)[0].reference
    assert isinstance(reference, PoseReference)
    np.testing.assert_allclose(reference.rotations(np.array([1.3]))[0][:, 2], [-1.0, 0.0, 0.0], atol=1e-12)


def test_pose_waypoints_and_a_pose_file_build_and_run(tmp_path: Path) -> None:
    (tmp_path / "recorded.csv").write_text(
        "t,x,y,z,qw,qx,qy,qz\n0,0.2553,0,0.2222,1,0,0,0\n2,0.2553,0.02,0.2222,1,0,0,0\n"
    )
    panda = (TASKS.parent / "examples" / "arms" / "panda.urdf").as_posix()
    head = (
        f"robot: {{file: {panda}, end_effector: panda_hand_tcp}}\nstart: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]\n"
        "duration: 2\nweights: [1, 1, 1, 1, 1, 1]\n"
    )
    waypoints = _task(
        tmp_path,
        head + "reference:\n  type: pose_waypoints\n  interpolation: smooth\n  times: [2]\n"
        "  poses: [{position: [0.31, 0.02, 0.48], rpy: [0, 0.2, 0]}]\n",
        "waypoints.yaml",
    )
    scenario, _ = load_task(waypoints)
    summary = summarize(rollout(scenario))
    assert summary["max_position_error_m"] < 1e-4 and summary["max_orientation_error_rad"] < 1e-3
    assert summary["final_position_error_m"] < 1e-6
    played, _ = load_task(_task(tmp_path, head + "reference: {type: pose_file, file: recorded.csv}\n", "file.yaml"))
    assert isinstance(played.reference, PoseReference)
    np.testing.assert_allclose(played.reference.positions(np.array([1.0]))[0], [0.2553, 0.01, 0.2222], atol=1e-12)


@pytest.mark.parametrize(
    ("reference", "message"),
    [
        (
            "{type: hold, orientation: {type: fixed, rotation: {quaternion: [1, 0.2, 0, 0]}}}",
            "reference.orientation.rotation: quaternion must be a unit quaternion",
        ),
        (
            "{type: hold, orientation: {type: fixed, rotation: {rpy: [0, 0, 0], quaternion: [1, 0, 0, 0]}}}",
            "give exactly one of rpy",
        ),
        ("{type: hold, orientation: {type: spin}}", "orientation"),
        (
            "{type: line, to: [0.25, 0, 0.2], orientation: {type: normal}}",
            "reference.orientation: type 'normal' is a circle's only",
        ),
        (
            "{type: hold, orientation: {type: waypoints, rotations: [{rpy: [0, 0, 0]}], times: [1, 2]}}",
            "must hold one time per rotation (1 rotations)",
        ),
        ("{type: pose_file, file: missing.csv}", "reference.file:"),
        (
            "{type: line, to: [-0.2, 0, 0.2], orientation: {type: fixed, rotation: {rpy: [0, 0, 0]}, "
            "follow_azimuth: true}}",
            "reference.orientation.follow_azimuth: the path passes",
        ),
        (
            "{type: hold, orientation: {type: fixed, rotation: {rpy: [0, 0, 0]}, follow_azimuth: 1}}",
            "reference.orientation.follow_azimuth: must be true or false",
        ),
        (  # the keys of the type the file names, not of the union's first member
            "{type: circle, center: [0.2, 0, 0.2], radius: 0.03, period: 5, orientation: {type: normal, "
            "follow_azimuth: true}}",
            "reference.orientation.follow_azimuth: unknown key; accepted keys: ['type', 'axis', 'sign']",
        ),
    ],
)
def test_bad_orientation_keys_are_named(tmp_path: Path, reference: str, message: str) -> None:
    path = _task(tmp_path, LYNX + f"reference: {reference}\n")
    with pytest.raises(TaskFileError) as caught:
        load_task(path)
    text = str(caught.value)
    assert str(path) in text and message in text, text


def test_the_shipped_panda_pose_circle_holds_10_um_and_1e_4_rad() -> None:
    scenario, _ = load_task(TASKS / "panda_pose_circle.yaml")
    assert isinstance(scenario.reference, PoseReference)
    assert scenario.dt == 0.01 and scenario.duration == 12.0
    summary = summarize(rollout(scenario))
    assert summary["statuses"] == {"optimal": 1200}
    assert summary["max_orientation_error_rad"] < 1e-4 and summary["max_position_error_m"] < 1e-5


def test_follow_azimuth_turns_the_orientation_about_the_base_with_the_path(tmp_path: Path) -> None:
    """follow_azimuth: the key orientations (relative to the start) turned about the base z axis
    by the tip's azimuth since the start (poses.TurningWithAzimuth), what the Lynx can reach."""
    text = (
        LYNX + "reference:\n  type: line\n  to: [0.15, 0.15, 0.2]\n  orientation:\n    type: fixed\n"
        "    rotation: {rpy: [0, 0, 0]}\n    follow_azimuth: {follow}\n"
    )
    turned = load_task(_task(tmp_path, text.replace("{follow}", "true")))[0]
    held = load_task(_task(tmp_path, text.replace("{follow}", "false"), "held.yaml"))[0]
    t = np.array([0.0, 4.0])
    p = turned.reference.positions(t)
    azimuth = np.arctan2(p[:, 1], p[:, 0])
    R_turned, R_held = turned.reference.rotations(t), held.reference.rotations(t)  # type: ignore[attr-defined]
    np.testing.assert_allclose(R_held[1], R_held[0], atol=1e-15)
    turn = Rotation.from_rotvec([0.0, 0.0, azimuth[1] - azimuth[0]]).as_matrix()
    np.testing.assert_allclose(R_turned[1], turn @ R_held[1], atol=1e-12)
    assert azimuth[1] - azimuth[0] > 0.5


def test_the_shipped_lynx_pose_circle_holds_10_um_and_1e_4_rad(tmp_path: Path) -> None:
    """The acceptance's pose circle on the 5-joint Lynx (4 cm, the pen tilting 30 degrees and
    turning +-90 degrees about its axis and back, 12 s, dt 0.01, all six axes), its poses kept
    reachable by follow_azimuth; without it the same file misses by centimetres."""
    scenario, _ = load_task(TASKS / "lynx_pose_circle.yaml")
    assert scenario.robot.n == 5 and scenario.dt == 0.01 and scenario.duration == 12.0
    summary = summarize(rollout(scenario))
    assert summary["statuses"] == {"optimal": 1200}
    assert summary["max_position_error_m"] < 1e-5 and summary["max_orientation_error_rad"] < 1e-4
    reference = scenario.reference
    assert isinstance(reference, PoseReference)
    R = reference.rotations(np.linspace(0.0, 12.0, 121))
    turns = Rotation.from_matrix(R[0].T @ R).magnitude()  # the pen turns a long way from the start
    assert np.degrees(turns.max()) > 80.0
    text = (TASKS / "lynx_pose_circle.yaml").read_text().replace("follow_azimuth: true", "follow_azimuth: false")
    loose, _ = load_task(_task(tmp_path, text))
    assert summarize(rollout(loose))["max_position_error_m"] > 1e-3


def test_waypoints_take_one_orientation_per_point(tmp_path: Path) -> None:
    """DESIGN.md's form: `orientations:` beside `points:`, SLERP under the points' timing law,
    relative to the start orientation (frame: start, the default) or as given (frame: base)."""
    text = (
        LYNX + "reference:\n  type: waypoints\n  points: [[0.22, 0.10, 0.15], [0.20, -0.10, 0.12]]\n"
        "  orientations: [{rpy: [0, pi/12, 0]}, {quaternion: [1, 0, 0, 0]}]\n  times: [2, 4]\n"
        "  interpolation: smooth\n"
    )
    scenario, _ = load_task(_task(tmp_path, text))
    reference = scenario.reference
    assert isinstance(reference, PoseReference)
    R0 = scenario.robot.fk(scenario.start)[:3, :3]
    R = reference.rotations(np.array([0.0, 2.0, 3.0, 4.0]))
    tilt = Rotation.from_euler("xyz", [0, np.pi / 12, 0]).as_matrix()
    np.testing.assert_allclose(R[0], R0, atol=1e-12)
    np.testing.assert_allclose(R[1], R0 @ tilt, atol=1e-12)
    np.testing.assert_allclose(R[3], R0, atol=1e-12)
    np.testing.assert_allclose(reference.positions(np.array([2.0]))[0], [0.22, 0.10, 0.15], atol=1e-12)
    base, _ = load_task(_task(tmp_path, text.replace("  interpolation", "  frame: base\n  interpolation"), "b.yaml"))
    np.testing.assert_allclose(base.reference.rotations(np.array([2.0]))[0], tilt, atol=1e-12)  # type: ignore[attr-defined]
    for wrong, message in (
        ("[{rpy: [0, 0, 0]}]", "orientations: must hold one orientation per point (2 points); got 1"),
        ("[{rpy: [0, 0, 0]}, {rpy: [0, 0, 0]}]\n  orientation: {type: fixed, rotation: {rpy: [0, 0, 0]}}",
         "give orientations (one per point) or orientation, not both"),
    ):  # fmt: skip
        bad = text.replace("[{rpy: [0, pi/12, 0]}, {quaternion: [1, 0, 0, 0]}]", wrong)
        with pytest.raises(TaskFileError, match=message.replace("(", r"\(").replace(")", r"\)")):
            load_task(_task(tmp_path, bad, "bad.yaml"))
