"""Hard limits that hold: a long randomized drive into and along the limits with ddq_max set."""

from __future__ import annotations

import numpy as np
import pytest

import lynx_qp as lq


@pytest.mark.parametrize(("dt", "ddq_max", "seed"), [(0.01, 5.0, 1), (0.005, 20.0, 2), (0.02, 2.0, 3)])
def test_randomized_drive_never_breaks_a_limit(robot: lq.LynxArm, dt: float, ddq_max: float, seed: int) -> None:
    rng = np.random.default_rng(seed)
    controller = lq.QPController(robot, dt, ddq_max=ddq_max)
    q = robot.random_configurations(1, rng, margin=0.3)[0]
    previous = np.zeros(5)  # the controller takes the arm to start at rest
    worst = {"acceleration": 0.0, "speed": 0.0, "position": 0.0}
    statuses = set()
    steps = 10_000
    for k in range(steps):
        if k % 50 == 0:  # a new, often violent, command every 0.25-1 s: toward and along the limits
            v = rng.normal(size=3) * rng.choice([0.05, 0.5, 3.0])
            omega = rng.normal(size=3) * rng.choice([0.0, 1.0, 5.0])
            weights = rng.choice([0.0, 1.0], size=6)
            weights[:3] = 1.0
        sol = controller.solve(q, v, omega, weights=weights)
        statuses.add(sol.status)
        worst["acceleration"] = max(worst["acceleration"], float(np.max(np.abs(sol.dq - previous) - ddq_max * dt)))
        worst["speed"] = max(worst["speed"], float(np.max(np.abs(sol.dq) - robot.dq_max)))
        previous = sol.dq
        q = q + sol.dq * dt
        worst["position"] = max(worst["position"], float(np.max(np.maximum(q - robot.q_max, robot.q_min - q))))
    assert worst["acceleration"] <= 1e-9, worst
    assert worst["speed"] <= 1e-9, worst
    assert worst["position"] <= 1e-9, worst
    assert statuses == {"optimal"}


def test_the_drive_reaches_the_limits(robot: lq.LynxArm) -> None:
    """The drive above is not a gentle one: joints end up pressed against their limits."""
    dt, ddq_max = 0.01, 5.0
    controller = lq.QPController(robot, dt, ddq_max=ddq_max)
    q = np.zeros(5)
    for _ in range(400):
        q = q + controller.solve(q, [0.0, 3.0, 3.0]).dq * dt
    assert np.min(np.minimum(robot.q_max - q, q - robot.q_min)) < 1e-3
