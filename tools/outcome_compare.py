#!/usr/bin/python3
"""Paired outcomes of two `spot eval` runs of the same trials (same
scenarios or families, worlds, seeds and methods), e.g. a planner option off
and on (docs/results/escape.md).

    /usr/bin/python3 tools/outcome_compare.py OFF/results.json ON/results.json [MORE_OFF MORE_ON ...]

More pairs of runs are pooled (e.g. two world seeds). Prints one row per
method and one for all methods: successes off → on, the trials won and lost
(success in one run only), collisions and timeouts off → on, and the paired
difference in success rate (points) with a percentile-bootstrap 95 %
interval over the trials (2000 resamples, fixed seed).
"""
import json
import random
import sys
from collections import defaultdict

RESAMPLES = 2000


def load(path):
    try:
        trials = json.load(open(path))["trials"]
    except (OSError, ValueError, KeyError) as e:
        print(f"outcome_compare: {path}: {e}", file=sys.stderr)
        sys.exit(2)
    return {(t["method"], t["scenario"], t["seed"], t["trial"]): t for t in trials}


def interval(diffs):
    rng = random.Random(1)
    n = len(diffs)
    means = sorted(sum(diffs[rng.randrange(n)] for _ in range(n)) / n for _ in range(RESAMPLES))
    return means[int(0.025 * RESAMPLES)], means[int(0.975 * RESAMPLES) - 1]


def main(args):
    if len(args) < 2 or len(args) % 2:
        sys.exit(__doc__)
    pairs = defaultdict(list)  # method -> [(off trial, on trial)]
    for off_path, on_path in zip(args[0::2], args[1::2]):
        off, on = load(off_path), load(on_path)
        if set(off) != set(on):
            print(f"outcome_compare: {off_path} and {on_path} hold different trials", file=sys.stderr)
            sys.exit(2)
        for key, t in off.items():
            pairs[key[0]].append((t, on[key]))
            pairs["all"].append((t, on[key]))
    print("method | trials | successes off → on | won / lost | collisions off → on | "
          "timeouts off → on | Δ success points (95 % CI)")
    for method in sorted(m for m in pairs if m != "all") + ["all"]:
        p = pairs[method]
        count = lambda k, outcome: sum(x[k]["outcome"] == outcome for x in p)
        won = sum(b["success"] and not a["success"] for a, b in p)
        lost = sum(a["success"] and not b["success"] for a, b in p)
        diffs = [100.0 * (int(b["success"]) - int(a["success"])) for a, b in p]
        lo, hi = interval(diffs)
        print(f"{method} | {len(p)} | {count(0, 'success')} → {count(1, 'success')} | "
              f"+{won} / −{lost} | {count(0, 'collision')} → {count(1, 'collision')} | "
              f"{count(0, 'timeout')} → {count(1, 'timeout')} | "
              f"{sum(diffs) / len(p):+.1f} [{lo:+.1f}, {hi:+.1f}]")


if __name__ == "__main__":
    main(sys.argv[1:])
