#!/usr/bin/env bash
# End-to-end checks of `spot eval --camera-keep` (docs/model.md Y9), of the
# variant options `spot run` shares with it and of the planner options
# (--velocity-shrinkage, --obstacle-growth, --reallocation-iterations,
# --escape, --escape-time, --escape-enough): a short run with the variant
# records it in results.json's config; bad modes and bad --keep-* values
# give exit status 2 and a reason naming the field.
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

# spot run takes the same variant options as spot eval: SPOT with λ_v = 0
# flies SPOT*'s trial (with the default λ_v it does not: a different path).
check run_bad_region 2 "--jv-region: must be disk or visible \(got bogus\)" -- \
  "$spot" run --scenario corner --jv-region bogus --out "$work/r"
check run_bad_keep 2 "--camera-keep: must be off, approach or near" -- \
  "$spot" run --scenario corner --camera-keep bogus --out "$work/r"
"$spot" run --scenario corner --method spot --jv-weight 0 --out "$work/r0" | head -1 | sed 's/^corner spot //; s/, planner.*//' >"$work/spot0"
"$spot" run --scenario corner --method spot_star --out "$work/r1" | head -1 | sed 's/^corner spot_star //; s/, planner.*//' >"$work/star"
"$spot" run --scenario corner --method spot --out "$work/r2" | head -1 | sed 's/^corner spot //; s/, planner.*//' >"$work/spot"
check run_jv_weight_zero_is_spot_star 0 "" -- cmp "$work/spot0" "$work/star"
check run_default_differs 1 "" -- cmp -s "$work/spot" "$work/star"

# The planner options of every method (docs/model.md K9, O2, O5): bad
# values name the option; a run records them in results.json's config;
# --obstacle-growth changes the flight that the default flies (and 0, the
# default, does not).
check bad_shrinkage 2 "--velocity-shrinkage \(SimConfig.velocity_shrinkage\)" -- \
  "$spot" eval --velocity-shrinkage -1 --quiet --out "$work/x"
check bad_growth 2 "--obstacle-growth \(SimConfig.obstacle_growth\)" -- \
  "$spot" eval --obstacle-growth 11 --quiet --out "$work/x"
check bad_reallocation 2 "--reallocation-iterations \(SimConfig.reallocation_iterations\)" -- \
  "$spot" run --scenario corner --reallocation-iterations -2 --out "$work/r"
check options_run 0 "1 trials" -- "$spot" eval --family forest --worlds 1 --methods ego \
  --velocity-shrinkage 2 --obstacle-growth 0.3 --reallocation-iterations 15 --no-pictures --quiet \
  --out "$work/o"
check options_recorded 0 '"obstacle_growth": 0.3' -- grep '"obstacle_growth"' "$work/o/results.json"
"$spot" run --scenario corner --method ego --obstacle-growth 0.5 --out "$work/g1" | head -1 | sed 's/, planner.*//' >"$work/grown"
"$spot" run --scenario corner --method ego --obstacle-growth 0 --out "$work/g0" | head -1 | sed 's/, planner.*//' >"$work/zero"
"$spot" run --scenario corner --method ego --out "$work/g2" | head -1 | sed 's/, planner.*//' >"$work/default"
check growth_zero_is_default 0 "" -- cmp "$work/zero" "$work/default"
check growth_changes_the_flight 1 "" -- cmp -s "$work/grown" "$work/default"

# The escape manoeuvres (docs/model.md O11): bad values name the option;
# a run records them; EGO's trial in the corridors_020 world of world seed
# 1001 (seed 1021) collides with a pedestrian without them (--escape 0) and
# arrives with them, and the default is --escape 12 --escape-time 1
# --escape-enough 0.6 --escape-trigger -0.2. (EGO, not SPOT: SPOT's flights
# differ between the release and the sanitizer builds, see golden_test.cpp.)
check bad_escape 2 "--escape \(SimConfig.escape_directions\)" -- \
  "$spot" eval --escape 65 --quiet --out "$work/x"
check bad_escape_time 2 "--escape-time \(SimConfig.escape_time\)" -- \
  "$spot" run --scenario corner --escape 8 --escape-time -1 --out "$work/r"
check bad_escape_enough 2 "--escape-enough \(SimConfig.escape_enough\)" -- \
  "$spot" run --scenario corner --escape 8 --escape-enough -1 --out "$work/r"
check escape_recorded 0 '"escape_directions": 8' -- sh -c \
  "'$spot' eval --family forest --worlds 1 --methods ego --escape 8 --escape-time 0.8 --no-pictures --quiet --out '$work/esc' >/dev/null && grep '\"escape_directions\"' '$work/esc/results.json'"
"$spot" generate --family corridors --world 20 --world-seed 1001 --out "$work/c20.yaml" >/dev/null
check escape_off_collides 0 "collision" -- \
  "$spot" run --scenario "$work/c20.yaml" --method ego --seed 1021 --escape 0 --out "$work/s0"
"$spot" run --scenario "$work/c20.yaml" --method ego --seed 1021 --out "$work/s2" | head -1 | sed 's/, planner.*//' >"$work/esc_default"
check escape_default_arrives 0 "success" -- cat "$work/esc_default"
"$spot" run --scenario "$work/c20.yaml" --method ego --seed 1021 --escape 12 --escape-time 1 \
  --escape-enough 0.6 --escape-trigger -0.2 --out "$work/s3" | head -1 | sed 's/, planner.*//' >"$work/esc_explicit"
check escape_default_is_12 0 "" -- cmp "$work/esc_explicit" "$work/esc_default"

echo "$pass passed, $fails failed"
[ "$fails" -eq 0 ]
