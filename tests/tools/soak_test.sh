#!/usr/bin/env bash
# spot_soak (tools/soak/soak_main.cc): option errors (exit 2, one line), a
# short soak's JSON report, and its properties — bounded RSS growth after
# warm-up, a working allocation counter — never its timings. Usage:
# soak_test.sh SPOT_SOAK [--strict] (--strict: also require 0 steady-state
# allocations outside Embree's rtcCommitScene and steps that threw, and at
# most kEmbreePerCommit per commit inside it; see tests/CMakeLists.txt).
set -u
soak="$1"
strict="${2:-}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
source "$(dirname "$0")/cli_check.sh"

check cycles_zero 2 "--cycles" -- "$soak" --cycles 0 --out "$work/x.json"
check cycles_text 2 "--cycles" -- "$soak" --cycles many --out "$work/x.json"
check worlds_zero 2 "--worlds" -- "$soak" --worlds 0 --out "$work/x.json"
check warmup_negative 2 "--warmup" -- "$soak" --warmup -1 --out "$work/x.json"
check rss_every_zero 2 "--rss-every" -- "$soak" --rss-every 0 --out "$work/x.json"
check threads_zero 2 "--threads" -- "$soak" --threads 0 --out "$work/x.json"
check episode_nan 2 "--episode-time" -- "$soak" --episode-time nan --out "$work/x.json"
check no_out 2 "--out" -- "$soak" --cycles 10
check unknown_option 2 "bogus" -- "$soak" --bogus 1 --out "$work/x.json"
check slowest_negative 2 "--slowest" -- "$soak" --slowest -1 --out "$work/x.json"
check out_dir_missing 2 "no/such/dir/x.json: cannot write" -- "$soak" --cycles 5 --out "$work/no/such/dir/x.json"

# 2000 cycles over two worlds flown in turn (episodes of 10 s: each world
# twice or more), so RSS after warm-up covers new Planner instances on worlds
# already seen.
check short_soak 0 "2000 cycles" -- "$soak" --cycles 2000 --worlds 2 --episode-time 10 --out "$work/soak.json" --records "$work/records.csv"
# A failing run (bad option found after the report path is known) leaves
# the earlier report byte-identical and no temporary file.
cp "$work/soak.json" "$work/before.json"
check failing_run_keeps_report 2 "--warmup" -- "$soak" --cycles 10 --warmup -5 --out "$work/soak.json"
if cmp -s "$work/soak.json" "$work/before.json" && [ -z "$(ls "$work" | grep '\.tmp-')" ]; then
  echo "ok   report_untouched"; pass=$((pass + 1))
else
  echo "FAIL report_untouched"; fails=$((fails + 1))
fi

/usr/bin/python3 - "$work/soak.json" "$strict" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
strict = sys.argv[2] == "--strict"
fails = []
a, r = j["allocations"], j["rss"]
if j["cycles"] != 2000: fails.append(f"cycles {j['cycles']} != 2000")
if j["episodes"] < 3: fails.append(f"{j['episodes']} episodes: expected each of 2 worlds flown, one twice")
if a["steady_steps"] + 60 * j["episodes"] < 2000: fails.append("steady steps + warm-up steps < cycles")
# The counter works: a Planner's first steps allocate (the tracks, Embree's
# first BVH), so 0 here would mean the hook counts nothing.
if a["warmup_total"] <= 0: fails.append("no warm-up allocations counted: the counter is broken")
# Bounded RSS growth after warm-up: 32 MiB is ~4 planners' worth of
# 40 m windows; a leak of one grid per step (~640 KiB) would pass it in < 60 steps.
import os
if os.environ.get("SPOT_SOAK_SKIP_RSS"):
    print(f"skip RSS bound ({os.environ['SPOT_SOAK_SKIP_RSS']})")
elif r["max_growth_bytes"] > 32 << 20: fails.append(f"RSS grew {r['max_growth_bytes'] >> 10} KiB after warm-up")
for key in ("step_time", "replan_time"):
    t = j[key]
    if t["count"] <= 0 or not (t["p50_s"] <= t["p99_s"] <= t["p999_s"] <= t["max_s"]):
        fails.append(f"{key}: percentiles out of order or empty")
    if sum(b["count"] for b in t["histogram"]) != t["count"]: fails.append(f"{key}: histogram does not sum")
if j["step_time"]["count"] != 2000: fails.append("step_time count != cycles")
# The tail attribution (docs/performance.md "Tail latency"): one record per
# replan, a histogram that sums to them, the slowest listed slowest first,
# and the work counters of a replan present (every replan runs a solve).
t = j["tail"]
if t["replans"] != j["replan_time"]["count"]: fails.append("tail.replans != replan_time.count")
if sum(b["count"] for b in t["histogram_log2"]) != t["replans"]: fails.append("tail histogram does not sum")
if len(t["histogram_text"]) != len(t["histogram_log2"]): fails.append("tail histogram_text lines")
slow = [c["time_s"] for c in t["slowest"]]
if len(slow) != min(20, t["replans"]) or slow != sorted(slow, reverse=True):
    fails.append("tail.slowest: not the 20 slowest, slowest first")
if slow and slow[0] != j["replan_time"]["max_s"]: fails.append("tail.slowest[0] is not the max replan")
for name in ("solves", "evaluations", "guide_expansions", "lattice_nodes", "minor_faults", "embree_commits"):
    if name not in t["counters"]: fails.append(f"tail.counters.{name} missing")
if t["counters"]["solves"]["mean"] < 1: fails.append("tail: a replan without a solve on average")
if not all(-1 <= c["correlation"] <= 1 for c in t["counters"].values()): fails.append("correlation out of [-1, 1]")
import csv, os
rows = list(csv.DictReader(open(os.path.join(os.path.dirname(sys.argv[1]), "records.csv"))))
if len(rows) != t["replans"]: fails.append(f"records.csv: {len(rows)} rows, {t['replans']} replans")
# The Embree share is a part of the total (0 commits without Embree).
if not 0 <= a["steady_in_embree_commit"] <= a["steady_total"]:
    fails.append("steady_in_embree_commit not within [0, steady_total]")
# Strict: in steady state nothing allocates but Embree's BVH build and C++
# exceptions (their objects are heap-allocated: the optimizer's time budget
# and non-finite line-search steps, 10 steps in 10^5 cycles; spot_soak reports
# the allocations of steps that threw apart). Embree 3.13's two-level
# builder (the dynamic scene of OcclusionScene) makes 2 heap allocations per
# commit that no option avoids (its name, a std::string, and one more in its
# set-up), plus new node blocks when a BVH outgrows the ones it kept:
# measured 2.05 per commit over this run and 2.45 over 10^5 cycles of 8
# worlds (docs/performance.md "Soak"); at most 3 per commit is required.
kEmbreePerCommit = 3.0
if strict:
    other = a["steady_other"]
    if other != 0:
        fails.append(f"{other} steady-state allocations outside Embree's commits and throwing steps "
                     f"in {a['steady_steps']} steps")
    commits = a["steady_embree_commits"]
    if a["steady_in_embree_commit"] > kEmbreePerCommit * commits:
        fails.append(f"{a['steady_in_embree_commit']} allocations in {commits} Embree commits "
                     f"(> {kEmbreePerCommit} per commit)")
for f in fails: print("FAIL soak.json:", f)
if not fails: print("ok   soak.json properties")
sys.exit(1 if fails else 0)
PY
[ $? -eq 0 ] && pass=$((pass + 1)) || fails=$((fails + 1))

# The deterministic work counters (StepCounters, Embree commits) are a
# function of the inputs: the same soak on two threads gives the same ones
# for every replan (docs/performance.md "Tail latency").
if [ -z "$strict" ]; then
  check short_soak_two_threads 0 "2000 cycles" -- "$soak" --cycles 2000 --worlds 2 --episode-time 10 \
      --threads 2 --out "$work/soak2.json" --records "$work/records2.csv"
  /usr/bin/python3 - "$work/soak.json" "$work/records.csv" "$work/records2.csv" <<'PY'
import csv, json, sys
counters = json.load(open(sys.argv[1]))["tail"]["counters"]
det = [k for k, v in counters.items() if v["deterministic"]]
one, two = (list(csv.DictReader(open(f))) for f in sys.argv[2:4])
bad = [(i, k) for i, (a, b) in enumerate(zip(one, two)) for k in det if a[k] != b[k]]
if len(one) != len(two) or bad:
    print(f"FAIL counters_thread_invariant: {len(one)} vs {len(two)} replans, differing {bad[:5]}")
    sys.exit(1)
print(f"ok   counters_thread_invariant ({len(one)} replans, {len(det)} counters)")
PY
  [ $? -eq 0 ] && pass=$((pass + 1)) || fails=$((fails + 1))
fi
echo "$pass passed, $fails failed"
[ "$fails" -eq 0 ]
