#!/usr/bin/env bash
# Test chosen survivors of a mutation run outside mutmut, against the tests at HEAD, in an
# environment the run cannot have: joblib's process workers on (run A turns them off, see
# mutation_run.sh). Each mutant is switched on by its name (MUTANT_UNDER_TEST), as mutmut does.
#
#   bash benchmarks/mutation_screen.sh DIR REGEX TEST... > benchmarks/results/mutation_screen.txt
#
# DIR: a copy made by mutation_run.sh; REGEX: which of its survivors (mutant names); TEST: the
# pytest arguments. Prints one line per mutant: "killed NAME" or "survived NAME", then a count.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
dir="$(cd "$1" && pwd)" pattern="$2"
shift 2
python="${PYTHON:-python}"
screen="$(mktemp -d)"
trap 'rm -rf "$screen"' EXIT
ln -s "$dir/mutants/lynx_qp" "$screen/lynx_qp"
git -C "$here" archive HEAD tests examples tasks README.md pyproject.toml | tar -x -C "$screen"
cd "$screen"
env -u JOBLIB_MULTIPROCESSING MUTANT_UNDER_TEST=none "$python" -m pytest -q -x -p no:cacheprovider "$@" > /dev/null \
    || { echo "screen: the tests fail with no mutant on; nothing screened" >&2; exit 1; }
killed=0 survived=0
names="$("$python" "$here/benchmarks/mutation_survivors.py" --names "$dir" | grep -E "$pattern" || true)"
for name in $names; do
    if env -u JOBLIB_MULTIPROCESSING MUTANT_UNDER_TEST="$name" "$python" -m pytest -q -x -p no:cacheprovider "$@" > /dev/null 2>&1; then
        echo "survived $name"; survived=$((survived + 1))
    else
        echo "killed $name"; killed=$((killed + 1))
    fi
done
echo "screened $((killed + survived)): $killed killed, $survived survived"
