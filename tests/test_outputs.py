"""lynx_qp._outputs.replace_folder: the staging folder beside `out` (so the final move is a
rename on one file system), created with its parents, readable like any folder the user makes;
the marker's exact text; the message when the staging folder cannot be made."""

from __future__ import annotations

import errno
import json
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest

from lynx_qp import __version__, _outputs
from lynx_qp.exceptions import LynxQPError


@pytest.fixture
def umask_022() -> Iterator[None]:
    previous = os.umask(0o022)
    yield
    os.umask(previous)


def test_a_folder_is_staged_beside_out_and_moved_into_place(tmp_path: Path, umask_022: None) -> None:
    out = tmp_path / "a" / "b" / "run"  # its parents do not exist yet
    staged: list[Path] = []

    def write(folder: Path) -> None:
        staged.append(folder)
        (folder / "summary.json").write_text("{}")

    _outputs.replace_folder(out, "run", write)
    assert staged[0].parent == out.parent and staged[0].name.startswith(".run.partial-")
    assert sorted(p.name for p in out.parent.iterdir()) == ["run"]
    assert out.stat().st_mode & 0o777 == 0o755  # not mkdtemp's private 0700
    assert (out / _outputs.MARKER).read_text() == (
        "{\n"
        f'  "written_by": "lynx-qp {__version__}",\n'
        '  "command": "run",\n'
        '  "files": [\n'
        '    "summary.json"\n'
        "  ]\n"
        "}\n"
    )


def test_an_owned_folder_is_replaced_whole(tmp_path: Path) -> None:
    out = tmp_path / "run"
    _outputs.replace_folder(out, "run", lambda folder: (folder / "old.png").write_text("old"))
    _outputs.replace_folder(out, "run", lambda folder: (folder / "new.png").write_text("new"))
    assert sorted(p.name for p in out.iterdir()) == [_outputs.MARKER, "new.png"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # the old folder is gone
    assert json.loads((out / _outputs.MARKER).read_text())["files"] == ["new.png"]


@pytest.mark.parametrize(
    ("error", "shown"),
    [(OSError(errno.ENOSPC, "No space left on device"), "No space left on device"), (OSError("refused"), "refused")],
)
def test_a_staging_folder_that_cannot_be_made_is_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, error: OSError, shown: str
) -> None:
    def refuse(**options: object) -> str:
        raise error

    monkeypatch.setattr(tempfile, "mkdtemp", refuse)
    out = tmp_path / "run"
    with pytest.raises(LynxQPError) as raised:
        _outputs.replace_folder(out, "run", lambda folder: None)
    assert str(raised.value) == f"--out: cannot create {out} ({shown})"
