"""lynx_qp.bench.run's orchestration with its parts stood in for: each scenario run, noted and
plotted; the sweep given the run count (at most 24 when quick), seed, jobs and progress; the
reach experiment its target count; results.json and results.md assembled in order; run_bench's
defaults and options handed on, inside the Dask scheduler only when one is named."""

from __future__ import annotations

import io
import json
from pathlib import Path
from types import SimpleNamespace
from typing import Any, ClassVar

import numpy as np
import pytest

from lynx_qp.bench import run as bench_run


@pytest.fixture
def parts(monkeypatch: pytest.MonkeyPatch) -> dict[str, list[Any]]:
    calls: dict[str, list[Any]] = {name: [] for name in ("scenario", "plots", "sweep", "reach", "reach_plot")}

    def run_scenario(path: Path) -> tuple[list[dict[str, Any]], list[str]]:
        calls["scenario"].append(path.name)
        return [{"scenario": path.stem, "row": 1}], [f"record of {path.stem}"]

    def load_task(path: Path) -> tuple[Any, list[str]]:
        benchmark = SimpleNamespace(note=f"note of {path.stem}") if path.stem == "a" else None
        return SimpleNamespace(name=path.stem, benchmark=benchmark, robot="robot"), []

    def sweep(runs: int, seed: int, n_jobs: int, progress: bool) -> list[dict[str, Any]]:
        calls["sweep"].append((runs, seed, n_jobs, progress))
        return [{"sweep": runs}]

    def reach_experiment(count: int, seed: int, n_jobs: int) -> list[dict[str, Any]]:
        calls["reach"].append((count, seed, n_jobs))
        return [{"reach": count}]

    monkeypatch.setattr(bench_run, "run_scenario", run_scenario)
    monkeypatch.setattr(bench_run, "load_task", load_task)
    monkeypatch.setattr(bench_run, "write_scenario_plots", lambda records, robot, folder, name: calls["plots"].append(
        (records, robot, folder.name, name)))  # fmt: skip
    monkeypatch.setattr(bench_run, "sweep", sweep)
    monkeypatch.setattr(bench_run, "sweep_statistics", lambda rows: [{"statistics of": rows}])
    monkeypatch.setattr(bench_run, "reach_experiment", reach_experiment)
    monkeypatch.setattr(bench_run, "reach_plot", lambda rows, path: calls["reach_plot"].append((rows, path.name)))
    monkeypatch.setattr(bench_run, "markdown", lambda rows, notes: f"SCENARIOS {rows} {notes}")
    monkeypatch.setattr(bench_run, "sweep_markdown", lambda statistics, seed: f"SWEEP {statistics} {seed}")
    monkeypatch.setattr(bench_run, "reach_markdown", lambda rows: f"REACH {rows}")
    return calls


def _tasks(tmp_path: Path) -> Path:
    tasks = tmp_path / "tasks"
    tasks.mkdir()
    for name in ("b", "a"):
        (tasks / f"{name}.yaml").write_text("duration: 0.1\nreference: {type: hold}\nbenchmark: {}\n")
    return tasks


def test_the_whole_benchmark_assembled_in_order(parts: dict[str, list[Any]], tmp_path: Path) -> None:
    folder = tmp_path / "out"
    folder.mkdir()
    payload = bench_run.run_all_into(_tasks(tmp_path), folder, runs=7, seed=3, n_jobs=1)
    assert parts["scenario"] == ["a.yaml", "b.yaml"]  # benchmark_files' order
    assert parts["plots"] == [(["record of a"], "robot", "plots", "a"), (["record of b"], "robot", "plots", "b")]
    assert parts["sweep"] == [(7, 3, 1, False)] and parts["reach"] == [(bench_run.REACH_FULL, 3, 1)]
    assert parts["reach_plot"] == [([{"reach": 300}], "reach.png")]
    assert payload == {
        "results": [{"scenario": "a", "row": 1}, {"scenario": "b", "row": 1}],
        "sweep": {"runs": [{"sweep": 7}], "statistics": [{"statistics of": [{"sweep": 7}]}], "seed": 3},
        "reach": [{"reach": 300}],
    }
    assert (folder / "results.json").read_text() == json.dumps(payload, indent=2) + "\n"
    notes = {"a": "note of a", "b": ""}
    assert (folder / "results.md").read_text() == "\n".join(
        [
            f"SCENARIOS {payload['results']} {notes}",
            f"SWEEP {payload['sweep']['statistics']} 3",
            "REACH [{'reach': 300}]",
            bench_run.GENERAL_NOTES,
        ]
    )


@pytest.mark.parametrize(
    ("runs", "quick", "swept", "targets"), [(300, True, 24, 50), (10, True, 10, 50), (30, False, 30, 300)]
)
def test_quick_runs_at_most_24_sweeps_and_50_targets(
    parts: dict[str, list[Any]], tmp_path: Path, runs: int, quick: bool, swept: int, targets: int
) -> None:
    folder = tmp_path / "out"
    folder.mkdir()
    bench_run.run_all_into(_tasks(tmp_path), folder, quick=quick, runs=runs, plots=False)
    assert parts["sweep"][0][0] == swept and parts["reach"][0][0] == targets
    assert parts["plots"] == [] and parts["reach_plot"] == [] and not (folder / "plots").exists()
    (tmp_path / "y").mkdir()
    bench_run.run_all_into(_tasks(tmp_path / "y"), _fresh(tmp_path / "z"), targets=5)
    assert parts["reach"][1][0] == 5  # an explicit count wins


def _fresh(folder: Path) -> Path:
    folder.mkdir(parents=True)
    return folder


@pytest.mark.parametrize(
    ("progress", "terminal", "line"), [(True, True, True), (True, False, False), (False, True, False)]
)
def test_the_reach_phase_is_announced_on_a_terminal_with_progress(
    parts: dict[str, list[Any]],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    progress: bool,
    terminal: bool,
    line: bool,
    terminal_stream: type[io.StringIO],
) -> None:
    import tqdm

    class Stream(terminal_stream if terminal else io.StringIO):  # type: ignore[misc]
        flushed_at: ClassVar[list[str]] = []

        def flush(self) -> None:
            Stream.flushed_at.append(self.getvalue())

    Stream.flushed_at = []
    stderr = Stream()
    bars: list[dict[str, Any]] = []
    monkeypatch.setattr(tqdm, "tqdm", lambda files, **options: bars.append(options) or files)
    monkeypatch.setattr(bench_run.sys, "stderr", stderr)
    bench_run.run_all_into(_tasks(tmp_path), _fresh(tmp_path / "out"), progress=progress, plots=False)
    assert ("reachable targets ...\n" in stderr.getvalue()) is line
    assert any(text.endswith("reachable targets ...\n") for text in Stream.flushed_at) is line  # shown at once
    assert bars == ([{"desc": "scenarios", "unit": "scenario", "leave": False}] if line else [])
    assert parts["sweep"][0][3] is progress


def _stand_in_run_all_into(monkeypatch: pytest.MonkeyPatch) -> list[dict[str, Any]]:
    asked: list[dict[str, Any]] = []

    def run_all_into(tasks: Path, staging: Path, **options: Any) -> dict[str, Any]:
        asked.append({"tasks": tasks, **options})
        (staging / "results.json").write_text("{}\n")
        return {"scenarios": [tasks.name]}

    monkeypatch.setattr(bench_run, "run_all_into", run_all_into)
    return asked


def test_run_bench_by_default_is_the_full_benchmark_into_a_folder_marked_as_the_benchs(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    asked = _stand_in_run_all_into(monkeypatch)
    entered: list[str] = []
    monkeypatch.setattr(bench_run, "dask_scheduler", lambda address: entered.append(address))  # never entered
    payload = bench_run.run_bench(tmp_path / "tasks", tmp_path / "out")
    assert payload == {"scenarios": ["tasks"]}
    assert asked == [
        {"tasks": tmp_path / "tasks", "quick": False, "runs": 300, "seed": 0, "n_jobs": 2, "plots": True,
         "progress": False, "targets": None},
    ]  # fmt: skip
    assert entered == []
    marker = json.loads((tmp_path / "out" / ".lynx-qp-output.json").read_text())
    assert (marker["command"], marker["files"]) == ("bench", ["results.json"])


def test_run_bench_passes_every_option_on_and_runs_inside_the_dask_scheduler(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import contextlib

    asked = _stand_in_run_all_into(monkeypatch)
    events: list[str] = []

    @contextlib.contextmanager
    def dask_scheduler(address: str) -> Any:
        events.append(f"enter {address}")
        yield
        events.append("exit")

    monkeypatch.setattr(bench_run, "dask_scheduler", dask_scheduler)
    monkeypatch.setattr(
        bench_run, "replace_folder", lambda folder, command, write: events.append(command) or write(tmp_path)
    )
    bench_run.run_bench(
        tmp_path / "t", tmp_path / "o", quick=True, runs=3, seed=5, n_jobs=8, plots=False, targets=7,
        scheduler="tcp://host:8786", progress=True,
    )  # fmt: skip
    assert events == ["enter tcp://host:8786", "bench", "exit"]
    assert asked == [
        {
            "tasks": tmp_path / "t",
            "quick": True,
            "runs": 3,
            "seed": 5,
            "n_jobs": 3,
            "plots": False,
            "progress": True,
            "targets": 7,
        },
    ]  # fmt: skip  (n_jobs: at most one job per run)


def test_run_all_into_runs_every_benchmark_file_with_its_defaults(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from lynx_qp.bench.run import REACH_FULL, REACH_QUICK

    asked: list[tuple[object, ...]] = []
    monkeypatch.setattr(bench_run, "benchmark_files", lambda tasks: [tasks / "a.yaml"])
    monkeypatch.setattr(bench_run, "_run_all_into", lambda *arguments: asked.append(arguments) or {})
    bench_run.run_all_into(tmp_path, tmp_path / "out")
    bench_run.run_all_into(tmp_path, tmp_path / "out", quick=True)
    assert asked == [
        ([tmp_path / "a.yaml"], tmp_path / "out", False, 300, 0, 2, True, False, REACH_FULL),
        ([tmp_path / "a.yaml"], tmp_path / "out", True, 300, 0, 2, True, False, REACH_QUICK),
    ]


def test_a_benchmark_scenario_runs_closed_loop_on_the_kinematic_plant(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Whatever the task file says (open loop, MuJoCo), the benchmark compares controllers
    closed loop on the kinematic plant; the rest of the controller's spec is the file's."""
    from lynx_qp.bench import scenarios

    text = (Path(__file__).resolve().parents[1] / "tasks" / "circle_open_loop.yaml").read_text()
    text = text.replace("plant: kinematic", "plant: mujoco") + "benchmark: {singular: false}\n"
    (tmp_path / "t.yaml").write_text(text)
    ran: list[Any] = []

    def rollout(scenario: Any, controller: Any = None) -> Any:
        assert controller is None  # registered controllers run from the scenario's spec
        ran.append(scenario)
        return SimpleNamespace()

    monkeypatch.setattr(scenarios, "rollout", rollout)
    monkeypatch.setattr(scenarios, "summarize", lambda record: {"metric": 1})
    monkeypatch.setattr(scenarios, "recovery_time", lambda record, returns_at: None)
    rows, _ = scenarios.run_scenario(tmp_path / "t.yaml", controllers=("qp", "pinv"))
    assert [(s.controller.type, s.controller.closed_loop, s.plant) for s in ran] == [
        ("qp", True, "kinematic"), ("pinv", True, "kinematic"),
    ]  # fmt: skip
    assert all(s.controller.gain == 10 for s in ran)
    assert [row["scenario"] for row in rows] == ["circle_open_loop", "circle_open_loop"]


def test_an_installed_peer_runs_every_scenario_under_its_own_name(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """scenario_controllers(): the registered types, then the installed peers; a peer is built
    with the file's dt, weights and gain and run through rollout's `controller`, its rows named
    after it (here a stand-in for pink: the real one is tested in test_peers.py)."""
    import lynx_qp.peers as peers
    from lynx_qp.bench import scenarios
    from lynx_qp.controllers import PinvController

    built: list[tuple[Any, ...]] = []

    class StandIn(PinvController):
        name = "pink"

    def make_peer(kind: str, robot: Any, dt: float, weights: Any, gain: float = 10.0) -> Any:
        built.append((kind, dt, tuple(weights), gain))
        return StandIn(robot, dt, weights, True, gain)

    monkeypatch.setattr(peers, "available_peers", lambda: ["pink"])
    monkeypatch.setattr(peers, "make_peer", make_peer)
    assert scenarios.scenario_controllers()[-1] == "pink"
    rows, records = scenarios.run_scenario(Path(__file__).resolve().parents[1] / "tasks" / "line.yaml")
    assert [row["controller"] for row in rows] == scenarios.scenario_controllers()
    assert built == [("pink", 0.01, (1.0, 1.0, 1.0, 0.0, 0.0, 0.0), 10.0)]
    assert records[-1].controller == "pink"
    np.testing.assert_array_equal(records[-1].q, records[0].q)  # the stand-in is pinv: the same run
