"""The controllers' parts: Rodrigues' rotation (mink's and the peers' step targets), DLS's
option and its check, the benchmark's recovery time at its edges and its rows."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import lynx_qp as lq
from lynx_qp import bench
from lynx_qp.controllers import DLSController, make_controller
from lynx_qp.controllers.base import rotation
from lynx_qp.controllers.dls import DLSOptions


def test_rotation_is_rodrigues() -> None:
    rng = np.random.default_rng(7)
    for vector in [*rng.normal(size=(50, 3)), [1e-13, 0, 0], [0, 0, np.pi], [2e-12, -1e-12, 0]]:
        vector = np.asarray(vector, dtype=float)
        np.testing.assert_allclose(rotation(vector), Rotation.from_rotvec(vector).as_matrix(), atol=1e-12)
    np.testing.assert_array_equal(rotation(np.zeros(3)), np.eye(3))


def test_dls_takes_its_damping_and_names_it() -> None:
    assert DLSOptions(damping=0.2).factory_options(lq.lynx(), "f") == {"damping": 0.2}
    assert DLSOptions().factory_options(lq.lynx(), "f") == {}
    controller = make_controller("dls", lq.lynx(), 0.01, [1, 1, 1, 0, 0, 0], options={"damping": 0.2})
    assert isinstance(controller, DLSController) and controller.damping == 0.2
    np.testing.assert_allclose(controller._damping_matrix, 0.04 * np.eye(3))
    with pytest.raises(lq.InvalidInputError, match=r"^damping must be a finite number from 0 to 1000; got -1"):
        DLSController(lq.lynx(), 0.01, np.ones(6), True, 1.0, damping=-1.0)


def _record(errors: list[float], dt: float = 0.1) -> SimpleNamespace:
    return SimpleNamespace(dt=dt, t=np.arange(len(errors)) * dt, position_error=np.array(errors))


def test_recovery_time_at_its_edges() -> None:
    assert bench.recovery_time(_record([1, 1, 1e-4, 1e-4]), None) is None
    assert bench.recovery_time(_record([1, 1, 1e-4, 1e-4]), 0.1) == pytest.approx(0.1)  # from t = 0.1 to 0.2
    assert bench.recovery_time(_record([1, 1e-4, 1e-4, 1e-4]), 0.1) == 0.0
    assert bench.recovery_time(_record([1, 1e-4, 1e-3, 1e-4]), 0.1) == pytest.approx(0.2)  # 1 mm is not under
    assert bench.recovery_time(_record([1, 1e-4, 1e-4, 2e-3]), 0.1) == "never"
    assert bench.recovery_time(_record([1, 1e-4, np.nan, 1e-4]), 0.1) == pytest.approx(0.2)  # NaN is not under
    assert bench.recovery_time(_record([1, 1, 1, 1e-4]), 0.3) == 0.0  # the last sample
    assert bench.recovery_time(_record([1, 1, 1, 1e-4]), 0.4) is None  # after the run
    assert bench.recovery_time(_record([1, 1, 1e-4, 1e-4]), 0.3 - 1e-12) == 0.0  # t = 0.3 within rounding


def test_a_scenarios_rows_are_closed_loop_and_carry_its_benchmark(tmp_path: Path) -> None:
    path = tmp_path / "open.yaml"
    path.write_text(
        "duration: 0.3\nreference: {type: line, velocity: [-0.05, 0, 0]}\n"
        "controller: {closed_loop: false}\nbenchmark: {singular: false, returns_at: 0.2, note: n}\n"
    )
    rows, records = bench.run_scenario(path, ["pinv", "qp"])
    assert [row["controller"] for row in rows] == ["pinv", "qp"] and len(records) == 2
    for row, record in zip(rows, records, strict=True):
        assert (row["singular"], row["returns_at_s"]) == (False, 0.2)
        assert row["recovery_s"] == bench.recovery_time(record, 0.2)
        assert row["scenario"] == "open" and row["plant"] == "kinematic"
    assert rows[1]["max_position_error_m"] < 1e-3  # closed loop: the benchmark closes every loop
    plain = tmp_path / "plain.yaml"
    plain.write_text("duration: 0.2\nreference: {type: hold}\n")
    row = bench.run_scenario(plain, ["pinv"])[0][0]
    assert (row["singular"], row["returns_at_s"], row["recovery_s"]) == (True, None, None)
