"""The tables of benchmarks/results/mutation.md: mutants per module and status, from the output
of `mutmut results --all true` on standard input (caught = killed + timeout + segfault: the
tests failed, ran out of time or crashed, over the mutants tested; suspicious and survived
count as not caught; `not checked` = not reached by the run).

    mutmut results --all true | python benchmarks/mutation_summary.py
"""

from __future__ import annotations

import collections
import sys


def main() -> None:
    by_module: dict[str, collections.Counter[str]] = collections.defaultdict(collections.Counter)
    for line in sys.stdin:
        if ": " not in line:
            continue
        name, status = line.strip().rsplit(": ", 1)
        by_module[".".join(name.split(".")[:-1])][status] += 1
    total: collections.Counter[str] = collections.Counter()
    print(
        "| module | mutants tested | killed | timeout or crash | survived | suspicious | no tests "
        "| not reached in this run | caught |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    rows = [*sorted(by_module.items()), ("**all**", total)]
    for counts in by_module.values():
        total.update(counts)
    for module, counts in rows:
        tested = sum(counts.values()) - counts["not checked"]
        stopped = counts["timeout"] + counts["segfault"]
        caught = f"{100 * (counts['killed'] + stopped) / tested:.1f} %" if tested else "-"
        print(
            f"| {module} | {tested} | {counts['killed']} | {stopped} | {counts['survived']} | {counts['suspicious']} "
            f"| {counts['no tests']} | {counts['not checked']} | {caught} |"
        )


if __name__ == "__main__":
    main()
