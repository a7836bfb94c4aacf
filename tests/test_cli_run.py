"""`lynx-qp run` end to end: every shipped task file writes its summary, trajectory and plots."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lynx_qp.cli import main

TASKS = Path(__file__).resolve().parent.parent / "tasks"
OUTPUTS = [
    ".lynx-qp-output.json",
    "animation.gif",
    "errors.png",
    "joint_speeds.png",
    "path.png",
    "sigma.png",
    "summary.json",
    "trajectory.csv",
]


@pytest.mark.parametrize("path", sorted(TASKS.glob("*.yaml")), ids=lambda p: p.stem)
def test_every_task_file_runs_and_writes_everything(
    path: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    assert main(["run", str(path), "--out", str(out), "--duration", "0.3"]) == 0
    assert sorted(p.name for p in out.iterdir()) == OUTPUTS
    summary = json.loads((out / "summary.json").read_text())
    assert summary["task"] == path.stem and summary["steps"] == 30
    assert f"written to {out}/" in capsys.readouterr().out
    for name in OUTPUTS[1:6]:  # the pictures (their content is tested in test_plots.py)
        assert (out / name).stat().st_size > 5000
    mode = stat.S_IMODE(out.stat().st_mode)
    umask = os.umask(0)
    os.umask(umask)
    assert mode == 0o777 & ~umask
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # no staging folder left


def test_default_output_folder_is_runs_task_name(tmp_path: Path) -> None:
    result = subprocess.run(
        [sys.executable, "-m", "lynx_qp.cli", "run", str(TASKS / "line.yaml"), "--no-plots", "--duration", "0.1"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in (tmp_path / "runs" / "line").iterdir()) == [
        ".lynx-qp-output.json", "summary.json", "trajectory.csv"
    ]  # fmt: skip
    assert "max_position_error_m" in result.stdout


def test_bad_duration_and_controller_options_are_one_line_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["run", str(TASKS / "line.yaml"), "--out", str(tmp_path / "o"), "--duration", "-1"]) == 2
    assert capsys.readouterr().err == "error: --duration: must be a finite number > 0 [s]; got -1.0\n"
    assert main(["run", str(TASKS / "line.yaml"), "--out", str(tmp_path / "o"), "--controller", "lqr"]) == 2
    assert capsys.readouterr().err == "error: --controller: must be one of ['pinv', 'dls', 'qp', 'mink']; got 'lqr'\n"
    assert list(tmp_path.iterdir()) == []


def test_a_failure_while_writing_leaves_no_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from lynx_qp import plots

    def broken(*args: object, **kwargs: object) -> None:
        raise RuntimeError("disk full")

    monkeypatch.setattr(plots, "write_plots", broken)
    with pytest.raises(RuntimeError, match="disk full"):
        main(["run", str(TASKS / "line.yaml"), "--out", str(tmp_path / "o"), "--duration", "0.1"])
    assert list(tmp_path.iterdir()) == []


def test_duration_override_is_checked_and_times_a_line_to(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    task = tmp_path / "t.yaml"
    task.write_text("duration: 4\nreference: {type: line, to: [0.2, 0.05, 0.2]}\n")
    out = tmp_path / "o"
    assert main(["run", str(task), "--out", str(out), "--no-plots", "--duration", "2"]) == 0
    last = (out / "trajectory.csv").read_text().splitlines()[-1].split(",")
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    reference = [float(last[header.index(c)]) for c in ("x_ref", "y_ref", "z_ref")]
    np.testing.assert_allclose(reference, [0.2, 0.05, 0.2], atol=1e-12)
    capsys.readouterr()
    assert main(["run", str(task), "--out", str(tmp_path / "p"), "--duration", "1e12"]) == 2
    assert capsys.readouterr().err == f"error: {task}: duration: must be <= 1e+07; got 1000000000000.0\n"
    assert not (tmp_path / "p").exists()


@pytest.mark.parametrize("case", ["file", "under_a_file"])
def test_out_that_cannot_be_a_folder_is_refused_before_the_run(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    blocker = tmp_path / "afile"
    blocker.write_text("mine")
    out = blocker if case == "file" else blocker / "sub"
    assert main(["run", str(TASKS / "line.yaml"), "--out", str(out)]) == 2
    expected = (
        f"{out} is a file, not a folder" if case == "file" else f"{blocker} is a file, so {out} cannot be created"
    )
    assert capsys.readouterr().err == f"error: --out: {expected}\n"
    assert blocker.read_text() == "mine" and sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_interrupt_is_one_line_and_leaves_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from lynx_qp import plots

    def interrupted(*args: object, **kwargs: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(plots, "write_plots", interrupted)
    assert main(["run", str(TASKS / "line.yaml"), "--out", str(tmp_path / "o"), "--duration", "0.1"]) == 130
    assert capsys.readouterr().err == "error: interrupted; nothing was written\n"
    assert list(tmp_path.iterdir()) == []


def test_a_closed_pipe_is_not_a_traceback() -> None:
    result = subprocess.run(
        f"{sys.executable} -m lynx_qp.cli pose --json | head -c 1",
        shell=True,
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.stdout == "{" and "Traceback" not in result.stderr


def test_no_progress_bar_when_stderr_is_not_a_terminal(tmp_path: Path) -> None:
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "lynx_qp.cli",
            "run",
            str(TASKS / "spiral.yaml"),
            "--no-plots",
            "--out",
            str(tmp_path / "o"),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0 and result.stderr == ""


def test_a_terminal_is_told_while_the_files_are_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import sys

    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert main(["run", str(TASKS / "line.yaml"), "--out", str(tmp_path / "o"), "--no-plots", "--duration", "0.1"]) == 0
    assert "writing summary.json and trajectory.csv (10 steps)...\n" in capsys.readouterr().err
    monkeypatch.setattr(sys.stderr, "isatty", lambda: False)
    assert main(["run", str(TASKS / "line.yaml"), "--out", str(tmp_path / "o"), "--no-plots", "--duration", "0.1"]) == 0
    assert capsys.readouterr().err == ""  # quiet where nobody watches
