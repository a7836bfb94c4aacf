"""Output folders by ownership: a folder is replaced only if lynx-qp wrote it.

Every folder `lynx-qp run`, `bench` or `map` writes holds MARKER, a small JSON file naming the
command and the files it wrote. An existing folder is replaced only when it is empty, or when
its marker is the same command's and it holds nothing the marker does not list: a user's own
file, even one named like a run's (summary.json), keeps the folder from being replaced.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path

from . import __version__
from .exceptions import LynxQPError

MARKER = ".lynx-qp-output.json"


def check_owned(out: Path, command: str) -> Path:
    """`out` resolved, or LynxQPError if `command`'s output could not be written there: a
    file, a folder lynx-qp's `command` did not write (or holding files it did not), or no
    writable ancestor."""
    out = out.resolve()
    if out.exists():
        if not out.is_dir():
            raise LynxQPError(f"--out: {out} is a file, not a folder")
        names = sorted(p.name for p in out.iterdir())
        if names:
            owned = _owned_names(out, command)
            foreign = [name for name in names if name != MARKER and (owned is None or name not in owned)]
            if foreign or owned is None:
                shown = ", ".join((foreign or names)[:5])
                raise LynxQPError(
                    f"--out: {out} holds files lynx-qp {command} did not write ({shown}); "
                    "choose another folder or move them"
                )
    ancestor = out.parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise LynxQPError(f"--out: {ancestor} is a file, so {out} cannot be created")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise LynxQPError(f"--out: {ancestor} is not writable, so {out} cannot be created")
    return out


def _owned_names(folder: Path, command: str) -> set[str] | None:
    """The top-level names `command` wrote into `folder` by its marker, or None (no valid one)."""
    try:
        marker = json.loads((folder / MARKER).read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(marker, dict) or marker.get("command") != command or not isinstance(marker.get("files"), list):
        return None
    return {str(name) for name in marker["files"]}


def replace_folder(out: Path, command: str, write: Callable[[Path], None]) -> None:
    """`write` a folder's files into a staging folder beside `out`, mark it as `command`'s, and
    move it into place at `out` when complete (an existing `out` only if `check_owned` allows:
    checked again now, since the work took a while). An interrupted or failed write leaves
    `out` as it was."""
    out = check_owned(out, command)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    except OSError as error:
        raise LynxQPError(f"--out: cannot create {out} ({error.strerror or error})") from None
    try:
        umask = os.umask(0)
        os.umask(umask)
        staging.chmod(0o777 & ~umask)  # mkdtemp's folder is private (0700); an output's is not
        write(staging)
        files = sorted(p.name for p in staging.iterdir())
        marker = {"written_by": f"lynx-qp {__version__}", "command": command, "files": files}
        (staging / MARKER).write_text(json.dumps(marker, indent=2) + "\n")
        if out.exists():
            old = out.with_name(f".{out.name}.old-{os.getpid()}")
            out.rename(old)
            staging.rename(out)
            shutil.rmtree(old, ignore_errors=True)
        else:
            staging.rename(out)
    except OSError as error:
        shutil.rmtree(staging, ignore_errors=True)
        raise LynxQPError(f"--out: cannot write {out} ({error.strerror or error})") from None
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
