#!/usr/bin/env bash
# One bounded libFuzzer run of a fuzz target (ctest fuzz.<target>, the fuzz
# preset; docs/testing.md, "Fuzzing"):
#   tools/fuzz.sh BINARY TARGET FUZZ_DIR [RUNS] [ARTIFACT_DIR]
# Reproducible: a fixed seed, a fixed number of inputs (RUNS, not a time),
# one OpenMP thread (spin loops in worker threads would make the coverage
# feedback, and so the inputs tried, depend on timing), and targets that are
# functions of their input (fuzz_planner_step fixes the planner's wall-time
# budgets). So a CI run tries exactly the inputs a local run with the same
# RUNS tried, and a crash it finds replays anywhere. SPOT_FUZZ_RUNS overrides
# RUNS (longer runs: also set SPOT_FUZZ_SEED for other inputs);
# SPOT_FUZZ_MAX_SECONDS (default 600) bounds the time whatever RUNS is.
# A read-write copy of the seed corpus in a temporary directory (the tree
# stays untouched), the target's regressions replayed first (read-only),
# memory and per-input time limits. A crash, leak, UB report, timeout or
# out-of-memory fails the run and leaves the input in ARTIFACT_DIR (default:
# the current directory) as <target>-crash-<sha1> etc.
set -euo pipefail
binary=$1 target=$2 dir=$3
runs=${SPOT_FUZZ_RUNS:-${4:-1000}}
artifacts=${5:-$PWD}
mkdir -p "$artifacts"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir "$tmp/corpus"
cp -r "$dir/corpus/$target/." "$tmp/corpus/"
inputs=("$tmp/corpus")
[ -d "$dir/regressions/$target" ] && inputs+=("$dir/regressions/$target")
dict=()
[ -f "$dir/$target.dict" ] && dict=("-dict=$dir/$target.dict")
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE
exec "$binary" -seed="${SPOT_FUZZ_SEED:-1}" -runs="$runs" \
  -max_total_time="${SPOT_FUZZ_MAX_SECONDS:-600}" -rss_limit_mb=2048 -malloc_limit_mb=1024 \
  -timeout=20 -max_len=8192 -print_final_stats=1 "${dict[@]}" \
  -artifact_prefix="$artifacts/$target-" "${inputs[@]}"
