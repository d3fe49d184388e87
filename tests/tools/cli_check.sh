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
