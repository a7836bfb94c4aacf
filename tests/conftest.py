"""Shared fixtures: the Lynx, seeded random configurations, a plain SerialArm of the Lynx table."""

from __future__ import annotations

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


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)
