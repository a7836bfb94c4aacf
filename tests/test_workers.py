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
