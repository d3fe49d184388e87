// Metrics of one closed-loop trial (SPEC §4; definitions in
// tools/sim/trial_log.hpp): encounters within d_f, observation lead time,
// observation time coverage, path length, dynamic clearance, planner times.
#include "tools/sim/trial_log.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace spot::sim {

const char* to_string(TrialOutcome outcome) {
  switch (outcome) {
    case TrialOutcome::success:
      return "success";
    case TrialOutcome::collision:
      return "collision";
    case TrialOutcome::timeout:
      return "timeout";
  }
  return "unknown";
}

double nearest_rank_percentile(std::vector<double> values, double p) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double n = static_cast<double>(values.size());
  // Nearest rank: the smallest value with at least p·n values at or below it.
  // The small tolerance keeps p·n = 50.0000000001 (rounding) at rank 50.
  const double rank = std::ceil(std::clamp(p, 0.0, 1.0) * n - 1e-9);
  const std::size_t index = static_cast<std::size_t>(std::max(1.0, rank)) - 1;
  return values[std::min(index, values.size() - 1)];
}

namespace {

// Time weight of sample k: the step to the next sample; the last sample takes
// the previous step (a log of one sample has no duration).
std::vector<double> sample_weights(const std::vector<double>& time) {
  const std::size_t n = time.size();
  std::vector<double> w(n, 0.0);
  for (std::size_t k = 0; k + 1 < n; ++k) w[k] = std::max(0.0, time[k + 1] - time[k]);
  if (n >= 2) w[n - 1] = w[n - 2];
  return w;
}

}  // namespace

TrialMetrics compute_metrics(const TrialLog& log, double d_f) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  TrialMetrics m;
  m.outcome = log.outcome;
  m.success = log.outcome == TrialOutcome::success;
  m.flight_time = log.end_time;

  const std::size_t n = std::min(log.time.size(), log.position.size());
  const std::vector<double> weight = sample_weights(
      std::vector<double>(log.time.begin(), log.time.begin() + static_cast<std::ptrdiff_t>(n)));

  for (std::size_t k = 1; k < n; ++k)
    m.path_length += (log.position[k].head<2>() - log.position[k - 1].head<2>()).norm();

  double lead_sum = 0.0, within_time = 0.0, within_detected_time = 0.0;
  double lead_possible_sum = 0.0, missed_sum = 0.0, within_detectable_time = 0.0;
  bool bound = !log.obstacles.empty();
  m.min_dynamic_clearance = std::numeric_limits<double>::infinity();
  m.first_detection_sample.assign(log.obstacles.size(), -1);
  m.first_detectable_sample.assign(log.obstacles.size(), -1);
  for (std::size_t o = 0; o < log.obstacles.size(); ++o) {
    const ObstacleTrace& obstacle = log.obstacles[o];
    const std::size_t samples = std::min(n, obstacle.position.size());
    const bool has_bound = obstacle.detectable.size() >= samples;
    bound = bound && has_bound;
    int first_detection = -1, first_detectable = -1, enter = -1;
    Encounter e;
    e.obstacle = static_cast<int>(o);
    for (std::size_t k = 0; k < samples; ++k) {
      const bool detected = k < obstacle.detected.size() && obstacle.detected[k] != 0;
      // What was detected was detectable (the rig's pixels need not cover
      // the camera's exactly): the bound is never below the achievement.
      const bool detectable = has_bound && (obstacle.detectable[k] != 0 || detected);
      const double distance = (log.position[k].head<2>() - obstacle.position[k]).norm();
      m.min_dynamic_clearance =
          std::min(m.min_dynamic_clearance, distance - log.uav_radius - obstacle.radius);
      if (detected && first_detection < 0) first_detection = static_cast<int>(k);
      if (detectable && first_detectable < 0) first_detectable = static_cast<int>(k);
      if (distance <= d_f) {
        if (enter < 0) enter = static_cast<int>(k);
        within_time += weight[k];
        e.within += weight[k];
        if (detected) {
          within_detected_time += weight[k];
          e.within_detected += weight[k];
        }
        if (detectable) e.within_detectable += weight[k];
      }
    }
    m.first_detection_sample[o] = first_detection;
    m.first_detectable_sample[o] = first_detectable;
    if (enter < 0) continue;
    ++m.encounters;
    e.t_enter = log.time[static_cast<std::size_t>(enter)];
    // Detected at or before entering d_f: the warning the planner had;
    // detected only later (or never): no warning, lead time 0.
    if (first_detection >= 0 && first_detection <= enter)
      e.lead = e.t_enter - log.time[static_cast<std::size_t>(first_detection)];
    lead_sum += e.lead;
    if (has_bound) {
      if (first_detectable >= 0 && first_detectable <= enter)
        e.lead_possible = e.t_enter - log.time[static_cast<std::size_t>(first_detectable)];
      lead_possible_sum += e.lead_possible;
      missed_sum += e.lead_possible - e.lead;
      within_detectable_time += e.within_detectable;
    } else {
      e.lead_possible = e.within_detectable = nan;
    }
    m.encounter_list.push_back(e);
  }
  m.lead_time = m.encounters > 0 ? lead_sum / m.encounters : nan;
  // An encounter at the only sample of a one-sample log has no duration: 0/0.
  m.coverage = m.encounters > 0 && within_time > 0.0 ? within_detected_time / within_time : nan;
  const bool with_bound = bound && m.encounters > 0;
  m.lead_possible = with_bound ? lead_possible_sum / m.encounters : nan;
  m.missed_lead = with_bound ? missed_sum / m.encounters : nan;
  m.coverage_possible =
      with_bound && within_time > 0.0 ? within_detectable_time / within_time : nan;

  m.planner_time_median = nearest_rank_percentile(log.planner_time, 0.5);
  m.planner_time_p99 = nearest_rank_percentile(log.planner_time, 0.99);
  m.planner_time_max = log.planner_time.empty()
                           ? nan
                           : *std::max_element(log.planner_time.begin(), log.planner_time.end());
  m.robustness = log.robustness;
  m.report_robustness = log.faults || log.robustness.any_failure();
  return m;
}

}  // namespace spot::sim
