"""The controller and reference registries: one entry is all a new type needs to reach task
files, `lynx-qp run --controller`, the CLI's help and the benchmark."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

import numpy as np
import pytest

from lynx_qp import bench
from lynx_qp.arm import SerialArm
from lynx_qp.cli import main
from lynx_qp.controllers import CONTROLLER_TYPES, Controller, ControllerOptions, ControllerType, make_controller
from lynx_qp.exceptions import InvalidInputError, TaskFileError
from lynx_qp.peers import available_peers
from lynx_qp.rollout import rollout
from lynx_qp.taskfile import REFERENCE_TYPES, ReferenceOptions, ReferenceType, load_task
from lynx_qp.trajectories import Hold, Reference


class BrakeController(Controller):
    """A controller of the test's own: dq = -brake * q (a pull toward zero), ignoring the target."""

    name = "brake"

    def __init__(
        self, robot: SerialArm, dt: float, weights: Any, closed_loop: bool, gain: float, brake: float = 1.0
    ) -> None:
        super().__init__(robot, dt, weights, closed_loop, gain)
        self.brake = brake

    def step(self, q: np.ndarray, target: np.ndarray, twist_ff: np.ndarray) -> tuple[np.ndarray, str]:
        return -self.brake * q, "ok"


class BrakeOptions(ControllerOptions):
    type: Literal["brake"] = "brake"
    brake: float = 1.0

    def factory_options(self, robot: SerialArm, source: str) -> dict[str, Any]:
        return {"brake": self.brake}


class PauseReference(ReferenceOptions):
    type: Literal["pause"]
    at: float = 0.0

    def build(self, robot: SerialArm, start: np.ndarray, duration: float, source: str) -> Reference:
        return Hold(robot.fk(start)[:3, 3])


@pytest.fixture
def registered(monkeypatch: pytest.MonkeyPatch) -> None:
    """The test's controller and reference types, each one registry line."""
    monkeypatch.setitem(CONTROLLER_TYPES, "brake", ControllerType(BrakeController, BrakeOptions, "pulls q to zero"))
    monkeypatch.setitem(REFERENCE_TYPES, "pause", ReferenceType(PauseReference, "stay where you are"))


def _task(tmp_path: Path, controller: str, reference: str = "{type: hold}") -> Path:
    path = tmp_path / "t.yaml"
    path.write_text(
        f"start: [0.3, 0.2, -0.2, 0.1, 0.1]\nduration: 0.2\nreference: {reference}\ncontroller: {controller}\n"
    )
    return path


def test_a_registered_controller_reaches_task_files_and_rollouts(registered: None, tmp_path: Path) -> None:
    scenario, _ = load_task(_task(tmp_path, "{type: brake, brake: 2.5, gain: 3}"))
    assert scenario.controller.type == "brake" and scenario.controller.options == {"brake": 2.5}
    assert scenario.controller.gain == 3.0
    record = rollout(scenario)
    np.testing.assert_allclose(record.dq[1], -2.5 * np.array([0.3, 0.2, -0.2, 0.1, 0.1]))
    assert isinstance(make_controller("brake", scenario.robot, 0.01, np.ones(6)), BrakeController)


def test_a_registered_controllers_keys_are_its_schema(registered: None, tmp_path: Path) -> None:
    with pytest.raises(TaskFileError, match=r"controller\.damping: not an option of controller type 'brake'; "
                       r"its keys: \['type', 'closed_loop', 'gain', 'feedforward', 'brake'\]"):  # fmt: skip
        load_task(_task(tmp_path, "{type: brake, damping: 0.1}"))
    with pytest.raises(TaskFileError, match=r"controller\.brake: must be a number; got 'hard'"):
        load_task(_task(tmp_path, "{type: brake, brake: hard}"))
    with pytest.raises(
        TaskFileError, match=r"controller\.type: must be one of \['pinv', 'dls', 'qp', 'mink', 'brake'\]"
    ):
        load_task(_task(tmp_path, "{type: lqr}"))
    with pytest.raises(InvalidInputError, match="'brake'"):
        make_controller("lqr", load_task(_task(tmp_path, "{type: brake}"))[0].robot, 0.01, np.ones(6))


def test_a_registered_controller_reaches_the_command_line(
    registered: None, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _task(tmp_path, "{type: qp, posture: {q: [0, 0, 0, 0, 0]}}")
    assert main(["run", str(path), "--controller", "brake", "--no-plots", "--out", str(tmp_path / "out")]) == 0
    captured = capsys.readouterr()
    assert "note: --controller brake: ignoring the file's controller options ['posture']" in captured.err
    assert '"controller": "brake"' in (tmp_path / "out" / "summary.json").read_text()
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    assert "brake: pulls q to zero" in " ".join(capsys.readouterr().out.split())


def test_the_benchmark_runs_every_registered_controller(registered: None, tmp_path: Path) -> None:
    path = tmp_path / "b.yaml"
    path.write_text("duration: 0.1\nreference: {type: hold}\nbenchmark: {returns_at: 0.05}\n")
    rows, _ = bench.run_scenario(path)
    assert [row["controller"] for row in rows] == ["pinv", "dls", "qp", "mink", "brake", *available_peers()]
    assert [row["controller"] for row in bench.sweep_run(0, ["qp", "brake"])] == ["qp", "brake"]
    assert "brake" in bench.reach_controllers()


def test_worker_processes_run_a_type_registered_here(registered: None) -> None:
    """The sweep and the reach rows in loky workers, which import a fresh registry."""
    rows = bench.sweep(2, seed=0, n_jobs=2)
    assert [row["controller"] for row in rows] == ["pinv", "dls", "qp", "mink", "brake"] * 2
    brake = [row for row in rows if row["controller"] == "brake"]
    assert all(row["recovery_s"] == "never" for row in brake)  # it ignores the reference
    reach = {row["controller"]: row for row in bench.reach_experiment(2, n_jobs=2)}
    assert reach["brake"]["targets"] == 2 and reach["brake"]["runs_with_a_violation"] == 0


def test_reused_workers_forget_a_type_no_longer_registered(monkeypatch: pytest.MonkeyPatch) -> None:
    """loky keeps its workers between calls: the next caller's registry is theirs, whole."""
    with monkeypatch.context() as patch:
        patch.setitem(CONTROLLER_TYPES, "brake", ControllerType(BrakeController, BrakeOptions, "pulls q to zero"))
        assert "brake" in {row["controller"] for row in bench.sweep(2, seed=0, n_jobs=2)}
    assert [row["controller"] for row in bench.sweep(2, seed=0, n_jobs=2)] == ["pinv", "dls", "qp", "mink"] * 2


def test_a_registered_reference_reaches_task_files(registered: None, tmp_path: Path) -> None:
    scenario, _ = load_task(_task(tmp_path, "{type: qp}", "{type: pause, at: 1.5}"))
    assert isinstance(scenario.reference, Hold)
    with pytest.raises(TaskFileError, match=r"reference\.at: must be a number; got 'x'"):
        load_task(_task(tmp_path, "{type: qp}", "{type: pause, at: x}"))
    with pytest.raises(TaskFileError, match=r"reference\.type: must be one of \[.*'joint_velocity', 'pause'\]"):
        load_task(_task(tmp_path, "{type: qp}", "{type: spiral}"))


def test_the_built_in_entries_are_consistent() -> None:
    for name, entry in CONTROLLER_TYPES.items():
        assert entry.options(type=name).type == name
        assert entry.factory.name == name  # the record's controller column is the registry name
        assert entry.description and "\n" not in entry.description
    for name, reference in REFERENCE_TYPES.items():
        assert reference.options.model_fields["type"].annotation == Literal[name]  # type: ignore[valid-type]
        assert reference.description and "\n" not in reference.description
