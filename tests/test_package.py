"""lynx_qp/__init__.py: the public names and submodules load on first use, so `import lynx_qp`
imports neither numba nor the kernels; lq.lynx stays the function once its module is loaded."""

from __future__ import annotations

import subprocess
import sys


def _run(code: str) -> str:
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True)
    return result.stdout.strip()


def test_importing_the_package_loads_no_numba_and_no_kernels() -> None:
    out = _run("import sys, lynx_qp; print(sorted(m for m in sys.modules if m.startswith(('numba', 'lynx_qp.'))))")
    assert out == "['lynx_qp._interrupt']"


def test_names_and_submodules_load_when_first_used() -> None:
    out = _run(
        "import lynx_qp as lq; print(callable(lq.lynx), lq.lie.__name__, lq.qp.QPController.__name__,"
        " lq.QPController is lq.qp.QPController)"
    )
    assert out == "True lynx_qp.lie QPController True"


def test_the_function_lynx_is_not_replaced_by_its_module() -> None:
    out = _run("import lynx_qp as lq, lynx_qp.lynx; import lynx_qp.qp; print(type(lq.lynx).__name__, lq.lynx().n)")
    assert out == "function 5"


def test_an_unknown_name_is_an_attribute_error() -> None:
    out = _run(
        "import lynx_qp as lq\n"
        "for name in ('nothing', '_private'):\n"
        "    try:\n"
        "        getattr(lq, name)\n"
        "    except AttributeError as error:\n"
        "        print(error)"
    )
    assert out.splitlines() == [
        "module 'lynx_qp' has no attribute 'nothing'",
        "module 'lynx_qp' has no attribute '_private'",
    ]
