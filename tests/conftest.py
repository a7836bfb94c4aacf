"""Shared fixtures: the Lynx, seeded random configurations, a plain SerialArm of the Lynx table,
a stand-in for a terminal; under the mutation tester, the fastest tests first."""

from __future__ import annotations

import io
import json
import os
from pathlib import Path

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp.lynx import LYNX_POINTS


@pytest.fixture(scope="session")
def robot() -> lq.LynxArm:
    return lq.lynx()


@pytest.fixture(scope="session")
def generic_lynx(robot: lq.LynxArm) -> lq.SerialArm:
    """The Lynx table as a plain SerialArm (no LynxArm subclass)."""
    return lq.SerialArm(robot.dh, robot.q_min, robot.q_max, robot.dq_max, points=LYNX_POINTS)


class _TerminalStream(io.StringIO):
    """A text stream that says it is a terminal (for code that shows progress only on one)."""

    def isatty(self) -> bool:
        return True


@pytest.fixture
def terminal_stream() -> type[io.StringIO]:
    """The class of a StringIO that reports isatty() True; call it for a fresh stream."""
    return _TerminalStream


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """While mutmut tests a mutant (it stops at the first failure), run the tests it selected
    fastest first, by the durations its stats phase measured: a caught mutant is then caught by
    its quickest test. Which tests run, and so every verdict, is unchanged."""
    if "__mutmut_" not in os.environ.get("MUTANT_UNDER_TEST", ""):
        return
    try:  # mutmut runs the tests from its mutants/ folder, where it keeps its stats
        durations = json.loads(Path("mutmut-stats.json").read_text())["duration_by_test"]
    except (OSError, ValueError, KeyError):
        return
    items.sort(key=lambda item: durations.get(item.nodeid, float("inf")))
