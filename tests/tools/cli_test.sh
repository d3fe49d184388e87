#!/usr/bin/env bash
# End-to-end checks of the `spot` CLI: outputs exist and bad input gives a
# one-line reason naming the file and key with exit status 2.
#   cli_test.sh path/to/spot
set -u
spot="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
source "$(dirname "$0")/cli_check.sh"

# A 24x20 grid of 0.2 as .npy (float32), written with printf.
python_free_npy() {
  local f="$1"
  local header="{'descr': '<f4', 'fortran_order': False, 'shape': (20, 24), }"
  local pad=$(( (64 - (10 + ${#header} + 1) % 64) % 64 ))
  local len=$(( ${#header} + pad + 1 ))
  {
    printf '\x93NUMPY\x01\x00'
    printf "\\x$(printf %02x $((len & 255)))\\x$(printf %02x $((len >> 8)))"
    printf '%s' "$header"; printf "%${pad}s" ""; printf '\n'
    for _ in $(seq 480); do printf '\xcd\xcc\x4c\x3e'; done   # 0.2f
  } >"$f"
}
python_free_npy "$work/mp.npy"
cat >"$work/traj.yaml" <<YAML
knot_span: 0.24
control_points: [[0.5,1,1.2],[0.7,1,1.2],[0.9,1,1.2],[1.1,1,1.2],[1.3,1.1,1.2],[1.5,1.2,1.2],[1.7,1.3,1.2],[1.9,1.4,1.2],[2.1,1.5,1.2],[2.3,1.6,1.2],[2.5,1.7,1.2],[2.7,1.8,1.2],[2.9,1.9,1.2],[3.1,2.0,1.2],[3.3,2.1,1.2]]
YAML
cat >"$work/obs.yaml" <<YAML
obstacles:
  - {position: [2.0, 2.5], velocity: [0.0, -1.0], covariance: [0.01, 0.0, 0.01], age: 0.0}
YAML

check info 0 "simd target" -- "$spot" info
check demo 0 "picture" -- "$spot" demo belief --steps 5 --size 64 --out "$work/demo"
[ -s "$work/demo/belief_demo.png" ] || { echo "FAIL demo: no picture"; fails=$((fails + 1)); }
check urgency 0 "U_r\[0\]" -- "$spot" kernels urgency --grid "$work/mp.npy" --origin 0 0 --resolution 0.2 \
  --trajectory "$work/traj.yaml" --obstacles "$work/obs.yaml" --out "$work/k"
[ -s "$work/k/urgency_potential.npy" ] && [ -s "$work/k/urgency.json" ] || { echo "FAIL urgency: outputs missing"; fails=$((fails + 1)); }
check diffuse 0 "diffused" -- "$spot" kernels diffuse --grid "$work/mp.npy" --resolution 0.2 --out "$work/d"

# Bad inputs: exit 2, one line naming the file and the key.
check missing_grid 2 "nope.npy" -- "$spot" kernels diffuse --grid "$work/nope.npy"
printf 'not numpy' >"$work/bad.npy"
check bad_grid 2 "bad.npy: not a .npy" -- "$spot" kernels diffuse --grid "$work/bad.npy"
# Found by fuzzing (tests/fuzz/regressions/npy): a float64 beyond float32's range.
check f8_beyond_float32 2 "f8_beyond_float_range.npy: value out of float32 range at row 0, column 1" -- \
  "$spot" kernels diffuse --grid "$(dirname "$0")/../fuzz/regressions/npy/f8_beyond_float_range.npy"
printf 'knot_span: -1\ncontrol_points: [[0,0,0],[1,0,0],[2,0,0],[3,0,0]]\n' >"$work/t1.yaml"
check bad_knot_span 2 "t1.yaml: knot_span" -- "$spot" kernels urgency --grid "$work/mp.npy" --trajectory "$work/t1.yaml"
printf 'knot_span: 0.2\ncontrol_points: [[0,0,0],[1,0,.nan],[2,0,0],[3,0,0]]\n' >"$work/t2.yaml"
check nan_control_point 2 "t2.yaml: control_points\[1\]\[2\]" -- "$spot" kernels urgency --grid "$work/mp.npy" --trajectory "$work/t2.yaml"
printf 'knot_span: 0.2\ncontrol_points: [[0,0,0],[1,0,0],[2,0,0],[3,0,0]]\nspeed: 3\n' >"$work/t3.yaml"
check unknown_key 2 "t3.yaml: speed: unknown key" -- "$spot" kernels urgency --grid "$work/mp.npy" --trajectory "$work/t3.yaml"
check horizon 2 "horizon|t_min" -- "$spot" kernels urgency --grid "$work/mp.npy" --trajectory "$work/traj.yaml" --horizon 0.05
check bad_steps 2 "steps" -- "$spot" demo belief --steps 0

# The simulator: one short trial, two shards merged, and bad input.
write_short_scenario "$work/short.yaml"
check run 0 "short spot seed 4: (success|collision|timeout)" -- "$spot" run --scenario "$work/short.yaml" --method spot --seed 4 \
  --out "$work/run" --trace "$work/run/trace.csv"
[ -s "$work/run/short_spot_4.json" ] && [ -s "$work/run/short_spot_4.png" ] && [ "$(wc -l <"$work/run/trace.csv")" -gt 10 ] \
  || { echo "FAIL run: outputs missing"; fails=$((fails + 1)); }
check shard0 0 "2 trials" -- "$spot" eval --scenario "$work/short.yaml" --methods spot,ego --trials 2 --shard 0/2 --out "$work/s0" --quiet
check shard1 0 "2 trials" -- "$spot" eval --scenario "$work/short.yaml" --methods spot,ego --trials 2 --shard 1/2 --out "$work/s1" --quiet
check merge 0 "merged 2 shard\(s\), 4 trials" -- "$spot" merge "$work/s0/results.json" "$work/s1/results.json" --out "$work/m"
grep -q '"trials": 2' "$work/m/results.json" && [ -s "$work/m/results.csv" ] && [ -s "$work/m/report.md" ] && [ -s "$work/m/short_bound.png" ] \
  || { echo "FAIL merge: merged results lack 2 trials per method"; fails=$((fails + 1)); }
check merge_duplicate 2 "s0/results.json|twice|duplicate" -- "$spot" merge "$work/s0/results.json" "$work/s0/results.json" --out "$work/m2"
check eval_list_metrics 0 '"label": "lead time s"' -- "$spot" eval --list-metrics
check eval_unknown_scenario 2 "nope" -- "$spot" eval --scenario nope --quiet
check eval_bad_methods 2 "--methods: unknown method 'rrt'" -- "$spot" eval --methods spot,rrt --quiet
check eval_bad_shard 2 "--shard" -- "$spot" eval --shard 3/2 --quiet
check eval_bad_range 2 "--range" -- "$spot" eval --range 0.1 --quiet
check run_omni_range 0 "short omni seed 1: .*possible" -- "$spot" run --scenario "$work/short.yaml" --method omni --seed 1 \
  --range 8 --out "$work/omni"
check eval_bound 0 "possible lead s" -- "$spot" eval --scenario "$work/short.yaml" --methods spot,ego --trials 1 --out "$work/b" --quiet
grep -q '"lead_possible_s"' "$work/b/results.json" && grep -q '"verdicts"' "$work/b/results.json" && [ -s "$work/b/short_bound.png" ] \
  || { echo "FAIL eval_bound: bound keys or picture missing"; fails=$((fails + 1)); }
check eval_no_bound 0 "1 trials|2 trials" -- "$spot" eval --scenario "$work/short.yaml" --methods ego --trials 1 --no-bound \
  --out "$work/nb" --quiet
grep -q '"opportunity_bound": false' "$work/nb/results.json" && grep -q '"lead_possible_s": null' "$work/nb/results.json" \
  || { echo "FAIL eval_no_bound: the bound was computed"; fails=$((fails + 1)); }
sed 's/speed: 1.0/speed: -1/' "$work/short.yaml" >"$work/neg.yaml"
check scenario_bad_speed 2 "neg.yaml: dynamic\[0\].speed" -- "$spot" run --scenario "$work/neg.yaml"
sed 's/goal: \[8, 0, 1.2\]/goal: [3.5, 2, 1.2]/' "$work/short.yaml" >"$work/goal.yaml"
check scenario_goal_in_box 2 "goal.yaml: goal" -- "$spot" run --scenario "$work/goal.yaml"
# Found by fuzzing (tests/fuzz/regressions/scenario): a sequence as a map's key.
sed 's/max: \[4, 3, 2.5\]/max:, [4, 3, 2.5]/' "$work/short.yaml" >"$work/seqkey.yaml"
check scenario_sequence_key 2 "seqkey.yaml: .*a key is a sequence or map" -- "$spot" run --scenario "$work/seqkey.yaml"

printf 'x' >"$work/afile"
check eval_out_is_a_file 2 "--out: cannot create" -- "$spot" eval --scenario "$work/short.yaml" --trials 1 --out "$work/afile/sub" --quiet
check profile_out_is_a_file 2 "--out: cannot create" -- "$spot" profile --scenario corner --time 1 --no-scaling --out "$work/afile/sub" --quiet

echo "$pass passed, $fails failed"
[ "$fails" -eq 0 ]
