"""The singularity benchmark: recovery time, the sweep's reproducibility, the map, the commands."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from lynx_qp import bench
from lynx_qp.cli import main
from lynx_qp.peers import available_peers
from lynx_qp.rollout import Record

TASKS = Path(__file__).resolve().parent.parent / "tasks"


def record_with_errors(errors: list[float], dt: float = 0.5) -> Record:
    n = len(errors)
    zeros = np.zeros((n, 5))
    return Record(
        "s", "qp", "kinematic", dt, np.arange(n) * dt, zeros, zeros, np.zeros((n, 3)), np.zeros((n, 3)),
        np.array(errors, dtype=float), np.zeros(n), np.zeros(n), np.zeros(n), ["ok"] * n,
        np.ones(5), -np.ones(5), np.ones(5), np.ones(6),
    )  # fmt: skip


@pytest.mark.parametrize(
    ("errors", "returns_at", "expected"),
    [
        ([0.1, 0.1, 0.0005, 0.0002, 0.0001], 0.5, 0.5),  # above until t = 0.5 (index 1), under from 1.0
        ([0.1, 0.1, 0.0005, 0.002, 0.0001], 0.5, 1.5),  # back above at t = 1.5: recovered only at 2.0
        ([0.1, 0.1, 0.0005, 0.0002, 0.002], 0.5, "never"),  # ends above
        ([0.1, 0.0001, 0.0001, 0.0001, 0.0001], 1.0, 0.0),  # already under at the return
        ([0.1, 0.1, float("nan"), 0.0001, 0.0001], 0.5, 1.0),  # NaN counts as not recovered
        ([0.1, 0.1, 0.1, 0.1, 0.1], None, None),
        ([0.1, 0.1, 0.1, 0.1, 0.1], 9.0, None),  # the run ends before the return
    ],
)
def test_recovery_time(errors: list[float], returns_at: float | None, expected: float | str | None) -> None:
    assert bench.recovery_time(record_with_errors(errors), returns_at) == expected


def test_sweep_runs_are_reproducible_from_their_seed() -> None:
    a, b = bench.sweep_run(7, controllers=("qp",)), bench.sweep_run(7, controllers=("qp",))
    assert a == b
    start_a = bench.sweep_scenario(7).start
    np.testing.assert_array_equal(start_a, bench.sweep_scenario(7).start)
    assert not np.array_equal(start_a, bench.sweep_scenario(8).start)
    assert bench.sweep(2, seed=7, n_jobs=2)[:4] == bench.sweep_run(7)  # the same through joblib's processes


def test_sweep_statistics_count_what_they_say() -> None:
    rows = [
        {"seed": 1, "controller": "qp", "violation": False, "nan": False, "recovery_s": 0.2, "final_error_m": 1e-5,
         "peak_joint_speed_ratio": 1.0, "max_position_error_m": 0.01, "min_singular_value": 0.01},
        {"seed": 2, "controller": "qp", "violation": True, "nan": True, "recovery_s": "never", "final_error_m": 0.004,
         "peak_joint_speed_ratio": 3.0, "max_position_error_m": 0.03, "min_singular_value": 0.01},
    ]  # fmt: skip
    (stats,) = bench.sweep_statistics(rows)
    assert stats["violation_fraction"] == 0.5 and stats["nan_fraction"] == 0.5
    assert stats["never_recovers_fraction"] == 0.5
    assert stats["never_recovers"] == [{"seed": 2, "final_error_m": 0.004, "reason": "other"}]
    assert stats["peak_speed_ratio_max"] == 3.0 and stats["max_error_median_m"] == pytest.approx(0.02)


def test_map_is_small_at_the_singular_families() -> None:
    data = bench.singularity_map(resolution=60, samples=30)
    x, z, sigma = data["x"], data["z"], data["sigma"]
    on_axis = sigma[:, np.argmin(np.abs(x))]
    inside = sigma[np.argmin(np.abs(z - 0.15)), np.argmin(np.abs(x - 0.2))]
    assert np.nanmax(on_axis) < 0.25 * inside  # over the base axis the sideways direction is lost
    reach = np.hypot(*np.meshgrid(x, z - 0.0762))
    assert np.all(np.isnan(sigma[reach > 0.42]))  # nothing beyond full stretch (0.401 m, plus a pixel)


def test_bench_and_map_commands_write_their_files(tmp_path: Path) -> None:
    tasks = tmp_path / "tasks"
    tasks.mkdir()
    for name in ("line.yaml", "up_and_back.yaml"):
        (tasks / name).write_text((TASKS / name).read_text())
    out = tmp_path / "bench"
    bench = ["bench", "--tasks", str(tasks), "--out", str(out), "--runs", "2", "--targets", "3", "--no-plots"]
    assert main(bench) == 0
    payload = json.loads((out / "results.json").read_text())
    reach = {row["controller"]: row for row in payload["reach"]}
    assert list(reach)[:5] == ["pinv", "dls", "qp", "qp, guide off", "mink"]
    assert all(row["targets"] == 3 and 0.0 <= row["fraction_reached"] <= 1.0 for row in reach.values())
    assert "## Reachable targets" in (out / "results.md").read_text()
    assert {(r["scenario"], r["controller"]) for r in payload["results"]} == {
        (s, c) for s in ("line", "up_and_back") for c in ("pinv", "dls", "qp", "mink", *available_peers())
    }
    assert len(payload["sweep"]["runs"]) == 8 and "## up_and_back" in (out / "results.md").read_text()
    assert main(["map", "--out", str(tmp_path / "map"), "--resolution", "20"]) == 0
    assert sorted(p.name for p in (tmp_path / "map").iterdir()) == [
        ".lynx-qp-output.json", "singularity_map.csv", "singularity_map.npz", "singularity_map.png",
    ]  # fmt: skip


def test_qp_keeps_every_limit_and_recovers_in_the_shipped_scenarios() -> None:
    for path in bench.benchmark_files(TASKS):
        rows, _ = bench.run_scenario(path, controllers=("qp",))
        (row,) = rows
        assert row["velocity_limit_violations"] == row["position_limit_violations"] == row["nan_steps"] == 0
        if row["scenario"] in ("stretch", "up_and_back", "singular_start"):
            assert row["recovery_s"] != "never" and row["recovery_s"] <= 1.5, row["scenario"]


# The QP's measured recovery [s] and largest error [m] in the singular scenarios (results.md),
# with a margin of 0.03 s and 3 %: a retune (lambda_max x2 gives 0.52 / 0.18 / 0.35 s) fails here.
MEASURED = {"singular_start": (0.44, 0.00876), "stretch": (0.0, 0.0654), "up_and_back": (0.0, 0.0253)}


def test_qp_recovery_in_the_singular_scenarios_stays_where_it_was_measured() -> None:
    for path in bench.benchmark_files(TASKS):
        if path.stem not in MEASURED:
            continue
        rows, _ = bench.run_scenario(path, controllers=("qp",))
        (row,) = rows
        recovery, error = MEASURED[path.stem]
        assert row["recovery_s"] != "never" and row["recovery_s"] <= recovery + 0.03, (path.stem, row["recovery_s"])
        assert row["max_position_error_m"] <= error * 1.03, (path.stem, row["max_position_error_m"])


def test_bench_arguments_are_checked_before_anything_runs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import os

    cpus = os.cpu_count() or 1
    cases = [
        (["--seed", "-5"], "error: --seed: must be >= 0; got -5"),
        (["--runs", "0"], "error: --runs: must be >= 1; got 0"),
        (["--targets", "0"], "error: --targets: must be from 1 to 100000; got 0"),
        (
            ["--jobs", "99999"],
            f"error: --jobs: must be from 1 to {4 * cpus} (4 x this machine's {cpus} CPUs); got 99999",
        ),
        (
            ["--tasks", str(tmp_path / "missing")],
            f"error: --tasks: {tmp_path / 'missing'} does not exist (default: tasks, relative to the current folder)",
        ),
    ]
    for extra, message in cases:
        assert main(["bench", "--tasks", str(TASKS), "--out", str(tmp_path / "o"), *extra]) == 2
        assert capsys.readouterr().err == message + "\n"
    (tmp_path / "empty").mkdir()
    assert main(["bench", "--tasks", str(tmp_path / "empty"), "--out", str(tmp_path / "o")]) == 2
    assert (
        capsys.readouterr().err
        == f"error: --tasks: {tmp_path / 'empty'} holds no task file with a 'benchmark:' section\n"
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty"]


def test_an_interrupted_bench_writes_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    tasks = tmp_path / "tasks"
    tasks.mkdir()
    (tasks / "line.yaml").write_text((TASKS / "line.yaml").read_text())
    out = tmp_path / "results"
    out.mkdir()

    def interrupted(*args: object, **kwargs: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(bench.run, "sweep", interrupted)
    assert main(["bench", "--tasks", str(tasks), "--out", str(out), "--runs", "2"]) == 130
    assert capsys.readouterr().err == "error: interrupted; nothing was written\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results", "tasks"]
    assert list(out.iterdir()) == []


def test_out_folders_are_replaced_only_when_lynx_qp_wrote_them(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """By ownership, not by file names: a user's own results.md, summary.json or a folder
    another command wrote keeps bench, run and map out; their own earlier output is replaced."""
    tasks = tmp_path / "tasks"
    tasks.mkdir()
    (tasks / "line.yaml").write_text((TASKS / "line.yaml").read_text())
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "results.md").write_text("my notes")
    args = ["--tasks", str(tasks), "--runs", "2", "--quick", "--no-plots", "--targets", "2"]
    assert main(["bench", *args, "--out", str(mine)]) == 2
    assert "holds files lynx-qp bench did not write (results.md)" in capsys.readouterr().err
    assert (mine / "results.md").read_text() == "my notes"
    (mine / "results.md").rename(mine / "summary.json")  # named like a run's file
    assert main(["run", str(TASKS / "line.yaml"), "--out", str(mine), "--no-plots", "--duration", "0.05"]) == 2
    assert "holds files lynx-qp run did not write (summary.json)" in capsys.readouterr().err
    assert (mine / "summary.json").read_text() == "my notes"
    ours = tmp_path / "ours"
    assert main(["bench", *args, "--out", str(ours)]) == 0
    assert main(["bench", *args, "--out", str(ours)]) == 0  # its own output: replaced
    assert main(["map", "--out", str(ours), "--resolution", "10"]) == 2  # another command's folder
    assert "holds files lynx-qp map did not write" in capsys.readouterr().err
    (ours / "extra.txt").write_text("mine too")
    assert main(["bench", *args, "--out", str(ours)]) == 2  # a user's file inside it now
    assert (ours / "extra.txt").read_text() == "mine too" and (ours / "results.md").exists()


def test_returns_at_past_the_duration_is_an_error(tmp_path: Path) -> None:
    from lynx_qp.exceptions import TaskFileError
    from lynx_qp.taskfile import load_task

    path = tmp_path / "s.yaml"
    path.write_text((TASKS / "stretch.yaml").read_text().replace("returns_at: 4.0", "returns_at: 100"))
    with pytest.raises(TaskFileError, match=r"benchmark.returns_at: must be <= the duration \(8.0 s\); got 100.0"):
        load_task(path)


def test_bench_on_a_local_dask_cluster_gives_the_local_results(tmp_path: Path) -> None:
    """`lynx-qp bench --scheduler ADDRESS` sends the sweep and the reach runs to a real Dask
    cluster (a LocalCluster of two worker processes); for the same seeds every result is the
    local run's. A scheduler nobody listens at is one clear error."""
    distributed = pytest.importorskip("distributed")
    import json

    tasks = tmp_path / "tasks"
    tasks.mkdir()
    (tasks / "line.yaml").write_text((TASKS / "line.yaml").read_text())
    args = ["bench", "--tasks", str(tasks), "--runs", "4", "--quick", "--no-plots", "--targets", "3", "--seed", "5"]
    assert main([*args, "--out", str(tmp_path / "local")]) == 0
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        assert main([*args, "--out", str(tmp_path / "dask"), "--scheduler", cluster.scheduler_address]) == 0
        prefixes = set(cluster.scheduler.task_prefixes)  # the work did go through the scheduler
        assert any(p.startswith("batch_of_sweep_run") for p in prefixes), prefixes
        assert any(p.startswith("batch_of_reach_run") for p in prefixes), prefixes
    local = json.loads((tmp_path / "local" / "results.json").read_text())
    remote = json.loads((tmp_path / "dask" / "results.json").read_text())
    assert len(remote["sweep"]["runs"]) == 4 * 4
    for key in ("sweep", "reach"):
        assert remote[key] == local[key], key
    assert [r["max_position_error_m"] for r in remote["results"]] == [
        r["max_position_error_m"] for r in local["results"]
    ]


def test_an_unreachable_scheduler_is_one_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("distributed")
    tasks = tmp_path / "tasks"
    tasks.mkdir()
    (tasks / "line.yaml").write_text((TASKS / "line.yaml").read_text())
    code = main(
        ["bench", "--tasks", str(tasks), "--quick", "--out", str(tmp_path / "o"), "--scheduler", "tcp://127.0.0.1:9"]
    )
    assert code == 2
    err = capsys.readouterr().err
    assert (
        err.startswith("error: --scheduler: cannot reach a Dask scheduler at 'tcp://127.0.0.1:9'")
        and err.count("\n") == 1
    )
    assert not (tmp_path / "o").exists()


# The QP's recovery [s] in sweep runs 0..11 as measured (the guide on; 0: never more than 1 mm off
# once the reference is back in the reachable region).
SWEEP_RECOVERY = [0.0, 0.33, 0.0, 0.22, 0.06, 0.04, 0.0, 0.07, 0.22, 0.0, 0.0, 0.0]


def test_sweep_runs_on_fixed_seeds_recover_as_measured() -> None:
    rows = bench.sweep(len(SWEEP_RECOVERY), seed=0, n_jobs=2)
    qp = [row for row in rows if row["controller"] == "qp"]
    assert [row["seed"] for row in qp] == list(range(len(SWEEP_RECOVERY)))
    for row, measured in zip(qp, SWEEP_RECOVERY, strict=True):
        assert row["recovery_s"] is not None and row["recovery_s"] <= measured + 0.03, (row["seed"], row["recovery_s"])
        assert not row["violation"] and not row["nan"]
    assert sum(row["recovery_s"] for row in qp) >= 0.8 * sum(SWEEP_RECOVERY)  # not vacuous: the runs do take time
