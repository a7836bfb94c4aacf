#!/usr/bin/env bash
# Mutation testing of the whole package in two runs, each in its own copy of this checkout
# (benchmarks/results/mutation.md says why two and what each covers):
#   A: every file without a compiled kernel, kernels compiled (pyproject.toml's [tool.mutmut]);
#   B: the files holding kernels, run as plain Python (NUMBA_DISABLE_JIT=1), their own tests.
#
#   bash benchmarks/mutation_run.sh prepare A|B DIR   # copy the committed tree (git archive) to DIR
#   bash benchmarks/mutation_run.sh sync DIR          # bring DIR's code and tests up to HEAD: mutmut
#                                                     # re-tests the mutants of changed functions
#   bash benchmarks/mutation_run.sh run DIR           # mutmut run (resumes where it stopped)
#   bash benchmarks/mutation_run.sh fast DIR SECONDS  # stage 1: test with the tests under SECONDS
#                                                     # each only (mutmut's test map is cut)
#   bash benchmarks/mutation_run.sh whole DIR         # stage 2: the whole test map back
#   bash benchmarks/mutation_run.sh rerun DIR [REGEX] # re-test every survivor (or those whose
#                                                     # name matches REGEX) and all untested
#   bash benchmarks/mutation_run.sh results DIR       # every mutant and its status (raw output)
#
# mutmut keeps each verdict in DIR/mutants/, so a stopped run resumes; DIR/TREE_COMMIT names
# the commit the copy's code and tests are at.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
mutmut="${MUTMUT:-mutmut}"

B_CONFIG='[tool.mutmut]
source_paths = ["lynx_qp"]
only_mutate = [
    "lynx_qp/sim_kernels.py", "lynx_qp/kinematics.py", "lynx_qp/ik.py", "lynx_qp/qp/controller.py",
    "lynx_qp/qp/limits.py", "lynx_qp/linalg.py", "lynx_qp/poses.py", "lynx_qp/qp/boxqp.py",
    "lynx_qp/qp/tasks.py",
]
also_copy = ["README.md", "examples/", "tasks/"]
# the heaviest tests as plain Python (20-60 s each) are left to run A
pytest_add_cli_args = ["-p", "no:cacheprovider", "-W", "ignore", "-k", "not reaches_99_percent and not 100000_random_box_qps and not every_readme_python_block and not 5_and_7_joint_test_arms and not qp_keeps_the_files_limits and not seven_joint_self_motion"]
pytest_add_cli_args_test_selection = [
    "tests/test_kinematics.py", "tests/test_mutants_kinematics.py", "tests/test_mutants_qp.py",
    "tests/test_mutants_rest.py", "tests/test_qp.py", "tests/test_qp_behaviour.py", "tests/test_boxqp.py",
    "tests/test_fast_path.py", "tests/test_ik.py", "tests/test_limits_hold.py", "tests/test_guide.py",
    "tests/test_velocity.py", "tests/test_lynx.py", "tests/test_singularity.py", "tests/test_robots.py",
    "tests/test_any_arm.py", "tests/test_errors.py", "tests/test_hardening.py", "tests/test_user_extensions.py",
    "tests/test_controllers_parts.py", "tests/test_rollout.py", "tests/test_summary_parts.py",
    "tests/test_refs_and_plants.py",
]'

kind_of() { cat "$1/RUN_KIND"; }

a_copy() {  # $1 $2: the command and DIR; DIR must be a copy made by `prepare` whose run has begun
    [ -f "$2/RUN_KIND" ] && [ -d "$2/mutants" ] \
        || { echo "$1: $2 is not a copy made by 'prepare' that has run (no RUN_KIND or mutants/)" >&2; exit 2; }
}

write_b_config() {  # DIR's pyproject.toml with run B's [tool.mutmut] table in place of A's
    python3 - "$1/pyproject.toml" "$B_CONFIG" <<'EOF'
import re, sys
path, config = sys.argv[1], sys.argv[2]
text = open(path).read()
start = text.index("\n[tool.mutmut]\n") + 1  # the table, not a comment naming it
following = re.search(r"\n\[", text[start + 1 :])
end = start + 1 + following.start() + 1 if following else len(text)
open(path, "w").write(text[:start] + config + "\n" + ("\n" + text[end:] if following else ""))
EOF
}

environment() {  # the run's environment: B runs the kernels as Python
    if [ "$(kind_of "$1")" = B ]; then echo "NUMBA_DISABLE_JIT=1 JOBLIB_MULTIPROCESSING=0"; else echo "JOBLIB_MULTIPROCESSING=0"; fi
}

case "${1:-}" in
prepare)
    kind="$2" dir="$3"
    [ "$kind" = A ] || [ "$kind" = B ] || { echo "prepare: the run is A or B; got $kind" >&2; exit 2; }
    [ ! -e "$dir" ] || { echo "prepare: $dir exists; choose a new folder" >&2; exit 2; }
    mkdir -p "$dir"
    git -C "$here" archive HEAD | tar -x -C "$dir"
    git -C "$here" rev-parse HEAD > "$dir/TREE_COMMIT"
    echo "$kind" > "$dir/RUN_KIND"
    [ "$kind" = A ] || write_b_config "$dir"
    ;;
sync)
    dir="$2"
    # code, tests and data; never pyproject.toml (the copy's mutmut configuration stays)
    tmp="$(mktemp -d)"
    git -C "$here" archive HEAD lynx_qp tests README.md examples tasks | tar -x -C "$tmp"
    for part in lynx_qp tests examples tasks; do
        rm -rf "${dir:?}/$part" && cp -r "$tmp/$part" "$dir/$part"
    done
    cp "$tmp/README.md" "$dir/README.md"
    rm -rf "$tmp"
    git -C "$here" rev-parse HEAD > "$dir/TREE_COMMIT"
    # mutmut 3.8.1's incremental stats after a sync lost most of its test map (4,673 mutants then
    # read "no tests"): collect the stats afresh, and re-test what that verdict was given to.
    # Without the stats file mutmut has no configuration to compare with, so B's table (its test
    # selection may have grown) is rewritten without resetting the verdicts kept.
    rm -f "$dir/mutants/mutmut-stats.json" "$dir/mutants/mutmut-stats.whole.json"
    [ "$(kind_of "$dir")" = A ] || write_b_config "$dir"
    python3 - "$dir/mutants" <<'EOF'
import json, pathlib, sys
for meta in pathlib.Path(sys.argv[1]).rglob("*.meta"):
    data = json.loads(meta.read_text())
    codes = data["exit_code_by_key"]
    if 33 in codes.values():  # 33: "no tests"
        data["exit_code_by_key"] = {key: (None if code == 33 else code) for key, code in codes.items()}
        meta.write_text(json.dumps(data, indent=4))
EOF
    ;;
run)
    dir="$2"
    cd "$dir" && env $(environment "$dir") "$mutmut" run --max-children 2
    ;;
fast)
    dir="$2" seconds="${3:-}"
    a_copy fast "$dir"
    [ -f "$dir/mutants/mutmut-stats.json" ] || { echo "fast: $dir has no test map yet; run it first" >&2; exit 2; }
    python3 -c 'import math, sys; x = float(sys.argv[1]); sys.exit(not (math.isfinite(x) and x > 0))' "$seconds" 2>/dev/null \
        || { echo "fast: SECONDS must be a number of seconds above 0; got '$seconds'" >&2; exit 2; }
    # A killed mutant costs the tests run until the first failure, a survivor all its tests; as
    # plain Python (run B) a few dozen scenario tests take 0.5-10 s each. Stage 1 tests each
    # mutant with the quick tests only; after `whole`, `rerun` tests its survivors with all of
    # them. A stage-1 verdict can be "survived" wrongly, never "killed". The map is kept beside.
    python3 - "$dir/mutants" "$seconds" <<'EOF'
import json, pathlib, sys
folder, limit = pathlib.Path(sys.argv[1]), float(sys.argv[2])
stats, whole = folder / "mutmut-stats.json", folder / "mutmut-stats.whole.json"
if not whole.exists():
    whole.write_text(stats.read_text())
data, full = json.loads(stats.read_text()), json.loads(whole.read_text())
durations = data["duration_by_test"]
data["tests_by_mangled_function_name"] = {
    name: [test for test in tests if durations.get(test, 0.0) < limit]
    for name, tests in full["tests_by_mangled_function_name"].items()
}
stats.write_text(json.dumps(data))
slow = sorted(test for test, seconds in durations.items() if seconds >= limit)
(folder / "slow_tests.txt").write_text("".join(f"{durations[test]:.2f} s  {test}\n" for test in slow))
print(f"fast: {len(slow)} of {len(durations)} tests take {limit} s or more; stage 1 leaves them out")
EOF
    ;;
whole)
    dir="$2"
    a_copy whole "$dir"
    [ -f "$dir/mutants/mutmut-stats.whole.json" ] || { echo "whole: $dir's test map was not cut by 'fast'; nothing to put back" >&2; exit 2; }
    # stage 2: the whole test map back, merged with what stats phases since `fast` have added
    python3 - "$dir/mutants" <<'EOF'
import json, pathlib, sys
folder = pathlib.Path(sys.argv[1])
stats, whole = folder / "mutmut-stats.json", folder / "mutmut-stats.whole.json"
data = json.loads(stats.read_text())
cut, full = data["tests_by_mangled_function_name"], json.loads(whole.read_text())["tests_by_mangled_function_name"]
data["tests_by_mangled_function_name"] = {
    name: sorted(set(full.get(name, [])) | set(cut.get(name, []))) for name in full.keys() | cut.keys()
}
stats.write_text(json.dumps(data))
whole.unlink()
EOF
    ;;
rerun)
    dir="$2" pattern="${3:-.}"
    a_copy rerun "$dir"
    python3 -c 'import re, sys; re.compile(sys.argv[1])' "$pattern" 2>/dev/null \
        || { echo "rerun: REGEX is not a Python regular expression: '${pattern:0:80}'" >&2; exit 2; }
    # survivors (and "no tests") whose name matches PATTERN back to untested; then one run tests
    # them against the current tests (and the map in place: see fast/whole), together with
    # anything a sync left untested, after a single stats phase
    python3 - "$dir/mutants" "$pattern" <<'EOF'
import json, pathlib, re, sys
folder, pattern = pathlib.Path(sys.argv[1]), re.compile(sys.argv[2])
for meta in folder.rglob("*.meta"):
    data = json.loads(meta.read_text())
    codes = data["exit_code_by_key"]
    again = {key for key, code in codes.items() if code in (0, 33) and pattern.search(key)}
    if again:  # 0: survived, 33: no tests
        data["exit_code_by_key"] = {key: (None if key in again else code) for key, code in codes.items()}
        meta.write_text(json.dumps(data, indent=4))
EOF
    cd "$dir" && env $(environment "$dir") "$mutmut" run --max-children 2
    ;;
results)
    cd "$2" && "$mutmut" results --all true
    ;;
*)
    sed -n '2,18p' "$0" >&2
    exit 2
    ;;
esac
