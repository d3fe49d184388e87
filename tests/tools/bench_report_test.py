"""Tests of tools/bench_report.py's logic on canned spot_bench JSON (no
benchmark runs): the regression rule, the growth exponent fit, summaries of
repetitions, frac_of_limit, and the history append + comparison of main()."""
import contextlib
import io
import json
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import bench_report  # noqa: E402


def run(name, us, rep, **counters):
    name += "/real_time"  # what UseRealTime() appends
    return dict(name=name, run_name=name, run_type="iteration", repetitions=3, repetition_index=rep,
                threads=1, iterations=100, real_time=us, cpu_time=us, time_unit="us", **counters)


def canned(scale=1.0):
    """Three repetitions of a few benchmarks; `scale` multiplies Diffuse/simd/400's time."""
    b = []
    for rep, jitter in enumerate((1.0, 1.01, 0.99)):
        b.append(run("BM_Diffuse/ref/400/threads:1", 4000.0 * jitter, rep))
        b.append(run("BM_Diffuse/simd/400/threads:1", 100.0 * scale * jitter, rep,
                     **{"flop/s": 1.76e11 / scale, "cells/s": 1.6e9 / scale}))
        b.append(run("BM_Diffuse/opencv/400/threads:1", 500.0 * jitter, rep))
        b.append(run("BM_Machine/fma_peak/1", 50.0 * jitter, rep, **{"flop/s": 2.2e11}))
        b.append(run("BM_VisibilityClear/simd/400", 20.0 * jitter, rep, omp_threads=2))
        for n, t in ((200, 10.0), (400, 40.0), (1000, 250.0)):
            b.append(run(f"BM_DistanceTransform/simd/{n}/threads:2", t * jitter, rep))
    b.append(dict(name="BM_Diffuse/simd/400/threads:1_median", run_name="BM_Diffuse/simd/400/threads:1",
                  run_type="aggregate", aggregate_name="median", real_time=1.0, time_unit="us"))
    return {"context": {"spot_simd_target": "avx512", "spot_available_targets": "avx512,avx2"},
            "benchmarks": b}


class RegressionRule(unittest.TestCase):
    def test_twofold_slowdown_beyond_noise_is_flagged(self):
        self.assertTrue(bench_report.is_regression(200.0, 2.0, 100.0, 1.0))

    def test_small_slowdown_is_not_flagged(self):
        self.assertFalse(bench_report.is_regression(110.0, 0.5, 100.0, 0.5))

    def test_large_ratio_within_noise_is_not_flagged(self):
        # 2× slower, but the repetitions spread by ±40 µs: 100 < 3 × 40.
        self.assertFalse(bench_report.is_regression(200.0, 40.0, 100.0, 1.0))

    def test_compare_reports_regressions_and_improvements(self):
        prev = {"a": dict(median_us=100.0, spread_us=1.0), "b": dict(median_us=100.0, spread_us=1.0),
                "c": dict(median_us=100.0, spread_us=1.0)}
        cur = {"a": dict(median_us=200.0, spread_us=1.0), "b": dict(median_us=110.0, spread_us=1.0),
               "c": dict(median_us=40.0, spread_us=1.0), "new": dict(median_us=1.0, spread_us=0.0)}
        regressions, improvements = bench_report.compare(cur, prev)
        self.assertEqual([r[0] for r in regressions], ["a"])
        self.assertEqual([r[0] for r in improvements], ["c"])


class ExponentFit(unittest.TestCase):
    def test_power_law_exponent(self):
        pts = [(n * n, 3.7e-3 * (n * n) ** 1.5) for n in (200, 400, 1000)]
        b, _ = bench_report.fit_exponent(pts)
        self.assertAlmostEqual(b, 1.5, delta=1e-9)

    def test_too_few_points(self):
        self.assertIsNone(bench_report.fit_exponent([(100, 1.0)]))

    def test_growth_curve_from_rows(self):
        rows = bench_report.summarize(canned())
        curves = bench_report.growth_curves(rows)
        self.assertEqual([c[1] for c in curves], ["DistanceTransform"])  # others absent: no curve
        self.assertIn("<svg", bench_report.svg_growth(curves))


class Summaries(unittest.TestCase):
    def test_median_spread_threads_and_limit(self):
        rows = bench_report.summarize(canned())
        simd = rows["BM_Diffuse/simd/400/threads:1"]
        self.assertAlmostEqual(simd["us"], 100.0)
        self.assertAlmostEqual(simd["spread_us"], 1.0)  # (101 − 99) / 2
        self.assertEqual(simd["reps"], 3)
        self.assertEqual(rows["BM_VisibilityClear/simd/400"]["threads"], 2)  # from omp_threads
        self.assertEqual(rows["BM_Machine/fma_peak/1"]["threads"], 1)
        frac, limit = bench_report.frac_of_limit(simd, rows)
        self.assertAlmostEqual(frac, 0.8)
        self.assertEqual(limit, "FMA peak")
        self.assertAlmostEqual(bench_report.speedup(simd, rows, "ref"), 40.0)
        self.assertAlmostEqual(bench_report.speedup(simd, rows, "opencv"), 5.0)

    def test_parse_name(self):
        self.assertEqual(bench_report.parse_name("BM_Machine/fma_peak/1/threads:2"),
                         dict(kernel="Machine", impl="fma_peak", size="1", threads=2))
        self.assertEqual(bench_report.parse_name("BM_ExpThroughput/simd/threads:2/real_time")["size"], "")
        self.assertEqual(bench_report.canonical_name("BM_Diffuse/simd/400/threads:2/real_time"),
                         "BM_Diffuse/simd/400/threads:2")


class HistoryAppend(unittest.TestCase):
    def test_main_appends_and_flags(self):
        with tempfile.TemporaryDirectory() as tmp, contextlib.redirect_stdout(io.StringIO()):
            hist = os.path.join(tmp, "history.jsonl")
            paths = []
            for k, scale in enumerate((1.0, 2.0, 1.1)):
                path = os.path.join(tmp, f"run{k}.json")
                with open(path, "w") as f:
                    json.dump(canned(scale), f)
                paths.append(path)
            common = ["--history", hist, "--out", os.path.join(tmp, "perf.md"),
                      "--svg", os.path.join(tmp, "growth.svg"), "--fail-on-regression",
                      "--python-build", os.path.join(tmp, "no-module")]
            self.assertEqual(bench_report.main(["--from-json", paths[0]] + common), 0)
            self.assertEqual(bench_report.main(["--from-json", paths[1]] + common), 1)  # 2× slower
            self.assertEqual(bench_report.main(["--from-json", paths[0]] + common), 0)  # back to 1×
            self.assertEqual(bench_report.main(["--from-json", paths[2]] + common), 0)  # 1.1×: noise
            with open(hist) as f:
                entries = [json.loads(line) for line in f]
            self.assertEqual(len(entries), 4)
            e = entries[1]
            for key in ("commit", "date", "machine", "dispatch_target", "compiler", "benchmarks"):
                self.assertIn(key, e)
            self.assertEqual(e["dispatch_target"], "avx512")
            self.assertAlmostEqual(e["benchmarks"]["BM_Diffuse/simd/400/threads:1"]["median_us"], 200.0)
            with open(os.path.join(tmp, "perf.md")) as f:
                page = f.read()
            self.assertIn("tools/bench_report.py", page)
            self.assertIn("Rule:", page)
            self.assertIn("growth.svg", page)
            # --no-history compares but leaves the file alone.
            self.assertEqual(bench_report.main(["--from-json", paths[1], "--no-history"] + common), 1)
            with open(hist) as f:
                self.assertEqual(len(f.readlines()), 4)



class BindingsSection(unittest.TestCase):
    def test_replace_section_in_the_middle_at_the_end_and_appended(self):
        page = "# P\n\n## A\na\n\n## Python binding overhead\nold\n\n## B\nb\n"
        new = bench_report.replace_section(page, "## Python binding overhead", "## Python binding overhead\nnew\n")
        self.assertEqual(new, "# P\n\n## A\na\n\n## Python binding overhead\nnew\n\n## B\nb\n")
        last = "# P\n\n## Python binding overhead\nold\n"
        self.assertEqual(bench_report.replace_section(last, "## Python binding overhead", "## Python binding overhead\nx\n"),
                         "# P\n\n## Python binding overhead\nx\n")
        self.assertEqual(bench_report.replace_section("# P\n", "## Python binding overhead", "## Python binding overhead\nx\n"),
                         "# P\n\n## Python binding overhead\nx\n")

    def test_no_module_gives_no_section_and_bindings_only_fails_cleanly(self):
        with tempfile.TemporaryDirectory() as tmp, contextlib.redirect_stderr(io.StringIO()) as err:
            self.assertIsNone(bench_report.bindings_section(os.path.join(tmp, "none")))
            self.assertEqual(bench_report.main(["--bindings-only", "--python-build", os.path.join(tmp, "none"),
                                                "--out", os.path.join(tmp, "perf.md")]), 2)
            self.assertIn("no Python module", err.getvalue())


class SoakSection(unittest.TestCase):
    def test_regenerated_page_keeps_the_soak_section(self):
        old = "# Performance\n\n## A\n\nold a\n\n## Soak\n\nsoak numbers\n\n## B\n\nold b\n"
        new = "# Performance\n\n## A\n\nnew a\n\n## B\n\nnew b\n"
        page = bench_report.carry_over(new, old, bench_report.SOAK_HEADING)
        self.assertIn("## Soak\n\nsoak numbers\n", page)
        self.assertIn("new a", page)
        self.assertIn("new b", page)
        self.assertNotIn("old", page)
        # A page with a Soak section of its own gets the old one; none: unchanged.
        self.assertEqual(bench_report.carry_over(page, old, bench_report.SOAK_HEADING).count("## Soak"), 1)
        self.assertEqual(bench_report.carry_over(new, "# Performance\n", bench_report.SOAK_HEADING), new)
        self.assertEqual(bench_report.carry_over(new, None, bench_report.SOAK_HEADING), new)


if __name__ == "__main__":
    unittest.main()
