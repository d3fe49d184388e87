#!/usr/bin/env bash
# `spot eval --faults` end to end (tools/sim/faults.hpp): the presets listed,
# a short faulty run with its robustness counters, and bad fault values and
# files rejected with a one-line error naming the file, the key and what is
# wrong, exit status 2.
#   faults_cli_test.sh path/to/spot
set -u
spot="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
source "$(dirname "$0")/cli_check.sh"

check list 0 "servo_stick:severe +servo stuck from 2 s to the end" -- "$spot" eval --faults list
check list_nominal 0 "^  nominal " -- "$spot" eval --faults list
check help 0 "depth_invalid, pose_noise" -- "$spot" eval --help

cat >"$work/short.yaml" <<YAML
name: short
bounds: [-2, -3, 12, 3]
start: [0, 0, 1.2]
goal: [8, 0, 1.2]
time_limit: 6
dynamic:
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[5, 2.5], [5, -2.5]]
    speed: 1.0
    mode: pingpong
YAML
check run 0 "^faults drops:moderate,depth_invalid:mild: 0 planner exception\(s\), 0 non-finite output\(s\) in 0 trial\(s\)" -- \
  "$spot" eval --scenario "$work/short.yaml" --methods spot,ego --trials 1 --faults drops:moderate,depth_invalid:mild \
  --no-pictures --quiet --out "$work/run"
grep -q '"robustness"' "$work/run/results.json" && grep -q '"drop_probability": 0.15' "$work/run/results.json" \
  || { echo "FAIL run: results.json lacks the robustness counters or the faults config"; fails=$((fails + 1)); }
printf 'frames:\n  drop_probability: 0.1\nservo: {lag: 0.1}\n' >"$work/ok.yaml"
check file 0 "^faults .*ok.yaml: 0 planner exception" -- \
  "$spot" eval --scenario "$work/short.yaml" --methods spot --trials 1 --faults "$work/ok.yaml" --no-pictures --quiet --out "$work/file"

# Bad values: exit 2, one line naming the option (or file) and the key.
check no_level 2 "^spot: --faults: 'drops' needs a level" -- "$spot" eval --faults drops --quiet --out "$work/x"
check bad_level 2 "--faults: unknown level 'huge' of drops" -- "$spot" eval --faults drops:huge --quiet --out "$work/x"
check bad_name 2 "--faults: unknown fault 'gremlins'.*servo_stick" -- "$spot" eval --faults gremlins:mild --quiet --out "$work/x"
check missing_file 2 "nope.yaml: cannot open" -- "$spot" eval --faults "$work/nope.yaml" --quiet --out "$work/x"
printf 'frames:\n  drop_probability: 1.5\n' >"$work/range.yaml"
check out_of_range 2 "range.yaml: frames.drop_probability: .*1.5" -- "$spot" eval --faults "$work/range.yaml" --quiet --out "$work/x"
printf 'depth:\n  nosie: 0.1\n' >"$work/key.yaml"
check unknown_key 2 "key.yaml: depth.nosie: unknown key \(allowed: noise, holes, invalid\)" -- \
  "$spot" eval --faults "$work/key.yaml" --quiet --out "$work/x"
printf 'gremlins: {count: 3}\n' >"$work/section.yaml"
check unknown_section 2 "section.yaml: gremlins: unknown key" -- "$spot" eval --faults "$work/section.yaml" --quiet --out "$work/x"
printf 'pose:\n  jump: lots\n' >"$work/nan.yaml"
check not_a_number 2 "nan.yaml: pose.jump: " -- "$spot" eval --faults "$work/nan.yaml" --quiet --out "$work/x"
printf 'servo:\n  rate_scale: 0\n' >"$work/open.yaml"
check open_bound 2 "open.yaml: servo.rate_scale: must be > 0" -- "$spot" eval --faults "$work/open.yaml" --quiet --out "$work/x"
printf 'frames: [1, 2]\n' >"$work/seq.yaml"
check not_a_map 2 "seq.yaml: frames: expected a map" -- "$spot" eval --faults "$work/seq.yaml" --quiet --out "$work/x"
[ ! -e "$work/x" ] || { echo "FAIL bad faults: the output directory was created"; fails=$((fails + 1)); }

echo "$pass passed, $fails failed"
[ "$fails" -eq 0 ]
