"""lynx_qp.bench.run_all's staging without running the benchmark: the work (run_all_into,
replaced here by a stand-in that writes the files) is given run_all's defaults and a staging
folder beside `out`; results and plots/ are moved into place, a user's other files kept, no
staging or old plots left, an earlier crash's leftovers no obstacle."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from lynx_qp.bench import run as bench_run


class _Work:
    """Stands in for run_all_into: records its arguments, writes results and one plot."""

    def __init__(self) -> None:
        self.calls: list[tuple[Any, ...]] = []

    def __call__(self, tasks: Path, folder: Path, *options: Any) -> dict[str, Any]:
        self.calls.append((tasks, folder, *options))
        assert folder.is_dir() and list(folder.iterdir()) == []
        (folder / "results.json").write_text('{"new": true}\n')
        (folder / "results.md").write_text("# new\n")
        if options[4]:  # plots
            (folder / "plots").mkdir()
            (folder / "plots" / "new.png").write_bytes(b"png")
        return {"new": True}


@pytest.fixture
def work(monkeypatch: pytest.MonkeyPatch) -> _Work:
    stand_in = _Work()
    monkeypatch.setattr(bench_run, "run_all_into", stand_in)
    return stand_in


def test_run_all_passes_its_defaults_and_stages_beside_out(work: _Work, tmp_path: Path) -> None:
    out = tmp_path / "a" / "b" / "out"  # its parents do not exist yet
    assert bench_run.run_all(tmp_path / "tasks", out) == {"new": True}
    (tasks, folder, *options) = work.calls[0]
    assert tasks == tmp_path / "tasks"
    assert options == [False, 300, 0, 2, True, False, None]  # quick, runs, seed, n_jobs, plots, progress, targets
    assert folder.parent == out.parent and folder.name.startswith(".out.bench-partial-")
    assert sorted(p.name for p in out.iterdir()) == ["plots", "results.json", "results.md"]
    assert sorted(p.name for p in out.parent.iterdir()) == ["out"]  # the staging folder is gone


def test_run_all_passes_its_options_on(work: _Work, tmp_path: Path) -> None:
    bench_run.run_all(
        tmp_path, tmp_path / "out", quick=True, runs=7, seed=3, n_jobs=1, plots=False, progress=True, targets=5
    )
    assert work.calls[0][2:] == (True, 7, 3, 1, False, True, 5)
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["results.json", "results.md"]


def test_run_all_replaces_its_files_and_plots_and_keeps_the_users(work: _Work, tmp_path: Path) -> None:
    out = tmp_path / "out"
    (out / "plots").mkdir(parents=True)
    (out / "plots" / "old.png").write_bytes(b"old")
    (out / ".plots-old").mkdir()  # left by a run that crashed between its two moves
    (out / ".plots-old" / "older.png").write_bytes(b"older")
    (out / "results.md").write_text("old")
    (out / "mine.txt").write_text("keep me")
    bench_run.run_all(tmp_path, out)
    assert sorted(p.name for p in out.iterdir()) == ["mine.txt", "plots", "results.json", "results.md"]
    assert [p.name for p in (out / "plots").iterdir()] == ["new.png"]
    assert (out / "results.md").read_text() == "# new\n" and json.loads((out / "results.json").read_text())
    assert (out / "mine.txt").read_text() == "keep me"


def test_a_failed_run_all_leaves_out_as_it_was(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    def fails(tasks: Path, folder: Path, *options: Any) -> dict[str, Any]:
        (folder / "results.md").write_text("half")
        raise RuntimeError("the sweep failed")

    monkeypatch.setattr(bench_run, "run_all_into", fails)
    out = tmp_path / "out"
    out.mkdir()
    (out / "results.md").write_text("old")
    with pytest.raises(RuntimeError, match="the sweep failed"):
        bench_run.run_all(tmp_path, out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"] and (out / "results.md").read_text() == "old"
