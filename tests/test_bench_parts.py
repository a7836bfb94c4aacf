"""The benchmark's parts called in this process (the command runs them in worker processes):
the reach rows on fixed seeds, the map's files, the reach plot, run_all's staging."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import lynx_qp
from lynx_qp import bench
from lynx_qp.bench.targets import REACH_STEPS
from lynx_qp.peers import available_peers

TASKS = Path(__file__).resolve().parents[1] / "tasks"

# reach_run(name, 12, seed=0), measured on this tree: (fraction reached, median / p95 time to
# 1 mm [s], runs breaking a limit, targets not reached). A retune of the guide, the damping or
# the loop moves them.
REACH_MEASURED = {
    "pinv": (1.0, 0.545, 0.6145, 11, []),
    "dls": (11 / 12, 0.76, 1.095, 11, [3]),
    "qp": (1.0, 0.99, 1.2645, 0, []),
    "qp, guide off": (0.75, 1.29, 1.832, 0, [0, 2, 3]),
    "mink": (0.75, 1.28, 1.754, 2, [0, 2, 3]),  # its 2 violations: overshoots of 1e-6 rad, counted at 1e-9
}
# The largest overshoot of a limit [rad] and the largest final error [m], where they are not
# numerical noise (pinv runs a joint 150 rad past its limit on the way: it has none).
REACH_SIZES = {"pinv": (150.68368013158036, None), "dls": (2.166192877008065, 0.0012941997148527816),
               "qp, guide off": (None, 0.22534701387320347), "mink": (None, 0.225347013873205)}  # fmt: skip


@pytest.mark.parametrize("name", list(REACH_MEASURED))
def test_reach_rows_on_fixed_seeds_are_as_measured(name: str) -> None:
    row = bench.reach_run(name, 12, seed=0)
    fraction, median, p95, violations, missed = REACH_MEASURED[name]
    assert (row["controller"], row["targets"], row["seed"]) == (name, 12, 0)
    assert row["fraction_reached"] == pytest.approx(fraction)
    assert row["time_to_1mm_median_s"] == pytest.approx(median, abs=0.006)  # a one-step shift fails
    assert row["time_to_1mm_p95_s"] == pytest.approx(p95, abs=0.006)
    overshoot, final_max = REACH_SIZES.get(name, (None, None))
    if overshoot is not None:
        assert row["max_position_overshoot_rad"] == pytest.approx(overshoot, rel=1e-4)
    if name == "mink":  # its overshoots are its QP solver's tolerance, about 1e-6 rad
        assert 1e-7 < row["max_position_overshoot_rad"] < 1e-5
    if final_max is not None:
        assert row["final_error_max_m"] == pytest.approx(final_max, rel=1e-6)
    assert row["runs_with_a_violation"] == violations and row["not_reached"] == missed
    by_time = np.array(row["reached_by_time"])
    assert by_time.shape == (REACH_STEPS + 1,) and np.all(np.diff(by_time) >= 0)
    assert by_time[-1] == pytest.approx(fraction) and by_time[0] == 0.0
    if violations == 0:
        assert row["max_position_overshoot_rad"] == 0.0
    else:
        assert row["max_position_overshoot_rad"] > 1e-7
    if missed:
        assert row["final_error_max_m"] > 1e-3 > row["final_error_median_m"]
    else:
        assert row["final_error_max_m"] < 1e-3


def test_reach_targets_are_reachable_pairs_from_the_seed() -> None:
    robot = lynx_qp.lynx()
    pairs = bench.reach_targets(robot, 4, seed=3)
    again = bench.reach_targets(robot, 4, seed=3)
    for (start, target), (start2, target2) in zip(pairs, again, strict=True):
        np.testing.assert_array_equal(start, start2)
        np.testing.assert_array_equal(target, target2)
        assert np.all(start >= robot.q_min) and np.all(start <= robot.q_max)
        assert target.shape == (4, 4)
    assert not np.allclose(pairs[0][0], bench.reach_targets(robot, 1, seed=4)[0][0])


def test_write_map_writes_the_data_it_was_given(tmp_path: Path) -> None:
    data = bench.singularity_map(resolution=16, samples=8)
    paths = bench.write_map(data, tmp_path)
    assert [p.name for p in paths] == ["singularity_map.png", "singularity_map.npz", "singularity_map.csv"]
    saved = np.load(tmp_path / "singularity_map.npz")
    for key in ("x", "z", "sigma"):
        np.testing.assert_array_equal(saved[key], data[key])
    lines = (tmp_path / "singularity_map.csv").read_text().splitlines()
    assert lines[0] == "x_m,z_m,sigma_min_m_per_rad" and len(lines) == 1 + 16 * 16
    table = np.genfromtxt(tmp_path / "singularity_map.csv", delimiter=",", skip_header=1)
    X, Z = np.meshgrid(data["x"], data["z"])
    np.testing.assert_allclose(table[:, 0], X.ravel(), rtol=1e-5)
    np.testing.assert_allclose(table[:, 1], Z.ravel(), rtol=1e-5)
    np.testing.assert_allclose(table[:, 2], data["sigma"].ravel(), rtol=1e-5)  # NaN where unreachable
    from PIL import Image

    with Image.open(paths[0]) as image:
        assert image.size == (770, 660)  # 7 x 6 in at 110 dpi


def test_map_into_writes_a_folder_marked_as_the_maps_at_120_pixels_by_default(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import inspect

    from lynx_qp.bench import workspace_map

    defaults = inspect.signature(workspace_map.singularity_map).parameters
    assert (defaults["resolution"].default, defaults["samples"].default) == (120, 60)  # the documented grid
    small = bench.singularity_map(resolution=8, samples=4)
    asked: list[int] = []
    monkeypatch.setattr(workspace_map, "singularity_map", lambda resolution: asked.append(resolution) or small)
    paths = workspace_map.map_into(tmp_path / "m")
    assert asked == [120]
    assert [p.name for p in paths] == ["singularity_map.png", "singularity_map.npz", "singularity_map.csv"]
    marker = json.loads((tmp_path / "m" / ".lynx-qp-output.json").read_text())
    assert (marker["command"], marker["files"]) == ("map", sorted(p.name for p in paths))
    assert workspace_map.map_into(tmp_path / "m", resolution=9) == paths  # its own folder: replaced
    assert asked == [120, 9]


def test_reach_plot_draws_each_row(tmp_path: Path) -> None:
    rows = [bench.reach_run(name, 2, seed=0) for name in ("pinv", "qp")]
    path = bench.reach_plot(rows, tmp_path / "reach.png")
    assert path == tmp_path / "reach.png" and path.stat().st_size > 10_000
    text = bench.reach_markdown(rows)
    assert "| pinv |" in text and "| qp |" in text


def test_run_all_replaces_its_files_and_keeps_the_users(tmp_path: Path) -> None:
    tasks = tmp_path / "tasks"
    tasks.mkdir()
    (tasks / "line.yaml").write_text((TASKS / "line.yaml").read_text())
    out = tmp_path / "out"
    out.mkdir()
    (out / "mine.txt").write_text("keep me")
    (out / "results.md").write_text("old")
    payload = bench.run_all(tasks, out, runs=2, targets=2, n_jobs=1, plots=True)
    assert (out / "mine.txt").read_text() == "keep me"
    assert (out / "results.md").read_text().startswith("#") and "old" != (out / "results.md").read_text()
    assert json.loads((out / "results.json").read_text()) == json.loads(json.dumps(payload))
    assert sorted(p.name for p in (out / "plots").iterdir()) == [
        "line_errors.png", "line_joint_speeds.png", "line_path.png", "line_sigma.png", "reach.png",
    ]  # fmt: skip
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # no staging left
    assert {row["controller"] for row in payload["results"]} == {"pinv", "dls", "qp", "mink", *available_peers()}
    assert [row["seed"] for row in payload["sweep"]["runs"]][::4] == [0, 1]


def test_the_singularity_map_on_a_small_grid_is_as_measured() -> None:
    """The grid spans the Lynx's reach (0.0762 + 0.14605 + 0.187325 + 0.068 = 0.477575 m, LYNX.md)
    about the shoulder (z = 0.0762 m); the values, measured on this tree at 30 x 30 pixels and
    12 samples a joint, move with any change of the grid, the batching or the binning."""
    data = bench.singularity_map(resolution=30, samples=12)
    x, z, sigma = data["x"], data["z"], data["sigma"]
    assert x.shape == z.shape == (30,) and sigma.shape == (30, 30)
    assert (x[0], x[-1]) == pytest.approx((-0.477575, 0.477575))
    assert (z[0], z[-1]) == pytest.approx((0.0762 - 0.477575, 0.0762 + 0.477575))
    assert int(np.isfinite(sigma).sum()) == 287
    assert float(np.nansum(sigma)) == pytest.approx(22.571236795564424, rel=1e-9)
    assert (float(np.nanmax(sigma)), float(np.nanmin(sigma))) == pytest.approx(
        (0.12290756316632015, 0.002436461868757154)
    )
    assert np.unravel_index(np.nanargmax(sigma), sigma.shape) == (11, 19)


def test_member_labels_are_not_keys() -> None:
    from lynx_qp.taskfile.errors import _member_label

    for label in (
        "list[function-after[...]]",
        "literal[False]",
        "GuideModel",
        "bool",
        "int",
        "float",
        "str",
        "list",
        "dict",
    ):
        assert _member_label(label), label
    for key in ("rest", "damping", "q_min", "type", "points", 3, "lambda_max"):
        assert not _member_label(key), key


def test_the_map_figure_names_its_axes_units_and_marks() -> None:
    from lynx_qp.bench.workspace_map import map_figure

    data = bench.singularity_map(resolution=16, samples=8)
    fig = map_figure(data)
    ax, bar = fig.axes
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x [m] (y = 0)", "z [m]")
    assert bar.get_ylabel() == "best smallest singular value of J_p [m/rad]"
    assert ax.get_title() == "Lynx, vertical slice y = 0: best sigma_min of the position Jacobian"
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [
        "full stretch (elbow)", "over the base axis (shoulder)", "straight up: q = [0, 0, -pi/2, 0, 0]",
    ]  # fmt: skip
    stretch, base_axis, up = ax.get_lines()
    radius = np.hypot(stretch.get_xdata(), np.asarray(stretch.get_ydata()) - 0.0762)
    np.testing.assert_allclose(radius, 0.14605 + 0.187325 + 0.068)  # the arm's reach from the shoulder
    assert list(base_axis.get_xdata()) == [0.0, 0.0] and (up.get_xdata()[0], up.get_ydata()[0]) == (0.0, 0.477575)
    np.testing.assert_array_equal(ax.collections[0].get_array().reshape(16, 16), np.ma.masked_invalid(data["sigma"]))


def test_the_reach_plot_leaves_the_users_backend_and_pyplot_alone(tmp_path: Path) -> None:
    import matplotlib
    import matplotlib.pyplot as plt

    before = matplotlib.get_backend()
    matplotlib.use("pdf")  # a user's choice (it switched every caller to Agg)
    try:
        rows = [{"controller": "qp", "targets": 2, "runs_with_a_violation": 0, "reached_by_time": [0.0, 1.0]}]
        bench.reach_plot(rows, tmp_path / "reach.png")
        assert matplotlib.get_backend() == "pdf" and plt.get_fignums() == []
        assert (tmp_path / "reach.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    finally:
        matplotlib.use(before)
