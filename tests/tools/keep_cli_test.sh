#!/usr/bin/env bash
# End-to-end checks of `spot eval --camera-keep` (docs/model.md Y9): a short
# run with the variant records it in results.json's config; bad modes and
# bad --keep-* values give exit status 2 and a reason naming the field.
#   keep_cli_test.sh path/to/spot
set -u
spot="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
source "$(dirname "$0")/cli_check.sh"

check keep_bad_mode 2 "--camera-keep: must be off, approach or near \(got bogus\)" -- \
  "$spot" eval --camera-keep bogus --quiet --out "$work/x"
check keep_bad_weight 2 "PlannerParams.keep.weight" -- \
  "$spot" eval --camera-keep near --keep-weight -1 --quiet --out "$work/x"
check keep_bad_distance 2 "PlannerParams.keep.distance" -- \
  "$spot" eval --camera-keep near --keep-distance 0 --quiet --out "$work/x"
check keep_bad_horizon 2 "PlannerParams.keep.horizon" -- \
  "$spot" eval --camera-keep approach --keep-horizon -1 --quiet --out "$work/x"
check keep_run 0 "1 trials" -- "$spot" eval --family forest --worlds 1 --methods spot --camera-keep near \
  --no-pictures --quiet --out "$work/e"
check keep_recorded 0 '"mode": "near"' -- grep -A6 '"camera_keep"' "$work/e/results.json"

echo "$pass passed, $fails failed"
[ "$fails" -eq 0 ]
