"""The benchmark's results.md sections, word for word, from rows made up to reach every branch
(one and several controllers that keep the limits, each peer present or absent, NaN and missing
values, never-recovering runs for each reason). The expected texts are in tests/reports/, read
and judged by hand; a change of wording is a deliberate edit of those files."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from lynx_qp.bench.random_sweep import sweep_markdown, sweep_statistics
from lynx_qp.bench.scenarios import markdown
from lynx_qp.bench.targets import _reasons, reach_markdown

REPORTS = Path(__file__).parent / "reports"


def _expected(name: str) -> str:
    return (REPORTS / name).read_text()


def _reach_row(name: str, reached: float, missed: list[int], timing: Any = (0.41, 1.234), broken: int = 0) -> dict:
    return {
        "controller": name,
        "targets": 12,
        "seed": 3,
        "fraction_reached": reached,
        "time_to_1mm_median_s": None if timing is None else timing[0],
        "time_to_1mm_p95_s": None if timing is None else timing[1],
        "runs_with_a_violation": broken,
        "max_position_overshoot_rad": 0.123 if name == "pinv" else 1.2e-6,
        "final_error_median_m": 1.5e-4,
        "final_error_max_m": 0.0312,
        "not_reached": missed,
        "reached_by_time": [0.0, 0.5, 1.0],
    }


def test_the_reach_section() -> None:
    rows = [
        _reach_row("pinv", 0.75, [1, 2, 3], broken=4),
        _reach_row("qp", 1.0, [], timing=None),
        _reach_row("qp, guide off", 0.5, [1, 4, 5]),
        _reach_row("mink", 0.5, [1, 5, 7], broken=2),
    ]
    assert reach_markdown(rows) == _expected("reach.md")


def test_the_reach_section_of_no_rows() -> None:
    assert reach_markdown([]) == _expected("reach_empty.md")


@pytest.mark.parametrize(
    ("case", "rows"),
    [
        ("one_local", [_reach_row("qp, guide off", 0.5, [2])]),
        (
            "every_peer",
            [
                _reach_row("qp, guide off", 0.5, [2, 3]),
                _reach_row("mink", 0.5, [2, 3]),
                _reach_row("pink", 0.5, [3]),
                _reach_row("drake", 0.5, [3, 4]),
            ],
        ),
    ],
)
def test_why_the_reach_rows_differ(case: str, rows: list[dict]) -> None:
    assert _reasons(rows) == _expected(f"reasons_{case}.md")


def _sweep_row(name: str, seed: int, recovery: Any, **values: Any) -> dict:
    row = {
        "controller": name,
        "seed": seed,
        "recovery_s": recovery,
        "violation": False,
        "nan": False,
        "peak_joint_speed_ratio": 0.5,
        "max_position_error_m": 0.002,
        "final_error_m": 0.01,
        "final_limit_gap_rad": 1.0,
        "final_sigma_min": 1.0,
    }
    return row | values


def test_the_sweep_section() -> None:
    rows = [
        _sweep_row(
            "pinv", 4, "never", violation=True, nan=True, peak_joint_speed_ratio=float("nan"),
            max_position_error_m=None, final_error_m=None,
        ),
        _sweep_row("pinv", 5, 0.2, peak_joint_speed_ratio=3.0),
        _sweep_row("qp", 4, "never", final_limit_gap_rad=1e-4),
        _sweep_row("qp", 5, "never", final_sigma_min=0.01234, final_error_m=0.0021),
        _sweep_row("qp", 6, 0.5, max_position_error_m=0.01, final_limit_gap_rad=2e-3, peak_joint_speed_ratio=0.9),
    ]  # fmt: skip
    assert sweep_markdown(sweep_statistics(rows), 4) == _expected("sweep.md")


def test_the_scenario_tables() -> None:
    common = {"velocity_limit_violations": 0, "position_limit_violations": 0, "nan_steps": 0}
    rows = [
        common | {
            "scenario": "stretch", "controller": "qp", "max_position_error_m": 0.0123456,
            "rms_position_error_m": None, "max_orientation_error_rad": 1.23456e-5, "peak_joint_speed_ratio": 1.0,
            "position_limit_violations": 3, "min_singular_value": 0.5, "recovery_s": "never",
            "step_time_us_median": 12.345, "step_time_us_p99": 40.04, "nan_steps": 1,
            "statuses": {"optimal": 10, "fallback": 2},
        },
        common | {
            "scenario": "circle", "controller": "pinv", "max_position_error_m": 2, "rms_position_error_m": 0.5,
            "max_orientation_error_rad": None, "peak_joint_speed_ratio": 7.25, "velocity_limit_violations": 5,
            "min_singular_value": None, "recovery_s": 0.25, "step_time_us_median": 1.0, "step_time_us_p99": 2.0,
            "statuses": {},
        },
    ]  # fmt: skip
    assert markdown(rows, {"stretch": "  From full\n   stretch.  ", "circle": ""}) == _expected("scenarios.md")


def test_the_reach_section_of_one_row_names_its_count_and_seed() -> None:
    text = reach_markdown([_reach_row("qp", 1.0, [], timing=None)])
    assert "12 targets (seed 3): start and target from two random in-limit " in text
