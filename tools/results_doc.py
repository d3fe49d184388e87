#!/usr/bin/env python3
"""Writes docs/results.md from `spot eval` output directories.

    python3 tools/results_doc.py --eval out/eval [--families DIR] [--range DIR]
                                 [--sweep DIR] [--out docs/results.md] [--command "..."]

Every number in the page comes from the runs' results.json: --eval (the
shipped scenarios), --families (a `spot eval --family ...` run), --range
(DIR/r<metres>/ of a range sweep), --sweep (DIR/w<weight>/ of a
recognized-weight sweep). tools/results_sweep.sh makes all of them. The
pictures are copied into docs/results/. The acceptance checks of issue #5
are evaluated on the averaged row. Standard library only.
"""
import argparse
import json
import math
import os
import shutil
import sys

METHODS = ["spot", "spot_star", "ego", "aasa", "omni"]
NAMES = {"spot": "SPOT", "spot_star": "SPOT*", "ego": "EGO", "aasa": "AASA", "omni": "omni (ref.)"}
PAPER = {"spot": (100.0, 4.02, 49.67), "spot_star": (64.0, 2.76, 41.59),
         "ego": (40.0, 1.15, 10.98), "aasa": (72.0, 3.06, 48.53)}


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
    head = "| method | success % | lead time s (± sd) | coverage % | collisions | timeouts | planner ms median |"
    sep = "|---|---|---|---|---|---|---|"
    if with_paper:
        head += " paper: success % / lead s / coverage % |"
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
    out = ["| method | trials | success % [Wilson 95 %] | lead s [95 %] | possible lead s [95 %] | "
           "camera efficiency [95 %] | missed s | coverage % [95 %] | possible coverage % [95 %] | "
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
    out = ["| pair | pairs | success points (McNemar p) | lead s (sign p) | possible lead s (vantage) | "
           "coverage points (sign p) |", "|---|---|---|---|---|---|"]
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


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--eval", required=True)
    ap.add_argument("--sweep")
    ap.add_argument("--families")
    ap.add_argument("--range")
    ap.add_argument("--out", default="docs/results.md")
    ap.add_argument("--command", default="tools/run.sh   # = spot eval --out out/eval")
    a = ap.parse_args()
    res = load(a.eval)
    cfg = res["config"]
    build = cfg.get("build", {})
    methods = [m for m in METHODS if m in res["average"]]
    pics = os.path.join(os.path.dirname(a.out), "results")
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
        L.append("| scenario | verdict | possible lead s, per method |\n|---|---|---|")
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
                L.append("| range m | " + " | ".join(NAMES.get(m, m) for m in rm) + " | SPOT − EGO lead s [95 %] | SPOT − SPOT* possible lead s [95 %] |")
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
            L.append("| w_r | success % (avg) | lead time s (avg) | coverage % (avg) | " +
                     " | ".join(f"{k} success %" for k in scen) + " |")
            L.append("|---|---|---|---|" + "---|" * len(scen))
            for w, s, per, _ in rows:
                L.append(f"| {w:g} | {100 * s['success_ratio']:.0f} | {num(s['lead_time_s'])} | "
                         f"{num(100 * s['coverage_ratio'], '{:.1f}')} | " +
                         " | ".join(f"{100 * per[k]['spot']['success_ratio']:.0f}" for k in scen) + " |")
            L.append("")
    analysis = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results_analysis.md")
    if os.path.exists(analysis):
        L.append(open(analysis).read())
    with open(a.out, "w") as f:
        f.write("\n".join(L))
    print(f"results_doc: wrote {a.out} and {len(copied)} pictures in {pics}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
