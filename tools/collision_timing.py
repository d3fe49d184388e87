#!/usr/bin/python3
"""When the collisions of `spot eval` runs happen, counted from the moment
the pedestrian first came within d_f (docs/model.md O2, the collision
breakdown).

    /usr/bin/python3 tools/collision_timing.py out/a/results.json [out/b/results.json ...]

For each trial that ended in a collision, the encounter it ended in is the
one whose time within d_f runs up to the end of the flight (else the last
one entered before it); its t_enter_s gives the time from first within d_f
to the collision, its lead_possible_s how early any camera could have seen
it. Prints the counts per bin, all methods pooled, and per method.
"""
import collections
import json
import sys

BINS = ((0.0, 1.5), (1.5, 3.0), (3.0, float("inf")))


def collision_encounter(trial):
    end = trial["flight_time_s"]
    entered = [e for e in trial.get("encounter_list") or [] if e["t_enter_s"] <= end + 1e-6]
    if not entered:
        return None
    ending = [e for e in entered if abs(e["t_enter_s"] + e["within_s"] - end) < 0.05]
    return max(ending or entered, key=lambda e: e["t_enter_s"])


def main(paths):
    if not paths:
        sys.exit(__doc__)
    counts = collections.defaultdict(collections.Counter)
    for path in paths:
        try:
            trials = json.load(open(path))["trials"]
        except (OSError, ValueError, KeyError) as e:
            print(f"collision_timing: {path}: {e}", file=sys.stderr)
            sys.exit(2)
        for t in trials:
            if t["outcome"] != "collision":
                continue
            e = collision_encounter(t)
            for key in ("all", t["method"]):
                c = counts[key]
                c["collisions"] += 1
                if e is None:
                    c["no encounter"] += 1
                    continue
                within = t["flight_time_s"] - e["t_enter_s"]
                for lo, hi in BINS:
                    if lo <= within < hi:
                        c[f"[{lo:g}, {hi:g}) s"] += 1
                if e["lead_possible_s"] is not None and e["lead_possible_s"] < 0.3:
                    c["possible lead < 0.3 s"] += 1
    for key in ["all"] + sorted(k for k in counts if k != "all"):
        c = counts[key]
        parts = [f"{name} {c[name]}" for name in
                 ["collisions"] + [f"[{lo:g}, {hi:g}) s" for lo, hi in BINS] +
                 ["possible lead < 0.3 s", "no encounter"]]
        print(f"{key}: " + ", ".join(parts))


if __name__ == "__main__":
    main(sys.argv[1:])
