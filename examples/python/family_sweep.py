"""A small sweep over worlds, SPOT against the EGO baseline, with paired differences.

Every world is flown by both methods with the same seed (same pedestrian
timing and detection noise), so the per-world difference SPOT − EGO of each
metric is a paired comparison. The worlds are generated ones: the first
WORLDS_PER_FAMILY worlds of each family of spot.sim.generate_world, the same
worlds that `spot eval --family all --worlds N` flies.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/family_sweep.py [out.png]
"""
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import spot.sim  # noqa: E402

METHODS = ["spot", "ego"]
WORLDS_PER_FAMILY = 2
SEEDS_PER_SCENARIO = 2                      # trials per (world, method): seeds 1, 2
out_png = sys.argv[1] if len(sys.argv) > 1 else "family_sweep.png"


def worlds():
    """The worlds of the sweep as spot.sim.Scenario objects (distinct names)."""
    return [spot.sim.generate_world(family, i, 1) for family in spot.sim.family_names()
            for i in range(WORLDS_PER_FAMILY)]


# 1. One evaluation: every world × method × seed, the trials run in parallel
#    with the GIL released; the result is the results.json document of `spot eval`.
results = spot.sim.evaluate(worlds(), METHODS, trials=SEEDS_PER_SCENARIO, seed=1)

# 2. Pair the trials: same world and trial index (hence seed) under both methods.
trials = {(t["scenario"], t["trial"], t["method"]): t for t in results["trials"]}  # flat records
keys = sorted({(s, k) for (s, k, _) in trials})
METRICS = [("lead_time_s", "observation lead time (s)"), ("coverage_ratio", "observation coverage"),
           ("path_length_m", "path length (m)"), ("success", "success (1/0)")]


def value(m, name):
    v = m.get(name)
    return float("nan") if v is None else float(v)


def pair(s, k, name):
    a, b = trials[(s, k, "spot")], trials[(s, k, "ego")]
    if name == "path_length_m" and not (a["success"] and b["success"]):
        return float("nan")  # a collision cuts the path short: compare lengths of successful pairs only
    return value(a, name) - value(b, name)


diffs = {name: np.array([pair(s, k, name) for (s, k) in keys]) for name, _ in METRICS}
labels = ["%s/seed %d" % (s, 1 + k) for (s, k) in keys]  # trial k uses seed 1 + k

# 3. Print the paired means (NaN where a trial had no encounter).
for name, title in METRICS:
    d = diffs[name]
    ok = d[~np.isnan(d)]
    print("%-28s SPOT − EGO: mean %+.3f over %d pairs (SPOT higher in %d, lower in %d)" % (
        title, ok.mean() if len(ok) else float("nan"), len(ok), int((ok > 0).sum()), int((ok < 0).sum())))

# 4. One panel per metric: the paired differences per world and trial, and their mean.
fig, axes = plt.subplots(len(METRICS), 1, figsize=(10, 2.6 * len(METRICS)), sharex=True)
x = np.arange(len(keys))
for ax, (name, title) in zip(axes, METRICS):
    d = diffs[name]
    colors = ["tab:green" if v > 0 else "tab:red" if v < 0 else "0.6" for v in np.nan_to_num(d)]  # SPOT higher / lower
    ax.bar(x, np.nan_to_num(d), color=colors)
    ax.axhline(0, color="black", lw=0.8)
    if np.any(~np.isnan(d)):
        ax.axhline(np.nanmean(d), color="tab:blue", ls="--", lw=1, label="mean %+.3f" % np.nanmean(d))
        ax.legend(loc="upper right", fontsize=8)
    ax.set_ylabel("Δ " + title, fontsize=8)
axes[-1].set_xticks(x)
axes[-1].set_xticklabels(labels, rotation=45, ha="right", fontsize=8)
axes[-1].set_xlabel("world / trial (same seed for both methods)")
fig.suptitle("paired differences SPOT − EGO (%d worlds × %d seeds)" % (len(worlds()), SEEDS_PER_SCENARIO))
fig.tight_layout()
fig.savefig(out_png, dpi=90)
print("wrote", out_png)
