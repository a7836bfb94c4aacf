"""summarize on a record made by hand (two joints, four steps), so every metric of summary.json
can be worked out on paper: limits counted with their tolerance, the start row left out of
commands, NaN kept out of the figures that would hide it, joints named or numbered."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from lynx_qp.rollout import Record, summarize

NAN = float("nan")


def _record() -> Record:
    t = np.array([0.0, 0.01, 0.02, 0.03, 0.04])
    q = np.array([[0.0, 0.0], [0.5, -1.0], [1.0 - 5e-7, 0.2], [1.0 + 1e-6, 0.2], [0.3, 0.2]])
    dq = np.array([[0.0, 0.0], [1.0, -0.5], [2.0 + 5e-10, 0.0], [0.5, 3.0], [0.0, 0.0]])
    error = np.array([0.0, 0.003, 0.004, 0.001, 0.002])
    return Record(
        scenario="made", controller="qp", plant="kinematic", dt=0.01, t=t, q=q, dq=dq,
        p=np.zeros((5, 3)), p_ref=np.zeros((5, 3)), position_error=error,
        orientation_error=np.array([0.0, NAN, 0.02, 0.01, 0.0]),
        sigma_min=np.array([0.5, 0.4, NAN, 0.1, 0.3]),
        step_time_s=np.array([NAN, 10e-6, 20e-6, 30e-6, 40e-6]),
        status=["start", "optimal", "optimal", "fallback", "optimal"],
        dq_max=np.array([2.0, 2.0]), q_min=np.array([-1.0, -1.0]), q_max=np.array([1.0, 1.0]),
        weights=np.ones(6), joint_names=("shoulder", "elbow"),
    )  # fmt: skip


def test_every_metric_of_a_record_made_by_hand() -> None:
    assert summarize(_record()) == {
        "task": "made",
        "controller": "qp",
        "plant": "kinematic",
        "steps": 4,
        "dt": 0.01,
        "duration_s": 0.04,
        "max_position_error_m": 0.004,
        "rms_position_error_m": pytest.approx(0.0024494897427831783, rel=1e-12),  # sqrt(30e-6 / 5)
        "final_position_error_m": 0.002,
        "max_orientation_error_rad": 0.02,  # the NaN row left out
        "rms_orientation_error_rad": pytest.approx(0.011180339887498949, rel=1e-12),  # sqrt(5e-4 / 4), NaN left out
        "peak_joint_speed_ratio": 1.5,  # 3.0 / 2.0
        "velocity_limit_violations": 1,  # step 3 (3.0); step 2 is within the 1e-9 tolerance
        "position_limit_violations": 1,  # 1 + 1e-6 is past q_max by more than the tolerance
        "min_singular_value": 0.1,
        "step_time_us_median": 25.0,
        "step_time_us_p99": pytest.approx(39.7, rel=1e-12),  # 30 + 0.97 * (40 - 30)
        "nan_steps": 0,
        "statuses": {"optimal": 3, "fallback": 1},  # the start row is not a step
        "steps_at_position_limit": 3,  # steps 1 (elbow at -1), 2 (shoulder within 1e-6), 3 (past)
        "joints_at_position_limit": {"shoulder": 2, "elbow": 1},
        "steps_out_of_reach": 0,
        "out_of_reach": None,
    }


def test_nan_errors_give_no_figure_and_count_as_nan_steps() -> None:
    record = _record()
    error = record.position_error.copy()
    error[2] = NAN
    dq = record.dq.copy()
    dq[4] = [NAN, 0.0]
    summary = summarize(replace(record, position_error=error, dq=dq, joint_names=None))
    assert summary["max_position_error_m"] is None and summary["rms_position_error_m"] is None
    assert summary["final_position_error_m"] == 0.002 and summary["nan_steps"] == 2
    assert summary["joints_at_position_limit"] == {"q0": 2, "q1": 1}
    error[-1] = np.inf
    assert summarize(replace(record, position_error=error))["final_position_error_m"] is None


def test_a_run_with_no_orientation_error_and_no_finite_sigma() -> None:
    record = _record()
    summary = summarize(replace(record, orientation_error=np.full(5, NAN), sigma_min=np.full(5, NAN)))
    assert summary["max_orientation_error_rad"] == 0.0 and summary["min_singular_value"] is None
    assert summary["rms_orientation_error_rad"] == 0.0


def test_write_record_writes_summary_json_indented_by_two_and_the_csv(tmp_path: Path) -> None:
    import json

    from lynx_qp.rollout import csv_text, write_record

    record = _record()
    summary = {"scenario": "hand", "steps": 4, "nested": {"a": [1, 2]}}
    write_record(record, summary, tmp_path)
    assert (tmp_path / "summary.json").read_text() == json.dumps(summary, indent=2) + "\n"
    assert (tmp_path / "trajectory.csv").read_text() == csv_text(record)
