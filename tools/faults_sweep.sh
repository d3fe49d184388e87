#!/usr/bin/env bash
# The fault sweep of docs/results.md ("Faults"): every fault preset of
# `spot eval --faults` at mild, moderate and severe, and nominal (--faults
# nominal: no fault, the robustness counters recorded), for SPOT and EGO on
# the four shipped scenarios, TRIALS trials each (seeds 1…TRIALS, the same
# worlds, seeds and fault realizations for both methods). Then writes the
# Faults section of docs/results.md (tools/results_doc.py --faults; with
# OUT/eval present the whole page is regenerated, otherwise only that
# section is replaced and the rest of the page is kept).
# 43 evaluations × 4 scenarios × 2 methods × TRIALS trials: with TRIALS=5
# 1720 trials, ~8 min on 2 quiet cores. Deterministic.
#   tools/faults_sweep.sh            run the sweep into out/results/faults, then the page
#   tools/faults_sweep.sh doc        only regenerate docs/results.md
# Environment: OUT (default out/results), TRIALS (default 5), JOBS (default 0 = all cores),
# SPOT (a spot binary to use as is; default: build/release/tools/spot, built first),
# RESUME=1 (skip the runs whose results.json exists: an interrupted sweep goes on).
# The moderate level runs first (the targets are at moderate).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${OUT:-out/results}
trials=${TRIALS:-5}
jobs=${JOBS:-0}
spot=${SPOT:-build/release/tools/spot}
faults="drops bursts latency depth_noise depth_holes depth_invalid pose_noise pose_jump missed_detections
false_positives detection_noise replan_jitter servo_lag servo_stick"
if [ "${1:-}" != doc ]; then
  if [ -z "${SPOT:-}" ]; then
    cmake --preset release >/dev/null
    cmake --build --preset release --target spot_cli
  fi
  run() {  # run NAME FAULTS
    if [ "${RESUME:-0}" = 1 ] && [ -s "$out/faults/$1/results.json" ]; then echo "$1: kept"; return; fi
    "$spot" eval --methods spot,ego --trials "$trials" --faults "$2" --jobs "$jobs" --no-pictures --quiet \
      --out "$out/faults/$1" >"$out/faults/$1.log"
    echo "$1: $(grep '^faults' "$out/faults/$1.log")"
  }
  mkdir -p "$out/faults"
  start=$(date +%s)
  run nominal nominal
  for level in moderate mild severe; do
    for f in $faults; do run "${f}_$level" "$f:$level"; done
  done
  echo "fault sweep: $(( $(date +%s) - start )) s wall"
fi
args=(--faults "$out/faults" --spot "$spot")
if [ -d "$out/eval" ]; then
  args+=(--eval "$out/eval")
  [ -d "$out/families" ] && args+=(--families "$out/families")
  [ -d "$out/range" ] && args+=(--range "$out/range")
  args+=(--command "tools/results_sweep.sh; tools/faults_sweep.sh   # spot eval runs into $out/, then this page")
fi
/usr/bin/python3 tools/results_doc.py "${args[@]}"
