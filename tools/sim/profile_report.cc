// The outputs of `spot profile` (tools/sim/profile.hpp): report.md and
// report.html share one table model; the HTML embeds its data as JSON and
// draws the plots into inline SVG with the script below (no network);
// trace.json is Chrome trace-event JSON ("X" events, µs) for Perfetto.
#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/common/atomic_file.hpp"
#include "tools/sim/profile.hpp"

namespace spot::sim {
namespace {

// SPEC §6.2 and the paper's budget, in ms.
constexpr double kBudgetMs = 10.0;
constexpr double kTargetMedian400Ms = 2.0;
constexpr double kTargetP99400Ms = 4.0;
constexpr double kTargetMedian1000Ms = 12.0;
constexpr int kFrameStages = 6;  // shift … tracks: what a frame-only step runs (then "other")

std::string format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}
std::string ms(double seconds) { return format("%.3f", seconds * 1e3); }
std::string percent(double ratio) { return format("%.1f %%", ratio * 100.0); }
std::string integer(long long v) { return std::to_string(v); }
std::string cells_name(int cells) {
  std::string s = std::to_string(cells);
  s.append("\xC2\xB2");
  return s;
}

struct Table {
  std::string title;
  std::string intro;  // plain text
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

// The replan steps' (full cycles') and the frame-only steps' samples of a
// set of runs.
struct Samples {
  std::vector<double> cycle, frame;
  std::vector<std::vector<double>> cycle_stage, frame_stage;  // [stage][sample]
};

Samples collect(const ProfileResult& r, const std::vector<int>& runs) {
  Samples s;
  s.cycle_stage.resize(kProfileStages);
  s.frame_stage.resize(kProfileStages);
  for (int i : runs) {
    for (const ProfileStep& step : r.runs[static_cast<std::size_t>(i)].steps) {
      (step.replan ? s.cycle : s.frame).push_back(step.times.total);
      auto& stages = step.replan ? s.cycle_stage : s.frame_stage;
      for (int k = 0; k < kProfileStages; ++k)
        stages[static_cast<std::size_t>(k)].push_back(stage_seconds(step.times, k));
    }
  }
  return s;
}

std::vector<std::string> stats_cells(const SampleStats& st) {
  return {ms(st.min), ms(st.median), ms(st.p99), ms(st.max), ms(st.mean)};
}

Table stage_table(const std::string& title, const std::string& intro,
                  const std::vector<double>& total, const std::vector<std::vector<double>>& stages,
                  bool frame_only) {
  Table t{title,
          intro,
          {"stage", "min ms", "median ms", "p99 ms", "max ms", "mean ms", "share of step"},
          {}};
  const SampleStats all = sample_stats(total);
  for (int k = 0; k < kProfileStages; ++k) {
    if (frame_only && k >= kFrameStages && k != kProfileStages - 1) continue;
    const SampleStats st = sample_stats(stages[static_cast<std::size_t>(k)]);
    std::vector<std::string> row = {profile_stage_names()[static_cast<std::size_t>(k)]};
    for (std::string& c : stats_cells(st)) row.push_back(c);
    row.push_back(all.sum > 0.0 ? percent(st.sum / all.sum) : "-");
    t.rows.push_back(row);
  }
  std::vector<std::string> row = {frame_only ? "frame step (total)" : "cycle (total)"};
  for (std::string& c : stats_cells(all)) row.push_back(c);
  row.push_back(all.count > 0 ? "100.0 %" : "-");
  t.rows.push_back(row);
  return t;
}

std::string verdict(bool met) { return met ? "met" : "MISSED"; }

std::vector<Table> build_tables(const ProfileResult& r, const Samples& main) {
  const ProfileOptions& o = r.options;
  std::vector<Table> tables;
  const SampleStats cycle = sample_stats(main.cycle);
  const int main_cells = r.runs.empty() || r.main_runs.empty()
                             ? 0
                             : r.runs[static_cast<std::size_t>(r.main_runs[0])].cells;
  {
    Table t{"Budget and targets", "", {"check", "measured", "target", "verdict"}, {}};
    char intro[256];
    std::snprintf(
        intro, sizeof intro,
        "Full planner cycle = one replan step (integration of its frame + replan). Main runs: %s "
        "cells, %d "
        "planner thread%s, %d cycles. Targets from SPEC 6.2 (2 threads); budget from the paper.",
        cells_name(main_cells).c_str(), o.threads, o.threads == 1 ? "" : "s", cycle.count);
    t.intro = intro;
    int stopped = 0;
    for (const ProfileRun& run : r.runs) stopped += run.outcome == "stopped" ? 1 : 0;
    if (stopped > 0) {
      char warn[320];
      std::snprintf(
          warn, sizeof warn,
          " WARNING: %d of %zu trials stopped at the %.1f s wall cap (a slow or loaded machine): "
          "their "
          "statistics cover only the start of the flight; see the cycles column, and rerun with "
          "--trial-wall 0 on a quiet machine.",
          stopped, r.runs.size(), o.trial_wall_cap_s);
      t.intro.append(warn);
    }
    const std::string where = cells_name(main_cells) + ", " + std::to_string(o.threads) + " thr";
    t.rows.push_back({"cycle median (" + where + ")", ms(cycle.median) + " ms",
                      "<= 2 ms at 400\xC2\xB2",
                      main_cells == 400 ? verdict(cycle.median * 1e3 <= kTargetMedian400Ms)
                                        : "n/a (not 400\xC2\xB2)"});
    t.rows.push_back({"cycle p99 (" + where + ")", ms(cycle.p99) + " ms", "<= 4 ms at 400\xC2\xB2",
                      main_cells == 400 ? verdict(cycle.p99 * 1e3 <= kTargetP99400Ms)
                                        : "n/a (not 400\xC2\xB2)"});
    bool have_1000 = false;
    for (int i : r.window_runs) {
      const ProfileRun& run = r.runs[static_cast<std::size_t>(i)];
      if (run.cells != 1000) continue;
      const SampleStats s = sample_stats(collect(r, {i}).cycle);
      t.rows.push_back({"cycle median (1000\xC2\xB2, " + std::to_string(run.threads) + " thr, " +
                            run.scenario + ")",
                        ms(s.median) + " ms", "<= 12 ms",
                        verdict(s.median * 1e3 <= kTargetMedian1000Ms)});
      have_1000 = true;
    }
    if (!have_1000) t.rows.push_back({"cycle median (1000\xC2\xB2)", "not run", "<= 12 ms", "n/a"});
    long over = 0;
    for (double c : main.cycle) over += c * 1e3 > kBudgetMs ? 1 : 0;
    t.rows.push_back({"cycles over the budget (main runs)",
                      std::to_string(over) + " of " + std::to_string(cycle.count),
                      "10 ms each (paper)", verdict(over == 0)});
    t.rows.push_back({"max cycle (main runs)", ms(cycle.max) + " ms", "10 ms (paper)",
                      verdict(cycle.max * 1e3 <= kBudgetMs)});
    tables.push_back(t);
  }
  tables.push_back(stage_table(
      "Stages of the full cycle (main runs)",
      "Every replan step of the main runs pooled. Share = stage time summed / cycle time "
      "summed; 'other' is the part no stage timer covers (safety checks, output). visibility and "
      "occupancy run at once on two threads, so shares can add up to more than 100 %.",
      main.cycle, main.cycle_stage, false));
  tables.push_back(
      stage_table("Frame-only steps (main runs)",
                  "The steps between replans: window shift and the integration of one depth frame "
                  "(belief predict, visibility, occupancy, tracks).",
                  main.frame, main.frame_stage, true));
  {
    Table t{"Per scenario (main runs)",
            "",
            {"run", "outcome", "simulated s", "cycles", "cycle median ms", "cycle p99 ms",
             "cycle max ms", "frame step median ms", "trial wall s"},
            {}};
    for (int i : r.main_runs) {
      const ProfileRun& run = r.runs[static_cast<std::size_t>(i)];
      const Samples s = collect(r, {i});
      const SampleStats c = sample_stats(s.cycle), f = sample_stats(s.frame);
      t.rows.push_back({run.label(), run.outcome, format("%.2f", run.end_time), integer(c.count),
                        ms(c.median), ms(c.p99), ms(c.max), ms(f.median),
                        format("%.2f", run.wall_s)});
    }
    tables.push_back(t);
  }
  if (!r.thread_runs.empty()) {
    const ProfileRun& base = r.runs[static_cast<std::size_t>(r.thread_runs[0])];
    Table t{"Thread scaling (" + base.scenario + ", " + cells_name(base.cells) + ")",
            "The simulator's results do not depend on the thread count, so these runs fly the same "
            "trajectory: "
            "the rows compare the same cycles. Median stage times; speed-up = first column / this "
            "column.",
            {"stage"},
            {}};
    std::vector<Samples> s;
    for (int i : r.thread_runs) {
      s.push_back(collect(r, {i}));
      t.header.push_back(std::to_string(r.runs[static_cast<std::size_t>(i)].threads) +
                         " thr median ms");
    }
    for (std::size_t j = 1; j < s.size(); ++j)
      t.header.push_back(
          "speed-up " + std::to_string(r.runs[static_cast<std::size_t>(r.thread_runs[j])].threads) +
          " thr");
    for (int k = 0; k <= kProfileStages; ++k) {
      std::vector<std::string> row = {k < kProfileStages
                                          ? profile_stage_names()[static_cast<std::size_t>(k)]
                                          : "cycle (total)"};
      std::vector<double> med;
      for (const Samples& x : s)
        med.push_back(
            sample_stats(k < kProfileStages ? x.cycle_stage[static_cast<std::size_t>(k)] : x.cycle)
                .median);
      for (double m : med) row.push_back(ms(m));
      for (std::size_t j = 1; j < med.size(); ++j)
        row.push_back(med[j] > 0.0 ? format("%.2f", med[0] / med[j]) : "-");
      t.rows.push_back(row);
    }
    std::vector<std::string> p99 = {"cycle p99"};
    for (const Samples& x : s) p99.push_back(ms(sample_stats(x.cycle).p99));
    for (std::size_t j = 1; j < s.size(); ++j) p99.push_back("");
    t.rows.push_back(p99);
    tables.push_back(t);
  }
  if (!r.window_runs.empty()) {
    const ProfileRun& base = r.runs[static_cast<std::size_t>(r.window_runs[0])];
    Table t{"Map-size scaling (" + base.scenario + ", " + std::to_string(base.threads) + " thr)",
            "Window side 20 / 40 / 100 m at 0.1 m. A larger window changes what the planner sees, "
            "so the flights "
            "differ a little; ns/cell = cycle median / cells.",
            {"window", "cells", "outcome", "cycles", "cycle median ms", "cycle p99 ms",
             "cycle max ms", "ns/cell"},
            {}};
    for (int i : r.window_runs) {
      const ProfileRun& run = r.runs[static_cast<std::size_t>(i)];
      const SampleStats c = sample_stats(collect(r, {i}).cycle);
      const double n = static_cast<double>(run.cells) * run.cells;
      t.rows.push_back({format("%.0f m", run.window_size_m), cells_name(run.cells), run.outcome,
                        integer(c.count), ms(c.median), ms(c.p99), ms(c.max),
                        format("%.1f", c.median * 1e9 / n)});
    }
    tables.push_back(t);
    Table st{"Stage medians by map size", "", {"stage"}, {}};
    std::vector<Samples> s;
    for (int i : r.window_runs) {
      s.push_back(collect(r, {i}));
      st.header.push_back(cells_name(r.runs[static_cast<std::size_t>(i)].cells) + " ms");
    }
    for (int k = 0; k <= kProfileStages; ++k) {
      std::vector<std::string> row = {k < kProfileStages
                                          ? profile_stage_names()[static_cast<std::size_t>(k)]
                                          : "cycle (total)"};
      for (const Samples& x : s)
        row.push_back(ms(
            sample_stats(k < kProfileStages ? x.cycle_stage[static_cast<std::size_t>(k)] : x.cycle)
                .median));
      st.rows.push_back(row);
    }
    tables.push_back(st);
  }
  {
    const MachineInfo& m = r.machine;
    Table t{"Machine and build",
            "Shared machines are noisy: compare medians, and rerun before trusting a p99.",
            {"item", "value"},
            {}};
    t.rows.push_back({"CPU", m.cpu_model});
    t.rows.push_back({"hardware threads", integer(m.cores)});
    t.rows.push_back(
        {"load average at start", m.load_average.empty() ? "unknown" : m.load_average});
    t.rows.push_back({"dispatch target", m.dispatch_target});
    t.rows.push_back({"OpenMP environment", m.openmp_env.empty() ? "(defaults)" : m.openmp_env});
    t.rows.push_back({"compiler", m.compiler});
    t.rows.push_back({"build type", m.build_type});
    t.rows.push_back({"flags", m.flags});
    t.rows.push_back({"commit", m.commit + (m.dirty ? " (uncommitted changes)" : "")});
    char run[256];
    std::snprintf(run, sizeof run,
                  "method %s, seed %llu, %d seed(s) per scenario, trials capped at %.1f s "
                  "simulated and %.1f s wall "
                  "(0: no wall cap)",
                  to_string(o.method), static_cast<unsigned long long>(o.seed), o.seeds,
                  o.time_cap_s, o.trial_wall_cap_s);
    t.rows.push_back({"run", run});
    t.rows.push_back({"profile wall time", format("%.1f s", r.wall_s)});
    t.rows.push_back({"optimizer budget",
                      "the simulator caps iterations only (SimConfig.optimizer_time_budget_s = " +
                          format("%g", o.sim.optimizer_time_budget_s) +
                          " s), so a slow cycle shows in full"});
    tables.push_back(t);
  }
  return tables;
}

std::string md_cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|')
      out.append("\\|");
    else
      out.push_back(c);
  }
  return out;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out.append("&amp;");
        break;
      case '<':
        out.append("&lt;");
        break;
      case '>':
        out.append("&gt;");
        break;
      case '"':
        out.append("&quot;");
        break;
      default:
        out.push_back(c);
    }
  }
  return out;
}

void write_md_table(std::ostream& f, const Table& t) {
  f << "## " << t.title << "\n\n";
  if (!t.intro.empty()) f << t.intro << "\n\n";
  f << "|";
  for (const std::string& h : t.header) f << " " << md_cell(h) << " |";
  f << "\n|";
  for (std::size_t i = 0; i < t.header.size(); ++i) f << (i == 0 ? "---|" : "---:|");
  f << "\n";
  for (const auto& row : t.rows) {
    f << "|";
    for (const std::string& c : row) f << " " << md_cell(c) << " |";
    f << "\n";
  }
  f << "\n";
}

void write_html_table(std::ostream& f, const Table& t) {
  f << "<h2>" << html_escape(t.title) << "</h2>\n";
  if (!t.intro.empty()) f << "<p>" << html_escape(t.intro) << "</p>\n";
  f << "<table><thead><tr>";
  for (const std::string& h : t.header) f << "<th>" << html_escape(h) << "</th>";
  f << "</tr></thead><tbody>\n";
  for (const auto& row : t.rows) {
    f << "<tr>";
    for (const std::string& c : row) {
      const bool bad = c == "MISSED";
      f << (bad ? "<td class=\"missed\">" : "<td>") << html_escape(c) << "</td>";
    }
    f << "</tr>\n";
  }
  f << "</tbody></table>\n";
}

nlohmann::json plot_data(const ProfileResult& r, const Samples& main) {
  nlohmann::json d;
  d["budget_ms"] = kBudgetMs;
  d["target_median_400_ms"] = kTargetMedian400Ms;
  d["target_p99_400_ms"] = kTargetP99400Ms;
  d["target_median_1000_ms"] = kTargetMedian1000Ms;
  d["main"] = nlohmann::json::array();
  for (int i : r.main_runs) {
    const ProfileRun& run = r.runs[static_cast<std::size_t>(i)];
    nlohmann::json t = nlohmann::json::array(), c = nlohmann::json::array();
    for (const ProfileStep& s : run.steps) {
      if (!s.replan) continue;
      t.push_back(std::round(s.time * 1e3) / 1e3);
      c.push_back(std::round(s.times.total * 1e6) / 1e3);
    }
    d["main"].push_back({{"label", run.label()}, {"t", t}, {"cycle_ms", c}});
  }
  const SampleStats cycle = sample_stats(main.cycle);
  d["median_ms"] = cycle.median * 1e3;
  d["p99_ms"] = cycle.p99 * 1e3;
  d["stages"] = nlohmann::json::array();
  for (int k = 0; k < kProfileStages; ++k) {
    const SampleStats st = sample_stats(main.cycle_stage[static_cast<std::size_t>(k)]);
    d["stages"].push_back({{"name", profile_stage_names()[static_cast<std::size_t>(k)]},
                           {"mean_ms", st.mean * 1e3},
                           {"share", cycle.sum > 0.0 ? st.sum / cycle.sum : 0.0}});
  }
  d["windows"] = nlohmann::json::array();
  for (int i : r.window_runs) {
    const ProfileRun& run = r.runs[static_cast<std::size_t>(i)];
    const SampleStats s = sample_stats(collect(r, {i}).cycle);
    d["windows"].push_back(
        {{"cells", run.cells}, {"median_ms", s.median * 1e3}, {"p99_ms", s.p99 * 1e3}});
  }
  return d;
}

// Draws #histogram, #timeseries, #stages and #map-scaling from the JSON in
// #profile-data; each drawn SVG gets data-drawn="1" (tests check it).
const char* const kScript = R"js(
(function () {
  const D = JSON.parse(document.getElementById('profile-data').textContent);
  const NS = 'http://www.w3.org/2000/svg';
  const COLORS = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#8c564b', '#e377c2', '#17becf'];
  function el(parent, name, attrs, text) {
    const e = document.createElementNS(NS, name);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    parent.appendChild(e);
    return e;
  }
  function ticks(lo, hi, n) {
    const span = hi - lo || 1, raw = span / n, mag = Math.pow(10, Math.floor(Math.log10(raw))), r = raw / mag;
    const step = (r < 1.5 ? 1 : r < 3 ? 2 : r < 7 ? 5 : 10) * mag, out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step) out.push(+v.toPrecision(10));
    return out;
  }
  function logTicks(lo, hi) {
    const out = [];
    for (let e = Math.floor(Math.log10(lo)); e <= Math.ceil(Math.log10(hi)); ++e)
      for (const m of [1, 2, 5]) { const v = m * Math.pow(10, e); if (v >= lo * 0.999 && v <= hi * 1.001) out.push(v); }
    return out;
  }
  // Axes on `svg`; returns the data → pixel maps.
  function axes(svg, x, y, xlabel, ylabel) {
    const W = 760, H = 300, L = 64, R = 16, T = 14, B = 46;
    svg.setAttribute('viewBox', '0 0 ' + W + ' ' + H);
    svg.setAttribute('width', W);
    svg.setAttribute('height', H);
    const map = (a, p0, p1) => a.log
      ? v => p0 + (Math.log10(v) - Math.log10(a.lo)) / (Math.log10(a.hi) - Math.log10(a.lo)) * (p1 - p0)
      : v => p0 + (v - a.lo) / (a.hi - a.lo) * (p1 - p0);
    const fx = map(x, L, W - R), fy = map(y, H - B, T);
    const g = el(svg, 'g', {class: 'axes'});
    el(g, 'line', {x1: L, y1: H - B, x2: W - R, y2: H - B});
    el(g, 'line', {x1: L, y1: T, x2: L, y2: H - B});
    for (const v of (x.log ? logTicks(x.lo, x.hi) : ticks(x.lo, x.hi, 8))) {
      el(g, 'line', {x1: fx(v), y1: H - B, x2: fx(v), y2: H - B + 5});
      el(g, 'text', {x: fx(v), y: H - B + 18, 'text-anchor': 'middle'}, x.fmt ? x.fmt(v) : String(v));
    }
    for (const v of (y.log ? logTicks(y.lo, y.hi) : ticks(y.lo, y.hi, 5))) {
      el(g, 'line', {x1: L - 5, y1: fy(v), x2: L, y2: fy(v)});
      el(g, 'line', {x1: L, y1: fy(v), x2: W - R, y2: fy(v), class: 'grid'});
      el(g, 'text', {x: L - 8, y: fy(v) + 4, 'text-anchor': 'end'}, String(v));
    }
    el(g, 'text', {x: (L + W - R) / 2, y: H - 8, 'text-anchor': 'middle'}, xlabel);
    el(g, 'text', {x: 14, y: (T + H - B) / 2, 'text-anchor': 'middle', transform: 'rotate(-90 14 ' + (T + H - B) / 2 + ')'}, ylabel);
    return {fx: fx, fy: fy, L: L, R: W - R, T: T, B: H - B};
  }
  // Reference lines; the labels of vertical ones go on successive rows so
  // that close lines do not print over each other.
  function refLine(svg, a, vertical, v, label, cls) {
    if (vertical ? a.fx(v) > a.R + 0.5 : a.fy(v) < a.T - 0.5) return;  // off the axis range
    if (vertical) {
      a.rows = (a.rows || 0) + 1;
      el(svg, 'line', {x1: a.fx(v), y1: a.T, x2: a.fx(v), y2: a.B, class: cls});
      el(svg, 'text', {x: a.fx(v) + 3, y: a.T + 11 * a.rows, class: 'ref'}, label);
    } else {
      el(svg, 'line', {x1: a.L, y1: a.fy(v), x2: a.R, y2: a.fy(v), class: cls});
      el(svg, 'text', {x: a.R - 3, y: a.fy(v) - 3, 'text-anchor': 'end', class: 'ref'}, label);
    }
  }
  function legend(svg, a, labels) {
    const longest = Math.max(...labels.map(s => s.length), 1);
    el(svg, 'rect', {x: a.L + 6, y: a.T + 1, width: 24 + 6.2 * longest, height: 14 * labels.length + 6, class: 'legend'});
    labels.forEach((s, i) => {
      el(svg, 'rect', {x: a.L + 10, y: a.T + 4 + 14 * i, width: 10, height: 10, fill: COLORS[i % COLORS.length]});
      el(svg, 'text', {x: a.L + 24, y: a.T + 13 + 14 * i}, s);
    });
  }
  function empty(svg, text) {
    svg.setAttribute('viewBox', '0 0 760 40'); svg.setAttribute('width', 760); svg.setAttribute('height', 40);
    el(svg, 'text', {x: 10, y: 24}, text);
  }
  const all = [].concat(...D.main.map(r => r.cycle_ms));
  const maxCycle = all.length ? Math.max(...all) : 1;
  // Axis range: up to 1.3 × p99 (at least past the p99 target and, when the
  // p99 is near it, the budget); rarer outliers are clipped and counted.
  let clip = Math.max(D.p99_ms * 1.3, D.target_p99_400_ms * 1.1);
  if (D.p99_ms > 0.7 * D.budget_ms) clip = Math.max(clip, D.budget_ms * 1.05);
  clip = Math.min(clip, maxCycle * 1.05);
  if (clip <= 0) clip = 1;
  const over = all.filter(v => v > clip).length;
  function clipNote(svg, a) {
    if (over > 0)
      el(svg, 'text', {x: a.R - 3, y: a.B - 6, 'text-anchor': 'end', class: 'ref'},
         over + ' cycle(s) above ' + clip.toFixed(1) + ' ms clipped (max ' + maxCycle.toFixed(1) + ' ms)');
  }

  function histogram(svg) {
    if (!all.length) return empty(svg, 'no cycles recorded');
    const hi = clip, bins = 50, w = hi / bins;
    const counts = new Array(bins).fill(0);
    for (const v of all) if (v <= hi) counts[Math.min(bins - 1, Math.floor(v / w))]++;
    const a = axes(svg, {lo: 0, hi: hi}, {lo: 0, hi: Math.max(...counts) * 1.1}, 'cycle time (ms)', 'cycles');
    counts.forEach((c, i) => {
      if (c > 0) el(svg, 'rect', {x: a.fx(i * w) + 0.5, y: a.fy(c), width: Math.max(1, a.fx(w) - a.fx(0) - 1), height: a.fy(0) - a.fy(c), class: 'bar'});
    });
    refLine(svg, a, true, D.target_median_400_ms, 'median target 2 ms', 'target');
    refLine(svg, a, true, D.target_p99_400_ms, 'p99 target 4 ms', 'target');
    if (D.budget_ms <= hi) refLine(svg, a, true, D.budget_ms, 'budget 10 ms', 'budget');
    refLine(svg, a, true, D.median_ms, 'measured median ' + D.median_ms.toFixed(2) + ' ms', 'measured');
    refLine(svg, a, true, D.p99_ms, 'measured p99 ' + D.p99_ms.toFixed(2) + ' ms', 'measured');
    clipNote(svg, a);
  }
  function timeseries(svg) {
    if (!all.length) return empty(svg, 'no cycles recorded');
    const tmax = Math.max(...D.main.map(r => r.t.length ? r.t[r.t.length - 1] : 0), 0.1);
    const a = axes(svg, {lo: 0, hi: tmax}, {lo: 0, hi: clip}, 'simulated time (s)', 'cycle time (ms)');
    D.main.forEach((r, i) => {
      const pts = r.t.map((t, j) => a.fx(t).toFixed(1) + ',' + a.fy(Math.min(r.cycle_ms[j], clip)).toFixed(1)).join(' ');
      el(svg, 'polyline', {points: pts, fill: 'none', stroke: COLORS[i % COLORS.length], 'stroke-width': 1.2});
    });
    refLine(svg, a, false, D.target_median_400_ms, 'median target 2 ms', 'target');
    refLine(svg, a, false, D.target_p99_400_ms, 'p99 target 4 ms', 'target');
    if (D.budget_ms <= clip) refLine(svg, a, false, D.budget_ms, 'budget 10 ms', 'budget');
    legend(svg, a, D.main.map(r => r.label));
    clipNote(svg, a);
  }
  function stages(svg) {
    const W = 760, rowH = 20, L = 110, T = 8, n = D.stages.length, H = T + n * rowH + 10;
    svg.setAttribute('viewBox', '0 0 ' + W + ' ' + H); svg.setAttribute('width', W); svg.setAttribute('height', H);
    const top = Math.max(...D.stages.map(s => s.mean_ms), 1e-9), scale = (W - L - 170) / top;
    D.stages.forEach((s, i) => {
      const y = T + i * rowH;
      el(svg, 'text', {x: L - 8, y: y + 14, 'text-anchor': 'end'}, s.name);
      el(svg, 'rect', {x: L, y: y + 3, width: Math.max(0.5, s.mean_ms * scale), height: rowH - 6, fill: COLORS[i % COLORS.length]});
      el(svg, 'text', {x: L + s.mean_ms * scale + 6, y: y + 14}, s.mean_ms.toFixed(3) + ' ms (' + (100 * s.share).toFixed(1) + ' %)');
    });
  }
  function mapScaling(svg) {
    if (!D.windows.length) return empty(svg, 'map-size scaling not run (--no-scaling)');
    const cells = D.windows.map(w => w.cells * w.cells);
    const ys = [].concat(D.windows.map(w => w.median_ms), D.windows.map(w => w.p99_ms), [D.target_median_400_ms, D.target_median_1000_ms]);
    const a = axes(svg, {lo: Math.min(...cells) / 1.5, hi: Math.max(...cells) * 1.5, log: true, fmt: v => v >= 1e6 ? v / 1e6 + 'M' : v / 1e3 + 'k'},
                   {lo: Math.min(...ys) / 2, hi: Math.max(...ys) * 2, log: true}, 'cells in the window', 'cycle time (ms)');
    [['median_ms', 0], ['p99_ms', 1]].forEach(([key, c]) => {
      const pts = D.windows.map((w, j) => a.fx(cells[j]).toFixed(1) + ',' + a.fy(w[key]).toFixed(1)).join(' ');
      el(svg, 'polyline', {points: pts, fill: 'none', stroke: COLORS[c], 'stroke-width': 1.5});
      D.windows.forEach((w, j) => el(svg, 'circle', {cx: a.fx(cells[j]), cy: a.fy(w[key]), r: 3.5, fill: COLORS[c]}));
    });
    el(svg, 'circle', {cx: a.fx(160000), cy: a.fy(D.target_median_400_ms), r: 5, class: 'target-mark'});
    el(svg, 'circle', {cx: a.fx(1000000), cy: a.fy(D.target_median_1000_ms), r: 5, class: 'target-mark'});
    legend(svg, a, ['median', 'p99']);
    el(svg, 'text', {x: a.L + 10, y: a.T + 44, class: 'ref'}, 'open circles: SPEC 6.2 median targets (2 ms at 400\u00b2, 12 ms at 1000\u00b2)');
  }
  let drawn = 0;
  for (const [id, f] of [['histogram', histogram], ['timeseries', timeseries], ['stages', stages], ['map-scaling', mapScaling]]) {
    const svg = document.getElementById(id);
    if (!svg) continue;
    f(svg);
    svg.setAttribute('data-drawn', '1');
    drawn++;
  }
  document.body.setAttribute('data-plots-drawn', String(drawn));
})();
)js";

const char* const kStyle = R"css(
body { font: 14px/1.45 system-ui, sans-serif; margin: 2em auto; max-width: 980px; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.15em; margin-top: 1.8em; }
table { border-collapse: collapse; margin: 0.5em 0; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: right; }
th:first-child, td:first-child { text-align: left; }
td.missed { color: #b00; font-weight: bold; }
svg { display: block; margin: 0.5em 0; }
svg text { font: 11px system-ui, sans-serif; fill: #333; }
svg .axes line { stroke: #555; } svg .axes line.grid { stroke: #eee; }
svg .bar { fill: #4c78a8; }
svg line.target { stroke: #2a2; stroke-dasharray: 5 3; } svg line.budget { stroke: #c00; stroke-width: 1.5; }
svg line.measured { stroke: #333; stroke-dasharray: 2 2; } svg text.ref { fill: #555; font-size: 10px; }
svg .target-mark { fill: none; stroke: #2a2; stroke-width: 2; }
svg .legend { fill: #fff; fill-opacity: 0.85; stroke: #ccc; }
)css";

void write_trace(const ProfileResult& r, const std::string& path) {
  const std::string temp = tools::temp_path_for(path);  // temporary file + rename
  std::FILE* f = std::fopen(temp.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write " + path);
  std::fprintf(f, "{\"traceEvents\": [\n");
  std::fprintf(f,
               "{\"name\": \"process_name\", \"ph\": \"M\", \"pid\": 1, \"tid\": 0, \"ts\": 0, "
               "\"args\": {\"name\": \"spot profile\"}}");
  const auto us = [](std::int64_t ns) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%" PRId64 ".%03d", ns / 1000, static_cast<int>(ns % 1000));
    return std::string(buf);
  };
  for (std::size_t i = 0; i < r.runs.size(); ++i) {
    const ProfileRun& run = r.runs[i];
    const int tid = static_cast<int>(i) + 1;
    std::fprintf(f,
                 ",\n{\"name\": \"thread_name\", \"ph\": \"M\", \"pid\": 1, \"tid\": %d, \"ts\": "
                 "0, \"args\": {\"name\": %s}}",
                 tid, nlohmann::json(run.label()).dump().c_str());
    std::fprintf(f,
                 ",\n{\"name\": \"thread_sort_index\", \"ph\": \"M\", \"pid\": 1, \"tid\": %d, "
                 "\"ts\": 0, \"args\": {\"sort_index\": %d}}",
                 tid, tid);
    for (const ProfileStep& s : run.steps) {
      // Integer nanoseconds, so the stages nest exactly inside their step.
      const std::int64_t start = std::llround(s.wall_start * 1e9),
                         dur = std::llround(s.times.total * 1e9);
      std::fprintf(f,
                   ",\n{\"name\": \"%s\", \"cat\": \"planner\", \"ph\": \"X\", \"pid\": 1, "
                   "\"tid\": %d, \"ts\": %s, "
                   "\"dur\": %s, \"args\": {\"sim_time_s\": %.4f}}",
                   s.replan ? "cycle" : "frame", tid, us(start).c_str(), us(dur).c_str(), s.time);
      std::int64_t at = start;
      const std::int64_t end = start + dur;
      for (int k = 0; k < kProfileStages; ++k) {
        std::int64_t d = std::llround(stage_seconds(s.times, k) * 1e9);
        d = std::min(d, end - at);
        if (d <= 0) continue;
        std::fprintf(f,
                     ",\n{\"name\": \"%s\", \"cat\": \"stage\", \"ph\": \"X\", \"pid\": 1, "
                     "\"tid\": %d, \"ts\": %s, \"dur\": %s}",
                     profile_stage_names()[static_cast<std::size_t>(k)], tid, us(at).c_str(),
                     us(d).c_str());
        at += d;
      }
    }
  }
  std::fprintf(f, "\n],\n\"displayTimeUnit\": \"ms\"}\n");
  if (std::fclose(f) != 0) {
    std::remove(temp.c_str());
    throw std::runtime_error("cannot write " + path);
  }
  tools::commit_temp_file(temp, path);
}

}  // namespace

void write_profile(const ProfileResult& r, const std::string& out_dir) {
  std::filesystem::create_directories(out_dir);
  const Samples main = collect(r, r.main_runs);
  const std::vector<Table> tables = build_tables(r, main);
  const std::string plots_md =
      "Plots (histogram of the cycle time, cycle time over simulated time, mean time per stage, "
      "map-size scaling) "
      "are in report.html; the per-step timeline is trace.json (open it in "
      "https://ui.perfetto.dev).";
  {
    tools::AtomicFile file(out_dir + "/report.md");  // temporary file + rename
    std::ofstream& f = file.stream();
    f << "# SPOT planner profile\n\n" << plots_md << "\n\n";
    for (const Table& t : tables) write_md_table(f, t);
    file.commit();
  }
  {
    tools::AtomicFile file(out_dir + "/report.html");
    std::ofstream& f = file.stream();
    std::string data = plot_data(r, main).dump();
    // The JSON sits in a <script> element: "</" must not close it.
    std::string safe;
    safe.reserve(data.size());
    for (std::size_t i = 0; i < data.size(); ++i) {
      safe.push_back(data[i]);
      if (data[i] == '<' && i + 1 < data.size() && data[i + 1] == '/') safe.push_back('\\');
    }
    f << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>SPOT planner "
         "profile</title>\n<style>"
      << kStyle << "</style></head>\n<body>\n<h1>SPOT planner profile</h1>\n";
    f << "<p>Trace: <code>trace.json</code> next to this file (open it in Perfetto, "
         "ui.perfetto.dev, "
         "&ldquo;Open trace file&rdquo;). How to read this report: docs/profiling.md.</p>\n";
    write_html_table(f, tables[0]);
    f << "<h2>Cycle time histogram (main runs)</h2>\n<svg id=\"histogram\" role=\"img\"></svg>\n";
    f << "<h2>Cycle time over simulated time (main runs)</h2>\n<svg id=\"timeseries\" "
         "role=\"img\"></svg>\n";
    for (std::size_t i = 1; i < tables.size(); ++i) {
      write_html_table(f, tables[i]);
      if (i == 1)
        f << "<h3>Mean time per stage in one cycle</h3>\n<svg id=\"stages\" role=\"img\"></svg>\n";
      if (tables[i].title.rfind("Map-size scaling", 0) == 0)
        f << "<h3>Cycle time against map size</h3>\n<svg id=\"map-scaling\" role=\"img\"></svg>\n";
    }
    if (r.window_runs.empty()) f << "<svg id=\"map-scaling\" role=\"img\"></svg>\n";
    f << "<script type=\"application/json\" id=\"profile-data\">" << safe << "</script>\n<script>"
      << kScript << "</script>\n</body></html>\n";
    file.commit();
  }
  write_trace(r, out_dir + "/trace.json");
}

}  // namespace spot::sim
