// tools/soak/tail_report.hpp — spot_soak's tail-latency attribution (issue #18
// item 4; docs/performance.md "Tail latency"). One record per planner cycle:
// its wall time, PlannerOutput's stage times (StageTimes) and work counters
// (StepCounters), and what the process did meanwhile (minor page faults from
// getrusage, Embree BVH commits). From the replanning cycles it reports
//
//  - the K slowest, each with its full breakdown;
//  - a log2 histogram of the cycle time (bins [2^k, 2^(k+1)) µs), as data
//    and as text lines with bars;
//  - per counter: the Pearson correlation with the cycle time, its mean over
//    all replans, over the slowest 1 % and the largest value;
//  - the K largest cycles by each deterministic counter (time is noisy on a
//    loaded machine; the counters are a function of the inputs, so these
//    lists are the same on any machine and show the deterministic spikes).
//
// Header-only, used by tools/soak/soak_main.cc alone.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "spot/planner.hpp"

namespace spot::soak {

struct CycleRecord {
  double seconds = 0.0;  // steady_clock around Planner::step
  bool replan = false;   // status != no_replan
  int episode = 0, step = 0, threads = 1;
  spot::PlanStatus status = spot::PlanStatus::no_replan;
  spot::GuidePathStatus guide_status = spot::GuidePathStatus::ok;
  spot::OptimizerStatus optimizer_status = spot::OptimizerStatus::converged;
  int dodge_attempts = 0, feasibility_rounds = 0;
  spot::StageTimes times;
  spot::StepCounters counters;
  long minor_faults = 0;    // getrusage(RUSAGE_SELF) ru_minflt during the step (every thread)
  long major_faults = 0;    // ru_majflt likewise
  long embree_commits = 0;  // rtcCommitScene calls during the step (occlusion-scene rebuilds)
};

// A counter of a cycle, by name; `deterministic` = a function of the inputs
// (the same on any machine).
struct Feature {
  const char* name;
  bool deterministic;
  double (*get)(const CycleRecord&);
};

inline const std::array<Feature, 20>& features() {
  static const std::array<Feature, 20> f{{
      {"window_shift_cells", true,
       [](const CycleRecord& r) { return double(r.counters.window_shift_cells); }},
      {"filtered_frames", true,
       [](const CycleRecord& r) { return double(r.counters.filtered_frames); }},
      {"guide_searches", true,
       [](const CycleRecord& r) { return double(r.counters.guide_searches); }},
      {"guide_expansions", true,
       [](const CycleRecord& r) { return double(r.counters.guide_expansions); }},
      {"urgency_refreshed", true,
       [](const CycleRecord& r) { return r.counters.urgency_refreshed ? 1.0 : 0.0; }},
      {"urgency_nodes", true,
       [](const CycleRecord& r) { return double(r.counters.urgency_nodes); }},
      {"urgency_cells", true,
       [](const CycleRecord& r) { return double(r.counters.urgency_cells); }},
      {"urgency_evaluations", true,
       [](const CycleRecord& r) { return double(r.counters.urgency_evaluations); }},
      {"solves", true, [](const CycleRecord& r) { return double(r.counters.solves); }},
      {"optimizations", true,
       [](const CycleRecord& r) { return double(r.counters.optimizations); }},
      {"iterations", true, [](const CycleRecord& r) { return double(r.counters.iterations); }},
      {"evaluations", true, [](const CycleRecord& r) { return double(r.counters.evaluations); }},
      {"iteration_limited", true,
       [](const CycleRecord& r) { return double(r.counters.iteration_limited); }},
      {"time_limited", false, [](const CycleRecord& r) { return double(r.counters.time_limited); }},
      {"rebounds", true, [](const CycleRecord& r) { return double(r.counters.rebounds); }},
      {"lattice_nodes", true,
       [](const CycleRecord& r) { return double(r.counters.lattice_nodes); }},
      {"dodge_attempts", true, [](const CycleRecord& r) { return double(r.dodge_attempts); }},
      {"embree_commits", true, [](const CycleRecord& r) { return double(r.embree_commits); }},
      {"minor_faults", false, [](const CycleRecord& r) { return double(r.minor_faults); }},
      {"major_faults", false, [](const CycleRecord& r) { return double(r.major_faults); }},
  }};
  return f;
}

inline nlohmann::json stage_json(const spot::StageTimes& t) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, field] : spot::kStageFields) j[name] = t.*field;
  return j;
}

inline nlohmann::json record_json(const CycleRecord& r, long cycle, const std::string& world) {
  nlohmann::json c;
  for (const Feature& f : features()) c[f.name] = f.get(r);
  return {{"cycle", cycle},
          {"episode", r.episode},
          {"world", world},
          {"step", r.step},
          {"time_s", r.seconds},
          {"threads", r.threads},
          {"status", spot::to_string(r.status)},
          {"guide_status", spot::to_string(r.guide_status)},
          {"optimizer_status", spot::to_string(r.optimizer_status)},
          {"feasibility_rounds", r.feasibility_rounds},
          {"stages_s", stage_json(r.times)},
          {"counters", c}};
}

inline double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  if (x.size() < 2) return 0.0;
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / n;
  const double my = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0;
}

// The report over the replanning cycles of `records` (world names by episode).
inline nlohmann::json tail_report(const std::vector<CycleRecord>& records,
                                  const std::vector<std::string>& episode_world, int slowest) {
  std::vector<long> replans;
  for (long i = 0; i < static_cast<long>(records.size()); ++i)
    if (records[static_cast<std::size_t>(i)].replan) replans.push_back(i);
  nlohmann::json j;
  j["definitions"] = {
      {"cycles", "replanning steps (status != no_replan) only"},
      {"histogram_log2", "bins [2^k, 2^(k+1)) us of the step's wall time"},
      {"correlation", "Pearson r of the step's wall time with the counter over the replans"},
      {"slowest_1pct_mean", "the counter's mean over the slowest 1 % of replans"},
      {"by_counter", "the replans with the largest value of each deterministic counter"},
      {"timing_caveat",
       "wall times are noisy on a loaded machine; the deterministic counters are not"}};
  j["replans"] = replans.size();
  if (replans.empty()) return j;
  const auto rec = [&](long i) -> const CycleRecord& {
    return records[static_cast<std::size_t>(i)];
  };
  const auto world = [&](const CycleRecord& r) {
    return r.episode < static_cast<int>(episode_world.size())
               ? episode_world[static_cast<std::size_t>(r.episode)]
               : std::string("?");
  };
  std::vector<long> by_time = replans;
  std::sort(by_time.begin(), by_time.end(), [&](long a, long b) {
    return rec(a).seconds != rec(b).seconds ? rec(a).seconds > rec(b).seconds : a < b;
  });
  const double p50 = [&] {
    std::vector<double> s;
    for (long i : replans) s.push_back(rec(i).seconds);
    std::nth_element(s.begin(), s.begin() + static_cast<long>(s.size() / 2), s.end());
    return s[s.size() / 2];
  }();
  j["median_s"] = p50;
  const std::size_t k = std::min(by_time.size(), static_cast<std::size_t>(std::max(slowest, 0)));
  nlohmann::json slow = nlohmann::json::array();
  for (std::size_t i = 0; i < k; ++i)
    slow.push_back(record_json(rec(by_time[i]), by_time[i], world(rec(by_time[i]))));
  j["slowest"] = slow;

  // log2 histogram, 1 µs .. 2^20 µs.
  constexpr int kBins = 21;
  std::array<long, kBins + 1> bins{};
  for (long i : replans) {
    const double us = rec(i).seconds * 1e6;
    const int b = us < 1.0 ? 0 : std::min(kBins, 1 + static_cast<int>(std::floor(std::log2(us))));
    ++bins[static_cast<std::size_t>(b)];
  }
  nlohmann::json h = nlohmann::json::array(), text = nlohmann::json::array();
  const long peak = *std::max_element(bins.begin(), bins.end());
  for (int b = 0; b <= kBins; ++b) {
    const long n = bins[static_cast<std::size_t>(b)];
    if (n == 0) continue;
    const double lo = b == 0 ? 0.0 : std::ldexp(1.0, b - 1) * 1e-3;  // ms
    const double hi = b == kBins ? INFINITY : std::ldexp(1.0, b) * 1e-3;
    h.push_back({{"lo_ms", lo},
                 {"hi_ms", std::isinf(hi) ? nlohmann::json(nullptr) : nlohmann::json(hi)},
                 {"count", n},
                 {"fraction", static_cast<double>(n) / static_cast<double>(replans.size())}});
    // log-scaled bar: a bin of 1 gets one '#', the fullest 40.
    const int bar = static_cast<int>(std::lround(40.0 * std::log1p(static_cast<double>(n)) /
                                                 std::log1p(static_cast<double>(peak))));
    char line[160];
    std::snprintf(line, sizeof line, "[%9.3f, %9.3f) ms %8ld %s", lo, hi, n,
                  std::string(static_cast<std::size_t>(std::max(bar, 1)), '#').c_str());
    text.push_back(line);
  }
  j["histogram_log2"] = h;
  j["histogram_text"] = text;

  // Per counter: correlation, means, the largest cycles.
  std::vector<double> t;
  for (long i : replans) t.push_back(rec(i).seconds);
  const std::size_t top = std::max<std::size_t>(1, replans.size() / 100);
  nlohmann::json counters = nlohmann::json::object(), by_counter = nlohmann::json::object();
  for (const Feature& f : features()) {
    std::vector<double> x;
    for (long i : replans) x.push_back(f.get(rec(i)));
    double slow_sum = 0;
    for (std::size_t i = 0; i < top; ++i) slow_sum += f.get(rec(by_time[i]));
    counters[f.name] = {
        {"deterministic", f.deterministic},
        {"correlation", pearson(x, t)},
        {"mean", std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size())},
        {"slowest_1pct_mean", slow_sum / static_cast<double>(top)},
        {"max", *std::max_element(x.begin(), x.end())}};
    if (!f.deterministic) continue;
    std::vector<long> order = replans;
    std::stable_sort(order.begin(), order.end(),
                     [&](long a, long b) { return f.get(rec(a)) > f.get(rec(b)); });
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t i = 0; i < std::min<std::size_t>(order.size(), 5); ++i) {
      const CycleRecord& r = rec(order[i]);
      list.push_back({{"cycle", order[i]},
                      {"world", world(r)},
                      {"step", r.step},
                      {"value", f.get(r)},
                      {"time_s", r.seconds}});
    }
    by_counter[f.name] = list;
  }
  j["counters"] = counters;
  j["by_counter"] = by_counter;
  // Stage means (s) over every replan and over the slowest 1 %.
  nlohmann::json all_mean = stage_json({}), slow_mean = stage_json({});
  for (std::size_t i = 0; i < by_time.size(); ++i) {
    const nlohmann::json s = stage_json(rec(by_time[i]).times);
    for (auto it = s.begin(); it != s.end(); ++it) {
      all_mean[it.key()] = all_mean[it.key()].get<double>() +
                           it.value().get<double>() / static_cast<double>(by_time.size());
      if (i < top)
        slow_mean[it.key()] =
            slow_mean[it.key()].get<double>() + it.value().get<double>() / static_cast<double>(top);
    }
  }
  j["stages_mean_s"] = all_mean;
  j["stages_slowest_1pct_mean_s"] = slow_mean;
  return j;
}

// One line per replanning cycle: cycle, world, step, time, stages, counters.
inline std::string records_csv(const std::vector<CycleRecord>& records,
                               const std::vector<std::string>& episode_world) {
  std::string out = "cycle,world,step,time_s";
  const nlohmann::json names = stage_json({});
  for (auto it = names.begin(); it != names.end(); ++it) out += ",stage_" + it.key();
  for (const Feature& f : features()) out += std::string(",") + f.name;
  out += ",status,guide_status\n";
  char buf[64];
  for (std::size_t i = 0; i < records.size(); ++i) {
    const CycleRecord& r = records[i];
    if (!r.replan) continue;
    std::snprintf(buf, sizeof buf, "%zu,", i);
    out += buf;
    out += (r.episode < static_cast<int>(episode_world.size())
                ? episode_world[static_cast<std::size_t>(r.episode)]
                : std::string("?"));
    std::snprintf(buf, sizeof buf, ",%d,%.9g", r.step, r.seconds);
    out += buf;
    const nlohmann::json s = stage_json(r.times);
    for (auto it = s.begin(); it != s.end(); ++it) {
      std::snprintf(buf, sizeof buf, ",%.9g", it.value().get<double>());
      out += buf;
    }
    for (const Feature& f : features()) {
      std::snprintf(buf, sizeof buf, ",%.17g", f.get(r));
      out += buf;
    }
    out +=
        std::string(",") + spot::to_string(r.status) + "," + spot::to_string(r.guide_status) + "\n";
  }
  return out;
}

}  // namespace spot::soak
