#!/usr/bin/env bash
# Runs every evaluation that docs/results.md reports, then regenerates it:
#   1. the shipped scenarios and their paper-faithful variants, the four
#      methods and the omni reference, 10 trials each (seeds 1…10);
#   2. the default family sweep: 4 families × 50 worlds (world seed 1);
#   3. the range sweep: 4, 6, 8, 10 m, 4 families × 10 worlds (world seed
#      1000, other worlds than the family sweep's).
# About 15 minutes on 2 quiet cores. Outputs in out/results/ (override:
# OUT=dir). Deterministic: the same commit gives the same numbers anywhere.
#   tools/results_sweep.sh            all, then docs/results.md
#   tools/results_sweep.sh doc        only regenerate docs/results.md
set -euo pipefail
cd "$(dirname "$0")/.."
out=${OUT:-out/results}
spot=build/release/tools/spot
methods=spot,spot_star,ego,aasa,omni
if [ "${1:-}" != doc ]; then
  cmake --preset release >/dev/null
  cmake --build --preset release --target spot_cli
  scen=()
  for s in street corner museum forest street_patrol museum_patrol corner_near; do scen+=(--scenario "$s"); done
  "$spot" eval "${scen[@]}" --methods "$methods" --trials 10 --out "$out/eval" --quiet
  "$spot" eval --family all --worlds 50 --world-seed 1 --methods "$methods" --out "$out/families" --quiet
  for r in 4 6 8 10; do
    "$spot" eval --family all --worlds 10 --world-seed 1000 --methods spot,spot_star,ego,aasa --range "$r" \
      --no-pictures --out "$out/range/r$r" --quiet
  done
fi
/usr/bin/python3 tools/results_doc.py --eval "$out/eval" --families "$out/families" --range "$out/range" \
  --command "tools/results_sweep.sh   # spot eval runs into $out/, then this page"
