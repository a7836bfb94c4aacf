"""The singularity-crossing benchmark and the workspace map, saved in benchmarks/results/.

Run: python benchmarks/singularity.py [--quick] [--out DIR]. The same code as `lynx-qp bench`
and `lynx-qp map`: every task file of tasks/ with a `benchmark:` section under pinv, DLS, the
QP and mink, the random sweep (300 runs; 24 with --quick), and the map. Results go to
benchmarks/results/ (results.md, results.json, plots/, singularity_map.*).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from lynx_qp.cli import main as lynx_qp

HERE = Path(__file__).resolve().parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="a short sweep (a smoke run)")
    parser.add_argument("--out", type=Path, default=HERE / "results", help="folder (default: benchmarks/results)")
    args = parser.parse_args()
    tasks = str(HERE.parent / "tasks")
    code = lynx_qp(["bench", "--tasks", tasks, "--out", str(args.out), *(["--quick"] if args.quick else [])])
    code = code or lynx_qp(["map", "--out", str(args.out), *(["--resolution", "40"] if args.quick else [])])
    sys.exit(code)


if __name__ == "__main__":
    main()
