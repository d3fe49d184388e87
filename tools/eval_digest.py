#!/usr/bin/python3
"""Prints the SHA-256 of a `spot eval` results.json's deterministic content.

The digest covers everything the evaluation computes from the scenarios, the
methods and the seeds (every trial's metrics and encounters, the summaries,
the paired differences, the verdicts). It leaves out what depends on the
machine and the build: wall-clock planner timings (every key starting with
"planner_ms") and config.build. Two runs of the same scenarios, methods and
seeds give the same digest whatever the thread count; a change of behaviour
anywhere in the planner, the kernels or the simulator changes it.

  tools/eval_digest.py RESULTS.json
"""
import hashlib
import json
import sys


def strip(value):
    if isinstance(value, dict):
        return {k: strip(v) for k, v in value.items() if not k.startswith("planner_ms")}
    if isinstance(value, list):
        return [strip(v) for v in value]
    return value


def digest(path):
    with open(path) as f:
        results = json.load(f)
    results.get("config", {}).pop("build", None)
    # repr of a float round-trips exactly, so the text is bitwise.
    text = json.dumps(strip(results), sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: eval_digest.py RESULTS.json")
    try:
        print(digest(sys.argv[1]))
    except (OSError, ValueError) as e:
        print(f"eval_digest.py: {sys.argv[1]}: {e}", file=sys.stderr)
        sys.exit(2)
