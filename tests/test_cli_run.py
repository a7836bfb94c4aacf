"""`lynx-qp run` end to end: every shipped task file writes its summary, trajectory and plots."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from lynx_qp.cli import main

TASKS = Path(__file__).resolve().parent.parent / "tasks"
OUTPUTS = ["animation.gif", "errors.png", "joint_speeds.png", "path.png", "sigma.png", "summary.json", "trajectory.csv"]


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
    for name in OUTPUTS[:5]:  # the pictures (their content is tested in test_plots.py)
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
    assert sorted(p.name for p in (tmp_path / "runs" / "line").iterdir()) == ["summary.json", "trajectory.csv"]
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
