#!/usr/bin/env bash
# End-to-end check of `spot profile`: a short run writes report.md,
# report.html and trace.json; headless Chromium loads report.html and its
# script draws the plots (the SVGs get data-drawn="1" and bars/lines); the
# trace is valid Chrome trace-event JSON with stages nested in their step;
# an unknown scenario is bad input (exit 2, one line naming --scenario).
#   profile_html_test.sh path/to/spot
# Needs Chromium (Debian package `chromium`, tools/install-deps.sh): without
# it this test FAILS rather than skipping.
set -u
spot="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL $*"; exit 1; }

chromium_bin=""
for c in chromium chromium-browser google-chrome; do
  if command -v "$c" >/dev/null 2>&1; then chromium_bin=$(command -v "$c"); break; fi
done
[ -n "$chromium_bin" ] || fail "chromium not found: install the Debian package 'chromium' (tools/install-deps.sh) to run this test"
command -v python3 >/dev/null 2>&1 || fail "python3 not found"

"$spot" profile --scenario corner --time 3 --no-scaling --quiet --out "$work/p" >"$work/out" 2>"$work/err" ||
  { cat "$work/out" "$work/err"; fail "spot profile exited $?"; }
for f in report.md report.html trace.json; do
  [ -s "$work/p/$f" ] || fail "missing or empty $f"
done
grep -q "Stages of the full cycle" "$work/p/report.md" || fail "report.md lacks the stage table"
echo "ok   profile writes report.md, report.html, trace.json"

# Chromium in a throw-away profile; --dump-dom prints the DOM after the load
# event, i.e. after the report's script ran.
timeout 120 "$chromium_bin" --headless --no-sandbox --disable-gpu --no-first-run \
  --user-data-dir="$work/chromium" --dump-dom "file://$work/p/report.html" >"$work/dom.html" 2>"$work/chromium.err" ||
  { tail -5 "$work/chromium.err"; fail "chromium --dump-dom failed"; }
python3 - "$work/dom.html" <<'PY' || fail "plots not drawn in report.html"
import sys
from html.parser import HTMLParser

class Svgs(HTMLParser):
    def __init__(self):
        super().__init__()
        self.stack, self.svgs = [], {}
    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "svg" and "id" in a:
            self.stack.append(a["id"])
            self.svgs[a["id"]] = {"drawn": a.get("data-drawn"), "marks": 0}
        elif self.stack and tag in ("rect", "path", "polyline", "circle"):
            self.svgs[self.stack[-1]]["marks"] += 1
    def handle_endtag(self, tag):
        if tag == "svg" and self.stack:
            self.stack.pop()

p = Svgs()
p.feed(open(sys.argv[1], encoding="utf-8").read())
bad = []
for need in ("histogram", "timeseries", "stages"):
    s = p.svgs.get(need)
    if s is None: bad.append(need + ": no <svg id>")
    elif s["drawn"] != "1": bad.append(need + ": data-drawn is not 1")
    elif s["marks"] == 0: bad.append(need + ": no rect/path/polyline drawn")
for b in bad: print("  " + b)
sys.exit(1 if bad else 0)
PY
echo "ok   report.html plots drawn (histogram, timeseries, stages)"

python3 - "$work/p/trace.json" <<'PY' || fail "trace.json is not a valid trace"
import json, sys
events = json.load(open(sys.argv[1]))["traceEvents"]
assert events, "traceEvents is empty"
for e in events:
    for k in ("ph", "name", "pid", "tid", "ts"):
        assert k in e, "event without %s: %r" % (k, e)
xs = [e for e in events if e["ph"] == "X"]
assert xs, "no complete (X) events"
steps = {}
for e in xs:
    assert "dur" in e and e["dur"] >= 0 and e["ts"] >= 0, "bad X event %r" % e
    if e["cat"] == "planner":
        steps.setdefault(e["tid"], []).append(e)
assert any(e["name"] == "cycle" for e in xs), "no cycle events"
for e in xs:
    if e["cat"] != "stage":
        continue
    inside = any(s["ts"] <= e["ts"] + 1e-3 and e["ts"] + e["dur"] <= s["ts"] + s["dur"] + 1e-3
                 for s in steps.get(e["tid"], []))
    assert inside, "stage event not inside a step on its track: %r" % e
PY
echo "ok   trace.json: traceEvents with ph/name/ts, X events with dur, stages nested in steps"

"$spot" profile --scenario no_such_scenario --out "$work/bad" >"$work/out" 2>"$work/err"
got=$?
[ "$got" -eq 2 ] || { cat "$work/err"; fail "unknown scenario: exit $got, want 2"; }
[ "$(wc -l <"$work/err")" -eq 1 ] || { cat "$work/err"; fail "unknown scenario: error is not one line"; }
grep -q -- "--scenario" "$work/err" || { cat "$work/err"; fail "unknown scenario: error does not name --scenario"; }
"$spot" profile --scenario corner --time -1 --out "$work/bad" >"$work/out" 2>"$work/err"
got=$?
[ "$got" -eq 2 ] && grep -q -- "--time" "$work/err" || { cat "$work/err"; fail "--time -1: exit $got, want 2 naming --time"; }
echo "ok   bad input: exit 2 with a one-line reason"
echo "profile_html_test: all passed"
