#!/usr/bin/python3
"""Per-family camera numbers of spot eval runs, and paired differences between two of them.

    tools/keep_compare.py A/results.json[:method] B/results.json[:method] [more ...]

For every run (a results.json, optionally one method of it; default spot) and
scenario group: success, lead efficiency (Σ lead / Σ possible lead over the
encounters with a possible lead > 0.2 s, as spot eval's camera efficiency),
coverage, possible coverage and coverage efficiency (Σ time detected / Σ time
detectable within d_f, pooled over encounters). Then, for every run after the
first, the paired difference against the first over the trials with the same
group and trial index (the same world and seed): coverage and lead time (trials
with an encounter in both), the possible lead along the flown path (the
opportunity bound's lead_possible_s: what the trajectory let any camera see,
the vantage the urgency term J_v is for) with percentile-bootstrap 95 %
intervals (2000 resamples, fixed seed) and success (difference of
proportions; the discordant pairs). Used by docs/results/keep.md and
docs/results/vantage.md.
"""
import json
import random
import sys
from collections import defaultdict

LEAD_MIN = 0.2  # s: spot eval's camera-efficiency cut (docs/simulator.md)


def load(arg):
    path, _, method = arg.partition(":")
    method = method or "spot"
    with open(path) as f:
        r = json.load(f)
    trials = {}
    for t in r["trials"]:
        if t["method"] == method:
            trials[(t["scenario"], t["trial"])] = t
    if not trials:
        sys.exit(f"{arg}: no trials of method {method}")
    return arg, r.get("scenario_order", []), trials


def bootstrap(xs, resamples=2000, seed=1):
    if not xs:
        return float("nan"), float("nan"), float("nan")
    rng = random.Random(seed)
    n = len(xs)
    means = sorted(sum(xs[rng.randrange(n)] for _ in range(n)) / n for _ in range(resamples))
    return sum(xs) / n, means[int(0.025 * resamples)], means[int(0.975 * resamples) - 1]


def summary(trials, group):
    ts = [t for (g, _), t in trials.items() if g == group]
    lead = lead_p = within = det = detectable = 0.0
    cov_trials = []
    for t in ts:
        for e in t.get("encounter_list") or []:
            if e["lead_possible_s"] is not None and e["lead_possible_s"] > LEAD_MIN:
                lead += e["lead_s"]
                lead_p += e["lead_possible_s"]
            within += e["within_s"]
            det += e["within_detected_s"]
            detectable += e["within_detectable_s"] or 0.0
        if t["encounters"] > 0:
            cov_trials.append(t["coverage_ratio"])
    succ = sum(1 for t in ts if t["success"]) / max(1, len(ts))
    return {
        "n": len(ts),
        "success": succ,
        "lead_eff": lead / lead_p if lead_p > 0 else float("nan"),
        "coverage": sum(cov_trials) / len(cov_trials) if cov_trials else float("nan"),
        "cov_possible": detectable / within if within > 0 else float("nan"),
        "cov_eff": det / detectable if detectable > 0 else float("nan"),
    }


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    runs = [load(a) for a in argv[1:]]
    groups = []
    for _, order, trials in runs:
        for g in order + sorted({g for g, _ in trials}):
            if g not in groups and any(k[0] == g for k in trials):
                groups.append(g)
    print("run | group | trials | success % | lead eff. | coverage % | possible coverage % | coverage eff.")
    for name, _, trials in runs:
        for g in groups:
            s = summary(trials, g)
            if s["n"] == 0:
                continue
            print(f"{name} | {g} | {s['n']} | {100 * s['success']:.1f} | {s['lead_eff']:.2f} | "
                  f"{100 * s['coverage']:.1f} | {100 * s['cov_possible']:.1f} | {s['cov_eff']:.2f}")
    base_name, _, base = runs[0]
    for name, _, trials in runs[1:]:
        print(f"\npaired: {name} − {base_name}")
        print("group | pairs | Δ coverage (95 % CI) | Δ lead s (95 % CI) | Δ possible lead s (95 % CI) "
              "| Δ success (+/− pairs)")
        for g in groups:
            keys = sorted(k for k in trials if k[0] == g and k in base)
            if not keys:
                continue
            both = [k for k in keys if trials[k]["encounters"] > 0 and base[k]["encounters"] > 0]
            dc = bootstrap([trials[k]["coverage_ratio"] - base[k]["coverage_ratio"] for k in both])
            dl = bootstrap([trials[k]["lead_time_s"] - base[k]["lead_time_s"] for k in both])
            bound = [k for k in both
                     if trials[k]["lead_possible_s"] is not None and base[k]["lead_possible_s"] is not None]
            dp = bootstrap([trials[k]["lead_possible_s"] - base[k]["lead_possible_s"] for k in bound])
            plus = sum(1 for k in keys if trials[k]["success"] and not base[k]["success"])
            minus = sum(1 for k in keys if base[k]["success"] and not trials[k]["success"])
            print(f"{g} | {len(both)} | {100 * dc[0]:+.1f} [{100 * dc[1]:+.1f}, {100 * dc[2]:+.1f}] | "
                  f"{dl[0]:+.2f} [{dl[1]:+.2f}, {dl[2]:+.2f}] | {dp[0]:+.2f} [{dp[1]:+.2f}, {dp[2]:+.2f}] | "
                  f"{100 * (plus - minus) / len(keys):+.1f} (+{plus}/−{minus})")


if __name__ == "__main__":
    main(sys.argv)
