"""The package in a read-only install with no writable HOME, and a mixed call loop with no stall."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import lynx_qp

PACKAGE = Path(lynx_qp.__file__).resolve().parent

# Every public call pattern, with arrays of every layout and kind a user may pass; the first
# pass through the loop is excluded from the timing.
MIXED_LOOP = r"""
import sys, time
import numpy as np
import lynx_qp as lq
assert lq.__file__.startswith(sys.argv[1]), lq.__file__
robot = lq.lynx()
other = lq.SerialArm(robot.dh, robot.q_min, robot.q_max)
controller = lq.QPController(robot, 0.01)
limited = lq.QPController(robot, 0.01, ddq_max=5.0, posture=lq.PostureTask(np.zeros(5)), frame="tool")
osqp = lq.QPController(robot, 0.01, solver="osqp")
q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])
frozen = q.copy(); frozen.flags.writeable = False
fortran = np.asfortranarray(np.tile(q, (2, 1)))[0]
strided = np.repeat(q, 2)[::2]
target = robot.fk(q)
views = [q, frozen, fortran, strided, q.tolist(), np.append(q, 10.0), q.astype(np.float32)]
calls = [
    lambda x: controller.solve(x, [0.01, 0, 0]),
    lambda x: controller.solve(x, np.array([0.01, 0, 0]), [0, 0, 0.1]),
    lambda x: controller.solve(x, [0.01, np.nan, 0], [np.nan, 0.1, np.nan], weights=[1, 1, 1, 0, 1, 0]),
    lambda x: controller.track(x, target),
    lambda x: controller.track(x, np.asfortranarray(target), twist_ff=np.zeros(6), weights=[1, 1, 1, 0, 0, 0]),
    lambda x: limited.solve(x, [1.0, 0, 0], [0, 0, 0]),
    lambda x: limited.track(x, target),
    lambda x: osqp.solve(x, [0.5, 0.2, 0]),
    lambda x: robot.fk(x),
    lambda x: robot.jacobian(x, joint=3),
    lambda x: robot.jacobian(x, joint=0),
    lambda x: other.jacobian(x, joint=4),
    lambda x: other.fk_jacobian(x),
    lambda x: robot.joint_positions(x),
    lambda x: lq.fk_velocity(robot, x, [1, 0, 0, 0, 0], joint=2),
    lambda x: lq.ik_velocity(robot, x, [0.01, 0, 0], [np.nan] * 3),
    lambda x: lq.dls_velocity(robot, x, [0.01, 0, 0], [np.nan] * 3),
    lambda x: lq.singular_values(robot.jacobian(x)),
]
worst, first = 0.0, True
for step in range(1000):
    x = views[step % len(views)]
    start = time.perf_counter()
    for call in calls:
        result = call(x)
    elapsed = time.perf_counter() - start
    if step >= len(views):
        worst = max(worst, elapsed)
sol = controller.solve(q, [0.01, 0, 0])
assert np.isfinite(sol.dq).all() and sol.status == "optimal", sol
print(f"worst step {worst * 1e3:.2f} ms")
"""


def _run_read_only(source: Path, mount: Path, code: str) -> subprocess.CompletedProcess[str]:
    """Run `code` with `source` bind-mounted read-only at `mount` (a private mount namespace)
    as the only copy of the package, and HOME inside that read-only mount."""
    script = f'mount --bind -o ro "{source}" "{mount}" && exec "$0" -c "$1" "{mount}"'
    environment = {"PATH": os.environ.get("PATH", ""), "HOME": str(mount), "PYTHONPATH": str(mount)}
    return subprocess.run(
        ["unshare", "-m", "sh", "-c", script, sys.executable, code],
        env=environment,
        cwd=mount.parent,  # not the checkout: `python -c` puts the working folder first on sys.path
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )


def _can_mount_read_only() -> bool:
    if shutil.which("unshare") is None:
        return False
    probe = subprocess.run(["unshare", "-m", "true"], capture_output=True, check=False)
    return probe.returncode == 0


@pytest.mark.skipif(not _can_mount_read_only(), reason="needs unshare -m (root) for a read-only bind mount")
def test_read_only_install_without_home_imports_and_steps_with_no_stall(tmp_path: Path) -> None:
    source, mount = tmp_path / "source", tmp_path / "mount"
    shutil.copytree(PACKAGE, source / "lynx_qp", ignore=shutil.ignore_patterns("__pycache__"))
    mount.mkdir()
    result = _run_read_only(source, mount, MIXED_LOOP)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "Read-only file system" not in result.stderr
    worst_ms = float(result.stdout.split("worst step ")[1].split(" ms")[0])
    assert worst_ms < 50.0, result.stdout
    assert not list(source.rglob("__pycache__")), "something was written into the read-only install"


def _kernel_like(x: float) -> float:
    return x


def test_the_compile_notice_looks_where_numba_caches(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """With NUMBA_CACHE_DIR set, numba caches there, so the notice's check looks there too (it
    looked beside the source and announced a compile on every run, or none)."""
    import sys

    import numba
    from numba.core import caching

    from lynx_qp import _jit

    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path))
    assert not _jit._cached(_kernel_like)
    folder = tmp_path / caching.UserProvidedCacheLocator.get_suitable_cache_subpath(__file__)
    folder.mkdir(parents=True, exist_ok=True)
    line = _kernel_like.__code__.co_firstlineno
    tag = f"py{sys.version_info.major}{sys.version_info.minor}"
    (folder / f"{Path(__file__).stem}._kernel_like-{line}.{tag}.nbi").write_bytes(b"")
    assert _jit._cached(_kernel_like)
