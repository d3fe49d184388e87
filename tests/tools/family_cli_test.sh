#!/usr/bin/env bash
# End-to-end checks of the generated scenario families in the `spot` CLI:
# `spot generate` writes a world that `spot run` flies, refuses to overwrite
# without --force; `spot eval --family` groups records as family-<name> and
# records the family config; bad family options give exit status 2 and a
# one-line reason naming the option.
#   family_cli_test.sh path/to/spot
set -u
spot="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
source "$(dirname "$0")/cli_check.sh"

check generate 0 "wrote .*corner_017" -- "$spot" generate --family corner --world 17 --out "$work/g/c17.yaml"
grep -q "^name: corner_017$" "$work/g/c17.yaml" || { echo "FAIL generate: no name in the file"; fails=$((fails + 1)); }
check generate_exists 2 "--out: .*exists" -- "$spot" generate --family corner --world 17 --out "$work/g/c17.yaml"
check generate_force 0 "wrote" -- "$spot" generate --family corner --world 17 --out "$work/g/c17.yaml" --force
"$spot" generate --family corner --world 17 --world-seed 1 --out "$work/g/again.yaml" >/dev/null
cmp -s "$work/g/c17.yaml" "$work/g/again.yaml" || { echo "FAIL generate: not deterministic"; fails=$((fails + 1)); }
check run_generated 0 "corner_017 ego seed 3: (success|collision|timeout)" -- "$spot" run --scenario "$work/g/c17.yaml" \
  --method ego --seed 3 --out "$work/run"
check eval_family 0 "1 trials" -- "$spot" eval --family forest --worlds 1 --methods ego --no-pictures --quiet --out "$work/e"
grep -q '"scenario": "family-forest"' "$work/e/results.json" && grep -q '"world_seed": 1' "$work/e/results.json" \
  || { echo "FAIL eval_family: results.json lacks the family group or config"; fails=$((fails + 1)); }
check family_shard0 0 "1 trials" -- "$spot" eval --family corner --worlds 2 --methods ego --shard 0/2 --no-pictures --quiet --out "$work/s0"
check family_shard1 0 "1 trials" -- "$spot" eval --family corner --worlds 2 --methods ego --shard 1/2 --no-pictures --quiet --out "$work/s1"
check family_merge 0 "merged 2 shard\(s\), 2 trials" -- "$spot" merge "$work/s0/results.json" "$work/s1/results.json" --out "$work/m"

check generate_unknown 2 "--family: unknown family 'meadow'" -- "$spot" generate --family meadow --world 0 --out "$work/x.yaml"
check generate_bad_world 2 "--world:" -- "$spot" generate --family corner --world -2 --out "$work/x.yaml"
check generate_no_out 2 "--out:" -- "$spot" generate --family corner --world 0
check eval_unknown_family 2 "--family: unknown family 'meadow'" -- "$spot" eval --family street,meadow --quiet
check eval_worlds_zero 2 "--worlds:" -- "$spot" eval --family corner --worlds 0 --quiet
check eval_worlds_abc 2 "--worlds:" -- "$spot" eval --family corner --worlds abc --quiet
check eval_negative_world_seed 2 "--world-seed:" -- "$spot" eval --family all --world-seed -1 --quiet
check eval_worlds_without_family 2 "--worlds: needs --family" -- "$spot" eval --worlds 3 --quiet
check eval_family_twice 2 "--family: 'street' given twice" -- "$spot" eval --family all,street --quiet

echo "$pass passed, $fails failed"
[ "$fails" -eq 0 ]
