"""The singularity-crossing benchmark and the workspace map, saved in benchmarks/results/.

Run: python benchmarks/singularity.py [--quick] [--out DIR]. The same code as `lynx-qp bench`
and `lynx-qp map` (lynx_qp.bench.run_all and write_map): every task file of tasks/ with a
`benchmark:` section under pinv, DLS, the QP and mink, the random sweep (300 runs; 24 with
--quick), the reachable targets, and the map. Results go to benchmarks/results/ (results.md,
results.json, plots/, singularity_map.*) beside the other benchmarks' files, which stay (the
commands themselves write only into folders of their own).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lynx_qp.bench import run_all, singularity_map, write_map

HERE = Path(__file__).resolve().parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="a short sweep (a smoke run)")
    parser.add_argument("--out", type=Path, default=HERE / "results", help="folder (default: benchmarks/results)")
    args = parser.parse_args()
    out = args.out.resolve()
    payload = run_all(HERE.parent / "tasks", out, quick=args.quick, runs=300, progress=True)
    for row in payload["sweep"]["statistics"]:
        print(f"sweep {row['controller']:5s}: never recover {row['never_recovers_fraction']:.1%}")
    for path in write_map(singularity_map(40 if args.quick else 120), out):
        print(f"written {path}")


if __name__ == "__main__":
    main()
