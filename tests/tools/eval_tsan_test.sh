#!/usr/bin/env bash
# A short closed-loop evaluation under ThreadSanitizer (ctest sim.eval_tsan,
# label tsan, the tsan preset only; docs/testing.md, "ThreadSanitizer"):
# `spot eval --trials 1` on its default scenarios and methods, two trials at a
# time (tools/sim/evaluate.cc's thread pool), each planner's OpenMP loops
# inside. A data race makes ThreadSanitizer exit non-zero (halt_on_error=1 in
# the preset's TSAN_OPTIONS), which fails the test.
#   eval_tsan_test.sh SPOT_BINARY
set -uo pipefail
spot="$1"
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
if ! "$spot" eval --trials 1 --jobs 2 --out "$work/eval" >"$work/log" 2>&1; then
  echo "FAIL spot eval --trials 1 exited non-zero"; cat "$work/log"; exit 1
fi
[ -s "$work/eval/results.json" ] || { echo "FAIL no results.json"; exit 1; }
echo "ok   spot eval --trials 1 under ThreadSanitizer"
