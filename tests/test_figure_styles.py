"""How every figure looks, pinned: sizes, margins, titles and labels with their font sizes,
each line's colour, style, width and marker, legends, scales, ticks, grids, the heat map's
colour map and the text of the GIF's frames, for the figures of lynx_qp.plots, the map and the
reach plot. test_figure_content.py checks what the figures show against their inputs; this
file keeps their look from changing unseen.

The expected descriptions are in tests/reports/figure_styles.json, reviewed by eye. After a
deliberate change of a figure's look, write them anew and read the diff:

    LYNX_QP_WRITE_FIGURE_STYLES=1 python -m pytest tests/test_figure_styles.py
"""

from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import pytest
from matplotlib.colors import to_hex

import lynx_qp as lq
from lynx_qp import plots
from lynx_qp.bench import targets, workspace_map
from lynx_qp.rollout import Record

GOLDEN = Path(__file__).parent / "reports" / "figure_styles.json"
WRITE = os.environ.get("LYNX_QP_WRITE_FIGURE_STYLES") == "1"


def _record(controller: str, seed: int, **fields: Any) -> Record:
    rng = np.random.default_rng(seed)
    t = np.arange(31) * 0.1
    rows, n = len(t), 5
    values: dict[str, Any] = {
        "scenario": "circle",
        "controller": controller,
        "plant": "kinematic",
        "dt": 0.1,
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
        "weights": np.array([1, 1, 1, 0, 1, 0.0]),
    }
    values.update(fields)
    return Record(**values)


def _rounded(values: Any) -> Any:
    return [round(float(v), 6) for v in np.ravel(values)]


def _text(text: Any) -> list[Any]:
    return [text.get_text(), float(text.get_fontsize()), to_hex(text.get_color())]


def _line(line: Any) -> dict[str, Any]:
    data = np.array(line.get_data_3d() if hasattr(line, "get_data_3d") else line.get_data(), dtype=float)
    return {
        "label": line.get_label(),
        "color": to_hex(line.get_color()),
        "style": line.get_linestyle(),
        "width": float(line.get_linewidth()),
        "marker": str(line.get_marker()),
        "marker_size": float(line.get_markersize()),
        "alpha": line.get_alpha(),
        "points": int(data.shape[1]) if data.ndim == 2 else 0,
    }


def _axes(ax: Any) -> dict[str, Any]:
    three_d = ax.name == "3d"
    described: dict[str, Any] = {
        "kind": ax.name,
        "title": _text(ax.title),
        "labels": [_text(ax.xaxis.label), _text(ax.yaxis.label), *([_text(ax.zaxis.label)] if three_d else [])],
        "scales": [ax.get_xscale(), ax.get_yscale()],
        "limits": [_rounded(ax.get_xlim()), _rounded(ax.get_ylim()), *([_rounded(ax.get_zlim())] if three_d else [])],
        "aspect": str(ax.get_aspect()),
        "position": [round(float(v), 3) for v in ax.get_position().bounds],
        "lines": [_line(line) for line in ax.get_lines()],
        "y_ticks": [_rounded(ax.get_yticks()), [label.get_text() for label in ax.get_yticklabels()]],
        "tick_label_size": [float(label.get_fontsize()) for label in ax.get_xticklabels()[:1]],
        "grid": [[line.get_visible(), line.get_alpha()] for line in ax.xaxis.get_gridlines()[:1]],
        "collections": [
            {
                "type": type(c).__name__,
                "colour_map": c.get_cmap().name if c.get_array() is not None else None,
                "alpha": c.get_alpha(),
                "coordinates": list(np.shape(c.get_coordinates())) if hasattr(c, "get_coordinates") else None,
            }
            for c in ax.collections
        ],
    }
    legend = ax.get_legend()
    if legend is not None:
        described["legend"] = {
            "location": legend._loc,
            "columns": legend._ncols,
            "entries": [_text(text) for text in legend.get_texts()],
        }
    return described


def _figure(fig: Any) -> dict[str, Any]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig).draw()  # tick labels and positions as drawn
    suptitle = fig._suptitle
    return {
        "size_inches": _rounded(fig.get_size_inches()),
        "dpi": float(fig.dpi),
        "suptitle": None if suptitle is None else _text(suptitle),
        "texts": [[*_text(text), text.get_ha(), _rounded(text.get_position())] for text in fig.texts],
        "axes": [_axes(ax) for ax in fig.axes],
    }


@pytest.fixture
def kept(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    figures: list[Any] = []
    monkeypatch.setattr(plots, "_save", lambda fig, path: figures.append(fig) or Path(path))
    return figures


class _Frames:
    """PillowWriter's stand-in: the fps it was given and the figure as it is at each frame."""

    made: ClassVar[list[_Frames]] = []

    def __init__(self, fps: int) -> None:
        self.fps = fps
        self.frames: list[dict[str, Any]] = []
        self.fig: Any = None
        _Frames.made.append(self)

    @contextlib.contextmanager
    def saving(self, fig: Any, outfile: Any, dpi: Any) -> Iterator[None]:
        self.fig = fig
        self.dpi = dpi
        yield

    def grab_frame(self) -> None:
        self.frames.append(_figure(self.fig))


def _two() -> list[Record]:
    return [_record("qp", 1), _record("pinv", 2)]


def _speeds_symlog() -> list[Record]:
    dq = np.random.default_rng(3).uniform(-0.5, 0.5, (31, 5))
    dq[10, 2] = 900.0  # a pinv blow-up: symlog panels
    return [_record("pinv", 3, dq=dq, prismatic=np.array([False, False, False, False, True])), _record("qp", 4)]


def _errors_with_floor() -> list[Record]:
    error = np.random.default_rng(5).uniform(1e-4, 1e-2, 31)
    error[:12] = 0.0  # under the log floor: marked
    return [_record("qp", 5, position_error=error, weights=np.array([1, 1, 1, 1, 0, 1.0])), _record("dls", 6)]


def _map_case(kept: list[Any]) -> None:
    kept.append(workspace_map.map_figure(workspace_map.singularity_map(resolution=10, samples=5)))


def _reach_case(kept: list[Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from matplotlib.figure import Figure

    monkeypatch.setattr(Figure, "savefig", lambda fig, *args, **kwargs: kept.append((fig, kwargs)))
    rows = [
        {"controller": "qp", "targets": 7, "runs_with_a_violation": 0, "reached_by_time": [0.0, 0.5, 1.0]},
        {"controller": "pinv", "targets": 7, "runs_with_a_violation": 3, "reached_by_time": [0.0, 0.25, 0.75, 1.0]},
    ]
    targets.reach_plot(rows, tmp_path / "reach.png")


CASES: dict[str, Callable[[], Any]] = {
    "path_one": lambda: plots.path_figure([_record("qp", 0)], "p.png"),
    "path_two": lambda: plots.path_figure(_two(), "p.png"),
    "joint_speeds_linear": lambda: plots.joint_speeds_figure([_record("qp", 0)], "s.png"),
    "joint_speeds_symlog": lambda: plots.joint_speeds_figure(_speeds_symlog(), "s.png"),
    "errors_position": lambda: plots.errors_figure([_record("qp", 0, weights=np.array([1, 1, 1, 0, 0, 0.0]))], "e.png"),
    "errors_with_floor": lambda: plots.errors_figure(_errors_with_floor(), "e.png"),
    "sigma_two": lambda: plots.sigma_figure(_two(), "g.png"),
}


def _describe_all(kept: list[Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> dict[str, Any]:
    import matplotlib.animation

    described: dict[str, Any] = {}
    for name, draw in CASES.items():
        kept.clear()
        draw()
        (fig,) = kept
        described[name] = _figure(fig)
    _Frames.made = []
    monkeypatch.setattr(matplotlib.animation, "PillowWriter", _Frames)
    plots.animation(_record("qp", 7), lq.lynx(), tmp_path / "a.gif", frames=3)
    (writer,) = _Frames.made
    described["animation"] = {
        "fps": writer.fps,
        "dpi": writer.dpi,
        "first": writer.frames[0],
        "last": writer.frames[-1],
    }
    kept.clear()
    _map_case(kept)
    described["map"] = _figure(kept[0])
    kept.clear()
    _reach_case(kept, tmp_path, monkeypatch)
    fig, saved_with = kept[0]
    described["reach"] = {**_figure(fig), "saved_with": saved_with}
    return json.loads(json.dumps(described))  # tuples as lists, as the file holds them


def test_every_figure_looks_as_reviewed(kept: list[Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    described = _describe_all(kept, tmp_path, monkeypatch)
    if WRITE:
        GOLDEN.write_text(json.dumps(described, indent=1, sort_keys=True) + "\n")
    expected = json.loads(GOLDEN.read_text())
    assert sorted(described) == sorted(expected)
    for name in expected:
        assert described[name] == expected[name], name
