// Scenarios of the closed-loop simulator (SPEC §4, file format §4.1): the
// static world, the pedestrians and their motion, start, goal and time
// limit. Loaded from YAML with errors that name the file, the key and the
// reason (spot::InvalidArgument → exit status 2); four scenarios are shipped
// in tools/sim/scenarios/ and embedded in the binary.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace spot::sim {

struct StaticBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();  // m, axis-aligned
};

struct StaticCylinder {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.0, height = 0.0;  // m; stands on z = 0
};

enum class PathMode { pingpong, loop, once };
const char* to_string(PathMode mode);

struct DynamicSpec {
  double radius = 0.3, height = 1.8;  // m, upright cylinder on z = 0
  std::vector<Eigen::Vector2d> path;  // ≥ 2 waypoints
  double speed = 1.0;                 // m/s, > 0
  PathMode mode = PathMode::pingpong;
  // Trigger (YAML `trigger: {uav_x_greater: v}` or uav_x_less, uav_y_greater,
  // uav_y_less; a file sets at most one): the obstacle's wait (start_delay
  // + phase jitter) begins at the first update at which the UAV's coordinate
  // is strictly past the value; without a trigger it begins at t = 0.
  // Several set in code must all hold.
  std::optional<double> trigger_uav_x_greater;  // starts moving when the UAV's x exceeds this
  std::optional<double> trigger_uav_x_less, trigger_uav_y_greater, trigger_uav_y_less;
  double start_delay = 0.0;  // s after t = 0 (or after the trigger fires)

  bool has_trigger() const;
  bool trigger_holds(const Eigen::Vector3d& uav) const;  // true when there is no trigger
};

struct Randomize {
  double speed_jitter = 0.0;  // relative: speed × (1 + U(−j, j))
  double phase_jitter = 0.0;  // s: start_delay + U(0, j)
  std::uint64_t seed_offset = 0;
};

struct Scenario {
  std::string name;
  std::string source;              // file path or "builtin:<name>", for messages
  std::array<double, 4> bounds{};  // xmin, ymin, xmax, ymax (m)
  Eigen::Vector3d start = Eigen::Vector3d::Zero(), goal = Eigen::Vector3d::Zero();
  double time_limit = 40.0;  // s of simulated time
  std::vector<StaticBox> boxes;
  std::vector<StaticCylinder> cylinders;
  std::vector<DynamicSpec> dynamics;
  Randomize randomize;
};

// Parses YAML text; `source` names it in messages ("corner.yaml: goal: ...").
// Validates everything SPEC §4.1 lists: unknown and missing keys, non-finite
// numbers, negative or zero sizes, min ≥ max, start or goal outside the
// bounds (by less than uav_radius) or inside (or within uav_radius of) a
// static footprint; also time_limit ≤ 0, paths of fewer than 2 waypoints (or
// repeated or out-of-bounds ones), speed ≤ 0, unknown modes, triggers with
// other than one condition, speed_jitter outside [0, 1). Required keys: name,
// bounds, start, goal and, per dynamic obstacle, path and speed; the others
// default as in the structs above. Throws spot::InvalidArgument.
Scenario parse_scenario(const std::string& yaml_text, const std::string& source,
                        double uav_radius = 0.25);
Scenario load_scenario_file(const std::string& path, double uav_radius = 0.25);

// The shipped scenarios: those of the paper's table in its order (street,
// corner, museum, forest), then their paper-faithful variants
// (street_patrol, museum_patrol, corner_near: see their files' headers).
const std::vector<std::string>& builtin_scenario_names();
// What `spot eval` and `spot profile` run by default: street, corner,
// museum, forest.
const std::vector<std::string>& default_scenario_names();
Scenario builtin_scenario(const std::string& name);  // throws InvalidArgument for unknown names
const std::string& builtin_scenario_yaml(const std::string& name);
// A path to an existing file, or a builtin name.
Scenario resolve_scenario(const std::string& file_or_name, double uav_radius = 0.25);

// Pedestrian motion: piecewise-linear along the waypoints at the (jittered)
// speed, pingpong / loop / once, waiting start_delay (+ phase jitter) after
// t = 0 or after the trigger fired. Deterministic given the seed.
class DynamicMotion {
 public:
  // `speed` (m/s, > 0) replaces spec.speed and `delay` (s, ≥ 0) is the whole
  // wait after t = 0 or the trigger — make_motions passes
  // spec.start_delay + U(0, phase_jitter); spec.start_delay is not added
  // again. Throws spot::InvalidArgument for a bad speed, delay or path.
  DynamicMotion(const DynamicSpec& spec, double speed, double delay);
  // Advances to time t (non-decreasing) given the UAV position (for the
  // trigger); returns the position at t.
  Eigen::Vector2d update(double t, const Eigen::Vector3d& uav);
  Eigen::Vector2d position() const { return position_; }
  Eigen::Vector2d velocity() const { return velocity_; }
  bool moving() const { return moving_; }
  const DynamicSpec& spec() const { return spec_; }
  double speed() const { return speed_; }
  double delay() const { return delay_; }
  std::optional<double> start_time() const { return start_time_; }

 private:
  // Position and unit direction at arc length s along the open (pingpong,
  // once) or closed (loop) polyline, 0 ≤ s ≤ its length.
  void place(double s, bool closed, Eigen::Vector2d& position, Eigen::Vector2d& direction) const;

  DynamicSpec spec_;
  double speed_, delay_;
  std::optional<double> start_time_;  // when motion starts (after trigger + delay)
  Eigen::Vector2d position_, velocity_;
  bool moving_ = false;
  std::vector<double> cumulative_;  // arc length at each waypoint, then (loop) back at the first
};

// One DynamicMotion per dynamic obstacle with speeds and delays drawn from
// the scenario's randomize block and the trial seed (splitmix64-based, so the
// same (scenario, seed) gives the same motion on any platform).
std::vector<DynamicMotion> make_motions(const Scenario& scenario, std::uint64_t seed);

}  // namespace spot::sim
