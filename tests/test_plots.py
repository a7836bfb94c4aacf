"""Figures of rollout records: the files write_plots makes, overlays, NaN records, scales, no leaks."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

import lynx_qp as lq
from lynx_qp import plots
from lynx_qp.exceptions import InvalidInputError
from lynx_qp.rollout import ControllerSpec, Record, Scenario, rollout
from lynx_qp.trajectories import Circle, JointVelocity

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
GIF_MAGICS = (b"GIF87a", b"GIF89a")
FILES = ["path.png", "joint_speeds.png", "errors.png", "sigma.png", "animation.gif"]
WEIGHTS = np.array([1, 1, 1, 0, 1, 0.0])
DURATION = 0.1  # [s]: 11 rows, so the GIF has 11 frames and the module runs in a few seconds


def _record(robot: lq.LynxArm, controller: str, weights: np.ndarray = WEIGHTS) -> Record:
    q0 = np.zeros(5)
    reference = Circle([0.255325, 0, 0.19225], 0.03, [1, 0, 0], 5.0 * DURATION, robot.fk(q0)[:3, 3])
    return rollout(Scenario("circle", robot, q0, 0.01, DURATION, reference, weights, ControllerSpec(type=controller)))


@pytest.fixture(scope="module")
def qp(robot: lq.LynxArm) -> Record:
    return _record(robot, "qp")


@pytest.fixture(scope="module")
def pinv(robot: lq.LynxArm) -> Record:
    return _record(robot, "pinv")


@pytest.fixture
def broken(pinv: Record) -> Record:
    """pinv blown up: speeds of 1e5 rad/s (and one inf) in rows 3-6, everything NaN from row 8."""
    record = dataclasses.replace(
        pinv,
        **{
            name: getattr(pinv, name).copy()
            for name in ("q", "dq", "p", "position_error", "orientation_error", "sigma_min")
        },
    )
    record.dq[3:7] = 1e5 * np.sin(np.arange(4))[:, None]
    record.dq[5, 1] = np.inf
    for name in ("q", "dq", "p", "position_error", "orientation_error", "sigma_min"):
        getattr(record, name)[8:] = np.nan
    return record


@pytest.fixture
def figures(monkeypatch: pytest.MonkeyPatch) -> Iterator[list[Any]]:
    """The figures the module saves, kept for inspection after it closes them."""
    saved: list[Any] = []
    save = plots._save

    def keep(fig: Any, path: Path | str) -> Path:
        saved.append(fig)
        return save(fig, path)

    monkeypatch.setattr(plots, "_save", keep)
    yield saved


def _check_png(path: Path) -> None:
    assert path.read_bytes()[:8] == PNG_MAGIC
    assert path.stat().st_size > 10_000  # a blank canvas of this size compresses to a few kB
    with Image.open(path) as image:
        assert image.format == "PNG" and min(image.size) >= 300


def _check_gif(path: Path, frames: int) -> None:
    assert path.read_bytes()[:6] in GIF_MAGICS
    with Image.open(path) as image:
        assert image.format == "GIF" and getattr(image, "n_frames", 1) == frames and min(image.size) >= 300
        first = np.asarray(image.convert("RGB"))
        image.seek(frames - 1)
        last = np.asarray(image.convert("RGB"))
    assert first.std() > 10  # not blank
    assert np.any(first != last)  # the arm moves


def _labels(ax: Any) -> list[str]:
    return [line.get_label() for line in ax.get_lines() if not line.get_label().startswith("_")]


def test_write_plots_makes_five_valid_files(qp: Record, robot: lq.LynxArm, tmp_path: Path) -> None:
    written = plots.write_plots(qp, robot, tmp_path)
    assert written == [tmp_path / name for name in FILES]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(FILES)
    for path in written[:4]:
        _check_png(path)
    _check_gif(written[4], len(qp.t))


def test_overlay_draws_one_line_per_record(qp: Record, pinv: Record, tmp_path: Path, figures: list[Any]) -> None:
    for figure in (plots.path_figure, plots.joint_speeds_figure, plots.errors_figure, plots.sigma_figure):
        _check_png(figure([qp, pinv], tmp_path / f"{figure.__name__}.png"))
    path, speeds, errors, sigma = figures
    for ax in path.axes[1:]:  # the three 2D views
        assert _labels(ax) == ["qp", "start", "pinv", "reference"]
        assert ax.get_aspect() == 1.0
    for ax in (*speeds.axes, *errors.axes, sigma.axes[0]):
        assert [label for label in _labels(ax) if label != "±dq_max" and not label.startswith("below")] == [
            "qp",
            "pinv",
        ]
    assert "qp, pinv" in path.texts[0].get_text() and "circle" in path.texts[0].get_text()
    ax3 = path.axes[0]  # equal spans: the circle is round in 3D too
    spans = [np.ptp(limits) for limits in (ax3.get_xlim(), ax3.get_ylim(), ax3.get_zlim())]
    np.testing.assert_allclose(spans, spans[0])
    assert [line.get_color() for line in ax3.get_lines()][:3:2] == ["C0", "C1"]


def test_joint_speed_limits_and_symlog(qp: Record, broken: Record, tmp_path: Path, figures: list[Any]) -> None:
    plots.joint_speeds_figure([qp], tmp_path / "calm.png")
    plots.joint_speeds_figure([qp, broken], tmp_path / "broken.png")
    calm, wild = figures
    for fig, scale in ((calm, "linear"), (wild, "symlog")):
        assert len(fig.axes) == 5
        for i, ax in enumerate(fig.axes):
            assert ax.get_yscale() == scale
            limits = sorted(line.get_ydata()[0] for line in ax.get_lines() if line.get_linestyle() == ":")
            assert limits == [-qp.dq_max[i], qp.dq_max[i]]
            low, high = ax.get_ylim()
            assert low <= -qp.dq_max[i] and high >= qp.dq_max[i]
    assert all(ax.get_ylim()[1] >= 1e5 for ax in wild.axes)


def test_orientation_panel_only_with_angular_weights(
    qp: Record, robot: lq.LynxArm, tmp_path: Path, figures: list[Any]
) -> None:
    position_only = _record(robot, "qp", np.array([1, 1, 1, 0, 0, 0.0]))
    plots.errors_figure([qp], tmp_path / "with.png")
    plots.errors_figure([position_only], tmp_path / "without.png")
    with_angular, without = figures
    assert [ax.get_ylabel() for ax in with_angular.axes] == [
        "position error [m]",
        "orientation error [rad]\n(weighted: wy)",
    ]
    assert [ax.get_ylabel() for ax in without.axes] == ["position error [m]"]
    for ax in (*with_angular.axes, *without.axes):
        assert ax.get_yscale() == "log"
        # row 0 (float noise) is drawn a decade under the rest, not at 1e-12 or lost below the axis
        assert plots.LOG_FLOOR <= ax.get_ylim()[0] and np.all(ax.get_lines()[0].get_ydata() >= ax.get_ylim()[0])


def test_nan_rows_do_not_crash(broken: Record, robot: lq.LynxArm, tmp_path: Path) -> None:
    written = plots.write_plots(broken, robot, tmp_path)
    for path in written[:4]:
        _check_png(path)
    _check_gif(written[4], len(broken.t))


def test_all_nan_record_without_animation(broken: Record, robot: lq.LynxArm, tmp_path: Path) -> None:
    for name in ("q", "dq", "p", "p_ref", "position_error", "orientation_error", "sigma_min"):
        setattr(broken, name, np.full_like(getattr(broken, name), np.nan))
    written = plots.write_plots(broken, robot, tmp_path, animation=False)
    assert written == [tmp_path / name for name in FILES[:4]]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(FILES[:4])
    with Image.open(plots.animation(broken, robot, tmp_path / "a.gif", frames=3)) as image:
        assert getattr(image, "n_frames", 1) == 3


def _orange(frame: np.ndarray) -> np.ndarray:
    """Pixels of the arm's colour (C1, #ff7f0e) in an RGB frame."""
    r, g, b = (frame[..., i].astype(int) for i in range(3))
    return (r > 200) & (g > 80) & (g < 170) & (b < 90)


def test_animation_moves_the_arm(robot: lq.LynxArm, tmp_path: Path) -> None:
    q0 = np.zeros(5)
    spin = JointVelocity(robot, q0, [2.0, 0.5, -0.5, 0.5, 0.0])  # [rad/s]: 1 rad of base turn in 0.5 s
    record = rollout(Scenario("spin", robot, q0, 0.01, 0.5, spin, WEIGHTS))
    path = plots.animation(record, robot, tmp_path / "a.gif", frames=5)
    _check_gif(path, 5)
    with Image.open(path) as image:
        first = _orange(np.asarray(image.convert("RGB")))
        image.seek(4)
        last = _orange(np.asarray(image.convert("RGB")))
    assert first.sum() > 300 and last.sum() > 300  # the arm is drawn
    assert (first & last).sum() < 0.5 * first.sum()  # and drawn elsewhere at the end


def test_bad_arguments(qp: Record, robot: lq.LynxArm, tmp_path: Path) -> None:
    with pytest.raises(InvalidInputError, match="non-empty sequence"):
        plots.sigma_figure([], tmp_path / "s.png")
    with pytest.raises(InvalidInputError, match="non-empty sequence"):
        plots.sigma_figure(qp, tmp_path / "s.png")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="existing directory"):
        plots.write_plots(qp, robot, tmp_path / "missing")
    with pytest.raises(InvalidInputError, match="frames"):
        plots.animation(qp, robot, tmp_path / "a.gif", frames=0)


def test_plots_leave_pyplot_and_its_backend_alone(qp: Record, tmp_path: Path) -> None:
    import matplotlib
    import matplotlib.pyplot as plt

    backend = matplotlib.get_backend()
    plots.write_plots(qp, lq.lynx(), tmp_path, animation=False)
    assert plt.get_fignums() == [] and matplotlib.get_backend() == backend


def test_a_path_that_is_one_point_plots_without_a_warning(robot: lq.LynxArm, tmp_path: Path) -> None:
    """A hold task's path is one point: the views get the 3D view's box (no matplotlib
    'identical low and high limits' warning), the same box in x-y, x-z and y-z."""
    import warnings

    from lynx_qp.trajectories import Hold

    q0 = np.zeros(5)  # held exactly: every recorded point the same
    scenario = Scenario("hold", robot, q0, 0.01, 0.2, Hold(robot.fk(q0)[:3, 3]), WEIGHTS, ControllerSpec())
    record = rollout(scenario)
    assert np.ptp(record.p, axis=0).max() == 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        plots.path_figure([record], tmp_path / "path.png")
    _check_png(tmp_path / "path.png")


def test_values_under_a_log_axis_are_marked_and_axes_say_their_units(
    qp: Record, tmp_path: Path, figures: list[Any]
) -> None:
    """An error of exactly 0 (row 0) or a sigma_min of 0 is drawn at the axis' floor with a
    marker and a legend entry saying so; sigma's axis has its unit."""
    record = dataclasses.replace(qp, sigma_min=np.where(np.arange(len(qp.t)) % 7 == 0, 0.0, qp.sigma_min))
    plots.sigma_figure([record], tmp_path / "sigma.png")
    plots.errors_figure([qp], tmp_path / "errors.png")
    sigma, errors = figures
    (ax,) = sigma.axes
    assert any(label.startswith("below ") and "(drawn at it)" in label for label in _labels(ax))
    marks = [line for line in ax.get_lines() if line.get_marker() == "v"]
    assert len(marks) == 1 and 0 < len(marks[0].get_xdata()) <= 61
    assert "[m/rad on position rows]" in ax.get_ylabel()
    assert any(line.get_marker() == "v" for line in errors.axes[0].get_lines())  # row 0's exact 0


def test_the_animation_frame_budget_keeps_long_runs_readable() -> None:
    assert plots.frame_budget(1.0) == 40 and plots.frame_budget(10.0) == 40
    assert plots.frame_budget(30.0) == 120 and plots.frame_budget(1000.0) == 200
