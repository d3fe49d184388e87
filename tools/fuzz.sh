#!/usr/bin/env bash
# One bounded libFuzzer run of a fuzz target (ctest fuzz.<target>, the fuzz
# preset; docs/testing.md, "Fuzzing"):
#   tools/fuzz.sh BINARY TARGET FUZZ_DIR [SECONDS] [ARTIFACT_DIR]
# Fixed seed, a read-write copy of the seed corpus in a temporary directory
# (the tree stays untouched), the target's regressions replayed first
# (read-only), memory and per-input time limits. SPOT_FUZZ_SECONDS overrides
# SECONDS (longer runs). A crash, leak, UB report, timeout or out-of-memory
# fails the run and leaves the input in ARTIFACT_DIR (default: the current
# directory) as <target>-crash-<sha1> etc.
set -euo pipefail
binary=$1 target=$2 dir=$3
seconds=${SPOT_FUZZ_SECONDS:-${4:-25}}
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
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-2} OMP_WAIT_POLICY=PASSIVE
exec "$binary" -seed=1 -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=1024 \
  -timeout=20 -max_len=8192 -print_final_stats=1 "${dict[@]}" \
  -artifact_prefix="$artifacts/$target-" "${inputs[@]}"
