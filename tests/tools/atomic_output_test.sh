#!/usr/bin/env bash
# Outputs of the `spot` CLI are written to a temporary file and renamed
# (tools/common/atomic_file.hpp): a run that fails — bad input found late,
# an output directory that cannot be created after the trial ran — gives a
# one-line error (exit 2) and leaves every earlier output byte-identical,
# with no temporary file behind. Usage: atomic_output_test.sh path/to/spot
set -u
spot="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
source "$(dirname "$0")/cli_check.sh"

write_short_scenario "$work/short.yaml"
sed 's/speed: 1.0/speed: -1/' "$work/short.yaml" >"$work/neg.yaml"
printf 'x' >"$work/afile"

# unchanged NAME FILE...: each FILE equals its copy FILE.before; no temporary
# file anywhere under $work.
unchanged() {
  local name="$1" ok=1
  shift
  for f in "$@"; do cmp -s "$f" "$f.before" || { echo "FAIL $name: $f changed"; ok=0; }; done
  if [ -n "$(find "$work" -name '*.tmp-*')" ]; then echo "FAIL $name: temporary file left"; find "$work" -name '*.tmp-*'; ok=0; fi
  if [ "$ok" -eq 1 ]; then echo "ok   $name"; pass=$((pass + 1)); else fails=$((fails + 1)); fi
}
keep() { for f in "$@"; do cp "$f" "$f.before"; done; }

# spot eval: a bad scenario after a good one, into the earlier run's --out.
check eval 0 "1 trials" -- "$spot" eval --scenario "$work/short.yaml" --methods ego --trials 1 --out "$work/e" --quiet
keep "$work/e/results.json" "$work/e/results.csv" "$work/e/report.md" "$work/e/short_ego.png"
check eval_bad_second_scenario 2 "neg.yaml: dynamic\[0\].speed" -- "$spot" eval --scenario "$work/short.yaml" \
  --scenario "$work/neg.yaml" --methods ego --trials 1 --seed 9 --out "$work/e" --quiet
unchanged eval_outputs_kept "$work/e/results.json" "$work/e/results.csv" "$work/e/report.md" "$work/e/short_ego.png"

# spot run: the trace and the animation are produced during the trial; a run
# whose --out cannot be created (found after the trial) keeps the earlier ones.
printf 'an earlier trace\n' >"$work/trace.csv"
printf 'an earlier animation\n' >"$work/anim.gif"
keep "$work/trace.csv" "$work/anim.gif"
check run_out_fails_after_trial 2 "--out: cannot create" -- "$spot" run --scenario "$work/short.yaml" --method ego \
  --seed 2 --trace "$work/trace.csv" --animate "$work/anim.gif" --out "$work/afile/sub"
unchanged run_trace_and_animation_kept "$work/trace.csv" "$work/anim.gif"
# … and a run that succeeds replaces them whole.
check run 0 "short ego seed 2" -- "$spot" run --scenario "$work/short.yaml" --method ego --seed 2 \
  --trace "$work/trace.csv" --animate "$work/anim.gif" --out "$work/r"
if head -1 "$work/trace.csv" | grep -q '^t,x,y' && [ "$(head -c 6 "$work/anim.gif")" = "GIF89a" ]; then
  echo "ok   run_outputs_replaced"; pass=$((pass + 1))
else
  echo "FAIL run_outputs_replaced"; fails=$((fails + 1))
fi

# spot merge: a bad shard keeps the earlier merge.
check merge 0 "merged 1 shard" -- "$spot" merge "$work/e/results.json" --out "$work/m"
keep "$work/m/results.json" "$work/m/report.md"
printf '{"not": "results"' >"$work/bad.json"
check merge_bad_shard 2 "bad.json" -- "$spot" merge "$work/e/results.json" "$work/bad.json" --out "$work/m"
unchanged merge_outputs_kept "$work/m/results.json" "$work/m/report.md"

# spot generate --force with a bad option keeps the earlier file.
check generate 0 "wrote" -- "$spot" generate --family corner --world 3 --out "$work/g.yaml"
keep "$work/g.yaml"
check generate_bad_world 2 "--world" -- "$spot" generate --family corner --world -1 --out "$work/g.yaml" --force
mkdir "$work/g_dir"
check generate_into_directory 2 "g_dir: cannot write" -- "$spot" generate --family corner --world 3 --out "$work/g_dir" --force
unchanged generate_output_kept "$work/g.yaml"

echo "$pass passed, $fails failed"
[ "$fails" -eq 0 ]
