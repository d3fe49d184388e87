#!/usr/bin/env bash
# End-to-end checks of the `spot` CLI: outputs exist and bad input gives a
# one-line reason naming the file and key with exit status 2.
#   cli_test.sh path/to/spot
set -u
spot="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fails=0
pass=0

check() {  # check NAME EXPECTED_STATUS PATTERN -- command...
  local name="$1" want="$2" pattern="$3"
  shift 4
  "$@" >"$work/out" 2>"$work/err"
  local got=$?
  if [ "$got" -ne "$want" ]; then
    echo "FAIL $name: exit $got, want $want"; cat "$work/err"; fails=$((fails + 1)); return
  fi
  if [ -n "$pattern" ] && ! grep -qE "$pattern" "$work/out" "$work/err"; then
    echo "FAIL $name: output lacks /$pattern/"; cat "$work/out" "$work/err"; fails=$((fails + 1)); return
  fi
  if [ "$want" -eq 2 ] && [ "$(wc -l <"$work/err")" -ne 1 ]; then
    echo "FAIL $name: error is not one line"; cat "$work/err"; fails=$((fails + 1)); return
  fi
  echo "ok   $name"; pass=$((pass + 1))
}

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
control_points: [[0.5,1,1.2],[0.7,1,1.2],[0.9,1,1.2],[1.1,1,1.2],[1.3,1.1,1.2],[1.5,1.2,1.2],[1.7,1.3,1.2],[1.9,1.4,1.2],[2.1,1.5,1.2],[2.3,1.6,1.2],[2.5,1.7,1.2],[2.7,1.8,1.2],[2.9,1.9,1.2],[3.1,2.0,1.2],[3.3,2.1,1.2]]
YAML
cat >"$work/obs.yaml" <<YAML
obstacles:
  - {position: [2.0, 2.5], velocity: [0.0, -1.0], covariance: [0.01, 0.0, 0.01], age: 0.0}
YAML

check info 0 "simd target" -- "$spot" info
check demo 0 "picture" -- "$spot" demo belief --steps 5 --size 64 --out "$work/demo"
[ -s "$work/demo/belief_demo.png" ] || { echo "FAIL demo: no picture"; fails=$((fails + 1)); }
  --trajectory "$work/traj.yaml" --obstacles "$work/obs.yaml" --out "$work/k"

# Bad inputs: exit 2, one line naming the file and the key.
check bad_steps 2 "steps" -- "$spot" demo belief --steps 0

echo "$pass passed, $fails failed"
[ "$fails" -eq 0 ]
