"""Task-file errors at depth and for a reference type of the user's own (the key path through
lists and nested mappings, the keys accepted there, the length a 3-vector must have), the
top-level path's name, and the CLI's pose report as a person and a program read it."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Literal

import pytest
from pydantic import Field

from lynx_qp._fields import FileModel, Vector3
from lynx_qp.arm import SerialArm
from lynx_qp.cli import main
from lynx_qp.exceptions import TaskFileError
from lynx_qp.taskfile import REFERENCE_TYPES, ReferenceOptions, ReferenceType, path_text, validate
from lynx_qp.trajectories import Hold, Reference

BUILT_IN = ["hold", "line", "circle", "waypoints", "pose_waypoints", "pose_file", "joint_velocity"]


class Inner(FileModel):
    """A mapping two levels below the reference."""

    gain: float = 1.0


class Outer(FileModel):
    """A mapping holding a mapping (three levels below the reference)."""

    inner: Inner | None = None


class Segment(FileModel):
    """One entry of the test reference's list of mappings."""

    to: Vector3
    inner: Inner | None = None
    outer: Outer | None = None


class PathReference(ReferenceOptions):
    """A reference type of the test's own: a list of segments and a mapping of mappings."""

    type: Literal["path"]
    segments: list[Segment] = Field(default_factory=list)
    named: dict[str, Inner] = Field(default_factory=dict)
    maybe_named: dict[str, Inner] | None = None

    def build(self, robot: SerialArm, start: Any, duration: float, source: str) -> Reference:
        return Hold(robot.fk(start)[:3, 3])


@pytest.fixture
def path_type(monkeypatch: pytest.MonkeyPatch) -> None:
    """The test's reference type, one registry line."""
    monkeypatch.setitem(REFERENCE_TYPES, "path", ReferenceType(PathReference, "through segments"))


def _error(data: dict[str, Any]) -> str:
    with pytest.raises(TaskFileError) as caught:
        validate({"duration": 1.0, **data}, "t.yaml")
    return str(caught.value)


def test_a_bad_number_inside_a_point_is_named_by_both_indices() -> None:
    reference = {"type": "waypoints", "points": [[0.1, 0.0, "x"], [0.2, 0.0, 0.1]], "times": [1.0, 2.0]}
    assert _error({"reference": reference}) == "t.yaml: reference.points[0][2]: must be a number; got 'x'"
    reference["points"] = [[0.1, 0.0, 0.1], [0.2, "y", 0.1]]
    assert _error({"reference": reference}) == "t.yaml: reference.points[1][1]: must be a number; got 'y'"


def test_the_top_level_path_is_named() -> None:
    assert path_text(()) == "(top level)"
    assert path_text(("reference", "points", 2, 0)) == "reference.points[2][0]"


def test_an_unknown_type_lists_a_registered_reference_type(path_type: None) -> None:
    assert _error({"reference": {"type": "curve"}}) == (
        f"t.yaml: reference.type: must be one of {[*BUILT_IN, 'path']}; got 'curve'"
    )


def test_an_unknown_key_below_a_list_of_mappings_lists_that_mappings_keys(path_type: None) -> None:
    reference = {"type": "path", "segments": [{"to": [0.1, 0.0, 0.1], "inner": {"gain": 2.0, "speed": 1.0}}]}
    assert _error({"reference": reference}) == (
        "t.yaml: reference.segments[0].inner.speed: unknown key; accepted keys: ['gain']"
    )


def test_an_unknown_key_three_mappings_deep_lists_the_innermost_keys(path_type: None) -> None:
    """Field names, not a user's names, at every level: only a dict's keys are the user's."""
    reference = {"type": "path", "segments": [{"to": [0.1, 0.0, 0.1], "outer": {"inner": {"speed": 1.0}}}]}
    assert _error({"reference": reference}) == (
        "t.yaml: reference.segments[0].outer.inner.speed: unknown key; accepted keys: ['gain']"
    )


def test_a_short_vector_in_a_list_of_mappings_must_hold_three(path_type: None) -> None:
    reference = {"type": "path", "segments": [{"to": [0.1, 0.0]}]}
    assert _error({"reference": reference}) == (
        "t.yaml: reference.segments[0].to: must hold exactly 3 entries; got [0.1, 0.0]"
    )


def test_an_unknown_key_in_a_mapping_of_mappings_is_reported(path_type: None) -> None:
    reference = {"type": "path", "named": {"first": {"speed": 1.0}}}
    message = _error({"reference": reference})  # the inner mapping's keys (it listed none)
    assert message == "t.yaml: reference.named.first.speed: unknown key; accepted keys: ['gain']"
    reference = {"type": "path", "maybe_named": {"first": {"speed": 1.0}}}  # the mapping optional
    message = _error({"reference": reference})
    assert message == "t.yaml: reference.maybe_named.first.speed: unknown key; accepted keys: ['gain']"


def test_the_pose_json_is_indented_by_two(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", "--json"]) == 0
    text = capsys.readouterr().out
    assert text.startswith('{\n  "arm": "lynx",\n  "q_rad": [\n    0.0,\n')
    assert json.loads(text)["arm"] == "lynx"


class _Recorder:
    """Stands in for a command's worker: records its arguments, returns `result`."""

    def __init__(self, result: Any) -> None:
        self.result = result
        self.calls: list[tuple[tuple[Any, ...], dict[str, Any]]] = []

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        self.calls.append((args, kwargs))
        return self.result


BENCH_PAYLOAD = {
    "sweep": {
        "statistics": [
            {"controller": "qp", "violation_fraction": 0.0, "nan_fraction": 0.0125, "never_recovers_fraction": 0.5},
            {"controller": "pinv", "violation_fraction": 0.25, "nan_fraction": 0.0, "never_recovers_fraction": 1.0},
        ]
    },
    "reach": [
        {"controller": "qp", "fraction_reached": 0.9, "time_to_1mm_median_s": 0.456, "runs_with_a_violation": 0},
        {"controller": "dls", "fraction_reached": 0.0, "time_to_1mm_median_s": None, "runs_with_a_violation": 3},
    ],
}


@pytest.fixture
def fake_bench(monkeypatch: pytest.MonkeyPatch) -> _Recorder:
    import lynx_qp.bench.run

    recorder = _Recorder(BENCH_PAYLOAD)
    monkeypatch.setattr(lynx_qp.bench.run, "run_bench", recorder)
    return recorder


def test_bench_passes_its_defaults_on_and_prints_one_line_a_row(
    fake_bench: _Recorder, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "tasks").mkdir()
    assert main(["bench"]) == 0
    assert fake_bench.calls == [
        (
            (Path("tasks"), Path("runs") / "bench"),
            {
                "quick": False, "runs": 300, "seed": 0, "n_jobs": 2, "plots": True, "targets": None,
                "scheduler": None, "progress": True,
            },
        )
    ]  # fmt: skip
    assert capsys.readouterr().out == (
        "sweep qp   : violations 0.0%, NaN 1.2%, never recover 50.0%\n"
        "sweep pinv : violations 25.0%, NaN 0.0%, never recover 100.0%\n"
        "reach qp           : 90.0% under 1 mm in 3 s, median 0.46 s, runs breaking a limit 0\n"
        "reach dls          : 0.0% under 1 mm in 3 s, median -, runs breaking a limit 3\n"
        "written to runs/bench/ (results.md, results.json, plots/)\n"
    )


def test_bench_passes_its_options_on(fake_bench: _Recorder, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "o"
    args = ["--tasks", str(tmp_path), "--out", str(out), "--quick", "--runs", "1", "--seed", "0", "--jobs", "1"]
    more = ["--targets", "100000", "--no-plots", "--scheduler", "tcp://host:8786"]
    assert main(["bench", *args, *more]) == 0
    assert fake_bench.calls[0] == (
        (tmp_path, out),
        {
            "quick": True, "runs": 1, "seed": 0, "n_jobs": 1, "plots": False, "targets": 100000,
            "scheduler": "tcp://host:8786", "progress": True,
        },
    )  # fmt: skip
    assert capsys.readouterr().out.endswith(f"written to {out}/ (results.md, results.json)\n")
    cpus = os.cpu_count() or 1
    assert main(["bench", "--tasks", str(tmp_path), "--out", str(out), "--jobs", str(4 * cpus), "--targets", "1"]) == 0
    assert (fake_bench.calls[1][1]["n_jobs"], fake_bench.calls[1][1]["targets"]) == (4 * cpus, 1)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--jobs", "0"], "--jobs: must be from 1 to {jobs} (4 x this machine's {cpus} CPUs); got 0"),
        (["--jobs", "{over}"], "--jobs: must be from 1 to {jobs} (4 x this machine's {cpus} CPUs); got {over}"),
        (["--targets", "100001"], "--targets: must be from 1 to 100000; got 100001"),
        (["--seed", "-1"], "--seed: must be >= 0; got -1"),
        (["--runs", "-3"], "--runs: must be >= 1; got -3"),
    ],
)
def test_bench_refuses_options_out_of_range(
    fake_bench: _Recorder, tmp_path: Path, capsys: pytest.CaptureFixture[str], extra: list[str], message: str
) -> None:
    cpus = os.cpu_count() or 1
    values = {"jobs": 4 * cpus, "cpus": cpus, "over": 4 * cpus + 1}
    words = [word.format(**values) for word in extra]
    assert main(["bench", "--tasks", str(tmp_path), "--out", str(tmp_path / "o"), *words]) == 2
    assert capsys.readouterr().err == f"error: {message.format(**values)}\n"
    assert fake_bench.calls == []


def test_bench_names_a_missing_or_wrong_tasks_folder(
    fake_bench: _Recorder, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    missing, file = tmp_path / "none", tmp_path / "a.yaml"
    file.write_text("")
    assert main(["bench", "--tasks", str(missing)]) == 2
    assert capsys.readouterr().err == (
        f"error: --tasks: {missing} does not exist (default: tasks, relative to the current folder)\n"
    )
    assert main(["bench", "--tasks", str(file)]) == 2
    assert capsys.readouterr().err == f"error: --tasks: {file} is a file, not a folder of task files\n"
    assert fake_bench.calls == []


@pytest.fixture
def fake_map(monkeypatch: pytest.MonkeyPatch) -> _Recorder:
    import lynx_qp.bench.workspace_map

    recorder = _Recorder([Path("m") / "map.png", Path("m") / "map.npz"])
    monkeypatch.setattr(lynx_qp.bench.workspace_map, "map_into", recorder)
    return recorder


def test_map_passes_its_defaults_on_and_names_each_file(
    fake_map: _Recorder, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["map"]) == 0
    assert fake_map.calls == [((Path("runs") / "map", 120), {})]
    assert capsys.readouterr().out == "written m/map.png\nwritten m/map.npz\n"
    assert main(["map", "--out", "x", "--resolution", "10"]) == 0
    assert main(["map", "--resolution", "2000"]) == 0
    assert [call[0] for call in fake_map.calls[1:]] == [(Path("x"), 10), (Path("runs") / "map", 2000)]


@pytest.mark.parametrize("resolution", ["9", "2001"])
def test_map_refuses_a_resolution_out_of_range(
    fake_map: _Recorder, capsys: pytest.CaptureFixture[str], resolution: str
) -> None:
    assert main(["map", "--resolution", resolution]) == 2
    assert capsys.readouterr().err == f"error: --resolution: must be from 10 to 2000 pixels; got {resolution}\n"
    assert fake_map.calls == []


class _Scenario:
    dt = 0.01


class _Done:
    """What run_task_file returns, as far as the command reads it."""

    scenario = _Scenario()
    out = Path("runs") / "line"
    summary = {  # noqa: RUF012
        "task": "line",
        "steps": 1200,
        "max_position_error_m": 0.00123456,
        "statuses": {"ok": 1190, "damped": 10},
        "joints_at_position_limit": {"wrist_pitch": 5, "base_yaw": 120},
    }


@pytest.fixture
def fake_run(monkeypatch: pytest.MonkeyPatch) -> _Recorder:
    import lynx_qp.runs

    recorder = _Recorder(_Done())
    monkeypatch.setattr(lynx_qp.runs, "run_task_file", recorder)
    return recorder


def test_run_passes_its_defaults_on_and_prints_the_summary_aligned(
    fake_run: _Recorder, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["run", "line.yaml"]) == 0
    ((args, kwargs),) = fake_run.calls
    say = kwargs.pop("say")
    assert (args, kwargs) == (
        ("line.yaml", None),
        {"controller": None, "duration": None, "plots": True, "animation": True, "progress": True},
    )
    out = capsys.readouterr().out.splitlines()
    assert out[:6] == [
        "task                      line",
        "steps                     1200",
        "max_position_error_m      0.001235",
        "statuses                  ok 1190, damped 10",
        "joints_at_position_limit  wrist_pitch 5 steps (0.05 s), base_yaw 120 steps (1.2 s)",
        "written to runs/line/",
    ]
    assert out[6].startswith("1,200 steps in ") and out[6].endswith(
        " steps/s; task file, rollout, summary and files included, the interpreter's start and imports not)"
    )
    assert len(out) == 7
    say("writing plots")
    assert capsys.readouterr() == ("", "writing plots\n")


def test_run_passes_its_options_on(fake_run: _Recorder, tmp_path: Path) -> None:
    words = ["run", "t.yaml", "--controller", "dls", "--out", str(tmp_path), "--duration", "0.5"]
    assert main([*words, "--no-plots", "--no-animation"]) == 0
    ((args, kwargs),) = fake_run.calls
    del kwargs["say"]
    assert (args, kwargs) == (
        ("t.yaml", tmp_path),
        {"controller": "dls", "duration": 0.5, "plots": False, "animation": False, "progress": True},
    )


def test_a_run_without_limit_contact_says_none(
    fake_run: _Recorder, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(_Done, "summary", {"steps": 3, "joints_at_position_limit": {}})
    assert main(["run", "t.yaml"]) == 0
    assert capsys.readouterr().out.splitlines()[:2] == ["steps                     3", "joints_at_position_limit  none"]


@pytest.mark.parametrize("duration", ["0", "inf", "nan", "-0.5"])
def test_run_refuses_a_duration_that_is_no_positive_time(
    fake_run: _Recorder, capsys: pytest.CaptureFixture[str], duration: str
) -> None:
    assert main(["run", "t.yaml", "--duration", duration]) == 2
    assert capsys.readouterr().err == f"error: --duration: must be a finite number > 0 [s]; got {float(duration)}\n"
    assert fake_run.calls == []


def test_run_reports_its_time_and_speed(
    fake_run: _Recorder, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from types import SimpleNamespace

    import lynx_qp.cli

    clock = iter([100.0, 102.5])
    monkeypatch.setattr(lynx_qp.cli, "time", SimpleNamespace(perf_counter=lambda: next(clock)))  # the CLI's clock only
    assert main(["run", "t.yaml"]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == (
        "1,200 steps in 2.50 s (480 steps/s; task file, rollout, summary and files included, the interpreter's "
        "start and imports not)"
    )


@pytest.mark.parametrize(
    ("installed", "found"),
    [
        ({"pink", "pinocchio", "pydrake"}, ["pink", "drake"]),
        ({"pink", "pinocchio"}, ["pink"]),
        ({"pink", "pydrake"}, ["drake"]),
        ({"pinocchio"}, []),
        (set(), []),
    ],
)
def test_the_peers_found_are_those_importable(
    monkeypatch: pytest.MonkeyPatch, installed: set[str], found: list[str]
) -> None:
    import importlib.util

    from lynx_qp.peers import available_peers

    monkeypatch.setattr(importlib.util, "find_spec", lambda name: object() if name in installed else None)
    assert available_peers() == found


@pytest.mark.parametrize("kind", ["pink", "drake"])
def test_a_peer_not_installed_says_how_to_install_it(monkeypatch: pytest.MonkeyPatch, kind: str) -> None:
    import lynx_qp.peers
    from lynx_qp.exceptions import InvalidInputError

    monkeypatch.setattr(lynx_qp.peers, "available_peers", lambda: [])
    with pytest.raises(InvalidInputError) as caught:
        lynx_qp.peers.make_peer(kind, None, 0.01, [1.0] * 6)  # type: ignore[arg-type]
    assert str(caught.value) == f"peer {kind!r} is not installed (pip install 'lynx-qp[peers]')"
    with pytest.raises(InvalidInputError) as caught:
        lynx_qp.peers.make_peer(kind.upper(), None, 0.01, [1.0] * 6)  # type: ignore[arg-type]
    assert str(caught.value) == f"peer must be 'pink' or 'drake'; got {kind.upper()!r}"


@pytest.mark.parametrize(("kind", "name"), [("pink", "PinkController"), ("drake", "DrakeController")])
def test_a_peer_is_built_closed_loop_with_its_gain(monkeypatch: pytest.MonkeyPatch, kind: str, name: str) -> None:
    import lynx_qp.peers

    recorder = _Recorder("built")
    monkeypatch.setattr(lynx_qp.peers, "available_peers", lambda: ["pink", "drake"])
    monkeypatch.setattr(lynx_qp.peers, name, recorder)
    assert lynx_qp.peers.make_peer(kind, "arm", 0.01, "weights") == "built"  # type: ignore[arg-type]
    assert lynx_qp.peers.make_peer(kind, "arm", 0.02, "weights", gain=3.0) == "built"  # type: ignore[arg-type]
    assert recorder.calls == [(("arm", 0.01, "weights", True, 10.0), {}), (("arm", 0.02, "weights", True, 3.0), {})]
