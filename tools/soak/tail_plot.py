#!/usr/bin/python3
"""The tail-latency picture and table of a spot_soak run (docs/performance.md
"Tail latency"): a log2 histogram of the replanning steps' wall time, and the
stage means of every replan beside those of the slowest 1 %.

    tools/soak/tail_plot.py out/soak/tail.json out/soak/tail.png [--markdown]

Reads the report's `tail` object (tools/soak/tail_report.hpp). --markdown also
prints the histogram and the stage table as Markdown on stdout.
"""
import argparse
import json
import sys


def markdown(tail):
    lines = ["| replan time (ms) | count | share |", "|---|---:|---:|"]
    for b in tail["histogram_log2"]:
        hi = "∞" if b["hi_ms"] is None else f"{b['hi_ms']:g}"
        lines.append(f"| [{b['lo_ms']:g}, {hi}) | {b['count']} | {100 * b['fraction']:.2f} % |")
    lines += ["", "| stage | mean, all replans (ms) | mean, slowest 1 % (ms) |", "|---|---:|---:|"]
    a, s = tail["stages_mean_s"], tail["stages_slowest_1pct_mean_s"]
    for k in sorted(a, key=lambda k: -s[k]):
        lines.append(f"| {k} | {1e3 * a[k]:.3f} | {1e3 * s[k]:.3f} |")
    lines += ["", "| counter | correlation with time | mean | mean, slowest 1 % | max |",
              "|---|---:|---:|---:|---:|"]
    for k, c in tail["counters"].items():
        lines.append(f"| {k}{'' if c['deterministic'] else ' (not deterministic)'} | "
                     f"{c['correlation']:+.3f} | {c['mean']:.4g} | {c['slowest_1pct_mean']:.4g} | "
                     f"{c['max']:.4g} |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("report")
    ap.add_argument("png")
    ap.add_argument("--markdown", action="store_true")
    a = ap.parse_args()
    with open(a.report) as f:
        tail = json.load(f)["tail"]
    if a.markdown:
        print(markdown(tail))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    bins = tail["histogram_log2"]
    labels = [f"{b['lo_ms']:g}" for b in bins]
    counts = [b["count"] for b in bins]
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.bar(range(len(counts)), counts, color="#4477aa")
    ax.set_yscale("log")
    ax.set_xticks(range(len(counts)), labels, rotation=45)
    ax.set_xlabel("replan step wall time, ms (bin lower edge; bins double)")
    ax.set_ylabel("replans")
    med = 1e3 * tail["median_s"]
    ax.set_title(f"{tail['replans']} replans, median {med:.2f} ms")
    fig.tight_layout()
    fig.savefig(a.png, dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
