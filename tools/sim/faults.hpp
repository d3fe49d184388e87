// Fault injection in the closed loop (spot eval --faults, issue #17): what
// the planner sees degrades — frames dropped (at random and in bursts) and
// late, depth noisy with holes and NaN/inf pixels, the pose noisy and
// jumping, detections missed, false or noisy, the replan clock jittered, the
// camera servo lagging or stuck — while the true world and state give the
// collisions and the metrics (docs/simulator.md "Faults"). Every fault draws
// from its own random stream derived from the trial's seed and scenario, so
// a fault's realization (e.g. which frames drop) is the same for every
// method, and with no fault nothing is drawn: results are bit-identical to a
// run without --faults.
#pragma once

#include <cstdint>
#include <deque>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "spot/planner.hpp"
#include "tools/sim/rng.hpp"
#include "tools/sim/trial_log.hpp"

namespace spot::sim {

// Every field 0 = that fault off. Ranges are checked by validate() and the
// YAML loader (docs/simulator.md lists the keys).
struct FaultConfig {
  std::string name = "nominal";  // what the CLI was given (preset list or file)
  bool enabled = false;          // --faults given (even nominal): robustness is reported
  // frames:
  double drop_probability = 0.0;  // per frame, [0, 1]
  double burst_rate = 0.0;        // bursts of drops per s of flight, [0, 10]
  double burst_max = 0.0;         // s, a burst lasts U(0, burst_max], [0, 5]
  double latency = 0.0;           // s, constant frame latency, [0, 2]
  double latency_jitter = 0.0;    // s, extra latency U(0, jitter) per frame, [0, 2]
  // depth:
  double depth_noise = 0.0;    // relative σ of each return (σ = noise · z), [0, 1]
  double depth_holes = 0.0;    // fraction of pixels set to 0 (no return), [0, 1]
  double depth_invalid = 0.0;  // fraction of pixels set to NaN, +inf or −inf, [0, 1]
  // pose (what the planner and the tracking controller believe):
  double pose_noise = 0.0;      // m, σ per horizontal axis, per frame, [0, 2]
  double yaw_noise = 0.0;       // rad, σ of the camera's yaw, per frame, [0, 1]
  double pose_jump = 0.0;       // m, a step of the position estimate (random direction), [0, 10]
  double pose_jump_time = 3.0;  // s, when it happens, [0, 1e4]
  // detections:
  double miss_probability = 0.0;     // per detection per frame, [0, 1]
  double false_positive_rate = 0.0;  // mean false detections per frame (Poisson), [0, 10]
  double detection_noise =
      0.0;  // m, extra σ per axis (the reported covariance is unchanged), [0, 5]
  // replan clock:
  double replan_jitter = 0.0;  // s, each replan period gets U(−j, j) added, [0, 1]
  // camera servo:
  double servo_lag = 0.0;         // s, the servo follows the target commanded this long ago, [0, 5]
  double servo_rate_scale = 1.0;  // × ω_max, (0, 1]
  double servo_stick_time = 0.0;  // s, the servo sticks from then ...
  double servo_stick_duration = 0.0;  // s, ... for this long (0: never sticks), [0, 1e9]

  bool any() const;                // some fault is on
  void validate() const;           // InvalidArgument naming the field
  nlohmann::json to_json() const;  // every field (config.faults of results.json)
};

// The named faults of the preset table and their levels.
const std::vector<std::string>& fault_preset_names();  // drops, bursts, latency, ...
const std::vector<std::string>& fault_levels();        // mild, moderate, severe
// One preset's fields set on `config` (others untouched). Throws
// InvalidArgument naming `key` for an unknown name or level.
void apply_fault_preset(const std::string& name, const std::string& level, FaultConfig& config,
                        const std::string& key = "--faults");
// A one-line description of a preset at a level ("frame drops 15 %").
std::string fault_preset_description(const std::string& name, const std::string& level);
// Reads a faults YAML file (keys frames, depth, pose, detections, replan,
// servo; docs/simulator.md). Unknown keys and out-of-range values throw
// InvalidArgument "FILE: KEY: reason".
FaultConfig load_fault_config(const std::string& path);
// --faults VALUE: "nominal", "NAME:LEVEL[,NAME:LEVEL...]" or a YAML file.
FaultConfig parse_faults(const std::string& value, const std::string& key = "--faults");

// The per-trial state of the faults: the random streams and the delayed
// frames. trial.cc calls it at the points where frames, detections, poses,
// the replan clock and the servo are produced.
class FaultInjector {
 public:
  FaultInjector(const FaultConfig& config, std::uint64_t stream_seed, double frame_dt);
  const FaultConfig& config() const { return config_; }
  bool active() const { return active_; }

  // Once per frame, in frame order: whether frame k (time t) is lost.
  bool drop_frame(double t);
  // The pose error of frame k's estimate (drawn once per frame): xy offset
  // and yaw offset; the jump is included from pose_jump_time on.
  void draw_pose_error(double t);
  const Eigen::Vector3d& position_error() const { return position_error_; }
  double yaw_error() const { return yaw_error_; }
  // Whether a true detection is missed; the extra noise of one.
  bool miss_detection();
  Eigen::Vector2d detection_offset();
  // False detections of a frame from `camera` (hfov_deg, range), appended.
  void add_false_positives(const CameraPose3D& camera, double hfov_deg, double range_min,
                           double range_max, double variance, std::vector<Detection>& out);
  // Corrupts a depth image in place.
  void corrupt_depth(std::vector<float>& depth);

  // The frame queue (latency): a captured frame group (1 frame, or omni's
  // 4) is copied with its depth, mask and detections and delivered at
  // capture + latency + U(0, jitter), in capture order.
  void push_frames(double t, std::span<const SensorFrame> frames, int width, int height);
  // The frames due at time t (their buffers live until release()).
  std::span<const SensorFrame> due_frames(double t);
  void release();  // after the planner's step: forget the delivered frames

  // The replan clock: whether to withhold the planner's step at time t
  // (the planner would replan, the jittered clock says not yet), and
  // whether to force a replan (the clock says now, the planner would not).
  // replanned(t, period) after each replan: the next one is due a period
  // plus U(-jitter, jitter) later.
  bool withhold_step(double t, double replan_period) const;
  bool force_replan(double t, double replan_period) const;
  void replanned(double t, double replan_period);

  // The servo: the target it follows at time ts, given targets commanded so
  // far (command(t, target) at each replan); its rate limit; whether it is stuck.
  void command(double t, double target);
  double servo_target(double ts, double current_target) const;
  double servo_rate(double rate) const { return rate * config_.servo_rate_scale; }
  bool servo_stuck(double ts) const;

 private:
  FaultConfig config_;
  bool active_ = false;
  double frame_dt_;
  Rng drops_, bursts_, latency_, depth_, pose_, detections_, replan_;
  double burst_until_ = -1.0;
  Eigen::Vector3d position_error_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d jump_ = Eigen::Vector2d::Zero();
  double yaw_error_ = 0.0;
  double last_replan_ = -1.0, next_replan_ = 0.0;
  bool has_replanned_ = false;

  struct Captured {
    double deliver = 0.0;
    std::vector<SensorFrame> frames;
    std::vector<std::vector<float>> depth;
    std::vector<std::vector<std::uint8_t>> mask;
    std::vector<std::vector<Detection>> detections;
  };
  std::deque<Captured> queue_;
  std::size_t delivered_groups_ = 0;
  std::vector<SensorFrame> due_;
  double last_deliver_ = -1e300;
  std::deque<std::pair<double, double>> commands_;  // (time, yaw target)
};

}  // namespace spot::sim
