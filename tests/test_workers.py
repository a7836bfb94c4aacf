"""lynx_qp.bench.workers: standard error hidden from starting workers and given back after,
results in order on any joblib backend, loky's workers deaf to Ctrl-C (the parent handles it)."""

from __future__ import annotations

import os
import signal

import joblib
import pytest

from lynx_qp.bench.workers import _stderr_to_devnull, parallel_map


def test_standard_error_is_hidden_inside_and_given_back_after(capfd: pytest.CaptureFixture[str]) -> None:
    os.write(2, b"before\n")
    with _stderr_to_devnull():
        os.write(2, b"hidden\n")
    os.write(2, b"after\n")
    assert capfd.readouterr().err == "before\nafter\n"


def _square(x: int) -> int:
    return x * x


def _sigint_handler(_: int) -> object:
    return signal.getsignal(signal.SIGINT)


def test_results_come_in_order_on_another_backend() -> None:
    with joblib.parallel_config(backend="threading"):
        assert list(parallel_map(_square, ((k,) for k in range(6)), 2)) == [0, 1, 4, 9, 16, 25]


@pytest.mark.skipif(
    os.environ.get("JOBLIB_MULTIPROCESSING") == "0", reason="joblib runs in this process (the mutation runs)"
)
@pytest.mark.skipif(
    signal.getsignal(signal.SIGINT) is signal.SIG_IGN, reason="started with SIGINT ignored (a background job)"
)
def test_loky_workers_ignore_ctrl_c_and_keep_the_order() -> None:
    before = signal.getsignal(signal.SIGINT)
    assert list(parallel_map(_square, ((k,) for k in range(4)), 2)) == [0, 1, 4, 9]
    assert set(parallel_map(_sigint_handler, ((k,) for k in range(2)), 2)) == {signal.SIG_IGN}
    assert signal.getsignal(signal.SIGINT) is before  # this process keeps its own


def test_a_registered_task_is_named_like_its_function_and_brings_the_callers_registries() -> None:
    import functools

    from lynx_qp.bench.workers import _Registered
    from lynx_qp.controllers import CONTROLLER_TYPES
    from lynx_qp.taskfile import REFERENCE_TYPES

    assert _Registered(_square, {}, {}).__name__ == "_square"  # joblib and Dask name tasks by it
    assert _Registered(functools.partial(_square), {}, {}).__name__ == "task"  # a partial has no name
    mine_controllers = {**CONTROLLER_TYPES, "mine": CONTROLLER_TYPES["qp"]}
    mine_references = dict(REFERENCE_TYPES)
    saved = dict(CONTROLLER_TYPES), dict(REFERENCE_TYPES)
    try:
        CONTROLLER_TYPES["stale"] = CONTROLLER_TYPES["qp"]  # what a reused worker's previous caller left
        assert _Registered(_square, mine_controllers, mine_references)(7) == 49
        assert CONTROLLER_TYPES == mine_controllers and REFERENCE_TYPES == mine_references
    finally:
        CONTROLLER_TYPES.clear()
        CONTROLLER_TYPES.update(saved[0])
        REFERENCE_TYPES.clear()
        REFERENCE_TYPES.update(saved[1])
