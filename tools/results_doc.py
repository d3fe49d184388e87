#!/usr/bin/env python3
"""Writes docs/results.md from `spot eval` output directories.

    python3 tools/results_doc.py --eval out/eval [--families DIR] [--range DIR]
                                 [--sweep DIR] [--faults DIR] [--out docs/results.md] [--command "..."]
    python3 tools/results_doc.py --faults DIR [--out docs/results.md]

Every number in the page comes from the runs' results.json: --eval (the
shipped scenarios), --families (a `spot eval --family ...` run), --range
(DIR/r<metres>/ of a range sweep), --sweep (DIR/w<weight>/ of a
recognized-weight sweep), --faults (DIR/nominal/ and DIR/<fault>_<level>/ of
tools/faults_sweep.sh). tools/results_sweep.sh makes the others. The
metrics' column labels come from the simulator's metric table
(`SPOT eval --list-metrics`, SPOT = --spot, default build/release/tools/spot),
where each metric is named once. The
pictures are copied into docs/results/. The acceptance checks of issue #5
are evaluated on the averaged row. Standard library only, except the fault
picture (matplotlib). With --faults and no --eval only the page's "Faults"
section is written (replaced, or inserted before the analysis), the rest of
the page and its pictures are kept.
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys

METHODS = ["spot", "spot_star", "ego", "aasa", "omni"]
NAMES = {"spot": "SPOT", "spot_star": "SPOT*", "ego": "EGO", "aasa": "AASA", "omni": "omni (ref.)"}
PAPER = {"spot": (100.0, 4.02, 49.67), "spot_star": (64.0, 2.76, 41.59),
         "ego": (40.0, 1.15, 10.98), "aasa": (72.0, 3.06, 48.53)}


# The simulator's metric table (tools/sim/metric_table.cc) by results.json
# key: each metric's label (unit included) is named there once and read here
# from `spot eval --list-metrics` (load_metrics()).
METRICS = {}


def load_metrics(spot):
    """Fills METRICS from `SPOT eval --list-metrics`; exits when it cannot."""
    try:
        out = subprocess.run([spot, "eval", "--list-metrics"], capture_output=True, text=True, check=True).stdout
        METRICS.update({m["key"]: m for m in json.loads(out)})
    except (OSError, subprocess.CalledProcessError, ValueError, KeyError) as e:
        sys.exit(f"results_doc.py: the metric labels come from `{spot} eval --list-metrics` (--spot): {e}")


def label(key, suffix=""):
    """The metric table's label of KEY (e.g. "lead time s"), then SUFFIX."""
    return METRICS[key]["label"] + suffix


def num(x, fmt="{:.2f}"):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "n/a"
    return fmt.format(x)


def row(m, s):
    return (f"| {NAMES.get(m, m)} | {num(100 * s['success_ratio'], '{:.0f}')} | "
            f"{num(s.get('lead_time_s'))} ± {num(s.get('lead_time_sd'))} | "
            f"{num(None if s.get('coverage_ratio') is None else 100 * s['coverage_ratio'], '{:.1f}')} | "
            f"{s.get('collisions', 0)} | {s.get('timeouts', 0)} | {num(s.get('planner_ms_median'))} |")


def table(block, methods, with_paper=False):
    head = (f"| method | {label('success_ratio')} | {label('lead_time_s', ' (± sd)')} | {label('coverage_ratio')} | "
            f"collisions | timeouts | {label('planner_ms_median')} |")
    sep = "|---|---|---|---|---|---|---|"
    if with_paper:
        head += f" paper: {label('success_ratio')} / {label('lead_time_s')} / {label('coverage_ratio')} |"
        sep += "---|"
    out = [head, sep]
    for m in methods:
        if m not in block:
            continue
        line = row(m, block[m])
        if with_paper:
            p = PAPER.get(m)
            line += f" {p[0]:.0f} / {p[1]:.2f} / {p[2]:.1f} |" if p else " – |"
        out.append(line)
    return "\n".join(out)


def ci(x, c, fmt="{:.2f}", scale=1.0):
    """x [lo, hi] with a scale, n/a for missing values."""
    if x is None:
        return "n/a"
    lo, hi = (c or [None, None])
    return (f"{num(scale * x, fmt)} [{num(None if lo is None else scale * lo, fmt)}, "
            f"{num(None if hi is None else scale * hi, fmt)}]")


def pval(p):
    if p is None:
        return "n/a"
    return "< 0.001" if p < 0.001 else f"{p:.3f}"


def bound_table(block, methods):
    """The opportunity bound and the intervals of one block of summaries."""
    out = [f"| method | trials | {label('success_ratio', ' [Wilson 95 %]')} | {label('lead_time_s', ' [95 %]')} | "
           f"{label('lead_possible_s', ' [95 %]')} | camera efficiency [95 %] | {label('missed_lead_s')} | "
           f"{label('coverage_ratio', ' [95 %]')} | {label('coverage_possible_ratio', ' [95 %]')} | "
           "coverage efficiency [95 %] |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for m in methods:
        if m not in block:
            continue
        b = block[m]
        out.append(f"| {NAMES.get(m, m)} | {b['trials']} | {ci(b['success_ratio'], b.get('success_ci'), '{:.0f}', 100)} | "
                   f"{ci(b.get('lead_time_s'), b.get('lead_time_ci'))} | "
                   f"{ci(b.get('lead_possible_s'), b.get('lead_possible_ci'))} | "
                   f"{ci(b.get('camera_efficiency'), b.get('camera_efficiency_ci'))} | {num(b.get('missed_lead_s'))} | "
                   f"{ci(b.get('coverage_ratio'), b.get('coverage_ci'), '{:.1f}', 100)} | "
                   f"{ci(b.get('coverage_possible_ratio'), b.get('coverage_possible_ci'), '{:.1f}', 100)} | "
                   f"{ci(b.get('coverage_efficiency'), b.get('coverage_efficiency_ci'))} |")
    return "\n".join(out)


def paired_table(pairs):
    """SPOT against each competitor on the same worlds and seeds."""
    if not pairs:
        return ""
    out = ["| pair | pairs | success points (McNemar p) | lead s (sign p) | "
           f"{label('lead_possible_s', ' (vantage)')} | coverage points (sign p) |", "|---|---|---|---|---|---|"]
    for c in pairs:
        su, le, lp, co = c["success"], c["lead_time_s"], c["lead_possible_s"], c["coverage_ratio"]
        out.append(f"| {NAMES.get(c['a'], c['a'])} − {NAMES.get(c['b'], c['b'])} | {su['pairs']} | "
                   f"{ci(su['difference'], su['ci'], '{:+.0f}', 100)} ({pval(su['mcnemar_p'])}) | "
                   f"{ci(le['mean'], le['ci'], '{:+.2f}')} ({pval(le['sign_test_p'])}) | "
                   f"{ci(lp['mean'], lp['ci'], '{:+.2f}')} | "
                   f"{ci(co['mean'], co['ci'], '{:+.1f}', 100)} ({pval(co['sign_test_p'])}) |")
    return "\n".join(out)


def block_section(L, res, key, block, methods, copied, prefix, picture_methods=("spot", "ego")):
    """One scenario or family: Table II shape, the bound, the paired differences, pictures."""
    L.append(table(block, methods) + "\n")
    if "verdicts" in res and key in res["verdicts"]:
        L.append(f"Opportunity bound, verdict: **{res['verdicts'][key]}**\n")
    L.append(bound_table(block, methods) + "\n")
    pt = paired_table(res.get("paired", {}).get(key, []))
    if pt:
        L.append("Paired differences, SPOT minus each competitor on the same worlds and seeds (95 % intervals):\n")
        L.append(pt + "\n")
    pics = [f"![{key}, {NAMES[m]}](results/{prefix}{key}_{m}.png)" for m in picture_methods
            if f"{prefix}{key}_{m}.png" in copied]
    if f"{prefix}{key}_bound.png" in copied:
        pics.append(f"![{key}: lead achieved against possible](results/{prefix}{key}_bound.png)")
    L.extend(pics)
    others = [f"[{NAMES[m]}](results/{prefix}{key}_{m}.png)" for m in methods
              if f"{prefix}{key}_{m}.png" in copied and m not in picture_methods]
    if others:
        L.append("\nThe other methods' pictures: " + ", ".join(others) + ".")
    L.append("")


def copy_pictures(src, dst, prefix=""):
    copied = []
    for f in sorted(os.listdir(src)):
        if f.endswith(".png"):
            shutil.copy(os.path.join(src, f), os.path.join(dst, prefix + f))
            copied.append(prefix + f)
    return copied


def load(path):
    try:
        return json.load(open(os.path.join(path, "results.json")))
    except (OSError, ValueError) as e:
        print(f"results_doc: {path}/results.json: {e}", file=sys.stderr)
        sys.exit(2)


# The fault sweep (tools/faults_sweep.sh): its presets in the order of
# `spot eval --faults list`, and the targets of issue #17.
FAULTS = ["drops", "bursts", "latency", "depth_noise", "depth_holes", "depth_invalid", "pose_noise", "pose_jump",
          "missed_detections", "false_positives", "detection_noise", "replan_jitter", "servo_lag", "servo_stick"]
LEVELS = ["mild", "moderate", "severe"]
FAULT_METHODS = ["spot", "ego"]
SUCCESS_DROP_POINTS = 10.0  # target: at "moderate", SPOT's success within 10 points of nominal
STOPPED_GAP_S = 1.0         # a replan gap longer than this (s) counts as replanning stopped


def pooled(trials, method):
    """A method's trials of one fault run pooled over its scenarios."""
    t = [x for x in trials if x["method"] == method]
    if not t:
        return None

    def mean(key):
        v = [x[key] for x in t if x.get(key) is not None]
        return sum(v) / len(v) if v else None

    rob = [x.get("robustness", {}) for x in t]
    clear = [x["min_dynamic_clearance_m"] for x in t if x.get("min_dynamic_clearance_m") is not None]
    return {"trials": len(t), "success": sum(1 for x in t if x["success"]) / len(t),
            "collisions": sum(1 for x in t if x["outcome"] == "collision"),
            "min_clearance": min(clear) if clear else None,
            "lead": mean("lead_time_s"), "coverage": mean("coverage_ratio"),
            "throws": sum(r.get("planner_exceptions", 0) for r in rob),
            "nonfinite": sum(r.get("nonfinite_outputs", 0) for r in rob),
            "gap": max((r.get("max_replan_gap_s", 0.0) for r in rob), default=0.0),
            "stopped": sum(1 for r in rob if r.get("max_replan_gap_s", 0.0) > STOPPED_GAP_S),
            "dropped": sum(r.get("frames_dropped", 0) for r in rob),
            "delivered": sum(r.get("frames_delivered", 0) for r in rob),
            "first_exception": next((r["first_exception"] for r in rob if r.get("first_exception")), "")}


def fault_description(spot, key):
    """`spot eval --faults list`'s description of KEY (e.g. drops:moderate)."""
    if not spot or not os.path.exists(spot):
        return ""
    try:
        out = subprocess.run([spot, "eval", "--faults", "list"], capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return ""
    for line in out.splitlines():
        parts = line.split(None, 1)
        if len(parts) == 2 and parts[0] == key:
            return parts[1]
    return ""


def faults_picture(runs, path):
    """Success against fault level, one line per fault, a panel per method."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        print(f"results_doc: no fault picture ({e})", file=sys.stderr)
        return False
    fig, axes = plt.subplots(1, len(FAULT_METHODS), figsize=(12, 5.6), sharey=True)
    x = list(range(len(LEVELS) + 1))
    cmap = plt.get_cmap("tab20")
    for ax, m in zip(axes, FAULT_METHODS):
        nominal = runs["nominal"][m]["success"] * 100
        for i, f in enumerate(FAULTS):
            ys = [nominal] + [100 * runs[f"{f}_{lv}"][m]["success"] if f"{f}_{lv}" in runs else float("nan")
                              for lv in LEVELS]
            dx = 0.012 * (i - (len(FAULTS) - 1) / 2)  # a small offset: coinciding lines stay visible
            ax.plot([v + dx for v in x], ys, marker="o", markersize=4, color=cmap(i % 20), label=f,
                    linestyle="-" if i % 2 == 0 else "--")
        if m == "spot":
            ax.axhline(nominal - SUCCESS_DROP_POINTS, color="grey", linestyle=":", linewidth=1)
            ax.annotate("nominal − 10 points", (0.05, nominal - SUCCESS_DROP_POINTS + 1), color="grey", fontsize=8)
        ax.set_xticks(x, ["nominal"] + LEVELS)
        ax.set_title(NAMES[m])
        ax.set_xlabel("fault level")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("success % (4 scenarios pooled)")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=7, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return True


def faults_section(fdir, pics, spot=None):
    """The "Faults" section: targets, a table per fault, the picture."""
    runs, cfg = {}, None
    for d in ["nominal"] + [f"{f}_{lv}" for f in FAULTS for lv in LEVELS]:
        p = os.path.join(fdir, d)
        if os.path.exists(os.path.join(p, "results.json")):
            r = load(p)
            cfg = cfg or r["config"]
            runs[d] = {m: pooled(r["trials"], m) for m in FAULT_METHODS}
    if "nominal" not in runs:
        print(f"results_doc: {fdir}/nominal/results.json: missing (tools/faults_sweep.sh)", file=sys.stderr)
        sys.exit(2)
    L = ["## Faults\n"]
    build = cfg.get("build", {})
    scen = ", ".join(s if isinstance(s, str) else s.get("name", "?") for s in cfg.get("scenarios", []))
    L.append("What SPOT and EGO do when the planner's inputs degrade (`spot eval --faults NAME:LEVEL`, issue #17; "
             "the faults and their presets: [simulator.md](simulator.md#faults), `spot eval --faults list`). "
             f"Generated by `tools/faults_sweep.sh` at commit `{build.get('commit', '?')}`"
             f"{' (dirty tree)' if build.get('dirty') else ''}: {cfg.get('trials')} trials per scenario and method "
             f"on {scen}, seeds {cfg.get('seed')}…{cfg.get('seed', 0) + cfg.get('trials', 1) - 1}; the same worlds, "
             "seeds and fault realizations for both methods. Each cell pools the "
             f"{runs['nominal']['spot']['trials']} trials of a method over the scenarios: success %, collisions "
             "(trials), minimum clearance (the smallest over the trials, m, UAV disk to pedestrian disk), lead time "
             "(s) and coverage (%) (means over the trials with an encounter). The robustness counters sum both "
             "methods: planner exceptions, non-finite outputs, and the longest time without a successful replan "
             f"(s; above {STOPPED_GAP_S:g} s counts as replanning stopped).\n")
    nom = runs["nominal"]
    # The targets.
    L.append("### Targets\n")
    L.append(f"At \"moderate\", SPOT's success within {SUCCESS_DROP_POINTS:g} points of nominal "
             f"({100 * nom['spot']['success']:.0f} %), and no method's planner ever throws, returns a non-finite "
             "output or stops replanning (any fault, any level):\n")
    L.append("| preset | SPOT success % | − nominal, points | within 10 points | throws | non-finite | "
             "longest replan gap s | met |")
    L.append("|---|---|---|---|---|---|---|---|")
    missed, not_run, clean_all = [], [], True
    for f in FAULTS:
        k = f"{f}_moderate"
        if k not in runs:
            L.append(f"| {f} | – | – | – | – | – | – | not run |")
            not_run.append(f)
            continue
        s = runs[k]["spot"]
        d = 100 * (s["success"] - nom["spot"]["success"])
        within = d >= -SUCCESS_DROP_POINTS - 1e-9
        throws = sum(runs[f"{f}_{lv}"][m]["throws"] for lv in LEVELS for m in FAULT_METHODS if f"{f}_{lv}" in runs)
        nonf = sum(runs[f"{f}_{lv}"][m]["nonfinite"] for lv in LEVELS for m in FAULT_METHODS if f"{f}_{lv}" in runs)
        gap = max(runs[f"{f}_{lv}"][m]["gap"] for lv in LEVELS for m in FAULT_METHODS if f"{f}_{lv}" in runs)
        clean = throws == 0 and nonf == 0 and gap <= STOPPED_GAP_S
        clean_all = clean_all and clean
        if not within:
            missed.append(f)
        L.append(f"| {f} | {100 * s['success']:.0f} | {d:+.0f} | {'yes' if within else '**no**'} | {throws} | {nonf} | "
                 f"{gap:.2f} | {'yes' if within and clean else '**no**'} |")
    L.append("")
    run_count = len(FAULTS) - len(not_run)
    L.append(f"Success target met for {run_count - len(missed)} of the {run_count} presets run"
             f"{' (missed: ' + ', '.join(missed) + ')' if missed else ''}"
             f"{'; not run: ' + ', '.join(not_run) if not_run else ''}; robustness "
             f"{'clean in every run' if clean_all else '**not clean** (see the tables)'}.\n")
    if os.path.isdir(pics) and faults_picture(runs, os.path.join(pics, "faults_success.png")):
        L.append("![Success against fault level, SPOT and EGO](results/faults_success.png)\n")
    for f in FAULTS:
        L.append(f"### {f}\n")
        L.append(f"| level | fault | {label('success_ratio')} SPOT / EGO | collisions SPOT / EGO | "
                 f"{label('min_dynamic_clearance_m')} SPOT / EGO | {label('lead_time_s')} SPOT / EGO | "
                 f"{label('coverage_ratio')} SPOT / EGO | frames dropped % | throws | non-finite | "
                 "longest replan gap s |")
        L.append("|---|---|---|---|---|---|---|---|---|---|---|")
        for lv in ["nominal"] + LEVELS:
            k = "nominal" if lv == "nominal" else f"{f}_{lv}"
            if k not in runs:
                continue
            a, b = runs[k]["spot"], runs[k]["ego"]
            pair = lambda key, fmt="{:.2f}", sc=1.0: " / ".join(  # noqa: E731
                num(None if x[key] is None else sc * x[key], fmt) for x in (a, b))
            ds = "" if lv == "nominal" else f" ({100 * (a['success'] - nom['spot']['success']):+.0f} / " \
                                            f"{100 * (b['success'] - nom['ego']['success']):+.0f})"
            frames = a["dropped"] + b["dropped"] + a["delivered"] + b["delivered"]
            drop = 100 * (a["dropped"] + b["dropped"]) / frames if frames else 0.0
            what = "no fault" if lv == "nominal" else (fault_description(spot, f"{f}:{lv}") or f"{f}:{lv}")
            L.append(f"| {lv} | {what} | {pair('success', '{:.0f}', 100)}{ds} | {a['collisions']} / {b['collisions']} | "
                     f"{pair('min_clearance')} | {pair('lead')} | {pair('coverage', '{:.1f}', 100)} | {drop:.1f} | "
                     f"{a['throws'] + b['throws']} | {a['nonfinite'] + b['nonfinite']} | {max(a['gap'], b['gap']):.2f} |")
        L.append("")
        ex = next((runs[k][m]["first_exception"] for k in runs if k.startswith(f + "_") for m in FAULT_METHODS
                   if runs[k][m]["first_exception"]), "")
        if ex:
            L.append(f"First planner exception: `{ex}`\n")
    return "\n".join(L)


def replace_section(page, section, before="## What the numbers say, and why"):
    """`page` with its "## Faults" section replaced by `section` (or inserted before `before`, or appended)."""
    start = page.find("\n## Faults\n")
    if start >= 0:
        end = page.find("\n## ", start + 1)
        return page[:start + 1] + section + ("\n" + page[end + 1:] if end >= 0 else "\n")
    at = page.find(before)
    if at >= 0:
        return page[:at] + section + "\n" + page[at:]
    return page.rstrip("\n") + "\n\n" + section + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--eval")
    ap.add_argument("--faults", help="DIR of tools/faults_sweep.sh (DIR/nominal, DIR/<fault>_<level>)")
    ap.add_argument("--spot", default="build/release/tools/spot",
                    help="the binary for the metric labels (eval --list-metrics) and the faults' descriptions")
    ap.add_argument("--sweep")
    ap.add_argument("--families")
    ap.add_argument("--range")
    ap.add_argument("--out", default="docs/results.md")
    ap.add_argument("--command", default="tools/run.sh   # = spot eval --out out/eval")
    a = ap.parse_args()
    load_metrics(a.spot)
    pics = os.path.join(os.path.dirname(a.out), "results")
    if not a.eval:
        if not a.faults:
            ap.error("--eval is required (or --faults alone: only the Faults section)")
        section = faults_section(a.faults, pics, a.spot)
        page = open(a.out).read() if os.path.exists(a.out) else "# Results: Table II in our simulator\n"
        with open(a.out, "w") as f:
            f.write(replace_section(page, section))
        print(f"results_doc: wrote the Faults section of {a.out}")
        return 0
    res = load(a.eval)
    cfg = res["config"]
    build = cfg.get("build", {})
    methods = [m for m in METHODS if m in res["average"]]
    os.makedirs(pics, exist_ok=True)
    for f in os.listdir(pics):  # pictures of an earlier run must not linger
        if f.endswith(".png"):
            os.remove(os.path.join(pics, f))
    copied = copy_pictures(a.eval, pics)

    avg = res["average"]
    spot, ego = avg.get("spot"), avg.get("ego")
    checks = []
    if spot and ego:
        others = [m for m in methods if m not in ("spot", "omni")]
        checks = [
            ("SPOT's success ≥ 95 %", f"{100 * spot['success_ratio']:.0f} %", spot["success_ratio"] >= 0.95),
            ("SPOT leads every baseline on success",
             ", ".join(f"{NAMES[m]} {100 * avg[m]['success_ratio']:.0f} %" for m in others),
             all(spot["success_ratio"] > avg[m]["success_ratio"] for m in others)),
            ("SPOT leads every baseline on lead time",
             f"SPOT {spot['lead_time_s']:.2f} s; " + ", ".join(f"{NAMES[m]} {avg[m]['lead_time_s']:.2f} s" for m in others),
             all(spot["lead_time_s"] > avg[m]["lead_time_s"] for m in others)),
            ("SPOT's lead time ≥ EGO's + 2 s", f"{spot['lead_time_s'] - ego['lead_time_s']:+.2f} s",
             spot["lead_time_s"] >= ego["lead_time_s"] + 2.0),
            ("SPOT's coverage ≥ 3 × EGO's", f"{spot['coverage_ratio'] / max(ego['coverage_ratio'], 1e-12):.2f} ×",
             spot["coverage_ratio"] >= 3.0 * ego["coverage_ratio"]),
        ]

    L = []
    L.append("# Results: Table II in our simulator\n")
    L.append("Generated by `python3 tools/results_doc.py` from the output of\n")
    L.append(f"```sh\n{a.command}\n```\n")
    L.append(f"at commit `{build.get('commit', '?')}`{' (dirty tree)' if build.get('dirty') else ''}, "
             f"{build.get('compiler', '?')} {build.get('build_type', '')}; "
             f"{cfg.get('trials')} trials per scenario and method, seeds {cfg.get('seed')}…"
             f"{cfg.get('seed', 0) + cfg.get('trials', 1) - 1}, d_f = {cfg.get('d_f')} m. "
             "Runs are deterministic: the same command at the same commit gives the same numbers on any machine. "
             "How the simulator works and what the metrics mean: [simulator.md](simulator.md).\n")
    L.append("## Acceptance (issue #5), on the average over street, corner and museum\n")
    L.append("| criterion | measured | met |\n|---|---|---|")
    for c, v, ok in checks:
        L.append(f"| {c} | {v} | {'yes' if ok else '**no**'} |")
    L.append("")
    L.append(f"## Averaged over {', '.join(res.get('average_over', []))} (the paper's Table II has no forest)\n")
    L.append(table(avg, methods, with_paper=True) + "\n")
    if "table2.png" in copied:
        L.append("![Table II: ours next to the paper's](results/table2.png)\n")
    L.append("The opportunity bound (what a 360° camera with the same detection rule could have seen from "
             "the flown path: [simulator.md](simulator.md#opportunity-bound)) and 95 % intervals, over the "
             "pooled trials of the averaged scenarios:\n")
    L.append(bound_table(avg, methods) + "\n")
    pt = paired_table(res.get("paired", {}).get("average", []))
    if pt:
        L.append(pt + "\n")
    verdicts = res.get("verdicts", {})
    if verdicts:
        L.append("## Verdicts\n")
        L.append("From the numbers (rule in [simulator.md](simulator.md#verdicts)): *geometry-bound* — the "
                 "possible lead is under 0.5 s for every method; *trajectory-bound* — a paired difference of the "
                 "possible lead between SPOT and a competitor of at least 0.2 s whose interval excludes 0; *camera-bound* — a method's camera "
                 "efficiency is under 0.8; *none* — every camera achieves what the geometry allows.\n")
        L.append(f"| scenario | verdict | {label('lead_possible_s', ', per method')} |\n|---|---|---|")
        for k in res.get("scenario_order", []):
            blk = res["scenarios"].get(k, {})
            L.append(f"| {k} | {verdicts.get(k, 'n/a')} | " +
                     ", ".join(f"{NAMES.get(m, m)} {num(blk[m].get('lead_possible_s'))}" for m in methods if m in blk) + " |")
        fam = load(a.families) if a.families else None
        if fam:
            for k in fam.get("scenario_order", []):
                blk = fam["scenarios"].get(k, {})
                L.append(f"| {k} | {fam.get('verdicts', {}).get(k, 'n/a')} | " +
                         ", ".join(f"{NAMES.get(m, m)} {num(blk[m].get('lead_possible_s'))}" for m in methods if m in blk) + " |")
        L.append("")
    for s in res.get("scenario_order", res["scenarios"].keys()):
        L.append(f"## {s}\n")
        block_section(L, res, s, res["scenarios"][s], methods, copied, "")
    if a.families:
        fam = load(a.families)
        fcfg = fam["config"]
        copied += copy_pictures(a.families, pics, "families_")
        fams = ", ".join(f"{f['name']} ({f['worlds']} worlds, world seed {f['world_seed']})" for f in fcfg.get("families", []))
        L.append("## Generated scenario families\n")
        L.append(f"`spot eval --family all` over {fams}; trial k of every method flies world k with seed "
                 f"{fcfg.get('seed')} + k (paired). The worlds are described in "
                 "[simulator.md](simulator.md#generated-scenario-families); pictures show world 0.\n")
        fmethods = [m for m in METHODS if m in fam["average"]]
        for k in fam.get("scenario_order", []):
            L.append(f"### {k}\n")
            block_section(L, fam, k, fam["scenarios"][k], fmethods, copied, "families_")
    if a.range and os.path.isdir(a.range):
        runs = []
        for d in os.listdir(a.range):
            p = os.path.join(a.range, d, "results.json")
            if d.startswith("r") and os.path.exists(p):
                runs.append((float(d[1:]), json.load(open(p))))
        runs.sort(key=lambda t: t[0])
        if runs:
            r0 = runs[0][1]
            rm = [m for m in METHODS if m in r0["average"]]
            fcfg = r0["config"].get("families", [])
            L.append("## Sensing range\n")
            L.append("The camera's range applied to every method alike (depth returns, belief clearing, sector "
                     "and J_v radius, the bound): `spot eval --family all --worlds "
                     f"{fcfg[0]['worlds'] if fcfg else '?'} --world-seed {fcfg[0]['world_seed'] if fcfg else '?'} "
                     "--range R` (other worlds than the family sweep's). Each cell: lead achieved / possible (s), "
                     "then coverage achieved / possible (%).\n")
            for k in r0.get("scenario_order", []):
                L.append(f"### {k}\n")
                L.append("| range m | " + " | ".join(NAMES.get(m, m) for m in rm) + f" | SPOT − EGO lead s [95 %] | SPOT − SPOT* {label('lead_possible_s', ' [95 %]')} |")
                L.append("|---|" + "---|" * (len(rm) + 2))
                for rng, rr in runs:
                    blk = rr["scenarios"].get(k, {})
                    cells = []
                    for m in rm:
                        b = blk.get(m)
                        if not b:
                            cells.append("–")
                            continue
                        cov = b.get("coverage_ratio")
                        pcov = b.get("coverage_possible_ratio")
                        cells.append(f"{num(b.get('lead_time_s'))} / {num(b.get('lead_possible_s'))}; "
                                     f"{num(None if cov is None else 100 * cov, '{:.0f}')} / "
                                     f"{num(None if pcov is None else 100 * pcov, '{:.0f}')}")
                    pairs = {c["b"]: c for c in rr.get("paired", {}).get(k, [])}
                    d_ego = pairs.get("ego", {}).get("lead_time_s")
                    d_star = pairs.get("spot_star", {}).get("lead_possible_s")
                    L.append(f"| {rng:g} | " + " | ".join(cells) + " | " +
                             (ci(d_ego["mean"], d_ego["ci"], "{:+.2f}") if d_ego else "–") + " | " +
                             (ci(d_star["mean"], d_star["ci"], "{:+.2f}") if d_star else "–") + " |")
                L.append("")
    if a.sweep and os.path.isdir(a.sweep):
        rows = []
        for d in sorted(os.listdir(a.sweep)):
            p = os.path.join(a.sweep, d, "results.json")
            if not d.startswith("w") or not os.path.exists(p):
                continue
            r = json.load(open(p))
            s = r["average"]["spot"]
            per = r["scenarios"]
            rows.append((float(d[1:]), s, per, r["config"]))
        if rows:
            rows.sort(key=lambda t: -t[0])
            c0 = rows[0][3]
            L.append("## The recognized-urgency weight w_r (docs/model.md Y8)\n")
            L.append(f"SPOT only, {c0.get('trials')} trials per scenario, seeds {c0.get('seed')}…"
                     f"{c0.get('seed', 0) + c0.get('trials', 1) - 1} — held out from the evaluation's seeds; "
                     "`spot eval --methods spot --seed 101 --recognized-weight W`. The paper's weight is 1; the default "
                     "is 0.001.\n")
            scen = [k for k in rows[0][2].keys()]
            L.append(f"| w_r | {label('success_ratio', ' (avg)')} | {label('lead_time_s', ' (avg)')} | "
                     f"{label('coverage_ratio', ' (avg)')} | " +
                     " | ".join(f"{k} success %" for k in scen) + " |")
            L.append("|---|---|---|---|" + "---|" * len(scen))
            for w, s, per, _ in rows:
                L.append(f"| {w:g} | {100 * s['success_ratio']:.0f} | {num(s['lead_time_s'])} | "
                         f"{num(100 * s['coverage_ratio'], '{:.1f}')} | " +
                         " | ".join(f"{100 * per[k]['spot']['success_ratio']:.0f}" for k in scen) + " |")
            L.append("")
    if a.faults:
        L.append(faults_section(a.faults, pics, a.spot))
        copied.append("faults_success.png")
    analysis = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results_analysis.md")
    if os.path.exists(analysis):
        L.append(open(analysis).read())
    with open(a.out, "w") as f:
        f.write("\n".join(L))
    print(f"results_doc: wrote {a.out} and {len(copied)} pictures in {pics}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
