"""Quick checks closing gaps the mutation run found: lynx_qp.cli.main's last-resort handlers
(a closed pipe, an OSError, an interrupt wrapped by numba, the start-up Ctrl-C handler, no
command, sys.argv), the output folders of lynx_qp._outputs (their messages, and that removing a
leftover folder never replaces the real outcome), summary.json's layout and the NaN counts of a
record that blew up part-way, task files (a start on its limits, returns_at at the end, the
checks of a registered controller type's keys) and the YAML reader's aliases. The slow
end-to-end tests reach the CLI's handlers through a subprocess; these reach them in-process."""

from __future__ import annotations

import errno
import io
import os
import shutil
import signal
import sys
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace
from typing import Any, Literal

import numpy as np
import pytest

from lynx_qp import _interrupt, _outputs, _yaml, cli
from lynx_qp import rollout as rollout_module
from lynx_qp._fields import FileModel
from lynx_qp._interrupt import INTERRUPTED
from lynx_qp.arm import SerialArm
from lynx_qp.controllers import CONTROLLER_TYPES, Controller, ControllerOptions, ControllerType
from lynx_qp.exceptions import LynxQPError, TaskFileError
from lynx_qp.rollout import ControllerSpec, Record, Scenario, rollout, summarize
from lynx_qp.taskfile import load_task
from lynx_qp.trajectories import Hold, JointVelocity


def _failing_command(error: BaseException) -> Any:
    def command(args: object) -> int:
        raise error

    return command


@pytest.mark.parametrize(
    ("error", "expected"),
    [
        (OSError(errno.ENOSPC, "No space left on device"), "error: No space left on device\n"),
        (
            OSError(errno.ENAMETOOLONG, "File name too long", "/tmp/yyyy"),
            "error: File name too long: /tmp/yyyy\n",
        ),
        (OSError("a message\n  over two lines"), "error: a message over two lines\n"),
    ],
    ids=["no file name", "with a file name", "no strerror"],
)
def test_an_os_error_is_one_line_on_stderr_and_exit_2(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], error: OSError, expected: str
) -> None:
    monkeypatch.setattr(cli, "_command", _failing_command(error))
    assert cli.main(["pose"]) == 2
    assert capsys.readouterr() == ("", expected)


def test_a_closed_pipe_sends_the_rest_of_stdout_to_devnull_and_exits_0(monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[tuple[Any, ...]] = []
    fake_os = SimpleNamespace(
        devnull=os.devnull,
        O_WRONLY=os.O_WRONLY,
        open=lambda path, flags: calls.append(("open", path, flags)) or 41,
        dup2=lambda fd, fd2: calls.append(("dup2", fd, fd2)),
    )
    monkeypatch.setattr(cli, "os", fake_os)  # this module's os only
    monkeypatch.setattr(sys, "stdout", SimpleNamespace(fileno=lambda: 17))
    monkeypatch.setattr(cli, "_command", _failing_command(BrokenPipeError(errno.EPIPE, "Broken pipe")))
    assert cli.main(["pose"]) == 0
    assert calls == [("open", os.devnull, os.O_WRONLY), ("dup2", 41, 17)]


def test_an_interrupt_wrapped_by_numba_is_one_line_and_exit_130(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def wrapped() -> SystemError:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as interrupt:
            try:
                raise SystemError("returned a result with an exception set") from interrupt
            except SystemError as error:
                return error

    monkeypatch.setattr(cli, "_command", _failing_command(wrapped()))
    assert cli.main(["pose"]) == 130
    assert capsys.readouterr() == ("", INTERRUPTED + "\n")


def test_an_unexpected_error_is_not_taken_for_an_interrupt(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(cli, "_command", _failing_command(ValueError("a bug")))
    with pytest.raises(ValueError, match=r"^a bug$"):
        cli.main(["pose"])


def test_a_foreign_folder_is_named_by_its_first_five_files_comma_separated(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    for name in "abcdefg":
        (out / f"{name}.txt").write_text("mine")
    with pytest.raises(LynxQPError) as raised:
        _outputs.check_owned(out, "run")
    assert str(raised.value) == (
        f"--out: {out} holds files lynx-qp run did not write (a.txt, b.txt, c.txt, d.txt, e.txt); "
        "choose another folder or move them"
    )


def test_an_ancestor_that_cannot_be_written_is_named(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """As root every folder is writable, so the read-only folder is os.access's answer."""
    read_only = SimpleNamespace(W_OK=os.W_OK, X_OK=os.X_OK, access=lambda path, mode: not mode & os.W_OK)
    monkeypatch.setattr(_outputs, "os", read_only)  # this module's os only
    out = tmp_path / "new" / "run"
    with pytest.raises(LynxQPError) as raised:
        _outputs.check_owned(out, "run")
    assert str(raised.value) == f"--out: {tmp_path} is not writable, so {out} cannot be created"


def test_a_failed_write_is_one_line_and_leaves_no_staging_folder(tmp_path: Path) -> None:
    def write(folder: Path) -> None:
        (folder / "summary.json").write_text("{}")
        raise OSError(errno.ENOSPC, "No space left on device")

    out = tmp_path / "run"
    with pytest.raises(LynxQPError) as raised:
        _outputs.replace_folder(out, "run", write)
    assert str(raised.value) == f"--out: cannot write {out} (No space left on device)"
    assert list(tmp_path.iterdir()) == []


@pytest.fixture
def stubborn_rmtree(monkeypatch: pytest.MonkeyPatch) -> None:
    """shutil.rmtree on a folder that cannot be removed: it raises unless told to ignore errors."""
    real = shutil.rmtree

    def rmtree(path: Any, ignore_errors: bool = False, **options: Any) -> None:
        if not ignore_errors:
            raise PermissionError(errno.EACCES, "Permission denied", str(path))
        real(path, ignore_errors=True)

    monkeypatch.setattr(_outputs.shutil, "rmtree", rmtree)


@pytest.mark.usefixtures("stubborn_rmtree")
def test_an_old_folder_that_cannot_be_removed_does_not_fail_the_replacement(tmp_path: Path) -> None:
    out = tmp_path / "run"
    _outputs.replace_folder(out, "run", lambda folder: (folder / "old.png").write_text("old"))
    _outputs.replace_folder(out, "run", lambda folder: (folder / "new.png").write_text("new"))
    assert sorted(p.name for p in out.iterdir()) == [_outputs.MARKER, "new.png"]


@pytest.mark.usefixtures("stubborn_rmtree")
@pytest.mark.parametrize(
    ("error", "raised_as"),
    [(OSError(errno.ENOSPC, "No space left on device"), LynxQPError), (KeyboardInterrupt(), KeyboardInterrupt)],
    ids=["os error", "interrupt"],
)
def test_a_staging_folder_that_cannot_be_removed_keeps_the_first_error(
    tmp_path: Path, error: BaseException, raised_as: type[BaseException]
) -> None:
    def write(folder: Path) -> None:
        raise error

    with pytest.raises(raised_as):
        _outputs.replace_folder(tmp_path / "run", "run", write)


def _record(q: np.ndarray, dq: np.ndarray) -> Record:
    rows, n = q.shape
    return Record(
        scenario="tiny", controller="qp", plant="kinematic", dt=0.1, t=np.arange(rows) * 0.1, q=q, dq=dq,
        p=np.zeros((rows, 3)), p_ref=np.zeros((rows, 3)), position_error=np.full(rows, 1e-3),
        orientation_error=np.zeros(rows), sigma_min=np.full(rows, 0.1), step_time_s=np.full(rows, 1e-5),
        status=["ok"] * rows, dq_max=np.full(n, 2.0), q_min=np.full(n, -1.0), q_max=np.full(n, 1.0),
        weights=np.array([1, 1, 1, 0, 0, 0.0]),
    )  # fmt: skip


def test_a_record_that_blew_up_part_way_counts_only_its_bad_steps() -> None:
    """Step 2 has a NaN q and step 3 a NaN dq: two NaN steps, and the peak speed ratio is that
    of the finite steps (0.5 / 2)."""
    q, dq = np.zeros((4, 2)), np.full((4, 2), 0.5)
    q[2, 0] = np.nan
    dq[3, 1] = np.nan
    summary = summarize(_record(q, dq))
    assert summary["nan_steps"] == 2
    assert summary["peak_joint_speed_ratio"] == 0.25


class _LeashOptions(ControllerOptions):
    """A registered controller type's options, with a key (leash) no built-in type takes."""

    type: Literal["leash"] = "leash"
    leash: float = 1.0

    def factory_options(self, robot: SerialArm, source: str) -> dict[str, Any]:
        return {"leash": self.leash}


def test_a_controller_without_a_type_is_checked_as_the_default_qp(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(CONTROLLER_TYPES, "leash", ControllerType(lambda *args, **options: None, _LeashOptions, "x"))
    path = tmp_path / "t.yaml"
    path.write_text("duration: 0.2\nreference: {type: hold}\ncontroller: {leash: 2}\n")
    qp_keys = list(CONTROLLER_TYPES["qp"].options.model_fields)
    with pytest.raises(TaskFileError) as raised:
        load_task(path)
    assert str(raised.value) == (
        f"{path}: controller.leash: not an option of controller type 'qp'; its keys: {qp_keys}"
    )


def test_no_command_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as raised:
        cli.main([])
    assert raised.value.code == 2
    assert capsys.readouterr() == (
        "",
        "error: lynx-qp: the following arguments are required: command (see lynx-qp --help)\n",
    )


def test_without_argv_the_words_after_the_program_name_are_read(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(sys, "argv", ["lynx-qp", "pose", "0", "0", "-pi/2", "0", "0", "--json"])
    assert cli.main() == 0
    assert '"q_rad": [\n    0.0,\n    0.0,\n    -1.5707963267948966,' in capsys.readouterr().out


def test_an_end_effector_without_an_arm_file_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["pose", "--end-effector", "tool"]) == 2
    assert capsys.readouterr() == (
        "",
        "error: --end-effector: needs --arm FILE (the built-in Lynx's end effector is fixed)\n",
    )


def test_the_start_up_ctrl_c_handler_is_replaced_by_keyboard_interrupt(capsys: pytest.CaptureFixture[str]) -> None:
    """While importing, a Ctrl-C writes one line and exits (lynx_qp._interrupt); once main runs,
    it is a KeyboardInterrupt again, which main reports itself."""
    previous = signal.signal(signal.SIGINT, _interrupt.while_starting)
    try:
        assert cli.main(["pose"]) == 0
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, previous)
    assert capsys.readouterr().out.startswith("arm: lynx (n = 5)\n")


@pytest.mark.parametrize("limit", ["q_min", "q_max"])
def test_a_start_exactly_on_the_joint_limits_is_inside_them(tmp_path: Path, robot: SerialArm, limit: str) -> None:
    start = getattr(robot, limit)
    path = tmp_path / "t.yaml"
    path.write_text(f"duration: 0.2\nreference: {{type: hold}}\nstart: [{', '.join(map(repr, start.tolist()))}]\n")
    scenario, _ = load_task(path)
    np.testing.assert_array_equal(scenario.start, start)


def test_a_benchmark_may_return_exactly_at_the_end(tmp_path: Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_text("duration: 2.0\nreference: {type: hold}\nbenchmark: {returns_at: 2.0}\n")
    scenario, _ = load_task(path)
    assert scenario.benchmark is not None and scenario.benchmark.returns_at == 2.0


def test_an_alias_to_an_enclosing_list_is_read_as_yaml_does() -> None:
    """PyYAML builds a mapping's values after the mapping: an alias inside it to the list that
    holds it is that same list (the schema then refuses it, naming the entry)."""
    data = _yaml.parse("a: &b [1, {c: *b}]\n", "t.yaml", ValueError)
    assert data["a"][0] == 1 and data["a"][1]["c"] is data["a"]


class _Gain(FileModel):
    k: float = 1.0


class _Inner(FileModel):
    deeper: _Gain | None = None


class _TunedOptions(ControllerOptions):
    """A registered type's options with a mapping of the user's names to models (gains) and a
    model inside a model (inner.deeper): the key paths of errors go through both."""

    type: Literal["tuned"] = "tuned"
    gains: dict[str, _Gain] | None = None
    inner: _Inner | None = None

    def factory_options(self, robot: SerialArm, source: str) -> dict[str, Any]:
        return {}


@pytest.mark.parametrize(
    ("controller", "message"),
    [
        ("{type: tuned, gains: {base: {kk: 1}}}", "controller.gains.base.kk: unknown key; accepted keys: ['k']"),
        ("{type: tuned, inner: {deeper: {kk: 1}}}", "controller.inner.deeper.kk: unknown key; accepted keys: ['k']"),
    ],
    ids=["a user's name in a mapping", "a model in a model"],
)
def test_an_unknown_key_deep_in_a_registered_type_names_the_keys_accepted_there(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, controller: str, message: str
) -> None:
    monkeypatch.setitem(CONTROLLER_TYPES, "tuned", ControllerType(lambda *args, **options: None, _TunedOptions, "x"))
    path = tmp_path / "t.yaml"
    path.write_text(f"duration: 0.2\nreference: {{type: hold}}\ncontroller: {controller}\n")
    with pytest.raises(TaskFileError) as raised:
        load_task(path)
    assert str(raised.value) == f"{path}: {message}"


def _hold(robot: SerialArm, steps: int = 3, **options: Any) -> Scenario:
    start = np.zeros(robot.n)
    return Scenario("tiny", robot, start, 0.01, 0.01 * steps, Hold(robot.fk(start)[:3, 3]), np.ones(6), **options)


def test_the_rollouts_bar_is_off_by_default_and_labelled_by_the_run(
    robot: SerialArm, monkeypatch: pytest.MonkeyPatch
) -> None:
    asked: list[tuple[Any, Any]] = []

    def progress(steps: range, enabled: bool, label: str) -> range:
        asked.append((enabled, label))
        return steps

    monkeypatch.setattr(rollout_module, "_progress", progress)
    joints = replace(_hold(robot), reference=JointVelocity(robot, np.zeros(robot.n), np.full(robot.n, 0.1)))
    for scenario in (_hold(robot), joints):
        rollout(scenario)
        rollout(scenario, progress=True)
    assert asked == [(False, "tiny (qp)"), (True, "tiny (qp)"), (False, "tiny (joint_velocity)"),
                     (True, "tiny (joint_velocity)")]  # fmt: skip


def test_the_bar_is_a_quiet_tqdm_only_when_asked_and_on_a_terminal(
    monkeypatch: pytest.MonkeyPatch, terminal_stream: type[io.StringIO]
) -> None:
    steps = range(3)
    assert rollout_module._progress(steps, True, "x") is steps  # pytest's stderr is no terminal
    monkeypatch.setattr(sys, "stderr", terminal_stream())
    assert rollout_module._progress(steps, False, "x") is steps
    bar = rollout_module._progress(steps, True, "tiny (qp)")
    try:
        assert (bar.desc, bar.unit, bar.delay, bar.mininterval, bar.leave) == ("tiny (qp)", "step", 1.0, 0.5, False)
        assert list(bar) == [0, 1, 2]
    finally:
        bar.close()
    assert sys.stderr.getvalue() == ""  # a run under the 1 s delay shows no bar


def test_a_joint_velocity_run_has_zero_controller_time_after_its_start(robot: SerialArm) -> None:
    scenario = replace(_hold(robot), reference=JointVelocity(robot, np.zeros(robot.n), np.full(robot.n, 0.1)))
    times = rollout(scenario).step_time_s
    assert np.isnan(times[0]) and times[1:].tolist() == [0.0, 0.0, 0.0]


def test_a_one_step_run_and_its_step_times(robot: SerialArm) -> None:
    record = rollout(_hold(robot, steps=1))
    assert len(record.t) == 2 and record.status == ["start", "optimal"]
    assert 0.0 <= record.step_time_s[1] < 1.0  # the step's own duration [s], not a clock reading


def test_a_record_carries_the_arms_prismatic_joints(robot: SerialArm) -> None:
    record = rollout(_hold(robot, steps=1))
    assert record.prismatic is not None and record.prismatic.tolist() == [False] * robot.n


def test_the_controller_gets_the_scenarios_gain(robot: SerialArm, monkeypatch: pytest.MonkeyPatch) -> None:
    gains: list[float] = []

    def make(
        kind: str, robot: SerialArm, dt: float, weights: Any, closed_loop: bool, gain: float, **options: Any
    ) -> Controller:
        gains.append(gain)
        return _Stuck(robot, dt, weights, closed_loop, gain)

    monkeypatch.setattr(rollout_module, "make_controller", make)
    rollout(_hold(robot, steps=1, controller=ControllerSpec("pinv", True, 3.5)))
    assert gains == [3.5]


class _Stuck(Controller):
    name = "stuck"

    def step(self, q: np.ndarray, target: np.ndarray, twist_ff: np.ndarray) -> tuple[np.ndarray, str]:
        return np.full(self.robot.n, 1e12), "ok"


def test_an_unstable_plant_is_named_in_every_status(
    robot: SerialArm, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.chdir(tmp_path)  # MuJoCo would write MUJOCO_LOG.TXT where it runs
    monkeypatch.setattr(
        rollout_module, "make_controller", lambda *args, **options: _Stuck(robot, 0.01, np.ones(6), True, 1.0)
    )
    assert rollout(_hold(robot, plant="mujoco")).status[1:] == ["ok+plant_unstable"] * 3
    joints = replace(
        _hold(robot, plant="mujoco"), reference=JointVelocity(robot, np.zeros(robot.n), np.full(robot.n, 1e12))
    )
    assert rollout(joints).status[1:] == ["joint_velocity+plant_unstable"] * 3


def test_a_scenario_written_with_plain_lists_runs(robot: SerialArm) -> None:
    start = [0, 0, 0, 0, 0]
    scenario = Scenario("tiny", robot, start, 0.01, 0.02, Hold(robot.fk(np.zeros(5))[:3, 3]), [1, 1, 1, 0, 0, 0])
    record = rollout(scenario)
    assert record.weights.dtype == np.float64 and record.weights.tolist() == [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]
    assert record.status == ["start", "optimal", "optimal"]
