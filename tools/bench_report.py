#!/usr/bin/env python3
"""Runs spot_bench, writes docs/performance.md and docs/growth.svg, appends a
history entry and flags regressions against the previous entry.

    python3 tools/bench_report.py [--filter REGEX] [--repetitions 5]
        [--bench build/release/bench/spot_bench] [--out docs/performance.md]
        [--svg docs/growth.svg] [--history bench/history.jsonl] [--no-history]
        [--json out/bench.json] [--from-json saved.json] [--fail-on-regression]
        [--python-build build/release/python] [--bindings-only]

Every number in the page comes from one run of spot_bench: medians of the
repetitions (real time), speed-ups of each implementation against the `ref`
and peer entries (`opencv`, `sundials`, ...) of the same kernel, size and
threads, and fractions of the machine limits measured by the BM_Machine probes
of the same run (frac_of_limit):
  - Diffuse and other rows with a flop/s counter: flop/s / BM_Machine/fma_peak;
  - UrgencyPotential: cells*nodes/s / BM_Machine/exp_throughput (one exp per
    cell and node, SPEC 6.2);
  - rows with a bytes/s counter (compulsory traffic): bytes/s /
    BM_Machine/bandwidth (DRAM stream triad; grids that fit in L2 can exceed 1);
always the probe with the row's thread count, and its best repetition.

Regression rule (REGRESSION_RULE below, also printed in the page): a
benchmark regressed when its median is more than 1.25x the previous entry's
median AND the difference exceeds 3x the larger of the two runs' spreads,
spread = (max - min) / 2 over the repetitions. The previous entry is the last
line of the history file before this run's line is appended. The exit status
is 0 whatever the comparison finds, unless --fail-on-regression is given
(then 1 when something regressed); 2 for bad input (missing binary, bad JSON).

Python binding overhead: when the Python module is built (--python-build),
python/bench/bench_bindings.py runs after spot_bench and its table is the
page's last section; --bindings-only re-runs just that and replaces that
section of an existing page (the rest is left as it was).

Soak: the "## Soak" section (spot_soak's numbers, tools/soak/soak_main.cc)
is not produced here; a regenerated page carries it over from the page it
replaces, as it was. So are "## Under load" (spot_bench --spot_load runs)
"## Two cores" (the BM_Machine placement probes) and "## Tail latency"
(spot_soak's tail report), which name their own commands.

Growth curves: time against cells (size²) for the kernels in GROWTH_SERIES,
with the exponent of a least-squares fit of log t against log cells, drawn as
a log-log SVG. Standard library only (Python 3.11).
"""
import argparse
import datetime
import json
import math
import os
import re
import statistics
import subprocess
import sys

NAME = re.compile(r"^BM_(?P<kernel>[^/]+)/(?P<impl>[^/]+)(?:/(?P<size>(?!threads:)[^/]+))?"
                  r"(?:/threads:(?P<threads>\d+))?$")

RATIO_LIMIT = 1.25   # a regression is slower than this factor ...
SPREAD_FACTOR = 3.0  # ... by more than this many spreads
REGRESSION_RULE = (f"a benchmark regressed when its median is > {RATIO_LIMIT}× the previous entry's "
                   f"median AND the difference exceeds {SPREAD_FACTOR:g}× the larger of the two runs' "
                   "spreads (spread = (max − min)/2 of the repetitions' real times)")

# (kernel, impl, threads, label) of the growth curves; sizes are n of n×n.
GROWTH_SERIES = [
    ("Diffuse", "simd", 2, "diffusion"),
    ("UrgencyPotential", "simd", 2, "U_p map"),
    ("DistanceTransform", "simd", 2, "distance transform"),
    ("PlannerCycle", "spot", 2, "planner cycle"),
]
GROWTH_SIZES = ("200", "400", "1000")

# Which probe a kernel row is held against: (counter of the row, probe impl,
# counter of the probe, short name).
LIMITS = {
    "flop": ("flop/s", "fma_peak", "flop/s", "FMA peak"),
    "exp": ("cells*nodes/s", "exp_throughput", "exp/s", "exp"),
    "bytes": ("bytes/s", "bandwidth", "bytes/s", "DRAM bw"),
}
KERNEL_LIMIT = {"UrgencyPotential": "exp"}

NON_COUNTERS = {
    "name", "run_name", "run_type", "repetitions", "repetition_index", "threads", "iterations",
    "real_time", "cpu_time", "time_unit", "aggregate_name", "aggregate_unit", "family_index",
    "per_family_instance_index", "label", "error_occurred", "error_message", "omp_threads",
}
TIME_SCALE_US = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}


# ------------------------------------------------------------------ parsing
# Name components Google Benchmark appends to the registered name.
RUN_SUFFIXES = ("real_time", "manual_time", "process_time")
RUN_PREFIXES = ("min_time:", "iterations:", "repeats:", "min_warmup_time:")


def canonical_name(name):
    """The SPEC 7 name: Google Benchmark's run name without /real_time etc."""
    return "/".join(p for p in name.split("/") if p not in RUN_SUFFIXES and not p.startswith(RUN_PREFIXES))


def parse_name(name):
    """{'kernel', 'impl', 'size', 'threads' (from /threads:N, else None)} or None."""
    m = NAME.match(canonical_name(name))
    if not m:
        return None
    return dict(kernel=m["kernel"], impl=m["impl"], size=m["size"] or "",
                threads=int(m["threads"]) if m["threads"] else None)


def spread(values):
    """(max − min) / 2 of the repetitions (0 for one value)."""
    return (max(values) - min(values)) / 2.0 if values else 0.0


def summarize(data):
    """Google Benchmark JSON -> {run_name: row}, one row per benchmark with the
    median and spread of its repetitions (µs) and the median of each counter."""
    runs = {}
    order = []
    for b in data.get("benchmarks", []):
        if b.get("run_type", "iteration") != "iteration" or b.get("error_occurred"):
            continue
        name = canonical_name(b.get("run_name", b["name"]))
        if name not in runs:
            runs[name] = []
            order.append(name)
        runs[name].append(b)
    rows = {}
    for name in order:
        parsed = parse_name(name)
        if parsed is None:
            continue
        reps = runs[name]
        times = [r["real_time"] * TIME_SCALE_US[r["time_unit"]] for r in reps]
        counters, counters_max = {}, {}
        for key in reps[0]:
            if key in NON_COUNTERS or not isinstance(reps[0][key], (int, float)):
                continue
            values = [r[key] for r in reps if isinstance(r.get(key), (int, float))]
            counters[key] = statistics.median(values)
            counters_max[key] = max(values)
        threads = parsed["threads"]
        if threads is None:
            threads = int(reps[0].get("omp_threads", 1))
        rows[name] = dict(parsed, threads=threads, us=statistics.median(times), spread_us=spread(times),
                          reps=len(times), counters=counters, counters_max=counters_max, label=reps[0].get("label", ""))
    return rows


# ----------------------------------------------------------------- analysis
def is_regression(new_median, new_spread, old_median, old_spread):
    """The rule of REGRESSION_RULE."""
    return (new_median > RATIO_LIMIT * old_median
            and new_median - old_median > SPREAD_FACTOR * max(new_spread, old_spread))


def compare(current, previous):
    """current, previous: {name: {'median_us', 'spread_us'}} -> (regressions,
    improvements), lists of (name, old, new) sorted by the ratio new/old."""
    regressions, improvements = [], []
    for name, cur in current.items():
        old = previous.get(name)
        if old is None:
            continue
        if is_regression(cur["median_us"], cur["spread_us"], old["median_us"], old["spread_us"]):
            regressions.append((name, old["median_us"], cur["median_us"]))
        elif is_regression(old["median_us"], old["spread_us"], cur["median_us"], cur["spread_us"]):
            improvements.append((name, old["median_us"], cur["median_us"]))
    regressions.sort(key=lambda r: -r[2] / r[1])
    improvements.sort(key=lambda r: r[2] / r[1])
    return regressions, improvements


def fit_exponent(points):
    """Least squares of log t = a + b·log n over [(n, t), ...] -> (b, a);
    None for fewer than two distinct n."""
    pts = [(math.log(n), math.log(t)) for n, t in points if n > 0 and t > 0]
    if len({x for x, _ in pts}) < 2:
        return None
    mx = sum(x for x, _ in pts) / len(pts)
    my = sum(y for _, y in pts) / len(pts)
    sxx = sum((x - mx) ** 2 for x, _ in pts)
    sxy = sum((x - mx) * (y - my) for x, y in pts)
    b = sxy / sxx
    return b, my - b * mx


def growth_curves(rows):
    """[(label, kernel, impl, threads, [(cells, µs)], exponent)] for the series
    present in rows (at least two sizes); absent series are left out."""
    curves = []
    for kernel, impl, threads, label in GROWTH_SERIES:
        pts = []
        for size in GROWTH_SIZES:
            r = next((r for r in rows.values() if r["kernel"] == kernel and r["impl"] == impl
                      and r["size"] == size and r["threads"] == threads), None)
            if r is not None:
                pts.append((int(size) ** 2, r["us"]))
        fit = fit_exponent(pts)
        if fit is not None:
            curves.append((label, kernel, impl, threads, pts, fit[0]))
    return curves


def limit_of(row):
    """Key of LIMITS the row is held against, or None."""
    if row["kernel"] == "Machine":
        return None
    key = KERNEL_LIMIT.get(row["kernel"])
    if key and LIMITS[key][0] in row["counters"]:
        return key
    for key in ("flop", "bytes"):
        if LIMITS[key][0] in row["counters"]:
            return key
    return None


def frac_of_limit(row, rows):
    """(fraction, short limit name) or None: the row's rate over the probe of
    the same thread count measured in the same run."""
    key = limit_of(row)
    if key is None:
        return None
    counter, probe_impl, probe_counter, short = LIMITS[key]
    probe = next((p for p in rows.values() if p["kernel"] == "Machine" and p["impl"] == probe_impl
                  and p["threads"] == row["threads"]), None)
    # The limit is the best repetition of the probe: a probe can only be
    # slowed down (by other load on a shared machine), never sped up.
    limit = probe.get("counters_max", probe["counters"]).get(probe_counter)
    if not limit:
        return None
    return row["counters"][counter] / limit, short


def speedup(row, rows, impl):
    """time(impl) / time(row) for the same kernel, size and threads (falling
    back to any thread count: references are often serial), or None."""
    same = [o for o in rows.values() if o["kernel"] == row["kernel"] and o["impl"] == impl
            and o["size"] == row["size"]]
    other = next((o for o in same if o["threads"] == row["threads"]), None)
    if other is None:
        other = next((o for o in same if o["threads"] == 1), same[0] if same else None)
    if other is None or other is row:
        return None
    return other["us"] / row["us"]


# ------------------------------------------------------------- environment
def git(*args):
    try:
        return subprocess.run(["git", *args], capture_output=True, text=True, check=False).stdout.strip()
    except OSError:
        return ""


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"


def compiler_of(bench):
    """First line of `<CMAKE_CXX_COMPILER> --version` from the build tree's cache."""
    cache = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(bench))), "CMakeCache.txt")
    try:
        with open(cache) as f:
            for line in f:
                if line.startswith("CMAKE_CXX_COMPILER:"):
                    cxx = line.split("=", 1)[1].strip()
                    out = subprocess.run([cxx, "--version"], capture_output=True, text=True, check=False)
                    return out.stdout.splitlines()[0] if out.stdout else cxx
    except OSError:
        pass
    return "unknown"


def run_bench(bench, flt, reps):
    cmd = [bench, f"--benchmark_filter={flt}", f"--benchmark_repetitions={reps}",
           "--benchmark_format=json"]
    # OpenMP's wait policy is inherited: the default (spinning briefly) is what
    # a planner process gets; OMP_WAIT_POLICY=passive makes every parallel
    # region pay a futex wake-up (tens of µs here).
    out = subprocess.run(cmd, check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


# ---------------------------------------------------------------- history
def history_entry(rows, meta):
    return dict(meta, benchmarks={name: dict(median_us=r["us"], spread_us=r["spread_us"], reps=r["reps"])
                                  for name, r in rows.items()})


def last_entry(path):
    """The last entry of a JSON-lines history file, or None."""
    try:
        with open(path) as f:
            lines = [line for line in f if line.strip()]
    except FileNotFoundError:
        return None
    return json.loads(lines[-1]) if lines else None


def append_entry(path, entry):
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    with open(path, "a") as f:
        f.write(json.dumps(entry, sort_keys=True, ensure_ascii=False) + "\n")


# --------------------------------------------------------------- rendering
def fmt_time(us):
    if us >= 1e6:
        return f"{us / 1e6:.2f} s"
    if us >= 1000:
        return f"{us / 1000:.2f} ms"
    if us >= 1:
        return f"{us:.1f} µs"
    return f"{us * 1000:.0f} ns"


def fmt_rate(v):
    for unit, scale in (("T", 1e12), ("G", 1e9), ("M", 1e6), ("k", 1e3)):
        if abs(v) >= scale:
            return f"{v / scale:.2f} {unit}"
    return f"{v:.3g}"


def svg_growth(curves):
    """A log-log plot of time (µs) against cells, one polyline per curve."""
    w, h, left, right, top, bottom = 720, 440, 80, 250, 30, 60
    colours = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"]
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" '
           'font-family="sans-serif" font-size="12">', f'<rect width="{w}" height="{h}" fill="white"/>']
    if not curves:
        out += [f'<text x="{w / 2}" y="{h / 2}" text-anchor="middle">no growth data in this run</text>', "</svg>"]
        return "\n".join(out) + "\n"
    xs = [n for c in curves for n, _ in c[4]]
    ys = [t for c in curves for _, t in c[4]]
    x0, x1 = math.floor(math.log10(min(xs))), math.ceil(math.log10(max(xs)))
    y0, y1 = math.floor(math.log10(min(ys))), math.ceil(math.log10(max(ys)))
    x1, y1 = max(x1, x0 + 1), max(y1, y0 + 1)
    pw, ph = w - left - right, h - top - bottom

    def px(n):
        return left + (math.log10(n) - x0) / (x1 - x0) * pw

    def py(t):
        return top + ph - (math.log10(t) - y0) / (y1 - y0) * ph

    out.append(f'<rect x="{left}" y="{top}" width="{pw}" height="{ph}" fill="none" stroke="black"/>')
    for e in range(x0, x1 + 1):
        for m in (1, 2, 5):
            v = m * 10 ** e
            if v > 10 ** x1:
                break
            x = px(v)
            out.append(f'<line x1="{x:.1f}" y1="{top}" x2="{x:.1f}" y2="{top + ph}" stroke="#ddd"/>')
            if m == 1:
                out.append(f'<text x="{x:.1f}" y="{top + ph + 16}" text-anchor="middle">10^{e}</text>')
    for e in range(y0, y1 + 1):
        for m in (1, 2, 5):
            v = m * 10 ** e
            if v > 10 ** y1:
                break
            y = py(v)
            out.append(f'<line x1="{left}" y1="{y:.1f}" x2="{left + pw}" y2="{y:.1f}" stroke="#ddd"/>')
            if m == 1:
                out.append(f'<text x="{left - 6}" y="{y + 4:.1f}" text-anchor="end">{fmt_time(v)}</text>')
    out.append(f'<text x="{left + pw / 2}" y="{h - 18}" text-anchor="middle">cells (n², log scale)</text>')
    out.append(f'<text transform="translate(18,{top + ph / 2}) rotate(-90)" text-anchor="middle">'
               'median time per call (log scale)</text>')
    for k, (label, kernel, impl, threads, pts, exponent) in enumerate(curves):
        c = colours[k % len(colours)]
        path = " ".join(f"{px(n):.1f},{py(t):.1f}" for n, t in pts)
        out.append(f'<polyline points="{path}" fill="none" stroke="{c}" stroke-width="2"/>')
        for n, t in pts:
            out.append(f'<circle cx="{px(n):.1f}" cy="{py(t):.1f}" r="3.5" fill="{c}"/>')
        ly = top + 14 + 36 * k
        out.append(f'<line x1="{left + pw + 14}" y1="{ly}" x2="{left + pw + 38}" y2="{ly}" stroke="{c}" '
                   'stroke-width="2"/>')
        out.append(f'<text x="{left + pw + 44}" y="{ly + 4}">{label}: t ∝ cells^{exponent:.2f}</text>')
        out.append(f'<text x="{left + pw + 44}" y="{ly + 18}" fill="#555" font-size="10">'
                   f'BM_{kernel}/{impl}/N/threads:{threads}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


# Measurements behind choices in the code, kept as history (moved here from
# code comments; the page is regenerated, so they live in the generator).
HISTORY = [
    '## History',
    '',
    'Measurements that explain a choice in the code; they were taken once, when the choice was made, and are kept as history (not re-measured by this report).',
    '',
    '- `OccupancyMap::occupied_mask` (kernels/mapping/occupancy.cc): row by row with restrict pointers, so that the compiler vectorises it; cell by cell through `is_occupied` it took ~250 µs at 400², row by row ~45 µs on one thread.',
    '- `DiskIntegrator::evaluate` (kernels/urgency/region_simd.cc, `kParallelMinCentres` = 64): the optimizer calls it once per cost evaluation (~150 times per solve) with ~20 centres; a parallel region per call made each solve wait on the other core 150 times, which on a loaded machine cost 10–300× (`BM_Optimize/spot/20`: 2.7 ms serial, 40 ms to 1 s with 2 threads under load), so fewer centres run on one thread.',
    '- Belief predict (kernels/planner/perception.cc, `Perception::predict`): frame times are sums of 1/30 s, so three frames after a predict the elapsed time can round to just under Δt = 0.1 s. Without the 1e-9 s tolerance the predicts fell every 4th frame, at Δt = 0.133 s, whose diffusion kernel radius (21 cells) misses the unrolled R = 18 path of the diffusion: about 2.5× the cost of a predict.',
    '',
]


def render_page(rows, meta, command, regressions, improvements, previous, curves, svg_rel):
    lines = ["# Performance", "",
             "Generated by `tools/bench_report.py` — do not edit by hand. Reproduce with:", "",
             "```sh", command, "```", "",
             f"- run: {meta['date']}, commit `{meta['commit'][:12]}`" + (" (with uncommitted changes)"
                                                                        if meta.get("dirty") else ""),
             f"- machine: {meta['machine']['cpu']}, {meta['machine']['cores']} logical CPUs; "
             f"SIMD target `{meta['dispatch_target']}` (available: {meta['available_targets']}); "
             f"compiler: {meta['compiler']}",
             f"- OMP_WAIT_POLICY={os.environ.get('OMP_WAIT_POLICY', '(default)')}; medians of "
             f"{meta['repetitions']} repetitions, real time; ± is the spread (max − min)/2 of the repetitions. "
             "The machine is shared and noisy: compare ratios within this run rather than absolute times "
             "across runs.",
             "- speed-up columns: time of `ref` (or the peer) ÷ time of this row, same kernel, size and "
             "threads (a serial reference is used for every thread count).",
             "- frac_of_limit: the row's median rate ÷ the best repetition of the machine probe of the same run "
             "and thread count "
             "(BM_Machine, bench/machine/machine_bench.cpp): flop/s ÷ FMA peak (flop/s is an estimate from "
             "a stated flop count per cell), cells·nodes/s ÷ exp/s for the U_p map, compulsory bytes/s ÷ "
             "DRAM stream-triad bandwidth (grids that fit in L2 can exceed 1).", ""]
    # Machine limits first.
    probes = [r for r in rows.values() if r["kernel"] == "Machine"]
    if probes:
        lines += ["## Machine limits (BM_Machine)", "",
                  "The limit is the probe's best repetition (load from others only slows a probe down); "
                  "the median is shown beside it.", "",
                  "| probe | size | threads | ISA | median time | limit (best) | median rate |",
                  "|---|---|---|---|---|---|---|"]
        for r in probes:
            best = ", ".join(f"{fmt_rate(v)} {k}" for k, v in r.get("counters_max", r["counters"]).items())
            med = ", ".join(f"{fmt_rate(v)} {k}" for k, v in r["counters"].items())
            lines.append(f"| {r['impl']} | {r['size']} | {r['threads']} | {r['label']} | "
                         f"{fmt_time(r['us'])} ± {fmt_time(r['spread_us'])} | {best} | {med} |")
        lines.append("")
    # Regressions.
    lines += ["## Change against the previous history entry", "", f"Rule: {REGRESSION_RULE}.", ""]
    if previous is None:
        lines += ["No previous entry: this is the first one.", ""]
    else:
        lines += [f"Previous entry: commit `{previous.get('commit', '?')[:12]}`, {previous.get('date', '?')}."
                  f" {len(regressions)} regression(s), {len(improvements)} improvement(s) by the same rule.", ""]
        before = (previous.get("machine") or {}).get("cpu")
        now = (meta.get("machine") or {}).get("cpu")
        if before and now and before != now:
            lines += [f"**The previous entry ran on another CPU** ({before}; this one: {now}): the "
                      "changes below compare machines as much as commits. Compare ratios within one "
                      "page instead.", ""]
        for title, items in (("Regressions", regressions), ("Improvements", improvements)):
            if items:
                lines += [f"{title}:", ""] + [f"- `{n}`: {fmt_time(o)} → {fmt_time(c)} ({c / o:.2f}×)"
                                               for n, o, c in items] + [""]
    # Growth.
    lines += ["## Growth with the window size", ""]
    if curves:
        lines += [f"![time against cells]({svg_rel})", "",
                  "| kernel | benchmark | " + " | ".join(f"{s}²" for s in GROWTH_SIZES) + " | exponent |",
                  "|---|---|" + "---|" * len(GROWTH_SIZES) + "---|"]
        for label, kernel, impl, threads, pts, exponent in curves:
            by = dict(pts)
            lines.append(f"| {label} | `BM_{kernel}/{impl}/N/threads:{threads}` | " +
                         " | ".join(fmt_time(by[int(s) ** 2]) if int(s) ** 2 in by else "" for s in GROWTH_SIZES)
                         + f" | {exponent:.2f} |")
        lines += ["", "exponent: slope of a least-squares fit of log t against log cells "
                  "(1 = linear in cells).", ""]
    missing = [f"`BM_{k}/{i}/N/threads:{t}`" for k, i, t, _ in GROWTH_SERIES
               if not any(c[1] == k and c[2] == i for c in curves)]
    if missing:
        lines += ["Not in this run (no curve): " + ", ".join(missing) + ".", ""]
    lines += HISTORY
    # Kernels.
    kernels = []
    for r in rows.values():
        if r["kernel"] != "Machine" and r["kernel"] not in kernels:
            kernels.append(r["kernel"])
    for k in kernels:
        mine = [r for r in rows.values() if r["kernel"] == k]
        peers = sorted({r["impl"] for r in mine if r["impl"] not in ("ref", "simd")})
        counter_names = sorted({c for r in mine for c in r["counters"]})
        has_ref = any(r["impl"] == "ref" for r in mine)
        fracs = {id(r): frac_of_limit(r, rows) for r in mine}
        head = ["impl", "size", "threads", "median"] + counter_names + (["vs ref"] if has_ref else []) + \
               [f"vs {p}" for p in peers] + (["frac_of_limit"] if any(fracs.values()) else [])
        lines += [f"## {k}", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for r in mine:
            def ratio(impl):
                s = speedup(r, rows, impl)
                return "" if s is None else f"{s:.2f}×"
            cells = [r["impl"], r["size"], str(r["threads"]),
                     f"{fmt_time(r['us'])} ± {fmt_time(r['spread_us'])}"]
            cells += [fmt_rate(r["counters"][c]) if c in r["counters"] else "" for c in counter_names]
            cells += ([ratio("ref")] if has_ref else []) + [ratio(p) for p in peers]
            if "frac_of_limit" in head:
                f = fracs[id(r)]
                cells.append("" if f is None else f"{f[0]:.2f} of {f[1]}")
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


BINDINGS_HEADING = "## Python binding overhead"
BINDINGS_SCRIPT = "python/bench/bench_bindings.py"


def bindings_section(python_build):
    """The binding-overhead section (python/bench/bench_bindings.py), or None without the module."""
    if not os.path.isdir(os.path.join(python_build, "spot")):
        return None
    env = dict(os.environ, PYTHONPATH=python_build)
    out = subprocess.run(["/usr/bin/python3", BINDINGS_SCRIPT], env=env, check=True, capture_output=True,
                         text=True).stdout
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    commit = (git("rev-parse", "HEAD") or "unknown")[:12]
    return "\n".join([BINDINGS_HEADING, "",
                      f"Run {date}, commit `{commit}`, {cpu_model()}, by `PYTHONPATH={python_build} "
                      f"/usr/bin/python3 {BINDINGS_SCRIPT}` (also run by this report):", "",
                      out.strip(), ""])


def replace_section(page, heading, section):
    """`page` with the section starting at `heading` (up to the next "## ") replaced by `section`, or appended."""
    start = page.find(heading + "\n")
    if start < 0:
        return page.rstrip("\n") + "\n\n" + section
    end = page.find("\n## ", start + len(heading))
    return page[:start] + section + ("" if end < 0 else page[end:])


SOAK_HEADING = "## Soak"
# Sections written from other tools' runs, carried over like the soak's.
CARRIED_HEADINGS = (SOAK_HEADING, "## Under load", "## Two cores", "## Tail latency")


def section_of(page, heading):
    """The section of `page` starting at `heading` (up to the next "## "), or None."""
    start = page.find(heading + "\n")
    if start < 0:
        return None
    end = page.find("\n## ", start + len(heading))
    return page[start:] if end < 0 else page[start:end + 1]


def carry_over(new_page, old_page, heading):
    """`new_page` with `old_page`'s section at `heading` put in (replacing or appended), if it had one."""
    section = section_of(old_page or "", heading)
    if section is None:
        return new_page
    return replace_section(new_page, heading, section.rstrip("\n") + "\n")


# -------------------------------------------------------------------- main
def main(argv=None):
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog=f"Regression rule: {REGRESSION_RULE}. Exit status 0 unless --fail-on-regression "
               "(then 1 on a regression); 2 for bad input.",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench", default="build/release/bench/spot_bench", help="spot_bench binary")
    ap.add_argument("--filter", default=".", help="--benchmark_filter regex (default: everything)")
    ap.add_argument("--repetitions", type=int, default=5, help="repetitions per benchmark (default 5)")
    ap.add_argument("--out", default="docs/performance.md", help="the page")
    ap.add_argument("--svg", default="docs/growth.svg", help="growth plot, embedded in the page")
    ap.add_argument("--history", default="bench/history.jsonl", help="JSON-lines history file")
    ap.add_argument("--no-history", action="store_true", help="compare, but do not append")
    ap.add_argument("--json", default="", help="also save spot_bench's raw JSON here")
    ap.add_argument("--from-json", default="", help="use this saved spot_bench JSON instead of running")
    ap.add_argument("--fail-on-regression", action="store_true", help="exit 1 when a benchmark regressed")
    ap.add_argument("--python-build", default="build/release/python",
                    help="the built Python module, for the binding-overhead section")
    ap.add_argument("--bindings-only", action="store_true",
                    help="only re-run the binding-overhead benchmark and replace its section of --out")
    args = ap.parse_args(argv)

    if args.bindings_only:
        try:
            section = bindings_section(args.python_build)
            if section is None:
                print(f"bench_report: {args.python_build}: no Python module (build the spot_python target)",
                      file=sys.stderr)
                return 2
            with open(args.out) as f:
                page = f.read()
        except (OSError, subprocess.CalledProcessError) as e:
            print(f"bench_report: {e}", file=sys.stderr)
            return 2
        with open(args.out, "w") as f:
            f.write(replace_section(page, BINDINGS_HEADING, section))
        print(f"wrote the binding-overhead section of {args.out}")
        return 0

    try:
        if args.from_json:
            with open(args.from_json) as f:
                data = json.load(f)
        else:
            if not os.access(args.bench, os.X_OK):
                print(f"bench_report: {args.bench}: no such executable (build the spot_bench target)",
                      file=sys.stderr)
                return 2
            data = run_bench(args.bench, args.filter, args.repetitions)
    except (OSError, json.JSONDecodeError, subprocess.CalledProcessError) as e:
        print(f"bench_report: {args.from_json or args.bench}: {e}", file=sys.stderr)
        return 2
    if args.json:
        os.makedirs(os.path.dirname(args.json) or ".", exist_ok=True)
        with open(args.json, "w") as f:
            json.dump(data, f, indent=1)

    rows = summarize(data)
    ctx = data.get("context", {})
    commit = git("rev-parse", "HEAD") or "unknown"
    meta = dict(
        commit=commit,
        dirty=bool(git("status", "--porcelain", "--untracked-files=no")),
        date=datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        machine=dict(cpu=cpu_model(), cores=os.cpu_count(), host=ctx.get("host_name", "?"),
                     mhz=ctx.get("mhz_per_cpu")),
        dispatch_target=ctx.get("spot_simd_target", "?"),
        available_targets=ctx.get("spot_available_targets", "?"),
        compiler=compiler_of(args.bench),
        repetitions=max((r["reps"] for r in rows.values()), default=0),
        filter=args.filter)
    command = " ".join(["python3", "tools/bench_report.py"] +
                       ([f"--filter '{args.filter}'"] if args.filter != "." else []) +
                       [f"--repetitions {args.repetitions}"])
    meta["command"] = command

    previous = last_entry(args.history)
    entry = history_entry(rows, meta)
    regressions, improvements = compare(entry["benchmarks"], previous["benchmarks"]) if previous else ([], [])
    curves = growth_curves(rows)

    svg_rel = os.path.relpath(args.svg, os.path.dirname(os.path.abspath(args.out)) or ".")
    os.makedirs(os.path.dirname(args.svg) or ".", exist_ok=True)
    with open(args.svg, "w") as f:
        f.write(svg_growth(curves))
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    page = render_page(rows, meta, command, regressions, improvements, previous, curves, svg_rel)
    try:
        section = bindings_section(args.python_build)
    except (OSError, subprocess.CalledProcessError) as e:
        print(f"bench_report: {BINDINGS_SCRIPT}: {e}", file=sys.stderr)
        return 2
    if section is not None:
        page = replace_section(page, BINDINGS_HEADING, section)
    try:
        with open(args.out) as f:
            old_page = f.read()
        for heading in CARRIED_HEADINGS:
            page = carry_over(page, old_page, heading)
    except OSError:
        pass  # no earlier page: nothing to carry over
    with open(args.out, "w") as f:
        f.write(page)
    if not args.no_history:
        append_entry(args.history, entry)

    print(f"wrote {args.out}, {args.svg} ({len(rows)} benchmarks)"
          + ("" if args.no_history else f"; appended to {args.history}"))
    for name, old, new in regressions:
        print(f"REGRESSION {name}: {fmt_time(old)} -> {fmt_time(new)} ({new / old:.2f}x)")
    return 1 if args.fail_on_regression and regressions else 0


if __name__ == "__main__":
    sys.exit(main())
