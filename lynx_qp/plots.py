"""Figures of rollout records: end-effector path, joint speeds, errors, sigma_min (PNG) and an arm GIF.

Every figure function takes a sequence of records of one scenario and overlays them, one line
per record labelled by its controller, so a benchmark can compare controllers on one figure.
Rendering is headless (Agg figures, not pyplot, so a user's backend is left alone). Values may be NaN
(a controller that blew up): NaN samples are left out of lines, axis limits and scale choices.
matplotlib is imported inside the functions so `import lynx_qp` stays fast.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .arm import SerialArm
from .exceptions import InvalidInputError
from .rollout import Record

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

FloatArray = NDArray[np.float64]

DPI = 100
"""Resolution of the PNGs [dots per inch]."""
LOG_FLOOR = 1e-12
"""Values under it count as zero on a log axis (an exact zero has no logarithm)."""
SYMLOG_FACTOR = 10.0
"""Joint speeds switch to a symlog axis when a peak exceeds this many times the limit."""
GIF_DPI = 80
"""Resolution of the GIF frames [dots per inch]: 5 in at 80 dpi, 400 px square."""
PLOT_FILES = ("path.png", "joint_speeds.png", "errors.png", "sigma.png")
ANIMATION_FILE = "animation.gif"


class _Headless:
    """pyplot's figure / subplots without pyplot: figures drawn by Agg and never registered with
    a GUI, so a user's interactive backend and open windows are left alone (and no figure is
    left open to leak: each one is freed with its last reference)."""

    @staticmethod
    def figure(figsize: tuple[float, float], dpi: float = DPI) -> Figure:
        from matplotlib.figure import Figure

        return Figure(figsize=figsize, dpi=dpi)

    @staticmethod
    def subplots(nrows: int = 1, ncols: int = 1, *, figsize: tuple[float, float], **options: Any) -> tuple[Figure, Any]:
        fig = _Headless.figure(figsize)
        return fig, fig.subplots(nrows, ncols, **options)


def _pyplot() -> type[_Headless]:
    return _Headless


def _check_records(records: Sequence[Record]) -> None:
    if isinstance(records, Record) or len(records) == 0:
        raise InvalidInputError("records must be a non-empty sequence of Record (wrap a single record in a list)")


def _finite(values: FloatArray) -> FloatArray:
    """A float copy with inf replaced by NaN, so lines and autoscaling skip both alike."""
    array = np.array(values, dtype=np.float64)
    array[~np.isfinite(array)] = np.nan
    return array


def _controllers(records: Sequence[Record]) -> str:
    return ", ".join(dict.fromkeys(record.controller for record in records))


def _title(what: str, records: Sequence[Record]) -> str:
    return f"{what}: {records[0].scenario} ({_controllers(records)})"


def _styles(count: int) -> list[dict[str, Any]]:
    """Line colour and width per record: earlier records wider, so equal curves stay visible."""
    return [{"color": f"C{i % 10}", "lw": 1.5 + 1.0 * (count - 1 - i)} for i in range(count)]


def _save(fig: Figure, path: Path | str) -> Path:
    path = Path(path)
    fig.savefig(path, dpi=DPI)
    return path


def _margins(fig: Figure, hspace: float = 0.2, wspace: float = 0.2, top: float = 0.5) -> None:
    """Fixed margins [in] around the panels: constrained layout would double a figure's time."""
    width, height = fig.get_size_inches()
    fig.subplots_adjust(
        left=1.0 / width,
        right=1 - 0.2 / width,
        bottom=0.55 / height,
        top=1 - top / height,
        hspace=hspace,
        wspace=wspace,
    )


def _time_axis(ax: Axes, records: Sequence[Record]) -> None:
    """The whole run on the time axis [s], even where a blown-up record is NaN to its end."""
    start = min(float(record.t[0]) for record in records)
    end = max(float(record.t[-1]) for record in records)
    if end > start:
        ax.set_xlim(start, end)


def _cube(points: FloatArray) -> tuple[FloatArray, float]:
    """Center (3,) [m] and half-width [m] of the cube around the finite rows of points (M, 3)."""
    finite = points[np.isfinite(points).all(axis=1)]
    if len(finite) == 0:
        return np.zeros(3), 0.1
    low, high = finite.min(axis=0), finite.max(axis=0)
    half = 0.55 * float((high - low).max())  # 10 % margin
    return (low + high) / 2, max(half, 1e-3)  # a point path still gets a visible box


def _set_cube(ax: Any, center: FloatArray, half: float) -> None:
    """Equal limits on the three axes of a 3D axes, so a circle looks round."""
    ax.set_xlim(center[0] - half, center[0] + half)
    ax.set_ylim(center[1] - half, center[1] + half)
    ax.set_zlim(center[2] - half, center[2] + half)
    ax.set_box_aspect((1, 1, 1))


def path_figure(records: Sequence[Record], path: Path | str) -> Path:
    """The end-effector path [m] in four views (3D, top x-y, side x-z, front y-z) as a PNG.

    The reference (the first record's p_ref) is dashed black, each record's start a dot; all
    views have equal axis scales so a circle looks round. Returns `path`.
    """
    _check_records(records)
    plt = _pyplot()
    fig = plt.figure(figsize=(9, 8))
    _margins(fig, hspace=0.3, wspace=0.3, top=0.75)
    reference = _finite(records[0].p_ref)
    paths = [_finite(record.p) for record in records]
    styles = _styles(len(records))
    ax3 = fig.add_subplot(2, 2, 1, projection="3d")
    for p, style in zip(paths, styles, strict=True):
        ax3.plot(*p.T, **style)
        ax3.plot(*p[:1].T, "o", color=style["color"], ms=5)
    ax3.plot(*reference.T, "k--", lw=0.8)  # on top: a good controller's path hides it otherwise
    center, half = _cube(np.vstack([reference, *paths]))
    _set_cube(ax3, center, half)
    ax3.set_xlabel("x [m]")
    ax3.set_ylabel("y [m]")
    ax3.set_zlabel("z [m]")
    ax3.set_title("3D")
    ax3.tick_params(labelsize=7)
    views = ((0, 1, "top (x-y)"), (0, 2, "side (x-z)"), (1, 2, "front (y-z)"))
    for slot, (i, j, name) in enumerate(views, start=2):
        ax = fig.add_subplot(2, 2, slot)
        for number, (record, p, style) in enumerate(zip(records, paths, styles, strict=True)):
            ax.plot(p[:, i], p[:, j], **style, label=record.controller)
            ax.plot(p[:1, i], p[:1, j], "o", color=style["color"], ms=5, label=None if number else "start")
        ax.plot(reference[:, i], reference[:, j], "k--", lw=0.8, label="reference")
        # the 3D view's cube: equal scales, and a path that is one point still gets a box
        ax.set_xlim(center[i] - half, center[i] + half)
        ax.set_ylim(center[j] - half, center[j] + half)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("xyz"[i] + " [m]")
        ax.set_ylabel("xyz"[j] + " [m]")
        ax.set_title(name)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=8)
        if slot == 2:
            ax.legend(fontsize=8)
    fig.suptitle(_title("End-effector path", records))
    return _save(fig, path)


def _symlog_ticks(limit: float, peak: float) -> tuple[list[float], list[str]]:
    """Ticks of a symlog speed axis [rad/s]: 0, ±limit and, if the peak is over SYMLOG_FACTOR ×
    limit, at most 3 decades a side up to it (matplotlib labels every decade; they overlap)."""
    values, labels, negative = [limit], [f"{limit:g}"], [f"${-limit:g}$"]  # mathtext: a true minus sign
    if peak > SYMLOG_FACTOR * limit:
        low = math.ceil(math.log10(SYMLOG_FACTOR * limit))
        high = max(low, math.ceil(math.log10(peak)))
        exponents = range(high, low - 1, -math.ceil((high - low + 1) / 3))[::-1]
        values += [10.0**e for e in exponents]
        labels += [f"$10^{{{e}}}$" for e in exponents]
        negative += [f"$-10^{{{e}}}$" for e in exponents]
    return [-v for v in reversed(values)] + [0.0] + values, [*negative[::-1], "0", *labels]


def joint_speeds_figure(records: Sequence[Record], path: Path | str) -> Path:
    """The commanded joint speeds dq_i [rad/s, or m/s for a prismatic joint] over time [s], one
    panel per joint, as a PNG.

    The limits ±dq_max are red dotted lines. When a peak exceeds SYMLOG_FACTOR × its limit
    (pinv near a singularity), every panel gets a symlog axis, linear up to the limit, so the
    limits and the peaks are both readable. Returns `path`.
    """
    _check_records(records)
    plt = _pyplot()
    n = records[0].dq.shape[1]
    limits = np.asarray(records[0].dq_max, dtype=np.float64)
    speeds = [_finite(record.dq) for record in records]
    with np.errstate(invalid="ignore"):
        peaks = np.array([np.nanmax(np.abs(dq), axis=0, initial=0.0) for dq in speeds])
    symlog = bool((peaks > SYMLOG_FACTOR * limits).any())
    fig, axes = plt.subplots(n, 1, figsize=(8, 1.5 + 1.3 * n), sharex=True, squeeze=False)
    _margins(fig, hspace=0.12)
    for i, ax in enumerate(axes[:, 0]):
        for record, dq, style in zip(records, speeds, _styles(len(records)), strict=True):
            ax.plot(record.t, dq[:, i], **style, label=record.controller)
        for sign in (1, -1):
            ax.axhline(sign * limits[i], color="red", ls=":", lw=1.2, label="±dq_max" if sign > 0 else None)
        if symlog:
            # linscale 2: the band within the limits is two decades tall, not squashed
            ax.set_yscale("symlog", linthresh=limits[i], linscale=2)
            ticks, labels = _symlog_ticks(limits[i], float(peaks[:, i].max()))
            ax.set_yticks(ticks, labels)
        prismatic = records[0].prismatic is not None and bool(records[0].prismatic[i])
        ax.set_ylabel(f"dq{i} [{'m/s' if prismatic else 'rad/s'}]")
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=8)
    axes[0, 0].legend(fontsize=8, loc="upper right", ncols=len(records) + 1)
    axes[-1, 0].set_xlabel("t [s]")
    _time_axis(axes[-1, 0], records)  # shared x: sets every panel
    scale = ", symlog scale" if symlog else ""
    fig.suptitle(_title(f"Joint speeds and limits{scale}", records))
    return _save(fig, path)


def _log_lines(ax: Axes, records: Sequence[Record], field: str) -> None:
    """One line per record of `field` (N+1,) on a log axis.

    Values under LOG_FLOOR count as zero (row 0 of an error is float noise, ~1e-17) and are
    drawn a decade below the smallest other value, not at a fixed floor that would stretch
    the axis over empty decades.
    """
    series = [_finite(getattr(record, field)) for record in records]
    above = np.concatenate([values[values >= LOG_FLOOR] for values in series])
    floor = max(LOG_FLOOR, float(above.min()) / 10) if len(above) else LOG_FLOOR
    styles = _styles(len(records))
    for record, values, style in zip(records, series, styles, strict=True):
        with np.errstate(invalid="ignore"):  # NaN stays NaN: a gap in the line
            ax.plot(record.t, np.maximum(values, floor), **style, label=record.controller)
    marked = False
    for record, values, style in zip(records, series, styles, strict=True):
        with np.errstate(invalid="ignore"):
            below = np.flatnonzero(values < floor)
        if len(below):  # marked, so a value under the axis is not read as the floor's
            shown = below[:: max(1, len(below) // 60)]
            label = None if marked else f"below {floor:.0e} (drawn at it)"
            ax.plot(record.t[shown], np.full(len(shown), floor), "v", color=style["color"], ms=4, label=label)
            marked = True
    ax.set_yscale("log")
    ax.grid(alpha=0.3)
    ax.tick_params(which="both", labelsize=8)  # a narrow log range is labelled by its minor ticks


def errors_figure(records: Sequence[Record], path: Path | str) -> Path:
    """Position error [m] over time [s] on a log axis, as a PNG; a second panel with the
    orientation error [rad] when any record weights an angular axis. Returns `path`."""
    _check_records(records)
    plt = _pyplot()
    angular = any(bool((np.asarray(record.weights)[3:] > 0).any()) for record in records)
    panels = 2 if angular else 1
    fig, axes = plt.subplots(panels, 1, figsize=(8, 1.5 + 2.5 * panels), sharex=True, squeeze=False)
    _margins(fig, hspace=0.08)
    _log_lines(axes[0, 0], records, "position_error")
    axes[0, 0].set_ylabel("position error [m]")
    axes[0, 0].legend(fontsize=8)
    if angular:
        _log_lines(axes[1, 0], records, "orientation_error")
        names = sorted(
            {
                axis
                for record in records
                for axis, w in zip(("wx", "wy", "wz"), record.weights[3:], strict=True)
                if w > 0
            }
        )
        axes[1, 0].set_ylabel(f"orientation error [rad]\n(weighted: {', '.join(names)})")
    axes[-1, 0].set_xlabel("t [s]")
    _time_axis(axes[-1, 0], records)
    what = "Position and orientation error" if angular else "Position error"
    fig.suptitle(_title(what, records))
    return _save(fig, path)


def sigma_figure(records: Sequence[Record], path: Path | str) -> Path:
    """The smallest singular value of the weighted Jacobian W J over time [s] on a log axis, as
    a PNG (its unit is that of the weighted rows: m/rad for position rows). Returns `path`."""
    _check_records(records)
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 3.5))
    _margins(fig)
    _log_lines(ax, records, "sigma_min")
    ax.set_ylabel(r"$\sigma_{\min}(W J)$ [m/rad on position rows]")
    ax.set_xlabel("t [s]")
    _time_axis(ax, records)
    ax.legend(fontsize=8)
    fig.suptitle(_title("Smallest singular value of the weighted Jacobian", records))
    return _save(fig, path)


GIF_FRAMES = (40, 200)
"""The animation's frame budget: 4 frames per simulated second, at least 40, at most 200."""
GIF_SECONDS = 20.0
"""The longest playback [s]: a longer run plays faster than real time, at most 25 fps."""


def frame_budget(duration: float) -> int:
    """Frames of a run's animation for its duration [s] (GIF_FRAMES), so that motion stays
    readable for any duration: a 10 s run gets 40, a 1000 s run 200 (one every 5 s)."""
    low, high = GIF_FRAMES
    return int(min(high, max(low, round(4 * duration))))


def animation(record: Record, robot: SerialArm, path: Path | str, frames: int | None = None) -> Path:
    """A GIF of the arm as a 3D stick figure through its joint points [m], at most `frames`
    frames (default: frame_budget of the record's duration) evenly spread over the record,
    with the end-effector path so far (solid) and the reference (dashed); the axes limits are
    fixed for the whole animation. It plays in real time up to GIF_SECONDS, faster beyond.
    Returns `path`.

    A frame whose q is not finite shows no arm.
    """
    if frames is None:
        frames = frame_budget(float(record.t[-1] - record.t[0]))
    if frames < 1:
        raise InvalidInputError(f"frames must be >= 1; got {frames!r}")
    plt = _pyplot()
    from matplotlib.animation import PillowWriter
    from matplotlib.ticker import MaxNLocator

    steps = len(record.t)
    index = np.unique(np.linspace(0, steps - 1, min(frames, steps)).round().astype(np.intp))
    Q = np.asarray(record.q, dtype=np.float64)[index]
    finite: NDArray[np.bool_] = np.all(np.isfinite(Q), axis=1)
    # joint_positions of a NaN q is not defined; compute at 0 and blank the frame instead
    points = robot.joint_positions(np.where(finite[:, None], Q, 0.0))
    points[~finite] = np.nan
    p, reference = _finite(record.p), _finite(record.p_ref)
    center, half = _cube(np.vstack([points.reshape(-1, 3), p, reference]))
    # real time up to GIF_SECONDS of playback, within 1..25 fps (viewers slow down frames under 20 ms)
    playback = min(max(float(record.t[-1] - record.t[0]), 1e-9), GIF_SECONDS)
    fps = min(25, max(1, round(len(index) / playback)))

    fig = plt.figure(figsize=(5, 5), dpi=GIF_DPI)  # the writer's dpi: savefig need not rescale every frame
    ax = fig.add_subplot(projection="3d")
    _set_cube(ax, center, half)
    for axis, name in zip((ax.xaxis, ax.yaxis, ax.zaxis), "xyz", strict=True):
        axis.set_major_locator(MaxNLocator(4))  # tick labels are most of a frame's drawing time
        axis.set_label_text(f"{name} [m]")
    ax.tick_params(labelsize=7)
    ax.plot(*reference.T, "k--", lw=1)
    (trace,) = ax.plot([], [], [], color="C0", lw=1.2)
    (arm,) = ax.plot([], [], [], "o-", color="C1", lw=3, ms=4)
    # one text, not a legend: a legend costs a fifth of every frame's drawing
    fig.text(0.5, 0.02, "orange: arm, blue: end-effector path so far, dashed: reference", ha="center", fontsize=8)
    name = f"Arm: {record.scenario} ({record.controller})"
    path = Path(path)
    writer = PillowWriter(fps=fps)
    # the writer's own loop (not FuncAnimation.save, which draws every frame twice)
    with writer.saving(fig, str(path), dpi=GIF_DPI):
        for frame, k in enumerate(index):
            arm.set_data_3d(*points[frame].T)
            trace.set_data_3d(*p[: k + 1].T)
            ax.set_title(f"{name}, t = {record.t[k]:.2f} s", fontsize=10)
            writer.grab_frame()
    return path


def write_plots(record: Record, robot: SerialArm, folder: Path | str, animation: bool = True) -> list[Path]:
    """path.png, joint_speeds.png, errors.png, sigma.png and (if `animation`) animation.gif of
    one record into the existing `folder`; returns the paths written, in that order."""
    folder = Path(folder)
    if not folder.is_dir():
        raise InvalidInputError(f"folder must be an existing directory; got {str(folder)!r}")
    records = [record]
    figures = (path_figure, joint_speeds_figure, errors_figure, sigma_figure)
    written = [figure(records, folder / name) for figure, name in zip(figures, PLOT_FILES, strict=True)]
    if animation:
        written.append(_animation(record, robot, folder / ANIMATION_FILE))
    return written


_animation = animation  # write_plots' `animation` flag shadows the function inside it
