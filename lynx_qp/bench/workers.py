"""The benchmark's parallel work: joblib's active backend, with Ctrl-C left to this process.

A terminal's Ctrl-C goes to the whole process group, so joblib's default (loky) workers each
got a KeyboardInterrupt and printed a traceback beside the command's one-line message. Here,
on that backend, the workers ignore SIGINT from the moment they are up (loky's initializer),
and are started with their standard error on /dev/null, so that one interrupted while still
starting (importing numpy) dies silently. This process keeps its own handler throughout: it
is interrupted, says so, and joblib stops the workers. What a worker prints is lost; what it
raises reaches this process as the exception. Any other backend (a Dask cluster) runs as it
is. Every task carries this process's controller and reference registries, so that a type
registered in a user's script runs in the workers too. (Neither a signal mask, which loky's
fork_exec resets, nor ignoring SIGINT here while the workers start, which loses a Ctrl-C
pressed then, would do.)
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
from collections.abc import Callable, Iterable, Iterator
from typing import Any


@contextlib.contextmanager
def _stderr_to_devnull() -> Iterator[None]:
    """File descriptor 2 on /dev/null while inside (what processes started inside inherit)."""
    sys.stderr.flush()
    saved = os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


class _Registered:
    """`function` run with the caller's registries in place of the (worker) process's; named like
    it (joblib and Dask name the tasks by it)."""

    def __init__(self, function: Callable[..., Any], controllers: dict[str, Any], references: dict[str, Any]) -> None:
        self.function, self.controllers, self.references = function, controllers, references
        self.__name__ = getattr(function, "__name__", "task")

    def __call__(self, *a: Any) -> Any:
        from ..controllers import CONTROLLER_TYPES
        from ..taskfile import REFERENCE_TYPES

        for registry, entries in ((CONTROLLER_TYPES, self.controllers), (REFERENCE_TYPES, self.references)):
            if registry != entries:  # a reused worker holds the previous caller's: replace, not add
                registry.clear()
                registry.update(entries)
        return self.function(*a)


def parallel_map(function: Callable[..., Any], arguments: Iterable[tuple[Any, ...]], n_jobs: int) -> Iterator[Any]:
    """function(*a) for each `a` of `arguments`, in order, as a generator over joblib's active
    backend with `n_jobs` workers."""
    from joblib import Parallel, delayed, parallel_config
    from joblib._parallel_backends import LokyBackend
    from joblib.parallel import get_active_backend

    from ..controllers import CONTROLLER_TYPES
    from ..taskfile import REFERENCE_TYPES

    task = _Registered(function, dict(CONTROLLER_TYPES), dict(REFERENCE_TYPES))
    tasks = (delayed(task)(*a) for a in arguments)
    if type(get_active_backend()[0]) is not LokyBackend:
        return iter(Parallel(n_jobs=n_jobs, return_as="generator")(tasks))
    quiet = {"initializer": signal.signal, "initargs": (signal.SIGINT, signal.SIG_IGN)}
    with parallel_config(backend="loky", **quiet), _stderr_to_devnull():  # joblib starts the workers here
        results: Iterator[Any] = Parallel(n_jobs=n_jobs, return_as="generator")(tasks)
    return results
