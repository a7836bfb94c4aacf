"""Every help text of the command, word for word (tests/reports/help_*.txt, read and judged by
hand): what each option is, its default and its units are what a user reads first."""

from __future__ import annotations

from pathlib import Path

import pytest

from lynx_qp.cli import main

REPORTS = Path(__file__).parent / "reports"


@pytest.mark.parametrize("command", ["", "pose", "run", "bench", "map"])
def test_each_help_text(command: str, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("COLUMNS", "100")  # argparse wraps to the terminal's width
    with pytest.raises(SystemExit) as exited:
        main([command, "--help"] if command else ["--help"])
    assert exited.value.code == 0
    assert capsys.readouterr().out == (REPORTS / f"help_{command or 'lynx-qp'}.txt").read_text()
