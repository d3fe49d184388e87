#!/usr/bin/env bash
# Pins the behaviour of the default evaluation: `spot eval` on its embedded
# defaults (four shipped scenarios x spot, spot_star, ego, aasa x 10 trials,
# seed 1) must give the digest in tests/sim/golden/default_eval.sha256
# (tools/eval_digest.py: every deterministic number of results.json, the
# planner timings and the build left out). When behaviour changes on purpose,
# regenerate it with
#   build/release/tools/spot eval --out /tmp/e && tools/eval_digest.py /tmp/e/results.json \
#     > tests/sim/golden/default_eval.sha256
# and say why in the commit. Release builds only: GCC's FMA contraction makes
# SPOT's numbers depend on the optimisation level (see golden_test.cpp).
#   eval_digest_test.sh SPOT_BINARY SOURCE_DIR
set -uo pipefail
spot="$1"; src="$2"
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
if ! "$spot" eval --out "$work/eval" >"$work/log" 2>&1; then
  echo "FAIL spot eval exited $?"; cat "$work/log"; exit 1
fi
got=$(/usr/bin/python3 "$src/tools/eval_digest.py" "$work/eval/results.json") || exit 1
want=$(cat "$src/tests/sim/golden/default_eval.sha256")
if [ "$got" != "$want" ]; then
  echo "FAIL default evaluation digest $got, pinned $want (behaviour changed)"; exit 1
fi
echo "ok   default evaluation digest $got"
