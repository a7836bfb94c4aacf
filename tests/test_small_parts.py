"""Small parts the larger tests pass through without looking: the kinematic plant's step, the
MuJoCo plant's kept warning, an arm's repr and partial limits, the YAML duplicate-key error,
the message helpers' length limits, regenerating the shipped Lynx files, and the URDF
exporter's rpy (gimbal lock included), escaping and one-sided joints."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp._fields import show
from lynx_qp._yaml import DuplicateKeyError
from lynx_qp.plants import KinematicPlant, MujocoPlant
from lynx_qp.robots._common import names_list


def test_the_kinematic_plant_integrates_one_period(robot: lq.LynxArm) -> None:
    plant = KinematicPlant(robot, 0.02)
    q = plant.reset(np.array([0.1, 0.2, 0.3, 0.4, 0.5]))
    np.testing.assert_allclose(plant.step(q, np.array([1.0, -2.0, 0.0, 0.5, 10.0])), [0.12, 0.16, 0.3, 0.41, 0.7])


def test_the_mujoco_plant_keeps_mujocos_warning_text(
    robot: lq.LynxArm, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    plant = MujocoPlant(robot, 0.01)
    q = plant.reset(np.zeros(5))
    assert plant.last_warning is None
    plant.step(q, np.full(5, 1e12))
    assert (
        plant.unstable
        and plant.last_warning is not None
        and plant.last_warning.startswith("Nan, Inf or huge value in CTRL")
    )
    assert list(tmp_path.iterdir()) == []


def test_an_arms_repr_names_its_class(robot: lq.LynxArm) -> None:
    assert repr(robot) == "LynxArm(name='lynx', n=5)"
    assert repr(lq.SerialArm(robot.dh, robot.q_min, robot.q_max)) == "SerialArm(name='arm', n=5)"


@pytest.mark.parametrize("key", ["q_min", "q_max", "dq_max"])
def test_with_limits_replaces_only_what_it_is_given(robot: lq.LynxArm, key: str) -> None:
    value = {"q_min": -np.full(5, 0.5), "q_max": np.full(5, 0.5), "dq_max": np.full(5, 0.25)}[key]
    arm = robot.with_limits(**{key: value})
    for name in ("q_min", "q_max", "dq_max"):
        np.testing.assert_array_equal(getattr(arm, name), value if name == key else getattr(robot, name))


def test_a_duplicate_key_error_says_which_key_and_line() -> None:
    error = DuplicateKeyError("dt", 4)
    assert str(error) == "duplicate key 'dt' at line 4"
    assert error.problem == "duplicate key 'dt' (line 4); each key may appear once"


def test_message_helpers_keep_values_short() -> None:
    assert show("x" * 78) == "'" + "x" * 78 + "'"  # 80 characters: whole
    assert show("x" * 79) == "'" + "x" * 76 + "..."  # 81: cut to 80
    names = [f"j{i}" for i in range(41)]
    listed = ", ".join(repr(name) for name in names[:40])
    assert names_list(names[:40]) == f"[{listed}]"
    assert names_list(names) == f"[{listed}, ...]"
    assert names_list(names[:3], most=2) == "['j0', 'j1', ...]"


def test_the_shipped_lynx_files_are_what_export_writes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib

    lynx_module = importlib.import_module("lynx_qp.lynx")
    from lynx_qp.robots.export import write_lynx_files

    shipped = lynx_module.URDF_FILE.read_text(), lynx_module.MJCF_FILE.read_text()
    monkeypatch.setattr(lynx_module, "URDF_FILE", tmp_path / "lynx.urdf")
    monkeypatch.setattr(lynx_module, "MJCF_FILE", tmp_path / "lynx.xml")
    write_lynx_files()
    assert ((tmp_path / "lynx.urdf").read_text(), (tmp_path / "lynx.xml").read_text()) == shipped


def test_the_osqp_backend_steps_without_a_warning(robot: lq.LynxArm) -> None:
    import warnings

    controller = lq.QPController(robot, 0.01, solver="osqp")
    q = np.full(5, 0.3)
    with warnings.catch_warnings():
        warnings.filterwarnings("error", category=PendingDeprecationWarning)  # osqp's, on every solve
        dq = controller.track(q, robot.fk(np.full(5, 1.2))).dq  # far: the speed limits bind, osqp solves
    assert np.all(np.isfinite(dq)) and np.linalg.norm(dq) > 0


def _rz_ry_rx(roll: float, pitch: float, yaw: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    Rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    Ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    Rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return Rz @ Ry @ Rx


@pytest.mark.parametrize(
    ("roll", "pitch", "yaw"),
    [(0.3, -0.7, 2.1), (-2.5, 1.2, -0.4), (0.9, np.pi / 2, 0.2), (-0.6, -np.pi / 2, 1.1)],
)
def test_rpy_of_rebuilds_the_rotation_also_in_gimbal_lock(roll: float, pitch: float, yaw: float) -> None:
    """URDF's rpy: rotation = Rz(yaw) Ry(pitch) Rx(roll); at pitch = +-90 deg only roll -+ yaw
    is defined, and rpy_of puts it all in yaw (roll 0)."""
    from lynx_qp.robots.export import rpy_of

    rotation = _rz_ry_rx(roll, pitch, yaw)
    got = rpy_of(rotation)
    np.testing.assert_allclose(_rz_ry_rx(*got), rotation, atol=1e-12)
    np.testing.assert_allclose(got[1], pitch, atol=1e-7)
    if abs(abs(pitch) - np.pi / 2) < 1e-9:
        assert got[0] == 0.0
    else:
        np.testing.assert_allclose(got, (roll, pitch, yaw), atol=1e-12)


def test_urdf_export_escapes_quoted_names_and_writes_one_sided_joints_continuous(robot: lq.LynxArm) -> None:
    """Names with quotes and ampersands survive the XML; a revolute joint with an infinite
    bound is written continuous, with no lower/upper (URDF's revolute needs both)."""
    import xml.etree.ElementTree as ET

    from lynx_qp.robots.export import urdf

    arm = lq.SerialArm(
        robot.dh,
        [-1.0, -np.inf, -2.0, -np.inf, -1.5],
        [1.0, 2.0, 2.0, np.inf, 1.5],
        name='the "first" arm & co',
        joint_names=['a"0', "b&1", "<c2>", "d3", "e4"],
    )
    root = ET.fromstring(urdf(arm))
    assert root.get("name") == 'the "first" arm & co'
    joints = root.findall("joint")
    assert [j.get("name") for j in joints] == ['a"0', "b&1", "<c2>", "d3", "e4", "end_effector_joint"]
    assert [j.get("type") for j in joints] == ["revolute", "continuous", "revolute", "continuous", "revolute", "fixed"]
    limits = [j.find("limit") for j in joints[:5]]
    assert [(lim.get("lower"), lim.get("upper")) for lim in limits] == [  # type: ignore[union-attr]
        ("-1", "1"), (None, None), ("-2", "2"), (None, None), ("-1.5", "1.5"),
    ]  # fmt: skip
