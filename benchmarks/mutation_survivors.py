"""Every mutant a mutation run left alive, with its change and the reason it is left, as markdown.

    python benchmarks/mutation_survivors.py DIR [DIR ...] > benchmarks/results/mutation_survivors.md
    python benchmarks/mutation_survivors.py --names DIR    # their names only, one a line

DIR is a copy made by benchmarks/mutation_run.sh; its mutants/ folder holds mutmut's verdicts
(*.meta) and the mutated sources. A survivor's change is read from the mutated source (the
mutant's function beside the original), so no mutmut process is needed. Reasons come from
benchmarks/mutation_explained.tsv: one line per judged change, `function<TAB>change<TAB>reason`,
where change is the mutant's removed and added lines as printed here ("- old | + new"); a
survivor without one is listed as "not explained". The exit status is 1 if any survivor is not
explained.
"""

from __future__ import annotations

import ast
import collections
import difflib
import functools
import json
import re
import sys
from pathlib import Path

SURVIVED, NO_TESTS = 0, 33
EXPLAINED = Path(__file__).with_name("mutation_explained.tsv")


@functools.cache
def _functions(path: Path) -> dict[str, list[str]]:
    text = path.read_text()
    lines = text.splitlines()
    return {
        node.name: lines[node.lineno - 1 : node.end_lineno]
        for node in ast.walk(ast.parse(text))
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef)
    }


def change(folder: Path, name: str) -> tuple[str, str]:
    """(function, "- old | + new") of mutant `name` (module.x_function__mutmut_N)."""
    match = re.fullmatch(r"(.*?)\.(x[^.]*?)__mutmut_(\d+)", name)
    if match is None:
        raise ValueError(f"not a mutant name: {name!r}")
    module, function, number = match.groups()
    source = folder / "mutants" / (module.replace(".", "/") + ".py")
    if not source.exists():
        source = folder / "mutants" / module.replace(".", "/") / "__init__.py"
    found = _functions(source)
    original, mutant = f"{function}__mutmut_orig", f"{function}__mutmut_{number}"
    if original not in found or mutant not in found:
        return f"{module}.{function}", "(source not found)"
    old = [line.replace(original, "F") for line in found[original]]
    new = [line.replace(mutant, "F") for line in found[mutant]]
    parts = [
        line[0] + " " + line[1:].strip()
        for line in difflib.unified_diff(old, new, lineterm="", n=0)
        if line[:1] in "+-" and not line.startswith(("---", "+++"))
    ]
    return f"{module}.{function}", " | ".join(parts) or "(no line changed)"


def survivors(folder: Path) -> list[tuple[str, int]]:
    """(mutant name, exit code) of every survivor and "no tests" verdict in `folder`'s run."""
    found = []
    for meta in sorted((folder / "mutants").rglob("*.meta")):
        for name, code in json.loads(meta.read_text())["exit_code_by_key"].items():
            if code in (SURVIVED, NO_TESTS):
                found.append((name, code))
    return found


def explanations(path: Path = EXPLAINED) -> dict[tuple[str, str], str]:
    table = {}
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        if not line.strip() or line.startswith("#"):
            continue
        try:
            function, text, reason = line.split("\t")
        except ValueError:
            raise SystemExit(f"{path}:{number}: expected function<TAB>change<TAB>reason; got {line!r}") from None
        table[(function, text)] = reason
    return table


def _kind(reason: str) -> str:
    """A reason's kind: its words before the first colon ("equivalent", "slow test", ...)."""
    head = reason.split(":", 1)[0] if ":" in reason else reason
    head = re.sub(r" \(.*", "", head).strip("* ")
    return re.sub(r"^killed by .*", "killed by a test written after the verdict", head)


def main(folders: list[str]) -> int:
    reasons = explanations() if EXPLAINED.exists() else {}
    unexplained = 0
    rows: dict[str, list[str]] = {}
    kinds: collections.Counter[str] = collections.Counter()
    count = 0
    for folder in map(Path, folders):
        for name, code in survivors(folder):
            function, text = change(folder, name)
            reason = reasons.get((function, text))
            if reason is None:
                unexplained += 1
                reason = "**not explained**"
            kinds[_kind(reason)] += 1
            verdict = "no tests" if code == NO_TESTS else "survived"
            number = name.rsplit("_", 1)[-1]
            rows.setdefault(function, []).append(f"- {number} ({verdict}): `{text}`: {reason}")
            count += 1
    print(f"# Surviving mutants: {count}, {unexplained} not explained\n")
    if kinds:
        print("| reason | survivors |\n|---|---|")
        print("\n".join(f"| {kind} | {number} |" for kind, number in kinds.most_common()) + "\n")
    for function in sorted(rows):
        print(f"## {function}\n")
        print("\n".join(rows[function]) + "\n")
    return 1 if unexplained else 0


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    if sys.argv[1] == "--names":
        for folder in sys.argv[2:]:
            print("\n".join(name for name, _ in survivors(Path(folder))))
        sys.exit(0)
    sys.exit(main(sys.argv[1:]))
