// What one closed-loop trial records (written by tools/sim/trial.cc, read by
// the metrics, the reports and the pictures). Samples are at the camera
// frame rate (30 Hz) of simulated time.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace spot::sim {

enum class TrialOutcome { success, collision, timeout };
const char* to_string(TrialOutcome outcome);

struct ObstacleTrace {
  double radius = 0.3;
  std::vector<Eigen::Vector2d> position;  // true position per sample
  std::vector<std::uint8_t> detected;     // 1 if detected in the frame of that sample
  // The opportunity bound (docs/simulator.md): 1 if the obstacle could have
  // been detected in that sample from where the camera was, by the camera's
  // own detection rule (>= min_hits pixels within range, occluded by the true
  // world, other pedestrians included) with a 360° horizontal field of view,
  // or was detected. Empty when the trial did not compute the bound.
  std::vector<std::uint8_t> detectable;
};

// One encounter: an obstacle that came within d_f of the UAV, first at
// t_enter. Lead times count from the first detection (detectability) at or
// before t_enter, 0 if there was none; the times within d_f are sums of
// sample weights.
struct Encounter {
  int obstacle = 0;
  double t_enter = 0.0;                                   // s
  double lead = 0.0;                                      // s, achieved
  double lead_possible = 0.0;                             // s, by the bound (NaN without it)
  double within = 0.0;                                    // s within d_f
  double within_detected = 0.0, within_detectable = 0.0;  // s of those (NaN without the bound)
};

// What a trial counts of its planner's failures (spot eval --faults writes
// them per trial as "robustness"; tools/sim/faults.hpp).
struct RobustnessCounters {
  int planner_exceptions = 0;  // planner.step threw (the UAV then brakes)
  int nonfinite_outputs = 0;   // a replan's trajectory or camera target was not finite
  double max_replan_gap =
      0.0;                   // s, longest time without a successful replan, start and end included
  int frames_dropped = 0;    // frames the planner never received (faults)
  int frames_delivered = 0;  // frames it received (counted with faults only)
  std::string first_exception;  // what() of the first exception
  bool any_failure() const { return planner_exceptions > 0 || nonfinite_outputs > 0; }
};

struct TrialLog {
  std::string scenario, method;
  std::uint64_t seed = 0;
  double uav_radius = 0.25;
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  TrialOutcome outcome = TrialOutcome::timeout;
  double end_time = 0.0;       // s of simulated time when the trial ended
  std::string collision_with;  // "static" or "dynamic <i>" when outcome == collision
  // Per sample:
  std::vector<double> time;               // s
  std::vector<Eigen::Vector3d> position;  // UAV
  std::vector<Eigen::Vector3d> velocity;
  std::vector<double> camera_yaw;        // rad, world
  std::vector<ObstacleTrace> obstacles;  // one per dynamic obstacle
  // Per replan: the planner's wall time of that step, s.
  std::vector<double> planner_time;
  RobustnessCounters robustness;
  bool faults = false;  // run with --faults (even nominal): the counters are reported
};

// Metrics of one trial (SPEC §4). Distances are in the horizontal plane,
// between the UAV's centre and the obstacle's centre. Each sample k stands
// for the time step to the next sample (the last one for the previous step).
struct TrialMetrics {
  bool success = false;
  TrialOutcome outcome = TrialOutcome::timeout;
  // Over the obstacles that came within d_f of the UAV ("encounters"; an
  // encounter starts at the first sample with distance ≤ d_f, t_enter):
  int encounters = 0;
  // Mean over encounters of t_enter − t_first_detection (first detection at
  // or before t_enter; 0 when it was not detected before entering d_f). NaN
  // when there is no encounter.
  double lead_time = 0.0;
  // Σ time within d_f while detected / Σ time within d_f, over encounters
  // (NaN when there is no encounter).
  double coverage = 0.0;
  double path_length = 0.0;            // m, xy
  double flight_time = 0.0;            // s, end_time
  double min_dynamic_clearance = 0.0;  // m, UAV disk to pedestrian disk (+inf if none)
  // Nearest-rank percentiles of planner_time; NaN when the log has none.
  double planner_time_median = 0.0, planner_time_p99 = 0.0, planner_time_max = 0.0;  // s
  // Where each obstacle was first detected (UAV and obstacle positions); -1 if never.
  std::vector<int> first_detection_sample;
  // The opportunity bound, same aggregation as lead_time and coverage (NaN
  // without an encounter or when the log has no bound): mean possible lead,
  // Σ time within d_f while detectable / Σ time within d_f, and the mean over
  // encounters of lead_possible − lead ("missed seconds").
  double lead_possible = std::numeric_limits<double>::quiet_NaN();
  double coverage_possible = std::numeric_limits<double>::quiet_NaN();
  double missed_lead = std::numeric_limits<double>::quiet_NaN();
  std::vector<Encounter> encounter_list;  // in obstacle order
  // First sample at which each obstacle was detectable; -1 if never or no bound.
  std::vector<int> first_detectable_sample;
  // The log's counters; reported (results.json "robustness") when the log
  // ran with faults or a planner failure was counted.
  RobustnessCounters robustness;
  bool report_robustness = false;
};

TrialMetrics compute_metrics(const TrialLog& log, double d_f = 3.0);

// Nearest-rank percentile, p ∈ [0, 1]: the ⌈p·n⌉-th smallest value (the
// smallest for p = 0); NaN for an empty vector.
double nearest_rank_percentile(std::vector<double> values, double p);

}  // namespace spot::sim
