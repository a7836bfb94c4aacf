"""The one place that imports numba: `njit` compiles a per-step kernel once, when first used.

Each kernel gets one explicit signature whose arrays have any layout ("A") and, where the
kernel only reads them, are read-only: one compiled version serves C, Fortran, strided and
frozen arrays alike, so once a call form has run, no call in a control loop triggers a
compilation. A kernel compiles at its first call (or when a kernel calling it compiles), so a
program pays only for the kernels it uses. Division by zero gives inf or NaN as in numpy
(error_model "numpy": no exception branches to compile; the kernels test their results).
Compiled code is cached on disk beside the module where that folder (or numba's user-wide
cache) is writable; where nothing is (a read-only install, no HOME), the kernels compile in
memory in every process instead of failing. The command line prints a notice before a
compilation that the cache cannot spare.

Kernels are compiled by assignment, `f = njit(...)(f)`, not with a decorator: the mutation
tester (mutmut) leaves decorated functions alone, and these are the ones it most must see
(it runs them as plain Python, with NUMBA_DISABLE_JIT=1).
"""

from __future__ import annotations

import hashlib
import inspect
import os
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar, cast

from ._interrupt import from_cli

PACKAGE = Path(__file__).resolve().parent


def source_hash(package: Path = PACKAGE) -> str:
    """A short hash of every .py file of the package (names and contents): the key of the
    compiled-code cache, so that an edit of any module (a helper a kernel inlines from another
    file included) compiles anew instead of loading a kernel built against the old code."""
    digest = hashlib.sha256()
    for path in sorted(package.rglob("*.py")):
        digest.update(str(path.relative_to(package)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def cache_folder(key: str) -> Path | None:
    """Where compiled kernels of sources `key` are cached: beside the package when writable,
    else in the user's cache, else the temporary folder; None when nothing is writable."""
    home = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    for base in (PACKAGE / "__pycache__", Path(home) / "lynx-qp", Path(tempfile.gettempdir()) / "lynx-qp"):
        folder = base / f"numba-{key}"
        try:
            folder.mkdir(parents=True, exist_ok=True)
            probe = folder / ".probe"
            probe.write_bytes(b"")
            probe.unlink()
        except OSError:
            continue
        _prune(folder)
        return folder
    return None


def _prune(folder: Path, age: float = 600.0) -> None:
    """Remove the caches of older sources beside `folder` (untouched for `age` seconds: not one
    another process of an older version is filling now), so edits do not pile them up."""
    import shutil

    now = time.time()
    for sibling in folder.parent.glob("numba-*"):
        try:
            if sibling != folder and now - sibling.stat().st_mtime > age:
                shutil.rmtree(sibling, ignore_errors=True)
        except OSError:
            continue


_folder = None if os.environ.get("NUMBA_CACHE_DIR") else cache_folder(source_hash())
if _folder is not None:
    os.environ["NUMBA_CACHE_DIR"] = str(_folder)

import numba  # noqa: E402  (after NUMBA_CACHE_DIR is set)
from numba import types  # noqa: E402

if _folder is not None:
    numba.config.CACHE_DIR = str(_folder)  # type: ignore[attr-defined]  # numba imported earlier by someone


F = TypeVar("F", bound=Callable[..., Any])

f8 = types.float64
i8 = types.int64
boolean = types.boolean
R1 = types.Array(f8, 1, "A", readonly=True)
"""A read-only float64 vector of any layout (accepts writable ones too)."""
R2 = types.Array(f8, 2, "A", readonly=True)
R3 = types.Array(f8, 3, "A", readonly=True)
I1 = types.Array(i8, 1, "A", readonly=True)
"""A read-only int64 vector of any layout (I2: a matrix)."""
I2 = types.Array(i8, 2, "A", readonly=True)
WI1 = types.Array(i8, 1, "A")
"""A writable int64 vector of any layout."""
W1 = types.Array(f8, 1, "A")
"""A writable float64 vector of any layout."""
W2 = types.Array(f8, 2, "A")
W3 = types.Array(f8, 3, "A")
W4 = types.Array(f8, 4, "A")
C1 = types.Array(f8, 1, "C")
"""A writable contiguous float64 vector (a buffer the kernels take views of)."""

compile_seconds = 0.0
"""Seconds spent compiling or loading kernels in this process (loading from the cache: ms)."""
NOTICE = "lynx-qp: compiling the numba kernels this command uses (once per install; up to half a minute)..."
_noticed = False
_depth = 0
_clock = time.perf_counter


def _cached(function: Callable[..., Any]) -> bool:
    """Whether numba's cache index of `function` exists where numba will look for it: the first
    of its cache locators that applies (NUMBA_CACHE_DIR when set, else beside the source, else
    the user-wide cache), as numba's own FunctionCache picks them."""
    source = inspect.getfile(function)
    line = function.__code__.co_firstlineno
    tag = f"py{sys.version_info.major}{sys.version_info.minor}"
    name = f"{Path(source).stem}.{function.__qualname__}-{line}.{tag}.nbi"
    try:
        from numba.core import caching

        for kind in (caching.UserProvidedCacheLocator, caching.InTreeCacheLocator, caching.UserWideCacheLocator):
            locator = kind.from_function(function, source)
            if locator is not None:
                return (Path(locator.get_cache_path()) / name).exists()
    except (AttributeError, ImportError, OSError):  # another numba's internals: guess beside the source
        pass
    return (Path(source).parent / "__pycache__" / name).exists()


def helper(function: F) -> F:
    """Compile a helper that only kernels call (its types come from the callers; cached with them)."""
    if numba.config.DISABLE_JIT:  # type: ignore[attr-defined]
        return function
    return cast(F, numba.njit(cache=True, nogil=True, error_model="numpy")(function))


def inline(function: F) -> F:
    """A helper whose body is inlined into each kernel that calls it (numba IR inlining): a thin
    layer between kernels costs no separate compile, which would repeat the code generation of
    everything beneath it."""
    if numba.config.DISABLE_JIT:  # type: ignore[attr-defined]
        return function
    return cast(F, numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")(function))


def njit(*argument_types: Any) -> Callable[[F], F]:
    """Compile a function for `argument_types` (nopython, no GIL, cached if possible) when it is
    first called or first compiled into a caller: a program compiles only the kernels it uses.
    It is compiled for those types alone, so a call with another array layout converts
    instead of compiling again."""

    def decorate(function: F) -> F:
        if numba.config.DISABLE_JIT:  # type: ignore[attr-defined]  # set by numba from the environment
            return function
        signature = tuple(argument_types)
        try:
            dispatcher = numba.njit(cache=True, nogil=True, error_model="numpy")(function)
        except RuntimeError:  # "cannot cache ... no locator available": nowhere writable
            dispatcher = numba.njit(cache=False, nogil=True, error_model="numpy")(function)
        dispatcher.compile = _compile_once(dispatcher, signature)  # type: ignore[method-assign]  # per kernel
        return cast(F, dispatcher)

    return decorate


def _compile_once(dispatcher: Any, signature: tuple[Any, ...]) -> Callable[..., Any]:
    """`dispatcher.compile` made to build `signature` whatever types it is asked for, once; the
    notice and compile_seconds count the outermost compilation (a kernel compiles those it calls)."""
    compile_declared = type(dispatcher).compile

    def compile_signature(_requested: Any = None) -> Any:
        global compile_seconds, _noticed, _depth
        if not _noticed and from_cli() and not _cached(dispatcher.py_func):
            print(NOTICE, file=sys.stderr, flush=True)
            _noticed = True
        start = _clock() if _depth == 0 else 0.0
        _depth += 1
        try:
            compile_declared(dispatcher, signature)
        finally:
            _depth -= 1
            if _depth == 0:
                compile_seconds += _clock() - start
        dispatcher.disable_compile()
        # the dispatcher, not the entry point: numba calls what compile returns with the first
        # call's arguments, unchecked; the dispatcher converts them or refuses them (TypeError)
        return dispatcher

    return compile_signature
