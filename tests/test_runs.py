"""lynx_qp.runs.run_task_file as a library call: its defaults (runs/<task name>, the plots and
the GIF), what it says and when (the notes first, the writing line only on a terminal with a
progress bar), and its result."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest

from lynx_qp import runs

TASK = "name: tiny\nduration: 0.05\nreference: {type: hold}\ncontroller: {type: dls}\nlimits: {ddq_max: 5}\n"
NOTE = "note: limits.ddq_max: only the qp controller has an acceleration limit; dls runs without it"


def test_by_default_a_run_goes_to_runs_with_its_plots_and_gif(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "t.yaml").write_text(TASK)
    said: list[str] = []
    result = runs.run_task_file("t.yaml", say=said.append)
    assert result.out == (tmp_path / "runs" / "tiny").resolve() and result.notes == [NOTE]
    assert said == [NOTE]  # no writing line: no progress bar asked for
    assert sorted(p.name for p in result.out.iterdir()) == [
        ".lynx-qp-output.json", "animation.gif", "errors.png", "joint_speeds.png", "path.png", "sigma.png",
        "summary.json", "trajectory.csv",
    ]  # fmt: skip
    assert json.loads((result.out / "summary.json").read_text()) == result.summary
    assert result.summary["steps"] == 5 and result.scenario.name == "tiny"


@pytest.mark.parametrize(
    ("plots", "progress", "duration", "line"),
    [(True, True, None, "writing summary.json, trajectory.csv and the plots (5 steps)..."),
     (False, True, 10.0, "writing summary.json and trajectory.csv (1,000 steps)..."),
     (False, False, None, None)],
)  # fmt: skip
def test_on_a_terminal_with_a_bar_the_writing_is_announced(
    plots: bool,
    progress: bool,
    duration: float | None,
    line: str | None,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    terminal_stream: type[io.StringIO],
) -> None:
    (tmp_path / "t.yaml").write_text(TASK)
    monkeypatch.setattr(runs.sys, "stderr", terminal_stream())
    said: list[str] = []
    out = tmp_path / "out"
    runs.run_task_file(
        tmp_path / "t.yaml", out, duration=duration, plots=plots, animation=False, progress=progress, say=said.append
    )
    assert said == ([NOTE] if line is None else [NOTE, line])
    written = sorted(p.name for p in out.iterdir())
    assert ("path.png" in written) is plots and "animation.gif" not in written


@pytest.mark.parametrize("progress", [None, False, True])
def test_the_rollout_shows_its_bar_only_when_asked(
    progress: bool | None, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    asked: list[object] = []
    rollout = runs.rollout
    monkeypatch.setattr(runs, "rollout", lambda scenario, progress: asked.append(progress) or rollout(scenario))
    (tmp_path / "t.yaml").write_text(TASK)
    options = {} if progress is None else {"progress": progress}
    runs.run_task_file(
        tmp_path / "t.yaml", tmp_path / "out", plots=False, animation=False, say=lambda line: None, **options
    )
    assert asked == [bool(progress)]  # off by default
