// Fault injection in the closed loop (tools/sim/faults.hpp).
#include "tools/sim/faults.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <sstream>

#include "spot/angle.hpp"
#include "spot/error.hpp"
#include "tools/common/yaml_input.hpp"

namespace spot::sim {
namespace {

// One field of FaultConfig: its YAML section and key, and its range.
struct Field {
  const char* section;
  const char* key;
  double FaultConfig::*member;
  double lo, hi;
  bool lo_open = false;
};

const std::vector<Field>& fields() {
  static const std::vector<Field> f = {
      {"frames", "drop_probability", &FaultConfig::drop_probability, 0.0, 1.0},
      {"frames", "burst_rate", &FaultConfig::burst_rate, 0.0, 10.0},
      {"frames", "burst_max", &FaultConfig::burst_max, 0.0, 5.0},
      {"frames", "latency", &FaultConfig::latency, 0.0, 2.0},
      {"frames", "latency_jitter", &FaultConfig::latency_jitter, 0.0, 2.0},
      {"depth", "noise", &FaultConfig::depth_noise, 0.0, 1.0},
      {"depth", "holes", &FaultConfig::depth_holes, 0.0, 1.0},
      {"depth", "invalid", &FaultConfig::depth_invalid, 0.0, 1.0},
      {"pose", "noise", &FaultConfig::pose_noise, 0.0, 2.0},
      {"pose", "yaw_noise", &FaultConfig::yaw_noise, 0.0, 1.0},
      {"pose", "jump", &FaultConfig::pose_jump, 0.0, 10.0},
      {"pose", "jump_time", &FaultConfig::pose_jump_time, 0.0, 1e4},
      {"detections", "miss_probability", &FaultConfig::miss_probability, 0.0, 1.0},
      {"detections", "false_positive_rate", &FaultConfig::false_positive_rate, 0.0, 10.0},
      {"detections", "noise", &FaultConfig::detection_noise, 0.0, 5.0},
      {"replan", "jitter", &FaultConfig::replan_jitter, 0.0, 1.0},
      {"servo", "lag", &FaultConfig::servo_lag, 0.0, 5.0},
      {"servo", "rate_scale", &FaultConfig::servo_rate_scale, 0.0, 1.0, true},
      {"servo", "stick_time", &FaultConfig::servo_stick_time, 0.0, 1e4},
      {"servo", "stick_duration", &FaultConfig::servo_stick_duration, 0.0, 1e9},
  };
  return f;
}

// The preset table: per fault, its fields at mild, moderate and severe
// (docs/simulator.md "Faults" shows it; values for a 30 Hz depth camera and
// a ~0.1 s replan period).
struct Preset {
  const char* name;
  const char* what;  // printf format of the description, from the first value
  std::vector<std::pair<double FaultConfig::*, std::array<double, 3>>> values;
};

const std::vector<Preset>& presets() {
  using F = FaultConfig;
  static const std::vector<Preset> p = {
      {"drops",
       "random frame drops, %.0f %% of frames",
       {{&F::drop_probability, {0.05, 0.15, 0.30}}}},
      {"bursts",
       "bursts of dropped frames, %.2f per s",
       {{&F::burst_rate, {0.1, 0.25, 0.5}}, {&F::burst_max, {0.2, 0.35, 0.5}}}},
      {"latency",
       "frame latency %.0f ms",
       {{&F::latency, {0.033, 0.067, 0.133}}, {&F::latency_jitter, {0.010, 0.033, 0.067}}}},
      {"depth_noise", "depth noise σ = %.0f %% of z", {{&F::depth_noise, {0.01, 0.03, 0.06}}}},
      {"depth_holes",
       "depth holes (0), %.0f %% of pixels",
       {{&F::depth_holes, {0.02, 0.10, 0.25}}}},
      {"depth_invalid",
       "NaN/±inf pixels, %.0f %% of pixels",
       {{&F::depth_invalid, {0.01, 0.05, 0.15}}}},
      {"pose_noise",
       "pose noise σ %.2f m",
       {{&F::pose_noise, {0.02, 0.05, 0.10}}, {&F::yaw_noise, {0.0044, 0.0087, 0.0175}}}},
      {"pose_jump",
       "pose jump %.2f m at 3 s",
       {{&F::pose_jump, {0.10, 0.25, 0.50}}, {&F::pose_jump_time, {3.0, 3.0, 3.0}}}},
      {"missed_detections",
       "missed detections, %.0f %% per frame",
       {{&F::miss_probability, {0.10, 0.30, 0.50}}}},
      {"false_positives",
       "false detections, %.2f per frame",
       {{&F::false_positive_rate, {0.02, 0.10, 0.30}}}},
      {"detection_noise",
       "detection position noise σ %.2f m",
       {{&F::detection_noise, {0.05, 0.15, 0.30}}}},
      {"replan_jitter", "replan period jitter ±%.0f ms", {{&F::replan_jitter, {0.02, 0.05, 0.10}}}},
      {"servo_lag",
       "servo lag %.0f ms",
       {{&F::servo_lag, {0.1, 0.2, 0.4}}, {&F::servo_rate_scale, {1.0, 0.75, 0.5}}}},
      {"servo_stick",
       "servo stuck from 2 s for %.0f s",
       {{&F::servo_stick_time, {2.0, 2.0, 2.0}}, {&F::servo_stick_duration, {1.0, 3.0, 1e9}}}},
  };
  return p;
}

const Preset* find_preset(const std::string& name) {
  for (const Preset& p : presets())
    if (name == p.name) return &p;
  return nullptr;
}

int level_index(const std::string& level) {
  const auto& l = fault_levels();
  const auto it = std::find(l.begin(), l.end(), level);
  return it == l.end() ? -1 : static_cast<int>(it - l.begin());
}

std::string preset_list() {
  std::string s;
  for (const Preset& p : presets()) s += (s.empty() ? "" : ", ") + std::string(p.name);
  return s;
}

int poisson(Rng& rng, double mean) {  // Knuth, mean <= 10
  const double limit = std::exp(-mean);
  int k = 0;
  for (double prod = rng.uniform(); prod > limit; prod *= rng.uniform()) ++k;
  return k;
}

}  // namespace

bool FaultConfig::any() const {
  for (const Field& f : fields()) {
    const double v = this->*f.member;
    if (f.member == &FaultConfig::pose_jump_time || f.member == &FaultConfig::servo_stick_time)
      continue;
    if (f.member == &FaultConfig::servo_rate_scale ? v != 1.0 : v != 0.0) return true;
  }
  return false;
}

void FaultConfig::validate() const {
  for (const Field& f : fields()) {
    const double v = this->*f.member;
    if (!std::isfinite(v) || v < f.lo || v > f.hi || (f.lo_open && v <= f.lo)) {
      std::ostringstream m;
      m << "faults." << f.section << "." << f.key << ": must be in " << (f.lo_open ? "(" : "[")
        << f.lo << ", " << f.hi << "] (got " << v << ")";
      throw InvalidArgument(m.str());
    }
  }
}

nlohmann::json FaultConfig::to_json() const {
  nlohmann::json j;
  j["name"] = name;
  for (const Field& f : fields()) j[f.section][f.key] = this->*f.member;
  return j;
}

const std::vector<std::string>& fault_preset_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Preset& p : presets()) n.push_back(p.name);
    return n;
  }();
  return names;
}

const std::vector<std::string>& fault_levels() {
  static const std::vector<std::string> l = {"mild", "moderate", "severe"};
  return l;
}

void apply_fault_preset(const std::string& name, const std::string& level, FaultConfig& config,
                        const std::string& key) {
  const Preset* p = find_preset(name);
  if (p == nullptr)
    throw InvalidArgument(key + ": unknown fault '" + name +
                          "' (expected nominal, a YAML file or NAME:LEVEL with " + "NAME one of " +
                          preset_list() + ")");
  const int l = level_index(level);
  if (l < 0)
    throw InvalidArgument(key + ": unknown level '" + level + "' of " + name +
                          " (expected mild, moderate or severe)");
  for (const auto& [member, values] : p->values)
    config.*member = values[static_cast<std::size_t>(l)];
}

std::string fault_preset_description(const std::string& name, const std::string& level) {
  const Preset* p = find_preset(name);
  const int l = level_index(level);
  if (p == nullptr || l < 0) return name + ":" + level;
  double v = p->values.front().second[static_cast<std::size_t>(l)];
  const std::string what = p->what;
  if (what.find("%%") != std::string::npos) v *= 100.0;
  if (what.find(" ms") != std::string::npos) v *= 1000.0;
  if (name == "servo_stick") v = p->values[1].second[static_cast<std::size_t>(l)];
  char buf[160];
  std::snprintf(buf, sizeof buf, p->what, v);
  std::string s = buf;
  if (name == "servo_stick" && l == 2) s = "servo stuck from 2 s to the end";
  if (name == "latency") {
    std::snprintf(buf, sizeof buf, " + U(0, %.0f ms)",
                  1000.0 * p->values[1].second[static_cast<std::size_t>(l)]);
    s += buf;
  }
  if (name == "servo_lag") {
    std::snprintf(buf, sizeof buf, ", rate × %.2f",
                  p->values[1].second[static_cast<std::size_t>(l)]);
    s += buf;
  }
  if (name == "bursts") {
    std::snprintf(buf, sizeof buf, " of up to %.2f s",
                  p->values[1].second[static_cast<std::size_t>(l)]);
    s += buf;
  }
  return s;
}

FaultConfig load_fault_config(const std::string& path) {
  const tools::YamlNode root = tools::load_yaml(path);
  FaultConfig c;
  c.name = path;
  c.enabled = true;
  if (root.node.IsNull()) return c;  // an empty file: no fault
  std::vector<std::string> sections;
  for (const Field& f : fields())
    if (std::find(sections.begin(), sections.end(), f.section) == sections.end())
      sections.push_back(f.section);
  root.only_keys(sections);
  for (const std::string& s : sections) {
    if (!root.has(s)) continue;
    const tools::YamlNode sec = root[s];
    std::vector<std::string> keys;
    for (const Field& f : fields())
      if (s == f.section) keys.push_back(f.key);
    sec.only_keys(keys);
    for (const Field& f : fields()) {
      if (s != f.section || !sec.has(f.key)) continue;
      const tools::YamlNode n = sec[f.key];
      const double v = n.number(f.lo, f.hi);
      if (f.lo_open && v <= f.lo)
        n.fail("must be > " + std::to_string(f.lo) + " (got " + n.node.Scalar() + ")");
      c.*f.member = v;
    }
  }
  c.validate();
  return c;
}

FaultConfig parse_faults(const std::string& value, const std::string& key) {
  if (value.empty())
    throw InvalidArgument(key + ": empty (expected nominal, NAME:LEVEL or a YAML file)");
  const bool looks_like_file = value.find('/') != std::string::npos || value.ends_with(".yaml") ||
                               value.ends_with(".yml") || std::filesystem::exists(value);
  if (looks_like_file) return load_fault_config(value);
  FaultConfig c;
  c.name = value;
  c.enabled = true;
  if (value == "nominal") return c;
  std::stringstream ss(value);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const auto colon = item.find(':');
    if (colon == std::string::npos) {
      if (find_preset(item) != nullptr)
        throw InvalidArgument(key + ": '" + item + "' needs a level (" + item +
                              ":mild, :moderate or :severe)");
      apply_fault_preset(item, "", c, key);  // throws naming the presets
    }
    apply_fault_preset(item.substr(0, colon), item.substr(colon + 1), c, key);
  }
  c.validate();
  return c;
}

FaultInjector::FaultInjector(const FaultConfig& config, std::uint64_t stream_seed, double frame_dt)
    : config_(config),
      active_(config.any()),
      frame_dt_(frame_dt),
      drops_(splitmix64_mix(stream_seed ^ 0x1ULL)),
      bursts_(splitmix64_mix(stream_seed ^ 0x2ULL)),
      latency_(splitmix64_mix(stream_seed ^ 0x3ULL)),
      depth_(splitmix64_mix(stream_seed ^ 0x4ULL)),
      pose_(splitmix64_mix(stream_seed ^ 0x5ULL)),
      detections_(splitmix64_mix(stream_seed ^ 0x6ULL)),
      replan_(splitmix64_mix(stream_seed ^ 0x7ULL)) {
  config_.validate();
  if (config_.pose_jump > 0.0) {
    const double a = pose_.uniform(-std::numbers::pi, std::numbers::pi);
    jump_ = config_.pose_jump * Eigen::Vector2d(std::cos(a), std::sin(a));
  }
}

bool FaultInjector::drop_frame(double t) {
  if (config_.burst_rate > 0.0 && t >= burst_until_) {
    // A burst starts in this frame with probability rate · dt.
    if (bursts_.uniform() < config_.burst_rate * frame_dt_) {
      burst_until_ = t + std::max(frame_dt_, config_.burst_max * (1.0 - bursts_.uniform()));
    }
  }
  const bool random = config_.drop_probability > 0.0 && drops_.uniform() < config_.drop_probability;
  return random || t < burst_until_;
}

void FaultInjector::draw_pose_error(double t) {
  position_error_.setZero();
  yaw_error_ = 0.0;
  if (config_.pose_noise > 0.0) {
    position_error_.x() = config_.pose_noise * pose_.normal();
    position_error_.y() = config_.pose_noise * pose_.normal();
  }
  if (config_.yaw_noise > 0.0) yaw_error_ = config_.yaw_noise * pose_.normal();
  if (config_.pose_jump > 0.0 && t >= config_.pose_jump_time) position_error_.head<2>() += jump_;
}

bool FaultInjector::miss_detection() {
  return config_.miss_probability > 0.0 && detections_.uniform() < config_.miss_probability;
}

Eigen::Vector2d FaultInjector::detection_offset() {
  if (config_.detection_noise <= 0.0) return Eigen::Vector2d::Zero();
  const double x = detections_.normal(), y = detections_.normal();
  return config_.detection_noise * Eigen::Vector2d(x, y);
}

void FaultInjector::add_false_positives(const CameraPose3D& camera, double hfov_deg,
                                        double range_min, double range_max, double variance,
                                        std::vector<Detection>& out) {
  if (config_.false_positive_rate <= 0.0) return;
  const int n = poisson(detections_, config_.false_positive_rate);
  const double half = 0.5 * hfov_deg * std::numbers::pi / 180.0;
  for (int i = 0; i < n; ++i) {
    const double bearing = camera.yaw + detections_.uniform(-half, half);
    const double r = detections_.uniform(std::max(range_min, 0.5), range_max);
    Detection d;
    d.x = camera.x + r * std::cos(bearing);
    d.y = camera.y + r * std::sin(bearing);
    d.cov_xx = d.cov_yy = variance;
    d.radius = 0.3;
    out.push_back(d);
  }
}

void FaultInjector::corrupt_depth(std::vector<float>& depth) {
  const bool noise = config_.depth_noise > 0.0, holes = config_.depth_holes > 0.0,
             invalid = config_.depth_invalid > 0.0;
  if (!noise && !holes && !invalid) return;
  constexpr float kBad[3] = {std::numeric_limits<float>::quiet_NaN(),
                             std::numeric_limits<float>::infinity(),
                             -std::numeric_limits<float>::infinity()};
  for (float& z : depth) {
    if (noise && z > 0.0f && std::isfinite(z))
      z = std::max(0.0f, static_cast<float>(z * (1.0 + config_.depth_noise * depth_.normal())));
    if (holes && depth_.uniform() < config_.depth_holes) z = 0.0f;
    if (invalid && depth_.uniform() < config_.depth_invalid) z = kBad[depth_.next() % 3];
  }
}

void FaultInjector::push_frames(double t, std::span<const SensorFrame> frames, int width,
                                int height) {
  Captured c;
  double deliver = t + config_.latency;
  if (config_.latency_jitter > 0.0) deliver += config_.latency_jitter * latency_.uniform();
  c.deliver = std::max(deliver, last_deliver_);  // in capture order
  last_deliver_ = c.deliver;
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  for (const SensorFrame& f : frames) {
    c.frames.push_back(f);
    c.depth.emplace_back(f.depth, f.depth + pixels);
    corrupt_depth(c.depth.back());
    if (f.dynamic_mask != nullptr)
      c.mask.emplace_back(f.dynamic_mask, f.dynamic_mask + pixels);
    else
      c.mask.emplace_back();
    c.detections.emplace_back(f.detections.begin(), f.detections.end());
  }
  for (std::size_t i = 0; i < c.frames.size(); ++i) {
    c.frames[i].depth = c.depth[i].data();
    c.frames[i].dynamic_mask = c.mask[i].empty() ? nullptr : c.mask[i].data();
    c.frames[i].detections = c.detections[i];
  }
  queue_.push_back(std::move(c));
}

std::span<const SensorFrame> FaultInjector::due_frames(double t) {
  due_.clear();
  delivered_groups_ = 0;
  for (const Captured& c : queue_) {
    if (c.deliver > t + 1e-9) break;
    due_.insert(due_.end(), c.frames.begin(), c.frames.end());
    ++delivered_groups_;
  }
  return due_;
}

void FaultInjector::release() {
  for (std::size_t i = 0; i < delivered_groups_; ++i) queue_.pop_front();
  delivered_groups_ = 0;
  due_.clear();
}

bool FaultInjector::withhold_step(double t, double replan_period) const {
  if (config_.replan_jitter <= 0.0 || !has_replanned_) return false;
  const bool planner_would = t - last_replan_ >= replan_period - 1e-9;
  return planner_would && t + 1e-9 < next_replan_;
}

bool FaultInjector::force_replan(double t, double replan_period) const {
  if (config_.replan_jitter <= 0.0 || !has_replanned_) return false;
  const bool planner_would = t - last_replan_ >= replan_period - 1e-9;
  return !planner_would && t + 1e-9 >= next_replan_;
}

void FaultInjector::replanned(double t, double replan_period) {
  has_replanned_ = true;
  last_replan_ = t;
  double period = replan_period;
  if (config_.replan_jitter > 0.0)
    period += replan_.uniform(-config_.replan_jitter, config_.replan_jitter);
  next_replan_ = t + std::max(period, 0.5 * frame_dt_);
}

void FaultInjector::command(double t, double target) {
  commands_.emplace_back(t, target);
  // Keep what the lag can still reach, and one older entry.
  while (commands_.size() > 2 && commands_[1].first <= t - config_.servo_lag - 1.0)
    commands_.pop_front();
}

double FaultInjector::servo_target(double ts, double current_target) const {
  if (config_.servo_lag <= 0.0) return current_target;
  double target = commands_.empty() ? current_target : commands_.front().second;
  for (const auto& [time, value] : commands_) {
    if (time <= ts - config_.servo_lag + 1e-12)
      target = value;
    else
      break;
  }
  return spot::wrap_angle(target);
}

bool FaultInjector::servo_stuck(double ts) const {
  return config_.servo_stick_duration > 0.0 && ts >= config_.servo_stick_time &&
         ts < config_.servo_stick_time + config_.servo_stick_duration;
}

}  // namespace spot::sim
