# Shared by the CLI test scripts (sourced): `check NAME STATUS PATTERN --
# command...` runs the command in $work, requires its exit status, a line
# matching PATTERN in its output, and a one-line error for status 2; counts
# passes and failures in $pass and $fails.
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
  if [ -n "$pattern" ] && ! grep -qE -e "$pattern" "$work/out" "$work/err"; then
    echo "FAIL $name: output lacks /$pattern/"; cat "$work/out" "$work/err"; fails=$((fails + 1)); return
  fi
  if [ "$want" -eq 2 ] && [ "$(wc -l <"$work/err")" -ne 1 ]; then
    echo "FAIL $name: error is not one line"; cat "$work/err"; fails=$((fails + 1)); return
  fi
  echo "ok   $name"; pass=$((pass + 1))
}

# write_short_scenario FILE: a short scenario (one box, one pedestrian) that
# flies in a second or two; the CLI tests' shared fixture.
write_short_scenario() {
  cat >"$1" <<YAML
name: short
bounds: [-2, -3, 12, 3]
start: [0, 0, 1.2]
goal: [8, 0, 1.2]
time_limit: 8
static:
  - box: {min: [3, 1, 0], max: [4, 3, 2.5]}
dynamic:
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[5, 2.5], [5, -2.5]]
    speed: 1.0
    mode: pingpong
YAML
}
