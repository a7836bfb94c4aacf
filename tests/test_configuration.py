"""configuration.py and the arms' named frames: poses and Jacobians of any frame."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import lynx_qp as lq

ARMS = Path(__file__).resolve().parent.parent / "examples" / "arms"


@pytest.fixture(scope="module")
def panda() -> lq.SerialArm:
    return lq.load_arm(ARMS / "panda.urdf", end_effector="panda_hand_tcp")


def _finite_difference(robot: lq.SerialArm, q: np.ndarray, frame: object, h: float = 1e-6) -> np.ndarray:
    """(6, n) from central differences of Configuration.pose: position rows and the rotation
    vector of R(q + h e_i) R(q - h e_i)^T / 2h."""
    J = np.empty((6, robot.n))
    for i in range(robot.n):
        step = np.zeros(robot.n)
        step[i] = h
        plus = lq.Configuration(robot, q + step).pose(frame)
        minus = lq.Configuration(robot, q - step).pose(frame)
        J[:3, i] = (plus[:3, 3] - minus[:3, 3]) / (2 * h)
        J[3:, i] = lq.lie.so3_log(plus[:3, :3] @ minus[:3, :3].T) / (2 * h)
    return J


def test_urdf_frames_hold_every_link_on_the_chain_fixed_children_included(panda: lq.SerialArm) -> None:
    names = panda.frame_names
    for link in ("panda_link0", "panda_link4", "panda_link7", "panda_link8", "panda_hand", "panda_hand_tcp"):
        assert link in names
    with pytest.raises(lq.InvalidInputError, match=r"panda_link9.*panda_link8"):
        panda.frame_ref("panda_link9")


def test_panda_frame_jacobians_equal_finite_differences(panda: lq.SerialArm, rng: np.random.Generator) -> None:
    for q in panda.random_configurations(5, rng, margin=0.1):
        cfg = lq.Configuration(panda, q)
        for frame in ("panda_link3", "panda_link4", "panda_link8", "panda_hand", None):
            np.testing.assert_allclose(cfg.jacobian(frame), _finite_difference(panda, q, frame), atol=1e-7)


def test_end_effector_frame_is_fk(panda: lq.SerialArm, robot: lq.LynxArm, rng: np.random.Generator) -> None:
    for arm in (panda, robot):
        q = arm.random_configurations(1, rng)[0]
        cfg = lq.Configuration(arm, q)
        np.testing.assert_allclose(cfg.pose(), arm.fk(q), atol=1e-12)
        np.testing.assert_allclose(cfg.jacobian(), arm.jacobian(q), atol=1e-12)
    np.testing.assert_allclose(
        lq.Configuration(panda, q := panda.random_configurations(1, rng)[0]).pose("panda_hand_tcp"),
        panda.fk(q),
        atol=1e-12,
    )


def test_dh_frames_by_index_and_name(robot: lq.LynxArm, rng: np.random.Generator) -> None:
    q = robot.random_configurations(1, rng)[0]
    cfg = lq.Configuration(robot, q)
    frames = robot.frames(q)
    assert robot.frame_names == tuple(f"frame{k}" for k in range(robot.n + 1))
    for k in range(robot.n + 1):
        np.testing.assert_allclose(cfg.pose(k), frames[k], atol=1e-14)
        np.testing.assert_allclose(cfg.pose(f"frame{k}"), frames[k], atol=1e-14)
    np.testing.assert_allclose(cfg.jacobian(3), _finite_difference(robot, q, 3), atol=1e-7)
    assert not cfg.jacobian(3)[:, 3:].any()  # joints past the frame do not move it


def test_mjcf_bodies_and_sites_on_the_chain(rng: np.random.Generator) -> None:
    import mujoco

    path = Path(lq.__file__).parent / "arms" / "lynx.xml"
    arm = lq.load_arm(path, end_effector="end_effector")
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    q = arm.random_configurations(1, rng)[0]
    data.qpos[: arm.n] = q
    mujoco.mj_kinematics(model, data)
    cfg = lq.Configuration(arm, q)
    checked = 0
    for name in arm.frame_names:
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name)
        if site >= 0:
            position, rotation = data.site_xpos[site], data.site_xmat[site].reshape(3, 3)
        elif body >= 0:
            position, rotation = data.xpos[body], data.xmat[body].reshape(3, 3)
        else:
            continue
        np.testing.assert_allclose(cfg.pose(name)[:3, 3], position, atol=1e-12)
        np.testing.assert_allclose(cfg.pose(name)[:3, :3], rotation, atol=1e-12)
        checked += 1
    assert checked >= arm.n


def test_configuration_arrays_are_read_only(robot: lq.LynxArm) -> None:
    cfg = lq.Configuration(robot, np.zeros(5))
    with pytest.raises(ValueError, match="read-only"):
        cfg.pose()[0, 0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        cfg.jacobian(2)[0, 0] = 1.0
    with pytest.raises(lq.InvalidInputError, match=r"q must be finite; entry 1 is nan"):
        lq.Configuration(robot, [0.0, np.nan, 0.0, 0.0, 0.0])
