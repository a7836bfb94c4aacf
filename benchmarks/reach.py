"""Reachable targets: how often each controller gets there, within the limits, and how fast.

Run: python benchmarks/reach.py [--quick] [--out DIR]. The experiment of `lynx-qp bench`
(lynx_qp.bench.targets: 300 seeded Lynx targets, 50 with --quick; pinv, DLS, the QP with its guide on
and off, mink, and pink and Drake's DiffIK when installed: `pip install -e ".[peers]"`), saved
on its own as reach.md/.json/.png, plus the guided `track` step's time against `solve` on the
same states (what the guide costs a step).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import guided_track_cost, machine, reach_targets, save

import lynx_qp as lq
from lynx_qp.bench.targets import REACH_DT, REACH_STEPS, reach_experiment, reach_markdown, reach_plot


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="50 targets (a smoke run)")
    parser.add_argument("--out", type=Path, default=None, help="folder for reach.json/.md/.png (default: results/)")
    args = parser.parse_args()
    count = 50 if args.quick else 300
    print(f"reachable targets: {count} ...", flush=True)
    rows = reach_experiment(count)
    timed = 20 if args.quick else 100
    cost = guided_track_cost(lq.lynx(), reach_targets(lq.lynx(), timed), REACH_STEPS, REACH_DT)
    info = machine()
    lines = [
        "# Reachable targets",
        "",
        f"Machine: {info['cpus']} CPUs, Python {info['python']}; {'quick run' if args.quick else 'full run'}.",
        "",
        reach_markdown(rows),
        f"Guided track against solve on the same states ({timed} targets, {int(cost['calls'])} calls, alternating): "
        f"track median {cost['track_guided_us_median']:.1f} us ({cost['track_over_solve_median']:.2f}x solve's "
        f"{cost['solve_us_median']:.1f} us), p99 {cost['track_guided_us_p99']:.0f} us, slowest "
        f"{cost['track_guided_us_max']:.0f} us (a step that ran a solve_ik start, or the machine's noise: "
        "on this shared machine single slow calls land on different steps from run to run; p99 is the steadier "
        "figure).",
    ]
    table = "\n".join(lines)
    name = "reach" + ("_quick" if args.quick else "")
    folder = save(name, {"machine": info, "quick": args.quick, "rows": rows, "guide_cost": cost}, table, args.out)
    reach_plot(rows, folder / f"{name}.png")
    print()
    print(table)
    print(f"\nsaved to {folder}")


if __name__ == "__main__":
    main()
