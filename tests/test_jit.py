"""lynx_qp._jit: what `njit` asks numba for (one signature, nopython, no GIL, cached, or in
memory where nothing is writable), the compile notice (once, only from the command line, only
when the cache cannot spare it) and where `_cached` looks for numba's index."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from typing import Any

import numba
import pytest

from lynx_qp import _jit

TAG = f"py{sys.version_info.major}{sys.version_info.minor}"
NOTICE = "lynx-qp: compiling the numba kernels (up to half a minute, once per install)...\n"


def _double(x: float) -> float:
    return 2.0 * x


@pytest.mark.skipif(bool(numba.config.DISABLE_JIT), reason="NUMBA_DISABLE_JIT: nothing compiles (mutation run B)")
def test_a_kernel_compiles_for_its_one_signature_without_the_gil() -> None:
    before = _jit.compile_seconds
    compiled: Any = _jit.njit(_jit.f8)(_double)
    assert compiled(1.5) == 3.0
    assert compiled.signatures == [(_jit.f8,)]
    assert compiled.targetoptions["nogil"] is True and compiled.targetoptions["nopython"] is True
    assert _jit.compile_seconds > before


class _Recorder:
    """Stands in for numba.njit: records each call's signature and options."""

    def __init__(self, fail_cached: bool) -> None:
        self.calls: list[tuple[Any, dict[str, Any]]] = []
        self.fail_cached = fail_cached

    def __call__(self, signature: Any, **options: Any) -> Any:
        self.calls.append((signature, options))
        if options["cache"] and self.fail_cached:
            raise RuntimeError("cannot cache function: no locator available")
        return lambda function: ("compiled", function)


@pytest.mark.parametrize("writable", [True, False])
def test_njit_caches_where_it_can_and_compiles_in_memory_where_it_cannot(
    writable: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    recorder = _Recorder(fail_cached=not writable)
    monkeypatch.setattr(numba, "njit", recorder)
    assert _jit.njit(_jit.f8, _jit.R1)(_double) == ("compiled", _double)
    expected = [((_jit.f8, _jit.R1), {"cache": True, "nogil": True})]
    if not writable:
        expected.append(((_jit.f8, _jit.R1), {"cache": False, "nogil": True}))
    assert recorder.calls == expected


@pytest.mark.parametrize(
    ("command_line", "cached", "disabled", "notice"),
    [(True, False, False, True), (False, False, False, False), (True, True, False, False), (True, False, True, False)],
)
def test_the_compile_notice(
    command_line: bool,
    cached: bool,
    disabled: bool,
    notice: bool,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    monkeypatch.setattr(numba, "njit", _Recorder(fail_cached=False))
    monkeypatch.setattr(numba.config, "DISABLE_JIT", disabled)
    monkeypatch.setattr(_jit, "from_cli", lambda: command_line)
    asked: list[Any] = []
    monkeypatch.setattr(_jit, "_cached", lambda function: asked.append(function) or cached)
    monkeypatch.setattr(_jit, "_noticed", False)
    _jit.njit(_jit.f8)(_double)
    _jit.njit(_jit.f8)(_double)  # a second kernel: the notice is not repeated
    assert capsys.readouterr().err == (NOTICE if notice else "")
    assert all(function is _double for function in asked)


class _Stream:
    """stderr's stand-in: what was written, and whether it was flushed before numba was asked."""

    def __init__(self) -> None:
        self.text = ""
        self.flushed = ""

    def write(self, text: str) -> int:
        self.text += text
        return len(text)

    def flush(self) -> None:
        self.flushed = self.text


def test_the_notice_is_on_screen_before_the_compilation_starts(monkeypatch: pytest.MonkeyPatch) -> None:
    stream = _Stream()
    seen_by_numba: list[str] = []

    def njit(signature: Any, **options: Any) -> Any:
        seen_by_numba.append(stream.flushed)
        return lambda function: function

    monkeypatch.setattr(numba, "njit", njit)
    monkeypatch.setattr(numba.config, "DISABLE_JIT", False)
    monkeypatch.setattr(_jit, "from_cli", lambda: True)
    monkeypatch.setattr(_jit, "_cached", lambda function: False)
    monkeypatch.setattr(_jit, "_noticed", False)
    monkeypatch.setattr(_jit.sys, "stderr", stream)
    _jit.njit(_jit.f8)(_double)
    assert seen_by_numba == [NOTICE]


def test_compile_seconds_adds_up_the_time_of_every_kernel(monkeypatch: pytest.MonkeyPatch) -> None:
    clock = iter([10.0, 12.5, 20.0, 21.25])  # two kernels: 2.5 s and 1.25 s
    monkeypatch.setattr(numba, "njit", _Recorder(fail_cached=False))
    monkeypatch.setattr(_jit.time, "perf_counter", lambda: next(clock))
    monkeypatch.setattr(_jit, "compile_seconds", 100.0)
    _jit.njit(_jit.f8)(_double)
    _jit.njit(_jit.f8)(_double)
    assert _jit.compile_seconds == 103.75


def _module(folder: Path) -> Any:
    (folder / "kernels_here.py").write_text("\n\ndef kernel(x):\n    return x\n")
    spec = importlib.util.spec_from_file_location("kernels_here", folder / "kernels_here.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _index(folder: Path) -> Path:
    """numba's cache index of kernels_here.kernel (defined on line 3) in `folder`."""
    folder.mkdir(parents=True, exist_ok=True)
    return folder / f"kernels_here.kernel-3.{TAG}.nbi"


def test_cached_looks_beside_the_source(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(numba.config, "CACHE_DIR", "")
    kernel = _module(tmp_path).kernel
    assert not _jit._cached(kernel)
    _index(tmp_path / "__pycache__" / "elsewhere").write_bytes(b"")
    assert not _jit._cached(kernel)
    _index(tmp_path / "__pycache__").write_bytes(b"")
    assert _jit._cached(kernel)


def test_cached_guesses_beside_the_source_with_another_numbas_internals(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from numba.core import caching

    def gone(*args: Any) -> None:
        raise AttributeError("no such locator")

    kernel = _module(tmp_path).kernel
    monkeypatch.setattr(caching.UserProvidedCacheLocator, "from_function", gone)
    assert not _jit._cached(kernel)
    _index(tmp_path / "__pycache__").write_bytes(b"")
    assert _jit._cached(kernel)


def test_cached_looks_only_in_numba_cache_dir_when_it_is_set(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    kernel = _module(tmp_path).kernel
    _index(tmp_path / "__pycache__").write_bytes(b"")
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path / "cache"))
    assert not _jit._cached(kernel)  # numba would not read the index beside the source
    from numba.core import caching

    subpath = caching.UserProvidedCacheLocator.get_suitable_cache_subpath(str(tmp_path / "kernels_here.py"))
    _index(tmp_path / "cache" / subpath).write_bytes(b"")
    assert _jit._cached(kernel)  # where it would
