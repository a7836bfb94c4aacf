"""What the figures show: lynx_qp.plots (path, joint speeds, errors, sigma_min, the arm GIF and
write_plots), the workspace singularity map (map_figure, write_map), the reachable-targets plot
(reach_plot) and the benchmark's per-scenario figures (write_scenario_plots).

Records are built by hand (no rollout), so every expected title, label, limit, tick and line is
computed here from the inputs. Figures are kept for inspection by wrapping plots._save (not
saved, except where the files themselves are checked); the GIF writer is replaced by one that
records each frame's artists instead of encoding it.
"""

from __future__ import annotations

import contextlib
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import pytest
from matplotlib.colors import to_rgba
from PIL import Image

import lynx_qp as lq
from lynx_qp import plots
from lynx_qp.bench import scenarios, targets, workspace_map
from lynx_qp.exceptions import InvalidInputError
from lynx_qp.rollout import Record

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
POSITION_AND_WY = np.array([1, 1, 1, 0, 1, 0.0])


def _make(
    controller: str = "qp",
    *,
    scenario: str = "circle",
    t: np.ndarray | None = None,
    n: int = 5,
    seed: int = 0,
    **fields: Any,
) -> Record:
    """A record of `scenario` / `controller` with seeded values; `fields` override any of them."""
    rng = np.random.default_rng(seed)
    t = np.arange(11) * 0.01 if t is None else np.asarray(t, dtype=np.float64)
    rows = len(t)
    values: dict[str, Any] = {
        "scenario": scenario,
        "controller": controller,
        "plant": "kinematic",
        "dt": float(t[1] - t[0]) if rows > 1 else 0.01,
        "t": t,
        "q": rng.uniform(-0.5, 0.5, (rows, n)),
        "dq": rng.uniform(-0.5, 0.5, (rows, n)),
        "p": np.array([0.2, 0.0, 0.2]) + rng.uniform(-0.05, 0.05, (rows, 3)),
        "p_ref": np.array([0.2, 0.0, 0.2]) + rng.uniform(-0.05, 0.05, (rows, 3)),
        "position_error": rng.uniform(1e-4, 1e-2, rows),
        "orientation_error": rng.uniform(1e-3, 1e-1, rows),
        "sigma_min": rng.uniform(1e-2, 1e-1, rows),
        "step_time_s": np.full(rows, 1e-5),
        "status": ["ok"] * rows,
        "dq_max": np.full(n, 2.0),
        "q_min": np.full(n, -np.pi),
        "q_max": np.full(n, np.pi),
        "weights": POSITION_AND_WY,
    }
    values.update(fields)
    return Record(**values)


@pytest.fixture
def figures(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    """The figures the plot functions finish, kept (not saved) for inspection."""
    kept: list[Any] = []

    def keep(fig: Any, path: Path | str) -> Path:
        kept.append(fig)
        return Path(path)

    monkeypatch.setattr(plots, "_save", keep)
    return kept


class _Writer:
    """PillowWriter's stand-in: records fps, the saving() arguments and, per grab_frame, the
    arm's and the trace's data and the title."""

    made: ClassVar[list[_Writer]] = []

    def __init__(self, fps: int) -> None:
        self.fps = fps
        self.frames: list[dict[str, Any]] = []
        self.fig: Any = None
        self.outfile: Any = None
        _Writer.made.append(self)

    @contextlib.contextmanager
    def saving(self, fig: Any, outfile: Any, dpi: Any) -> Iterator[None]:
        self.fig, self.outfile = fig, outfile
        yield

    def grab_frame(self) -> None:
        (ax,) = self.fig.axes
        arm = next(line for line in ax.get_lines() if line.get_marker() == "o")
        trace = next(line for line in ax.get_lines() if line.get_color() == "C0")
        self.frames.append(
            {
                "arm": np.array(arm.get_data_3d()).T,
                "trace": np.array(trace.get_data_3d()).T,
                "title": ax.get_title(),
            }
        )


@pytest.fixture
def writer(monkeypatch: pytest.MonkeyPatch) -> type[_Writer]:
    import matplotlib.animation

    _Writer.made = []
    monkeypatch.setattr(matplotlib.animation, "PillowWriter", _Writer)
    return _Writer


def _labels(ax: Any) -> list[str]:
    return [line.get_label() for line in ax.get_lines() if not line.get_label().startswith("_")]


def _legend(ax: Any) -> list[str] | None:
    legend = ax.get_legend()
    return None if legend is None else [text.get_text() for text in legend.get_texts()]


def _cube(*arrays: np.ndarray) -> tuple[np.ndarray, float]:
    """The expected box: centre of the finite rows' bounds, half 0.55 x the largest span."""
    points = np.vstack([np.asarray(a, dtype=float) for a in arrays])
    points = points[np.isfinite(points).all(axis=1)]
    low, high = points.min(axis=0), points.max(axis=0)
    return (low + high) / 2, max(0.55 * float((high - low).max()), 1e-3)


def _same_color(a: Any, b: Any) -> bool:
    return to_rgba(a) == to_rgba(b)


# --- path_figure ------------------------------------------------------------------------------


def test_path_figure_shows_each_record_its_start_and_the_reference_in_four_equal_views(figures: list[Any]) -> None:
    first = _make("qp", seed=1)
    second = _make("pinv", seed=2)
    second.p[4] = [np.inf, 0.0, 0.0]  # not finite: a gap, and left out of the box
    second.p_ref[:] = 5.0  # only the first record's reference is drawn (and boxed)
    assert plots.path_figure([first, second], "unused.png") == Path("unused.png")
    (fig,) = figures
    ax3, *views = fig.axes
    assert fig._suptitle.get_text() == "End-effector path: circle (qp, pinv)"
    assert ax3.name == "3d" and [view.name for view in views] == ["rectilinear"] * 3
    assert [ax.get_subplotspec().get_geometry() for ax in fig.axes] == [(2, 2, k, k) for k in range(4)]
    shown = np.where(np.isfinite(second.p), second.p, np.nan)
    center, half = _cube(first.p_ref, first.p, shown)

    assert (ax3.get_title(), ax3.get_xlabel(), ax3.get_ylabel(), ax3.get_zlabel()) == ("3D", "x [m]", "y [m]", "z [m]")
    lines = ax3.get_lines()
    assert len(lines) == 5
    for k, (p, color) in enumerate(((first.p, "C0"), (shown, "C1"))):
        path, start = lines[2 * k], lines[2 * k + 1]
        np.testing.assert_array_equal(np.array(path.get_data_3d()).T, p)
        np.testing.assert_array_equal(np.array(start.get_data_3d()).T, p[:1])
        assert start.get_marker() == "o" and start.get_linestyle() == "None"
        assert path.get_color() == color and start.get_color() == color
    assert lines[0].get_linewidth() > lines[2].get_linewidth()  # the earlier record is wider
    reference = lines[4]
    np.testing.assert_array_equal(np.array(reference.get_data_3d()).T, first.p_ref)
    assert reference.get_linestyle() == "--" and _same_color(reference.get_color(), "k")
    for limits, c in zip((ax3.get_xlim(), ax3.get_ylim(), ax3.get_zlim()), center, strict=True):
        np.testing.assert_allclose(limits, (c - half, c + half), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ax3.get_box_aspect(), ax3.get_box_aspect()[0])

    expected = ((0, 1, "top (x-y)"), (0, 2, "side (x-z)"), (1, 2, "front (y-z)"))
    for ax, (i, j, title) in zip(views, expected, strict=True):
        assert (ax.get_title(), ax.get_xlabel(), ax.get_ylabel()) == (title, "xyz"[i] + " [m]", "xyz"[j] + " [m]")
        assert _labels(ax) == ["qp", "start", "pinv", "reference"]
        lines = ax.get_lines()
        for k, p in enumerate((first.p, shown)):
            np.testing.assert_array_equal(lines[2 * k].get_xydata(), p[:, [i, j]])
            np.testing.assert_array_equal(lines[2 * k + 1].get_xydata(), p[:1, [i, j]])
            assert lines[2 * k + 1].get_marker() == "o" and lines[2 * k + 1].get_color() == lines[2 * k].get_color()
        np.testing.assert_array_equal(lines[4].get_xydata(), first.p_ref[:, [i, j]])
        assert lines[4].get_linestyle() == "--" and _same_color(lines[4].get_color(), "k")
        np.testing.assert_allclose(ax.get_xlim(), (center[i] - half, center[i] + half), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(ax.get_ylim(), (center[j] - half, center[j] + half), rtol=1e-12, atol=1e-12)
        assert ax.get_aspect() == 1.0 and ax.get_adjustable() == "box"
    assert [_legend(ax) for ax in views] == [["qp", "start", "pinv", "reference"], None, None]


def test_path_figure_of_one_point_boxes_it_a_millimetre_wide(figures: list[Any]) -> None:
    """A held point (a reference given as integers, too): the box is centred on it, 1 mm each side."""
    rows = 4
    record = _make(p=np.zeros((rows, 3)), p_ref=np.zeros((rows, 3), dtype=int), t=np.arange(rows) * 0.01)
    plots.path_figure([record], "p.png")
    (fig,) = figures
    assert fig._suptitle.get_text() == "End-effector path: circle (qp)"
    for ax in fig.axes[1:]:
        assert ax.get_xlim() == pytest.approx((-1e-3, 1e-3)) and ax.get_ylim() == pytest.approx((-1e-3, 1e-3))
        assert _labels(ax) == ["qp", "start", "reference"]
    ax3 = fig.axes[0]
    for limits in (ax3.get_xlim(), ax3.get_ylim(), ax3.get_zlim()):
        assert limits == pytest.approx((-1e-3, 1e-3))


def test_path_figure_with_one_finite_point_and_with_none(figures: list[Any]) -> None:
    """One finite row is boxed around it; no finite row at all gets a 0.1 m box at the origin."""
    p = np.full((3, 3), np.nan)
    p[1] = [0.1, 0.2, 0.3]
    plots.path_figure([_make(t=np.arange(3) * 0.01, p=p, p_ref=p.copy())], "one.png")
    nothing = np.full((3, 3), np.nan)
    plots.path_figure([_make(t=np.arange(3) * 0.01, p=nothing, p_ref=nothing.copy())], "none.png")
    one, none = figures
    for ax, (i, j) in zip(one.axes[1:], ((0, 1), (0, 2), (1, 2)), strict=True):
        assert ax.get_xlim() == pytest.approx((p[1, i] - 1e-3, p[1, i] + 1e-3))
        assert ax.get_ylim() == pytest.approx((p[1, j] - 1e-3, p[1, j] + 1e-3))
    for ax in none.axes[1:]:
        assert ax.get_xlim() == pytest.approx((-0.1, 0.1)) and ax.get_ylim() == pytest.approx((-0.1, 0.1))
    for limits in (none.axes[0].get_xlim(), none.axes[0].get_ylim(), none.axes[0].get_zlim()):
        assert limits == pytest.approx((-0.1, 0.1))


def test_figures_refuse_a_bare_record_or_an_empty_list_word_for_word() -> None:
    message = "records must be a non-empty sequence of Record (wrap a single record in a list)"
    record = _make()
    for figure in (plots.path_figure, plots.joint_speeds_figure, plots.errors_figure, plots.sigma_figure):
        for bad in ([], record):
            with pytest.raises(InvalidInputError) as error:
                figure(bad, "x.png")  # type: ignore[arg-type]
            assert str(error.value) == message


def test_one_record_and_a_repeated_controller_are_named_once(figures: list[Any]) -> None:
    plots.sigma_figure([_make("dls")], "a.png")
    plots.sigma_figure([_make("dls"), _make("dls", seed=3)], "b.png")
    assert [fig._suptitle.get_text() for fig in figures] == [
        "Smallest singular value of the weighted Jacobian: circle (dls)"
    ] * 2


# --- joint_speeds_figure ----------------------------------------------------------------------


def test_joint_speed_panels_lines_limits_units_and_a_shared_time_axis(figures: list[Any]) -> None:
    """Linear scale: every peak within 10 x its limit (joint 0 exactly at it), even where the
    largest speed of all (8 rad/s) is over 10 x another joint's limit."""
    limits = np.array([0.5, 2.0, 0.05])
    t = np.arange(6) * 0.1
    dq = np.zeros((6, 3))
    dq[2] = [5.0, -8.0, 0.01]  # 10 x 0.5 exactly; 8 < 20; 0.01 < 0.5
    first = _make("qp", n=3, t=t, dq=dq, dq_max=limits, prismatic=np.array([False, True, False]))
    later = np.arange(9) * 0.1  # the second record runs longer
    dq2 = np.zeros((9, 3))
    dq2[3] = [np.inf, 0.1, -0.02]  # inf is left out of the peaks (and the line)
    second = _make("pinv", n=3, t=later, dq=dq2, dq_max=limits * 3)
    plots.joint_speeds_figure([first, second], "s.png")
    (fig,) = figures
    axes = fig.axes
    assert fig._suptitle.get_text() == "Joint speeds and limits: circle (qp, pinv)"
    assert [ax.get_ylabel() for ax in axes] == ["dq0 [rad/s]", "dq1 [m/s]", "dq2 [rad/s]"]
    assert [ax.get_xlabel() for ax in axes] == ["", "", "t [s]"]
    assert [ax.get_subplotspec().get_geometry() for ax in axes] == [(3, 1, k, k) for k in range(3)]
    for i, ax in enumerate(axes):
        assert ax.get_yscale() == "linear"
        assert ax.get_xlim() == pytest.approx((0.0, 0.8))
        assert ax.get_shared_x_axes().joined(ax, axes[-1])
        lines = ax.get_lines()
        assert [line.get_label() for line in lines] == ["qp", "pinv", "±dq_max", "_child3"]
        np.testing.assert_array_equal(lines[0].get_xydata(), np.column_stack([t, dq[:, i]]))
        np.testing.assert_array_equal(
            lines[1].get_xydata(), np.column_stack([later, np.where(np.isfinite(dq2[:, i]), dq2[:, i], np.nan)])
        )
        assert [lines[k].get_color() for k in (0, 1)] == ["C0", "C1"]
        assert lines[0].get_linewidth() > lines[1].get_linewidth()
        for line, sign in zip(lines[2:], (1, -1), strict=True):
            assert list(line.get_ydata()) == [sign * limits[i]] * 2  # the first record's limits
            assert line.get_linestyle() == ":" and _same_color(line.get_color(), "red")
    assert [_legend(ax) for ax in axes] == [["qp", "pinv", "±dq_max"], None, None]
    legend = axes[0].get_legend()
    assert legend._ncols == 3 and legend._loc == 1  # one row, upper right


def test_joint_speeds_switch_to_symlog_with_ticks_at_the_limits_and_at_most_three_decades(
    figures: list[Any],
) -> None:
    limits = np.array([1.0, 2.0, 1.0, 2.0, 1.0])
    peaks = np.array([1e5, 1e4, 1e4, 8.0, 10.0])  # per joint; only joint 0-2 exceed 10 x the limit
    dq = np.zeros((5, 5))
    dq[2] = peaks * [1, -1, 1, -1, 1]
    record = _make("pinv", dq=dq, dq_max=limits, t=np.arange(5) * 0.01)
    blown_up = _make("dls", dq=np.full((5, 5), np.nan), dq_max=limits, t=np.arange(5) * 0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # an all-NaN record: no peak (0), and no warning
        plots.joint_speeds_figure([record, blown_up], "s.png")
    (fig,) = figures
    assert fig._suptitle.get_text() == "Joint speeds and limits, symlog scale: circle (pinv, dls)"
    assert [ax.get_ylabel() for ax in fig.axes] == [f"dq{i} [rad/s]" for i in range(5)]

    def ticks(limit: float, exponents: list[int]) -> tuple[list[float], list[str]]:
        values = [limit] + [10.0**e for e in exponents]
        labels = [f"{limit:g}"] + [f"$10^{{{e}}}$" for e in exponents]
        negative = [f"$-{limit:g}$"] + [f"$-10^{{{e}}}$" for e in exponents]
        return [-v for v in reversed(values)] + [0.0] + values, [*reversed(negative), "0", *labels]

    expected = [ticks(1.0, [1, 3, 5]), ticks(2.0, [2, 3, 4]), ticks(1.0, [2, 4]), ticks(2.0, []), ticks(1.0, [])]
    assert expected[3] == ([-2.0, 0.0, 2.0], ["$-2$", "0", "2"])
    for ax, limit, (values, labels) in zip(fig.axes, limits, expected, strict=True):
        assert ax.get_yscale() == "symlog"
        transform = ax.yaxis.get_transform()
        assert transform.linthresh == limit and transform.linscale == 2
        assert list(ax.get_yticks()) == values
        assert [label.get_text() for label in ax.get_yticklabels()] == labels


def test_a_speed_of_zero_everywhere_stays_linear_under_small_limits(figures: list[Any]) -> None:
    limits = np.array([0.05, 0.05])
    plots.joint_speeds_figure([_make(n=2, dq=np.full((11, 2), 0.01), dq_max=limits)], "s.png")
    plots.joint_speeds_figure([_make(n=1, dq=np.zeros((11, 1)), dq_max=np.array([0.05]))], "one.png")
    for fig in figures:
        assert [ax.get_yscale() for ax in fig.axes] == ["linear"] * len(fig.axes)
        assert not fig._suptitle.get_text().startswith("Joint speeds and limits,")
    assert [ax.get_ylabel() for ax in figures[1].axes] == ["dq0 [rad/s]"]


# --- errors_figure, sigma_figure (log axes) --------------------------------------------------


def test_errors_figure_with_angular_weights_has_two_log_panels_and_names_the_axes(figures: list[Any]) -> None:
    t = np.arange(8) * 0.1
    first = _make("qp", t=t, weights=np.array([1, 1, 1, 0, 1, 0.0]))
    first.position_error[:] = [0.0, 1e-3, 2e-3, np.nan, 3e-3, 4e-3, 5e-3, 6e-3]
    first.orientation_error[:] = [0.0, 0.1, 0.2, 0.3, 0.2, 0.1, 0.05, 0.01]
    second = _make("pinv", t=t, weights=np.array([1, 1, 1, 1, 0, 0.5]))
    second.position_error[:] = [0.0, 5e-4, 1e-3, 1e-3, np.inf, 1e-3, 1e-3, 1e-3]
    plots.errors_figure([first, second], "e.png")
    (fig,) = figures
    top, bottom = fig.axes
    assert fig._suptitle.get_text() == "Position and orientation error: circle (qp, pinv)"
    assert top.get_ylabel() == "position error [m]"
    assert bottom.get_ylabel() == "orientation error [rad]\n(weighted: wx, wy, wz)"
    assert (top.get_xlabel(), bottom.get_xlabel()) == ("", "t [s]")
    assert top.get_yscale() == bottom.get_yscale() == "log"
    assert top.get_shared_x_axes().joined(top, bottom)
    assert top.get_xlim() == pytest.approx((0.0, 0.7)) and bottom.get_xlim() == pytest.approx((0.0, 0.7))
    floor = 5e-5  # a decade under the smallest value over 1e-12 (5e-4)
    qp_line, pinv_line, *marks = top.get_lines()
    np.testing.assert_array_equal(qp_line.get_xdata(), t)
    np.testing.assert_array_equal(qp_line.get_ydata(), np.maximum(first.position_error, floor))
    np.testing.assert_array_equal(pinv_line.get_ydata(), [floor, 5e-4, 1e-3, 1e-3, np.nan, 1e-3, 1e-3, 1e-3])
    assert [(mark.get_marker(), mark.get_label()) for mark in marks] == [
        ("v", "below 5e-05 (drawn at it)"),
        ("v", "_child3"),
    ]
    for mark, line in zip(marks, (qp_line, pinv_line), strict=True):
        assert list(mark.get_xydata()) == [pytest.approx([0.0, floor])]
        assert mark.get_color() == line.get_color()
    assert _legend(top) == ["qp", "pinv", "below 5e-05 (drawn at it)"] and _legend(bottom) is None
    qp_line, pinv_line, *marks = bottom.get_lines()
    np.testing.assert_array_equal(qp_line.get_ydata(), [1e-3, 0.1, 0.2, 0.3, 0.2, 0.1, 0.05, 0.01])
    assert [mark.get_label() for mark in marks] == ["below 1e-03 (drawn at it)"]


def test_errors_figure_of_position_only_or_one_rotation_weight(figures: list[Any]) -> None:
    only_position = _make("qp", weights=np.array([1, 1, 1, 0, 0, 0.0]))
    only_wx = _make("qp", weights=np.array([1, 1, 1, 1, 0, 0.0]))
    plots.errors_figure([only_position], "a.png")
    plots.errors_figure([only_wx], "b.png")
    without, with_wx = figures
    (ax,) = without.axes
    assert without._suptitle.get_text() == "Position error: circle (qp)"
    assert (ax.get_ylabel(), ax.get_xlabel(), ax.get_yscale()) == ("position error [m]", "t [s]", "log")
    assert ax.get_xlim() == pytest.approx((0.0, 0.1))
    assert _legend(ax) == ["qp"]
    assert [ax.get_ylabel() for ax in with_wx.axes] == ["position error [m]", "orientation error [rad]\n(weighted: wx)"]


def test_values_at_the_log_floor_count_and_marks_are_thinned_to_about_sixty(figures: list[Any]) -> None:
    """1e-12 is kept (not < LOG_FLOOR); 120 zeros get every second one marked; 3 zeros all 3."""
    t = np.arange(130) * 0.01
    sigma = np.full(130, 0.5)
    sigma[:120] = 0.0
    sigma[125] = 1e-12
    few = np.full(130, 0.25)
    few[[3, 50, 77]] = 0.0
    plots.sigma_figure([_make("qp", t=t, sigma_min=sigma), _make("pinv", t=t, sigma_min=few)], "s.png")
    (fig,) = figures
    (ax,) = fig.axes
    assert fig._suptitle.get_text() == "Smallest singular value of the weighted Jacobian: circle (qp, pinv)"
    assert (ax.get_ylabel(), ax.get_xlabel()) == (r"$\sigma_{\min}(W J)$ [m/rad on position rows]", "t [s]")
    assert ax.get_yscale() == "log" and ax.get_xlim() == pytest.approx((0.0, 1.29))
    qp_line, pinv_line, qp_marks, pinv_marks = ax.get_lines()
    np.testing.assert_array_equal(qp_line.get_ydata(), np.maximum(sigma, 1e-12))
    np.testing.assert_array_equal(pinv_line.get_ydata(), np.maximum(few, 1e-12))
    np.testing.assert_array_equal(qp_marks.get_xdata(), t[:120:2])
    np.testing.assert_array_equal(qp_marks.get_ydata(), np.full(60, 1e-12))
    np.testing.assert_array_equal(pinv_marks.get_xdata(), t[[3, 50, 77]])
    assert [qp_marks.get_label(), pinv_marks.get_label()] == ["below 1e-12 (drawn at it)", "_child3"]
    assert _legend(ax) == ["qp", "pinv", "below 1e-12 (drawn at it)"]


def test_a_series_of_zeros_is_drawn_at_the_floor(figures: list[Any]) -> None:
    record = _make(sigma_min=np.zeros(11), orientation_error=np.full(11, np.nan))
    plots.sigma_figure([record], "s.png")
    (ax,) = figures[0].axes
    line, marks = ax.get_lines()
    np.testing.assert_array_equal(line.get_ydata(), np.full(11, 1e-12))
    np.testing.assert_array_equal(marks.get_xdata(), record.t)
    assert marks.get_label() == "below 1e-12 (drawn at it)"


def test_a_one_row_record_leaves_the_time_axis_to_matplotlib(figures: list[Any]) -> None:
    record = _make(t=np.array([0.0]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # set_xlim(0, 0) would warn
        plots.sigma_figure([record], "s.png")
        plots.errors_figure([record], "e.png")
    for fig in figures:
        assert fig.axes[-1].get_xlim() != (0.0, 0.0)


def test_records_starting_later_get_the_whole_run_on_the_time_axis(figures: list[Any]) -> None:
    early = _make("qp", t=np.arange(5) * 0.5)  # 0 .. 2 s
    late = _make("pinv", t=3.0 + np.arange(3) * 0.5)  # 3 .. 4 s
    plots.sigma_figure([late, early], "s.png")
    plots.joint_speeds_figure([late, early], "j.png")
    for fig in figures:
        for ax in fig.axes:
            assert ax.get_xlim() == pytest.approx((0.0, 4.0))


# --- animation, frame_budget, write_plots ----------------------------------------------------


def test_the_frame_budget_is_four_a_second_within_40_and_200() -> None:
    durations = [0.0, 10.0, 10.1, 12.5, 30.0, 49.9, 50.0, 1000.0]
    assert [plots.frame_budget(d) for d in durations] == [40, 40, 40, 50, 120, 200, 200, 200]
    assert isinstance(plots.frame_budget(12.5), int)


def _arm_record(robot: lq.LynxArm, t: np.ndarray, seed: int = 0) -> Record:
    rng = np.random.default_rng(seed)
    q = rng.uniform(-0.5, 0.5, (len(t), 5))
    p = robot.fk(q)[:, :3, 3]
    return _make("qp", scenario="reach", t=t, q=q, p=p, p_ref=p + 0.01)


def test_animation_frames_show_the_arm_the_path_so_far_and_the_time(
    robot: lq.LynxArm, writer: type[_Writer], tmp_path: Path
) -> None:
    t = 5.0 + np.arange(10) * 0.25  # starts at 5 s; 2.25 s long
    record = _arm_record(robot, t)
    record.q[3] = np.nan  # frame 1 (row 3) shows no arm
    assert plots.animation(record, robot, str(tmp_path / "a.gif"), frames=4) == tmp_path / "a.gif"
    (made,) = writer.made
    assert made.outfile == str(tmp_path / "a.gif")
    rows = [0, 3, 6, 9]  # evenly spread over the record, first and last included
    assert [frame["title"] for frame in made.frames] == [f"Arm: reach (qp), t = {t[k]:.2f} s" for k in rows]
    assert made.fps == 2  # 4 frames over 2.25 s, real time
    points = robot.joint_positions(np.nan_to_num(record.q[rows]))
    points[1] = np.nan
    for frame, k, arm in zip(made.frames, rows, points, strict=True):
        np.testing.assert_allclose(frame["arm"], arm)
        np.testing.assert_array_equal(frame["trace"], record.p[: k + 1])
    fig = made.fig
    (ax,) = fig.axes
    assert ax.name == "3d"
    assert [ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()] == ["x [m]", "y [m]", "z [m]"]
    center, half = _cube(points.reshape(-1, 3), record.p, record.p_ref)
    for limits, c in zip((ax.get_xlim(), ax.get_ylim(), ax.get_zlim()), center, strict=True):
        np.testing.assert_allclose(limits, (c - half, c + half), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ax.get_box_aspect(), ax.get_box_aspect()[0])
    reference, trace, arm = ax.get_lines()
    np.testing.assert_array_equal(np.array(reference.get_data_3d()).T, record.p_ref)
    assert reference.get_linestyle() == "--" and _same_color(reference.get_color(), "k")
    # the caption names the colours: orange arm with joint dots, blue trace
    assert _same_color(arm.get_color(), "C1") and arm.get_marker() == "o" and arm.get_linestyle() == "-"
    assert _same_color(trace.get_color(), "C0") and trace.get_marker() == "None"
    (caption,) = fig.texts
    assert caption.get_text() == "orange: arm, blue: end-effector path so far, dashed: reference"
    x, y = caption.get_position()
    assert 0 < x < 1 and 0 < y < 1 and caption.get_horizontalalignment() == "center"


def test_animation_frame_count_and_playback_speed(robot: lq.LynxArm, writer: type[_Writer], tmp_path: Path) -> None:
    """Default frames: frame_budget of the duration; fps: real time within 1..25, at most 20 s."""
    cases = [
        (5.0 + np.arange(301) * 0.1, None, 120, 6),  # 30 s: 120 frames over 20 s of playback
        (2.0 + np.arange(11) * 0.01, None, 11, 25),  # 0.1 s: every row, as fast as allowed
        (np.arange(101) * 1.0, 3, 3, 1),  # 100 s in 3 frames: at least 1 fps
        (np.array([0.0, 0.8, 1.6, 2.4]), None, 4, 2),  # 4 rows over 2.4 s
        (np.array([1.0]), None, 1, 25),  # one row: no duration
        (np.arange(10) * 0.1, 1, 1, 1),  # one frame: the first row
    ]
    for t, frames, count, fps in cases:
        plots.animation(_arm_record(robot, t), robot, tmp_path / "a.gif", frames=frames)
        made = writer.made[-1]
        titles = [frame["title"] for frame in made.frames]
        assert (len(titles), made.fps) == (count, fps), (t[-1], frames)
        shown = [float(title.split("t = ")[1].removesuffix(" s")) for title in titles]
        rows = [int(np.argmin(np.abs(t - value))) for value in shown]
        if count == len(t):
            assert rows == list(range(len(t)))  # every row
        elif count == 1:
            assert rows == [0]
        else:  # spread evenly from the first row to the last
            assert rows[0] == 0 and rows[-1] == len(t) - 1
            steps = set(np.diff(rows).tolist())
            assert steps <= {(len(t) - 1) // (count - 1), -(-(len(t) - 1) // (count - 1))}, steps
        assert titles == [f"Arm: reach (qp), t = {t[k]:.2f} s" for k in rows]
    with pytest.raises(InvalidInputError) as error:
        plots.animation(_arm_record(robot, np.arange(3) * 0.1), robot, tmp_path / "a.gif", frames=0)
    assert str(error.value) == "frames must be >= 1; got 0"


def test_write_plots_writes_the_four_pngs_and_the_gif_by_default(
    robot: lq.LynxArm, writer: type[_Writer], tmp_path: Path
) -> None:
    record = _arm_record(robot, np.arange(6) * 0.02)
    written = plots.write_plots(record, robot, str(tmp_path))
    assert written == [tmp_path / name for name in (*plots.PLOT_FILES, plots.ANIMATION_FILE)]
    for path in written[:4]:
        assert path.read_bytes()[:8] == PNG_MAGIC
    (made,) = writer.made  # the stand-in writer writes no file
    assert made.outfile == str(tmp_path / "animation.gif") and len(made.frames) == 6
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(plots.PLOT_FILES)
    with Image.open(written[0]) as image:
        assert image.format == "PNG"


def test_write_plots_without_animation_and_into_a_missing_folder(
    robot: lq.LynxArm, figures: list[Any], writer: type[_Writer], tmp_path: Path
) -> None:
    record = _make()
    written = plots.write_plots(record, robot, tmp_path, animation=False)
    assert written == [tmp_path / name for name in plots.PLOT_FILES] and writer.made == []
    assert [fig._suptitle.get_text().split(":")[0] for fig in figures] == [
        "End-effector path",
        "Joint speeds and limits",
        "Position and orientation error",
        "Smallest singular value of the weighted Jacobian",
    ]
    missing = tmp_path / "missing"
    with pytest.raises(InvalidInputError) as error:
        plots.write_plots(record, robot, missing)
    assert str(error.value) == f"folder must be an existing directory; got {str(missing)!r}"


# --- the singularity map -----------------------------------------------------------------------


def _map_data() -> dict[str, np.ndarray]:
    x = np.linspace(-0.4, 0.4, 5)
    z = np.linspace(-0.3, 0.5, 4)
    sigma = np.arange(20, dtype=float).reshape(4, 5) * 0.01 + 1e-7
    sigma[0, 0] = np.nan
    return {"x": x, "z": z, "sigma": sigma}


def test_map_figure_draws_sigma_and_the_three_singular_families() -> None:
    data = _map_data()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # e.g. matplotlib's warning for a shading it does not know
        fig = workspace_map.map_figure(data)
    ax, colorbar = fig.axes
    assert colorbar.get_ylabel() == "best smallest singular value of J_p [m/rad]"
    (mesh,) = ax.collections
    assert mesh.get_cmap().name == "viridis"
    np.testing.assert_array_equal(np.ma.filled(mesh.get_array(), np.nan).ravel(), data["sigma"].ravel())
    corners = mesh.get_coordinates()  # "nearest": cells centred on the samples, edges halfway
    for edges, centres in ((corners[0, :, 0], data["x"]), (corners[:, 0, 1], data["z"])):
        step = centres[1] - centres[0]
        np.testing.assert_allclose(edges, np.append(centres - step / 2, centres[-1] + step / 2), atol=1e-12)
    assert ax.get_xlabel() == "x [m] (y = 0)" and ax.get_ylabel() == "z [m]"
    assert ax.get_title() == "Lynx, vertical slice y = 0: best sigma_min of the position Jacobian"
    assert ax.get_aspect() == 1.0
    stretch, base, up = ax.get_lines()
    reach, angle = 0.14605 + 0.187325 + 0.068, np.linspace(0, 2 * np.pi, 200)
    np.testing.assert_allclose(stretch.get_xdata(), reach * np.cos(angle))
    np.testing.assert_allclose(stretch.get_ydata(), 0.0762 + reach * np.sin(angle))
    assert stretch.get_linestyle() == "--" and _same_color(stretch.get_color(), "k")
    assert list(base.get_xdata()) == [0.0, 0.0] and base.get_linestyle() == ":" and _same_color(base.get_color(), "r")
    assert list(up.get_xydata()) == [pytest.approx([0.0, 0.477575])]
    assert up.get_marker() == "*" and up.get_linestyle() == "None" and _same_color(up.get_color(), "r")
    assert _legend(ax) == [
        "full stretch (elbow)",
        "over the base axis (shoulder)",
        "straight up: q = [0, 0, -pi/2, 0, 0]",
    ]
    assert ax.get_legend()._loc == 3  # lower left


def test_write_map_writes_the_png_the_npz_and_the_csv(tmp_path: Path) -> None:
    data = _map_data()
    written = workspace_map.write_map(data, tmp_path)
    assert written == [
        tmp_path / "singularity_map.png",
        tmp_path / "singularity_map.npz",
        tmp_path / "singularity_map.csv",
    ]
    assert written[0].read_bytes()[:8] == PNG_MAGIC
    with np.load(written[1]) as saved:
        assert sorted(saved.files) == ["sigma", "x", "z"]
        for key in ("x", "z", "sigma"):
            np.testing.assert_array_equal(saved[key], data[key])
    lines = written[2].read_text().splitlines()
    assert lines[0] == "x_m,z_m,sigma_min_m_per_rad" and len(lines) == 21
    assert lines[1] == "-0.4,-0.3,nan"  # x varies fastest, rows of z
    assert lines[2] == "-0.2,-0.3,0.0100001"
    assert lines[6] == "-0.4,-0.0333333,0.0500001"


# --- the reachable-targets plot and the benchmark's scenario figures --------------------------


def test_reach_plot_draws_the_fraction_reached_in_percent_against_time(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    saved: list[Any] = []
    savefig = Figure.savefig

    def keep(self: Any, *args: Any, **kwargs: Any) -> None:
        saved.append(self)
        savefig(self, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", keep)
    rows = [
        {"controller": "qp", "targets": 7, "runs_with_a_violation": 0, "reached_by_time": [0.0, 0.5, 1.0]},
        {"controller": "pinv", "targets": 7, "runs_with_a_violation": 3, "reached_by_time": [0.0, 0.25, 0.75, 1.0]},
    ]
    before = plt.get_fignums()
    assert targets.reach_plot(rows, tmp_path / "reach.png") == tmp_path / "reach.png"
    assert (tmp_path / "reach.png").read_bytes()[:8] == PNG_MAGIC
    assert plt.get_fignums() == before  # closed
    (fig,) = saved
    (ax,) = fig.axes
    assert ax.get_title() == "Random reachable Lynx targets (7), position only"
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("t [s]", "targets under 1 mm [%]")
    qp, pinv = ax.get_lines()
    np.testing.assert_allclose(qp.get_xydata(), [[0.0, 0.0], [0.01, 50.0], [0.02, 100.0]])
    np.testing.assert_allclose(pinv.get_xydata(), [[0.0, 0.0], [0.01, 25.0], [0.02, 75.0], [0.03, 100.0]])
    assert _legend(ax) == ["qp (limits kept)", "pinv (3 runs break a limit)"]
    monkeypatch.setattr(Figure, "savefig", savefig)
    targets.reach_plot(rows[1:], tmp_path / "one.png")  # one row is enough
    assert (tmp_path / "one.png").read_bytes()[:8] == PNG_MAGIC


def test_write_scenario_plots_makes_the_four_figures_of_the_records(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    calls: list[tuple[str, Any, Path]] = []
    for figure in ("path_figure", "joint_speeds_figure", "errors_figure", "sigma_figure"):

        def record(records: Any, path: Path, figure: str = figure) -> Path:
            calls.append((figure, records, path))
            return path

        monkeypatch.setattr(plots, figure, record)
    records = [_make("qp"), _make("pinv")]
    written = scenarios.write_scenario_plots(records, None, tmp_path, "cross")
    names = ["cross_path.png", "cross_joint_speeds.png", "cross_errors.png", "cross_sigma.png"]
    assert written == [tmp_path / n for n in names]
    assert [(figure, path) for figure, _, path in calls] == list(
        zip(("path_figure", "joint_speeds_figure", "errors_figure", "sigma_figure"), written, strict=True)
    )
    assert all(given is records for _, given, _ in calls)
