#!/usr/bin/env python3
"""Interleaved A/B comparison of two spot_bench binaries (e.g. before and
after a refactor), for a quiet machine: ROUNDS rounds, each running A then B
(B then A on odd rounds) with the same --benchmark_filter, one repetition per
run; prints per benchmark the median of A's and B's times over the rounds and
B/A. Interleaving puts both binaries under the same drift of the machine
(frequency, the host's placement of the vCPUs).

  /usr/bin/python3 tools/bench_compare.py A_BINARY B_BINARY \\
      --filter 'BM_PlannerCycle/spot/400|BM_Optimize/spot' --rounds 5

Exit status 2 on a bad argument or a binary that fails; nothing is written.
"""
import argparse
import json
import statistics
import subprocess
import sys


def run(binary, pattern):
    cmd = [binary, f"--benchmark_filter={pattern}", "--benchmark_format=json",
           "--benchmark_min_time=0.2"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        print(f"bench_compare.py: {binary} failed (exit {p.returncode}): {p.stderr.strip()[:200]}",
              file=sys.stderr)
        sys.exit(2)
    times = {}
    for b in json.loads(p.stdout)["benchmarks"]:
        if b.get("run_type", "iteration") != "iteration":
            continue
        times[b["name"]] = b["real_time"] * {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}[b["time_unit"]]
    return times


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--filter", required=True)
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    if args.rounds < 1:
        print("bench_compare.py: --rounds: must be >= 1", file=sys.stderr)
        sys.exit(2)
    samples = {"a": {}, "b": {}}
    for r in range(args.rounds):
        order = ("a", "b") if r % 2 == 0 else ("b", "a")
        for which in order:
            for name, t in run(getattr(args, which), args.filter).items():
                samples[which].setdefault(name, []).append(t)
    print(f"| benchmark | A median (µs) | B median (µs) | B/A |  ({args.rounds} interleaved rounds)")
    print("|---|---|---|---|")
    for name in samples["a"]:
        if name not in samples["b"]:
            continue
        ma, mb = statistics.median(samples["a"][name]), statistics.median(samples["b"][name])
        print(f"| {name} | {ma:.1f} | {mb:.1f} | {mb / ma:.3f} |")


if __name__ == "__main__":
    main()
