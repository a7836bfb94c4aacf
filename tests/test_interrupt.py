"""Ctrl-C during any command, through the real command: a terminal sends SIGINT to the whole
process group (the command and its worker processes); the command says one line, exits 130
and writes nothing, and no worker is left behind or prints a traceback."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

TASKS = Path(__file__).resolve().parents[1] / "tasks"
INTERRUPTED = "error: interrupted; nothing was written\n"


def _workers(group: int) -> list[str]:
    found = subprocess.run(["pgrep", "-g", str(group), "-f", "popen_loky"], capture_output=True, text=True)
    return found.stdout.split()


def _group(group: int) -> list[str]:
    return subprocess.run(["pgrep", "-g", str(group)], capture_output=True, text=True).stdout.split()


def _interrupt(args: list[str], cwd: Path, ready: Callable[[int], bool]) -> subprocess.CompletedProcess[str]:
    """Run `lynx-qp ARGS` in its own process group; Ctrl-C the group once ready(pid) holds."""
    process = subprocess.Popen(
        [sys.executable, "-m", "lynx_qp.cli", *args],
        cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
    )  # fmt: skip
    deadline = time.monotonic() + 120
    while not ready(process.pid):
        assert process.poll() is None, f"ended before the interrupt: {process.communicate()}"
        assert time.monotonic() < deadline
        time.sleep(0.02)
    os.killpg(process.pid, signal.SIGINT)
    out, err = process.communicate(timeout=120)
    deadline = time.monotonic() + 10  # joblib's resource trackers leave a moment after the command
    while _group(process.pid) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert _group(process.pid) == [], "a process of the command outlived it"
    return subprocess.CompletedProcess(args, process.returncode, out, err)


@pytest.fixture
def bench_tasks(tmp_path: Path) -> Path:
    (tmp_path / "tasks").mkdir()
    (tmp_path / "tasks" / "line.yaml").write_text((TASKS / "line.yaml").read_text())
    return tmp_path


BENCH = ["bench", "--tasks", "tasks", "--runs", "400", "--no-plots", "--targets", "4", "--out", "out"]


@pytest.mark.parametrize("jobs", ["2", "4"])
def test_ctrl_c_while_the_sweep_runs(bench_tasks: Path, jobs: str) -> None:
    started: list[float] = []

    def sweeping(pid: int) -> bool:  # the workers are up and at work
        if len(_workers(pid)) < int(jobs):
            return False
        started.append(time.monotonic())
        return time.monotonic() - started[0] > 0.5

    result = _interrupt([*BENCH, "--jobs", jobs], bench_tasks, sweeping)
    assert (result.returncode, result.stderr, result.stdout) == (130, INTERRUPTED, "")
    assert sorted(p.name for p in bench_tasks.iterdir()) == ["tasks"]


def test_ctrl_c_while_the_workers_start(bench_tasks: Path) -> None:
    """The moment the first worker exists (still importing: where tracebacks came from)."""
    result = _interrupt([*BENCH, "--jobs", "4"], bench_tasks, lambda pid: len(_workers(pid)) >= 1)
    assert (result.returncode, result.stderr, result.stdout) == (130, INTERRUPTED, "")
    assert sorted(p.name for p in bench_tasks.iterdir()) == ["tasks"]


def _after(seconds: float) -> Callable[[int], bool]:
    start = time.monotonic()
    return lambda pid: time.monotonic() - start > seconds


def test_ctrl_c_during_a_run_and_a_map(tmp_path: Path) -> None:
    task = tmp_path / "long.yaml"
    task.write_text("duration: 5000\nreference: {type: circle, center: [0.25, 0, 0.2], radius: 0.05, period: 4}\n")
    result = _interrupt(["run", "long.yaml", "--out", "out"], tmp_path, _after(3.0))  # in the rollout
    assert (result.returncode, result.stderr, result.stdout) == (130, INTERRUPTED, "")
    result = _interrupt(["run", "long.yaml", "--out", "out"], tmp_path, _after(0.3))  # still importing
    assert (result.returncode, result.stderr, result.stdout) == (130, INTERRUPTED, "")
    result = _interrupt(["map", "--out", "map", "--resolution", "2000"], tmp_path, _after(2.5))
    assert (result.returncode, result.stderr, result.stdout) == (130, INTERRUPTED, "")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["long.yaml"]


def test_ctrl_c_while_the_reach_targets_run(bench_tasks: Path) -> None:
    started: list[float] = []

    def reaching(pid: int) -> bool:  # the sweep (2 runs) is long over; 1000 targets take minutes more
        if not started:
            started.append(time.monotonic())
        return time.monotonic() - started[0] > 7.0 and len(_workers(pid)) >= 2

    args = ["bench", "--tasks", "tasks", "--runs", "2", "--no-plots", "--targets", "1000", "--out", "out"]
    result = _interrupt(args, bench_tasks, reaching)
    assert (result.returncode, result.stderr, result.stdout) == (130, INTERRUPTED, "")
    assert sorted(p.name for p in bench_tasks.iterdir()) == ["tasks"]


def _python(code: str, *argv: str) -> str:
    run = subprocess.run(
        [sys.executable, "-c", code, *argv], capture_output=True, text=True, timeout=120,
        env={k: v for k, v in os.environ.items() if k != "MUJOCO_GL"},
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    return run.stdout.strip()


PROBE = (
    "import sys; sys.argv[0] = sys.argv[1]; import signal, os, lynx_qp, mujoco; "
    "print(signal.getsignal(signal.SIGINT) is signal.default_int_handler, os.environ.get('MUJOCO_GL'), "
    "'glfw' in sys.modules)"
)


def test_a_library_import_keeps_pythons_ctrl_c_and_mujocos_gl() -> None:
    assert _python(PROBE, "my_script.py") == "True None True"


def test_the_command_answers_ctrl_c_from_its_start_and_skips_mujocos_gl_probe() -> None:
    assert _python(PROBE, "/usr/local/bin/lynx-qp") == "False disable False"
    from lynx_qp._interrupt import from_cli

    assert from_cli() is False  # pytest
