"""Ctrl-C while the `lynx-qp` command is still starting (importing numpy, numba, the kernels):
one line and exit 130, as during the command itself; and no GL probe by MuJoCo in the command.
A library import is left alone."""

from __future__ import annotations

import itertools
import os
import signal
import sys
from pathlib import Path
from types import FrameType

INTERRUPTED = "error: interrupted; nothing was written"


def from_cli() -> bool:
    """Whether this process is the `lynx-qp` command (its script, or python -m lynx_qp.cli)."""
    first = sys.argv[0] if sys.argv else ""  # an embedded interpreter may have no argv
    if Path(first).name == "lynx-qp" or first.endswith(("lynx_qp/cli.py", "lynx_qp\\cli.py")):
        return True
    words = getattr(sys, "orig_argv", [])
    return any(a == "-m" and b == "lynx_qp.cli" for a, b in itertools.pairwise(words))


def while_starting(signum: int, frame: FrameType | None) -> None:
    os.write(2, (INTERRUPTED + "\n").encode())
    os._exit(130)  # nothing has been written yet; the command's own handling starts in main()


if from_cli():
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, while_starting)
    # The command renders nothing; MuJoCo's GL probe (glfw starts a child Python) would print a
    # traceback of its own on a Ctrl-C while MuJoCo is imported.
    os.environ.setdefault("MUJOCO_GL", "disable")
