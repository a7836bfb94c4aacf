"""The lynx-qp command: pose report and one-line errors with exit code 2."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lynx_qp.cli import main


def test_pose_report(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", "0.3", "-0.4", "0.5", "-0.6", "0.7"]) == 0
    out = capsys.readouterr().out
    assert "end effector position [m]: +0.180740 +0.055910 +0.224621" in out
    assert "rank: 5 (position rows: 3)" in out


def test_pose_json_at_singularity(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", "0", "0", str(-np.pi / 2), "0", "0", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["rank"] == 3 and report["position_rank"] == 1
    np.testing.assert_allclose(report["point_position_m"], [0, 0, 0.477575], atol=1e-9)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["pose", "0", "0", "0"],
            "error: q must have shape (5,) or (6,), or (N, 5) / (N, 6) for a batch; got shape (3,)\n",
        ),
        (["pose", "--joint", "7"], "error: joint must be an integer from 0 to 5 or None; got 7\n"),
        (
            ["pose", "--arm", "/nonexistent/arm.yaml"],
            "error: /nonexistent/arm.yaml: cannot read arm file (No such file or directory)\n",
        ),
    ],
)
def test_bad_input_is_one_line(capsys: pytest.CaptureFixture[str], args: list[str], message: str) -> None:
    assert main(args) == 2
    captured = capsys.readouterr()
    assert captured.err == message and captured.out == ""


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["pose", "0", "x"],
            "error: lynx-qp pose: argument q: invalid joint position: 'x' (a number, or like -pi/2, 0.5*pi) "
            "(see lynx-qp pose --help)\n",
        ),
        (
            ["spin"],
            "error: lynx-qp: argument command: invalid choice: 'spin' (choose from ",
        ),
    ],
)
def test_bad_command_line_is_one_line(capsys: pytest.CaptureFixture[str], args: list[str], message: str) -> None:
    with pytest.raises(SystemExit) as info:
        main(args)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith(message) and err.count("\n") == 1  # argparse's quoting varies by version


def test_console_script_with_an_arm_file(tmp_path: Path) -> None:
    arm = tmp_path / "two.yaml"
    arm.write_text(
        "name: two\njoints:\n  - {a: 0.1, alpha: 0, d: 0, q_min: -1, q_max: 1}\n  - {a: 0.1, alpha: 0, d: 0, q_min: -1, q_max: 1}\n"
    )
    result = subprocess.run(
        [sys.executable, "-m", "lynx_qp.cli", "pose", "0", "0", "--arm", str(arm)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    assert "arm: two (n = 2)" in result.stdout
    assert "end effector position [m]: +0.200000 +0.000000 +0.000000" in result.stdout


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    import lynx_qp as lq

    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out == f"lynx-qp {lq.__version__}\n"


def test_pose_takes_the_angle_forms_of_task_files(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", "0", "0", "-pi/2", "0", "0", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["q_rad"] == [0.0, 0.0, -np.pi / 2, 0.0, 0.0]
    np.testing.assert_allclose(report["point_position_m"], [0, 0, 0.477575], atol=1e-9)
    assert main(["pose", "0.25*pi", "0", "0", "0", "pi/4", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["q_rad"] == [np.pi / 4, 0.0, 0.0, 0.0, np.pi / 4]


def _command(args: list[str], **options: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "lynx_qp.cli", *args], capture_output=True, text=True, timeout=300, **options
    )  # type: ignore[call-overload]


def test_odd_inputs_end_in_one_line_and_exit_2_never_a_traceback(tmp_path: Path) -> None:
    """YAML nested 1000 deep, an --out part over the file system's name limit, and a full
    stdout: one 'error:' line on stderr, exit 2, through the real command."""
    deep = tmp_path / "deep.yaml"
    deep.write_text("a: " + "[" * 1000 + "]" * 1000 + "\n")
    result = _command(["run", str(deep), "--out", str(tmp_path / "o")])
    assert result.returncode == 2
    assert (
        result.stderr
        == f"error: {deep}: invalid YAML: nested too deeply (more levels than any task or arm file needs)\n"
    )
    task = Path(__file__).resolve().parents[1] / "tasks" / "line.yaml"
    long_part = tmp_path / ("y" * 300)
    result = _command(["run", str(task), "--no-plots", "--duration", "0.05", "--out", str(long_part)])
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr.count("\n") == 1 and result.stderr.startswith("error: ")
    assert "File name too long" in result.stderr
    with open("/dev/full", "w") as full:
        result = subprocess.run(
            [sys.executable, "-m", "lynx_qp.cli", "pose", "0", "0", "0", "0", "0"],
            stdout=full, stderr=subprocess.PIPE, text=True, timeout=120,
        )  # fmt: skip
    assert result.returncode == 2 and result.stderr == "error: No space left on device\n"
