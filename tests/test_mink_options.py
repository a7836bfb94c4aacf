"""The mink controller's options: its solvers are qpsolvers' names (mink calls qpsolvers; a
lynx-qp backend name such as 'qpsolvers:osqp' used to pass the check and fail inside mink),
each bad option a one-line error naming it, in the library and in a task file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import qpsolvers

import lynx_qp as lq
from lynx_qp.controllers.mink import MinkController, mink_solvers
from lynx_qp.exceptions import InvalidInputError, TaskFileError
from lynx_qp.taskfile import load_task

ROBOT = lq.lynx()


def test_minks_solvers_are_qpsolvers_names() -> None:
    assert {"daqp", "osqp"} <= set(mink_solvers())  # installed with lynx-qp
    assert not any(name.startswith("qpsolvers:") for name in mink_solvers())  # lynx-qp's own names


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (
            {"solver": "qpsolvers:osqp"},
            f"mink solver must be one of {sorted(qpsolvers.available_solvers)}; got 'qpsolvers:osqp'",
        ),
        ({"damping": -1}, "damping must be a finite number from 0 to 1000; got -1"),
        ({"damping": True}, "damping must be a finite number from 0 to 1000; got True"),
    ],
)
def test_a_bad_mink_option_is_named(options: dict[str, object], message: str) -> None:
    with pytest.raises(InvalidInputError) as raised:
        MinkController(ROBOT, 0.01, np.ones(6), True, 10.0, **options)  # type: ignore[arg-type]
    assert str(raised.value) == message


def test_a_task_files_mink_solver_is_checked_against_minks_names(tmp_path: Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_text("duration: 0.05\nreference: {type: hold}\ncontroller: {type: mink, solver: qpsolvers:osqp}\n")
    with pytest.raises(TaskFileError) as raised:
        load_task(path)
    assert str(raised.value) == (
        f"{path}: controller.solver: must be one of {sorted(qpsolvers.available_solvers)}; got 'qpsolvers:osqp'"
    )


@pytest.mark.parametrize("solver", ["osqp", "daqp"])
def test_mink_steps_with_each_solver_and_no_warning(solver: str) -> None:
    import warnings

    controller = MinkController(ROBOT, 0.01, np.ones(6), True, 10.0, solver=solver)
    q = np.full(5, 0.3)
    with warnings.catch_warnings():
        warnings.simplefilter("error", qpsolvers.warnings.SparseConversionWarning)
        dq, status = controller.step(q, ROBOT.fk(np.full(5, 0.35)), np.zeros(6))
    assert status == "ok" and np.all(np.isfinite(dq)) and np.linalg.norm(dq) > 0
