"""The package in a read-only install with no writable HOME, a mixed call loop that compiles nothing,
and the compiled-code cache keyed by the package's sources."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import lynx_qp

PACKAGE = Path(lynx_qp.__file__).resolve().parent

# Every public call pattern, with arrays of every layout and kind a user may pass: the first pass
# compiles what the calls use (nothing is compiled at import), the loop after it nothing more.
MIXED_LOOP = r"""
import sys
import numpy as np
import lynx_qp as lq
assert lq.__file__.startswith(sys.argv[1]), lq.__file__
import numba
from lynx_qp.qp import controller  # noqa: F401  (the kernels' modules loaded: their kernels defined)


def signatures():  # compiled versions of every kernel of the package: a compile adds one
    total = 0
    for name, module in list(sys.modules.items()):
        if name.startswith("lynx_qp"):
            for value in vars(module).values():
                if isinstance(value, numba.core.dispatcher.Dispatcher):
                    total += len(value.overloads)
    return total


at_import = signatures()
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
    lambda x: other.jacobian(np.asarray(x, dtype=float)[:5], joint=4),  # no gripper entry: 5 values
    lambda x: other.fk_jacobian(np.asarray(x, dtype=float)[:5]),
    lambda x: robot.joint_positions(x),
    lambda x: lq.fk_velocity(robot, x, [1, 0, 0, 0, 0], joint=2),
    lambda x: lq.ik_velocity(robot, x, [0.01, 0, 0], [np.nan] * 3),
    lambda x: lq.dls_velocity(robot, x, [0.01, 0, 0], [np.nan] * 3),
    lambda x: lq.singular_values(robot.jacobian(x)),
]
for x in views:
    for call in calls:
        call(x)
before = signatures()
for step in range(200):
    x = views[step % len(views)]
    for call in calls:
        result = call(x)
sol = controller.solve(q, [0.01, 0, 0])
assert np.isfinite(sol.dq).all() and sol.status == "optimal", sol
print(f"at import {at_import}, kernels {before}, compiled in the loop {signatures() - before}")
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
def test_read_only_install_without_home_imports_and_steps_without_compiling(tmp_path: Path) -> None:
    source, mount = tmp_path / "source", tmp_path / "mount"
    shutil.copytree(PACKAGE, source / "lynx_qp", ignore=shutil.ignore_patterns("__pycache__"))
    mount.mkdir()
    result = _run_read_only(source, mount, MIXED_LOOP)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "Read-only file system" not in result.stderr
    at_import, kernels, compiled = (int(part.split()[-1]) for part in result.stdout.strip().split(", "))
    assert at_import == 0, result.stdout  # kernels compile when first used, not at import
    assert kernels > 20 and compiled == 0, result.stdout  # once used, no call pattern compiles again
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


def test_the_kernel_cache_is_keyed_by_every_source_file(tmp_path: Path) -> None:
    """An edit of any module (a helper that a kernel in another file inlines) changes the cache
    key, so the next run compiles against the new code instead of loading a stale kernel."""
    from lynx_qp import _jit

    copy = tmp_path / "lynx_qp"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    before = _jit.source_hash(copy)
    assert before == _jit.source_hash(PACKAGE)  # the key depends on the sources alone
    helper = copy / "linalg.py"
    helper.write_text(helper.read_text() + "\n# an edit\n")
    assert _jit.source_hash(copy) != before
    import numba

    if os.environ.get("NUMBA_CACHE_DIR") == numba.config.CACHE_DIR and "numba-" not in numba.config.CACHE_DIR:
        pytest.skip("NUMBA_CACHE_DIR was set by the user: numba caches where it says")
    assert Path(numba.config.CACHE_DIR).name == f"numba-{_jit.source_hash(PACKAGE)}"


def test_a_helper_edited_in_another_file_is_compiled_anew(tmp_path: Path) -> None:
    """Two runs of a copied package in fresh processes: a kernel that inlines a helper of another
    module (qp/step.py's step_core -> qp/damping.py's damping_lambda) gives the edited helper's
    answer (the damping doubled) with the first run's cache on disk."""
    copy = tmp_path / "pkg"
    shutil.copytree(PACKAGE, copy / "lynx_qp", ignore=shutil.ignore_patterns("__pycache__"))
    code = (
        "import numpy as np, lynx_qp as lq; r = lq.lynx();"
        "s = lq.QPController(r, guide=False).solve(np.array([0.0, 0.1, -1.55, 0.1, 0.0]), [0.01, 0, 0]);"
        "print(s.damping)"
    )
    environment = {**os.environ, "PYTHONPATH": str(copy), "XDG_CACHE_HOME": str(tmp_path / "cache")}
    environment.pop("NUMBA_CACHE_DIR", None)

    def run() -> float:
        result = subprocess.run(
            [sys.executable, "-c", code], env=environment, cwd=tmp_path, capture_output=True, text=True, timeout=900,
            check=False,
        )  # fmt: skip
        assert result.returncode == 0, result.stderr[-2000:]
        return float(result.stdout.split()[-1])

    first = run()
    damping = copy / "lynx_qp" / "qp" / "damping.py"
    text = damping.read_text()
    edited = text.replace(
        "    return math.sqrt(floor * floor + p[1] * p[1] * (1.0 - ratio * ratio))",
        "    return 2.0 * math.sqrt(floor * floor + p[1] * p[1] * (1.0 - ratio * ratio))",
    )
    assert edited != text
    damping.write_text(edited)
    second = run()
    assert second == pytest.approx(2.0 * first, rel=1e-12) and first > 1e-3
