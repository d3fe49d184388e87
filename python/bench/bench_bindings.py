"""Overhead of a kernel call through the Python bindings, per call, in µs.

Times a tiny-grid kernel (clear_visible on a 16 × 16 grid, 8 azimuth bins)
called from a Python loop against the same call in a C++ loop inside the
module (spot._core._time_clear_visible_cpp: same arguments, no Python in the
loop). The difference is what the binding adds: argument parsing, the dtype /
shape / stride checks, building the GridView, releasing and re-taking the GIL.
Target: <= 5 µs. Prints a Markdown table for docs/performance.md.

Run it on a quiet machine (no other builds or benchmarks):
    PYTHONPATH=build/release/python /usr/bin/python3 python/bench/bench_bindings.py [--repeats 20000]
"""
import argparse
import platform
import statistics
import time

import numpy as np

import spot


def median_per_call(fn, repeats, rounds):
    """Median over `rounds` of the mean time per call of `repeats` calls, in s."""
    per_call = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        for _ in range(repeats):
            fn()
        per_call.append((time.perf_counter() - t0) / repeats)
    return statistics.median(per_call)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=20000, help="calls per round")
    ap.add_argument("--rounds", type=int, default=7, help="rounds (the median is reported)")
    args = ap.parse_args()

    grid = spot.grid(16, 16, 0.2)
    cam = spot.CameraPose2D(x=0.8, y=0.8, yaw=0.3)
    fov = spot.FovParams(range_max=0.6)
    ranges = np.full(8, np.inf, np.float32)
    threads = spot.num_threads()
    spot.set_num_threads(1)
    try:
        # warm-up (first-call dispatch, caches)
        for _ in range(1000):
            spot.clear_visible(grid, cam, fov, ranges)
        cpp = statistics.median(spot._core._time_clear_visible_cpp(grid, cam, fov, ranges, args.repeats)
                                for _ in range(args.rounds))
        py = median_per_call(lambda: spot.clear_visible(grid, cam, fov, ranges), args.repeats, args.rounds)
        noop = median_per_call(spot.num_threads, args.repeats, args.rounds)
        kw = median_per_call(lambda: spot.clear_visible(grid, cam, fov, ranges, origin=(0.0, 0.0), resolution=0.1),
                             args.repeats, args.rounds)
    finally:
        spot.set_num_threads(threads)

    us = 1e6
    print("Binding overhead (python/bench/bench_bindings.py, %s, %s target, 1 thread, %d calls × %d rounds, median):"
          % (platform.processor() or platform.machine(), spot.current_target(), args.repeats, args.rounds))
    print()
    print("| call | per call (µs) |")
    print("|---|---:|")
    print("| `clear_visible` 16×16, C++ loop | %.2f |" % (cpp * us))
    print("| `spot.clear_visible(grid, cam, fov, ranges)` from Python | %.2f |" % (py * us))
    print("| same with `origin=`, `resolution=` keywords | %.2f |" % (kw * us))
    print("| `spot.num_threads()` (a bare pybind11 call) | %.2f |" % (noop * us))
    print("| **overhead** (Python − C++) | **%.2f** |" % ((py - cpp) * us))
    print()
    print("Target: overhead <= 5 µs: %s" % ("met" if (py - cpp) * us <= 5.0 else "NOT met"))


if __name__ == "__main__":
    main()
