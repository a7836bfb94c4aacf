"""Reading a user's text file (an arm file, a task file) with one-line errors naming it."""

from __future__ import annotations

from pathlib import Path


def read_file_text(path: Path, kind: str, what: str, error: type[Exception]) -> str:
    """The UTF-8 text of `path`, or `error` naming it: unreadable, not UTF-8, or holding NUL bytes.

    kind: what the file is ("arm file", "task file"); what: what its text should be.
    """
    try:
        raw = path.read_bytes()
    except OSError as failure:
        raise error(f"{path}: cannot read {kind} ({failure.strerror or failure})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise error(f"{path}: not a text file (invalid UTF-8); {what}") from None
    if "\x00" in text:
        raise error(f"{path}: not a text file (it holds NUL bytes); {what}")
    return text
