"""lynx_qp._jit: what `njit` asks numba for (one signature compiled when first used, nopython,
no GIL, cached, or in memory where nothing is writable), the compile notice (once, only from the
command line, only when the cache cannot spare it) and where `_cached` looks for numba's index."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from typing import Any

import numba
import pytest

from lynx_qp import _jit

TAG = f"py{sys.version_info.major}{sys.version_info.minor}"
NOTICE = _jit.NOTICE + "\n"
JIT_ON = pytest.mark.skipif(
    bool(numba.config.DISABLE_JIT), reason="NUMBA_DISABLE_JIT: nothing compiles (mutation run B)"
)


def _double(x: float) -> float:
    return 2.0 * x


def _kernel(name: str, body: str = "return 2.0 * x") -> Any:
    """A fresh function (its own name: numba's cache of one test does not serve another)."""
    namespace: dict[str, Any] = {}
    exec(f"def {name}(x):\n    {body}\n", namespace)
    return namespace[name]


@JIT_ON
def test_a_kernel_compiles_when_first_called_for_its_one_signature_without_the_gil() -> None:
    before = _jit.compile_seconds
    compiled: Any = _jit.njit(_jit.f8)(_kernel("lazy_double"))
    assert compiled.signatures == []  # nothing compiled when defined
    assert compiled(1.5) == 3.0
    assert compiled(2) == 4.0  # an int converts to the one signature: no second compilation
    assert compiled.signatures == [(_jit.f8,)]
    assert compiled.targetoptions["nogil"] is True and compiled.targetoptions["nopython"] is True
    assert compiled.targetoptions["error_model"] == "numpy"
    assert _jit.compile_seconds > before


@JIT_ON
def test_a_kernels_first_call_checks_its_arguments_as_every_later_one() -> None:
    """The first call compiles, then runs through the dispatcher's type check: an int64 array is
    refused on the first call as on the second (it was read as float64 bits, unchecked)."""
    import numpy as np

    compiled: Any = _jit.njit(_jit.R1)(_kernel("first_call_sum", "return x[0] + x[1]"))
    for _ in range(2):
        with pytest.raises(TypeError):
            compiled(np.array([1, 2]))
    assert compiled(np.array([1.0, 2.0])) == 3.0


@JIT_ON
def test_a_kernel_compiled_into_a_caller_gets_its_signature_not_the_callers_types() -> None:
    inner: Any = _jit.njit(_jit.f8)(_kernel("inner_double"))
    namespace: dict[str, Any] = {"inner": inner}
    exec("def outer(x):\n    return inner(x) + 1.0\n", namespace)
    outer: Any = _jit.njit(_jit.i8)(namespace["outer"])
    assert outer(3) == 7.0
    assert inner.signatures == [(_jit.f8,)]  # compiled for its own signature, the int converted


class _FakeDispatcher:
    def __init__(self, function: Any) -> None:
        self.function = function

    def compile(self, signature: Any) -> None:
        raise AssertionError("nothing is compiled when a kernel is defined")


class _Recorder:
    """Stands in for numba.njit: records each call's options, refuses to cache when asked to."""

    def __init__(self, fail_cached: bool) -> None:
        self.calls: list[dict[str, Any]] = []
        self.fail_cached = fail_cached

    def __call__(self, **options: Any) -> Any:
        self.calls.append(options)
        if options["cache"] and self.fail_cached:
            raise RuntimeError("cannot cache function: no locator available")
        return lambda function: _FakeDispatcher(function)


@pytest.mark.parametrize("writable", [True, False])
def test_njit_caches_where_it_can_and_compiles_in_memory_where_it_cannot(
    writable: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    recorder = _Recorder(fail_cached=not writable)
    monkeypatch.setattr(numba, "njit", recorder)
    monkeypatch.setattr(numba.config, "DISABLE_JIT", False)
    assert _jit.njit(_jit.f8, _jit.R1)(_double).function is _double
    expected = [{"cache": True, "nogil": True, "error_model": "numpy"}]
    if not writable:
        expected.append({"cache": False, "nogil": True, "error_model": "numpy"})
    assert recorder.calls == expected


@JIT_ON
@pytest.mark.parametrize(
    ("command_line", "cached", "notice"), [(True, False, True), (False, False, False), (True, True, False)]
)
def test_the_compile_notice(
    command_line: bool,
    cached: bool,
    notice: bool,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    monkeypatch.setattr(_jit, "from_cli", lambda: command_line)
    asked: list[Any] = []
    monkeypatch.setattr(_jit, "_cached", lambda function: asked.append(function) or cached)
    monkeypatch.setattr(_jit, "_noticed", False)
    first: Any = _jit.njit(_jit.f8)(_kernel(f"notice_a_{command_line}_{cached}"))
    second: Any = _jit.njit(_jit.f8)(_kernel(f"notice_b_{command_line}_{cached}"))
    assert capsys.readouterr().err == ""  # defining a kernel compiles nothing, says nothing
    first(1.0)
    second(1.0)  # a second kernel: the notice is not repeated
    assert capsys.readouterr().err == (NOTICE if notice else "")
    assert all(function is first.py_func or function is second.py_func for function in asked)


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


@JIT_ON
def test_the_notice_is_on_screen_before_the_compilation_starts(monkeypatch: pytest.MonkeyPatch) -> None:
    from numba.core.dispatcher import Dispatcher

    stream = _Stream()
    seen_by_numba: list[str] = []
    compile_for_real = Dispatcher.compile

    def compile(self: Any, signature: Any) -> Any:
        seen_by_numba.append(stream.flushed)
        return compile_for_real(self, signature)

    monkeypatch.setattr(Dispatcher, "compile", compile)
    monkeypatch.setattr(_jit, "from_cli", lambda: True)
    monkeypatch.setattr(_jit, "_cached", lambda function: False)
    monkeypatch.setattr(_jit, "_noticed", False)
    monkeypatch.setattr(_jit.sys, "stderr", stream)
    kernel: Any = _jit.njit(_jit.f8)(_kernel("notice_first"))
    kernel(1.0)
    assert seen_by_numba[:1] == [NOTICE]


@JIT_ON
def test_compile_seconds_counts_the_outermost_compilation_once(monkeypatch: pytest.MonkeyPatch) -> None:
    inner: Any = _jit.njit(_jit.f8)(_kernel("seconds_inner"))
    namespace: dict[str, Any] = {"inner": inner}
    exec("def seconds_outer(x):\n    return inner(x)\n", namespace)
    outer: Any = _jit.njit(_jit.f8)(namespace["seconds_outer"])
    clock = iter([10.0, 12.5, 20.0, 21.25])  # read at the outer kernel's start and end only
    monkeypatch.setattr(_jit, "_clock", lambda: next(clock))
    monkeypatch.setattr(_jit, "compile_seconds", 100.0)
    outer(1.0)  # compiles inner inside: not counted again
    assert _jit.compile_seconds == 102.5
    assert inner.signatures == [(_jit.f8,)]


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
