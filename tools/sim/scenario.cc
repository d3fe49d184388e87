// Scenarios of the closed-loop simulator (tools/sim/scenario.hpp): the YAML
// reader with file/key/reason errors (SPEC §4.1), the embedded builtin
// scenarios, pedestrian motion and its seeded jitter.
#include "tools/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <limits>
#include <sstream>

#include "spot/error.hpp"
#include "tools/common/yaml_input.hpp"
#include "tools/sim/rng.hpp"

// The scenario files of tools/sim/scenarios/, embedded by tools/CMakeLists.txt
// (generated from tools/sim/builtin_scenarios.cc.in at configure time).
namespace spot::sim::detail {
extern const char* const kBuiltinScenarioNames[];
extern const char* const kBuiltinScenarioYaml[];
extern const std::size_t kBuiltinScenarioCount;
}  // namespace spot::sim::detail

namespace spot::sim {
namespace {

using tools::YamlNode;

std::string format_number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// Streams, not operator+ chains: GCC 12 at -O3 warns (-Wrestrict, a false
// positive) on "[" + std::string + ... here.
std::string format_point(const Eigen::Vector2d& p) {
  std::ostringstream out;
  out << "[" << p.x() << ", " << p.y() << "]";
  return out.str();
}

double positive(const YamlNode& n) {
  const double v = n.number();
  if (v <= 0.0) n.fail("must be > 0 (got " + format_number(v) + ")");
  return v;
}

double non_negative(const YamlNode& n) {
  const double v = n.number();
  if (v < 0.0) n.fail("must be >= 0 (got " + format_number(v) + ")");
  return v;
}

Eigen::Vector2d point2(const YamlNode& n) {
  const std::vector<double> v = n.numbers(2);
  return {v[0], v[1]};
}

Eigen::Vector3d point3(const YamlNode& n) {
  const std::vector<double> v = n.numbers(3);
  return {v[0], v[1], v[2]};
}

// Distance from p to the footprint of a box or a cylinder (0 inside).
double footprint_distance(const StaticBox& b, const Eigen::Vector2d& p) {
  const double dx = std::max({b.min.x() - p.x(), 0.0, p.x() - b.max.x()});
  const double dy = std::max({b.min.y() - p.y(), 0.0, p.y() - b.max.y()});
  return std::hypot(dx, dy);
}

double footprint_distance(const StaticCylinder& c, const Eigen::Vector2d& p) {
  return std::max(0.0, (p - c.center).norm() - c.radius);
}

bool inside_bounds(const std::array<double, 4>& b, const Eigen::Vector2d& p, double margin) {
  return p.x() >= b[0] + margin && p.x() <= b[2] - margin && p.y() >= b[1] + margin &&
         p.y() <= b[3] - margin;
}

std::string bounds_text(const std::array<double, 4>& b) {
  std::ostringstream out;
  out << "[" << b[0] << ", " << b[1] << ", " << b[2] << ", " << b[3] << "]";
  return out.str();
}

// Where each static obstacle came from, for messages: "static[3] (box)".
struct StaticLabels {
  std::vector<std::string> boxes, cylinders;
};

// Start and goal: within the bounds and clear of every static footprint by
// the UAV radius.
Eigen::Vector3d parse_endpoint(const YamlNode& n, const Scenario& s, const StaticLabels& labels,
                               double uav_radius) {
  const Eigen::Vector3d p = point3(n);
  if (p.z() < 0.0) n.fail("z must be >= 0 (got " + format_number(p.z()) + ")");
  const Eigen::Vector2d xy = p.head<2>();
  if (!inside_bounds(s.bounds, xy, uav_radius)) {
    n.fail(format_point(xy) + " is outside bounds " + bounds_text(s.bounds) +
           " (with the UAV radius " + format_number(uav_radius) + " m as margin)");
  }
  const auto blocked = [&](const std::string& label) {
    n.fail(format_point(xy) + " is inside (or within the UAV radius " + format_number(uav_radius) +
           " m of) " + label);
  };
  for (std::size_t k = 0; k < s.boxes.size(); ++k) {
    if (footprint_distance(s.boxes[k], xy) < uav_radius) blocked(labels.boxes[k]);
  }
  for (std::size_t k = 0; k < s.cylinders.size(); ++k) {
    if (footprint_distance(s.cylinders[k], xy) < uav_radius) blocked(labels.cylinders[k]);
  }
  return p;
}

void parse_static(const YamlNode& list, Scenario& s, StaticLabels& labels) {
  if (!list.is_sequence()) list.fail("expected a sequence of {box: ...} or {cylinder: ...}");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YamlNode item = list.at(i);
    item.only_keys({"box", "cylinder"});
    if (item.has("box") == item.has("cylinder")) item.fail("expected exactly one of box, cylinder");
    if (item.has("box")) {
      const YamlNode box = item["box"];
      box.only_keys({"min", "max"});
      StaticBox b;
      b.min = point3(box["min"]);
      b.max = point3(box["max"]);
      static const char* const kAxis[] = {"x", "y", "z"};
      for (int a = 0; a < 3; ++a) {
        if (!(b.min[a] < b.max[a])) {
          box.fail(std::string("min must be < max on every axis (") + kAxis[a] + ": " +
                   format_number(b.min[a]) + " >= " + format_number(b.max[a]) + ")");
        }
      }
      s.boxes.push_back(b);
      labels.boxes.push_back("static[" + std::to_string(i) + "] (box)");
    } else {
      const YamlNode cyl = item["cylinder"];
      cyl.only_keys({"center", "radius", "height"});
      StaticCylinder c;
      c.center = point2(cyl["center"]);
      c.radius = positive(cyl["radius"]);
      c.height = positive(cyl["height"]);
      s.cylinders.push_back(c);
      labels.cylinders.push_back("static[" + std::to_string(i) + "] (cylinder)");
    }
  }
}

void parse_trigger(const YamlNode& n, DynamicSpec& d) {
  static const std::vector<std::string> kKeys = {"uav_x_greater", "uav_x_less", "uav_y_greater",
                                                 "uav_y_less"};
  n.only_keys(kKeys);
  int count = 0;
  for (const auto& k : kKeys) count += n.has(k) ? 1 : 0;
  if (count != 1)
    n.fail("expected exactly one of uav_x_greater, uav_x_less, uav_y_greater, uav_y_less");
  if (n.has("uav_x_greater")) d.trigger_uav_x_greater = n["uav_x_greater"].number();
  if (n.has("uav_x_less")) d.trigger_uav_x_less = n["uav_x_less"].number();
  if (n.has("uav_y_greater")) d.trigger_uav_y_greater = n["uav_y_greater"].number();
  if (n.has("uav_y_less")) d.trigger_uav_y_less = n["uav_y_less"].number();
}

void parse_dynamic(const YamlNode& list, Scenario& s) {
  if (!list.is_sequence()) list.fail("expected a sequence of dynamic obstacles");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YamlNode item = list.at(i);
    item.only_keys({"cylinder", "path", "speed", "mode", "trigger", "start_delay"});
    DynamicSpec d;
    if (item.has("cylinder")) {
      const YamlNode cyl = item["cylinder"];
      cyl.only_keys({"radius", "height"});
      if (cyl.has("radius")) d.radius = positive(cyl["radius"]);
      if (cyl.has("height")) d.height = positive(cyl["height"]);
    }
    const YamlNode path = item["path"];
    if (!path.is_sequence() || path.size() < 2) {
      path.fail("expected at least 2 waypoints [[x, y], [x, y], ...] (got " +
                std::to_string(path.size()) + ")");
    }
    for (std::size_t k = 0; k < path.size(); ++k) {
      const YamlNode w = path.at(k);
      const Eigen::Vector2d p = point2(w);
      if (!inside_bounds(s.bounds, p, 0.0))
        w.fail(format_point(p) + " is outside bounds " + bounds_text(s.bounds));
      if (!d.path.empty() && (p - d.path.back()).norm() < 1e-9)
        w.fail("repeats the previous waypoint");
      d.path.push_back(p);
    }
    d.speed = positive(item["speed"]);
    if (item.has("mode")) {
      const YamlNode mode = item["mode"];
      const std::string m = mode.string();
      if (m == "pingpong") {
        d.mode = PathMode::pingpong;
      } else if (m == "loop") {
        d.mode = PathMode::loop;
      } else if (m == "once") {
        d.mode = PathMode::once;
      } else {
        mode.fail("expected pingpong, loop or once (got '" + m + "')");
      }
    }
    if (item.has("trigger")) parse_trigger(item["trigger"], d);
    if (item.has("start_delay")) d.start_delay = non_negative(item["start_delay"]);
    s.dynamics.push_back(std::move(d));
  }
}

void parse_randomize(const YamlNode& n, Randomize& r) {
  n.only_keys({"speed_jitter", "phase_jitter", "seed_offset"});
  if (n.has("speed_jitter")) {
    const YamlNode j = n["speed_jitter"];
    r.speed_jitter = j.number();
    // Below 1 so that a jittered speed stays > 0.
    if (r.speed_jitter < 0.0 || r.speed_jitter >= 1.0) {
      j.fail("must be in [0, 1) (got " + format_number(r.speed_jitter) + ")");
    }
  }
  if (n.has("phase_jitter")) r.phase_jitter = non_negative(n["phase_jitter"]);
  if (n.has("seed_offset")) {
    const YamlNode o = n["seed_offset"];
    const double v = o.number();
    // Exactly representable integers only (YAML numbers pass through double).
    if (v < 0.0 || v > 9007199254740992.0 || v != std::floor(v)) {
      o.fail("must be an integer in [0, 2^53] (got " + format_number(v) + ")");
    }
    r.seed_offset = static_cast<std::uint64_t>(v);
  }
}

Scenario parse_root(const YamlNode& root, const std::string& source, double uav_radius) {
  if (!std::isfinite(uav_radius) || uav_radius < 0.0) {
    throw InvalidArgument(source + ": uav_radius must be finite and >= 0 (got " +
                          format_number(uav_radius) + ")");
  }
  root.only_keys(
      {"name", "bounds", "start", "goal", "time_limit", "static", "dynamic", "randomize"});
  Scenario s;
  s.source = source;
  {
    const YamlNode name = root["name"];
    s.name = name.string();
    if (s.name.empty()) name.fail("must not be empty");
  }
  {
    const YamlNode bounds = root["bounds"];
    const std::vector<double> b = bounds.numbers(4);
    if (!(b[0] < b[2]) || !(b[1] < b[3])) {
      bounds.fail("expected [xmin, ymin, xmax, ymax] with xmin < xmax and ymin < ymax (got " +
                  bounds_text({b[0], b[1], b[2], b[3]}) + ")");
    }
    s.bounds = {b[0], b[1], b[2], b[3]};
  }
  if (root.has("time_limit")) s.time_limit = positive(root["time_limit"]);
  StaticLabels labels;
  if (root.has("static")) parse_static(root["static"], s, labels);
  // Start and goal after the static obstacles, which they are checked against.
  s.start = parse_endpoint(root["start"], s, labels, uav_radius);
  s.goal = parse_endpoint(root["goal"], s, labels, uav_radius);
  if (root.has("dynamic")) parse_dynamic(root["dynamic"], s);
  if (root.has("randomize")) parse_randomize(root["randomize"], s.randomize);
  return s;
}

}  // namespace

const char* to_string(PathMode mode) {
  switch (mode) {
    case PathMode::pingpong:
      return "pingpong";
    case PathMode::loop:
      return "loop";
    case PathMode::once:
      return "once";
  }
  return "unknown";
}

bool DynamicSpec::has_trigger() const {
  return trigger_uav_x_greater || trigger_uav_x_less || trigger_uav_y_greater || trigger_uav_y_less;
}

bool DynamicSpec::trigger_holds(const Eigen::Vector3d& uav) const {
  if (trigger_uav_x_greater && !(uav.x() > *trigger_uav_x_greater)) return false;
  if (trigger_uav_x_less && !(uav.x() < *trigger_uav_x_less)) return false;
  if (trigger_uav_y_greater && !(uav.y() > *trigger_uav_y_greater)) return false;
  if (trigger_uav_y_less && !(uav.y() < *trigger_uav_y_less)) return false;
  return true;
}

Scenario parse_scenario(const std::string& yaml_text, const std::string& source,
                        double uav_radius) {
  YAML::Node node;
  try {
    node = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw InvalidArgument(source + ": YAML syntax error at line " +
                          std::to_string(e.mark.line + 1) + ": " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InvalidArgument(source + ": " + e.what());
  }
  return parse_root(YamlNode{node, source, ""}, source, uav_radius);
}

Scenario load_scenario_file(const std::string& path, double uav_radius) {
  return parse_root(tools::load_yaml(path), path, uav_radius);
}

const std::vector<std::string>& builtin_scenario_names() {
  static const std::vector<std::string> names(
      detail::kBuiltinScenarioNames, detail::kBuiltinScenarioNames + detail::kBuiltinScenarioCount);
  return names;
}

const std::vector<std::string>& default_scenario_names() {
  static const std::vector<std::string> names = {"street", "corner", "museum", "forest"};
  return names;
}

const std::string& builtin_scenario_yaml(const std::string& name) {
  static const std::vector<std::string> texts(
      detail::kBuiltinScenarioYaml, detail::kBuiltinScenarioYaml + detail::kBuiltinScenarioCount);
  const auto& names = builtin_scenario_names();
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InvalidArgument("scenario '" + name + "': no such builtin scenario (builtins: " + list +
                          ")");
  }
  return texts[static_cast<std::size_t>(it - names.begin())];
}

Scenario builtin_scenario(const std::string& name) {
  return parse_scenario(builtin_scenario_yaml(name), "builtin:" + name);
}

Scenario resolve_scenario(const std::string& file_or_name, double uav_radius) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(file_or_name, ec))
    return load_scenario_file(file_or_name, uav_radius);
  const auto& names = builtin_scenario_names();
  if (std::find(names.begin(), names.end(), file_or_name) != names.end()) {
    return parse_scenario(builtin_scenario_yaml(file_or_name), "builtin:" + file_or_name,
                          uav_radius);
  }
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  throw InvalidArgument(file_or_name +
                        ": not a scenario file nor a builtin scenario (builtins: " + list + ")");
}

DynamicMotion::DynamicMotion(const DynamicSpec& spec, double speed, double delay)
    : spec_(spec),
      speed_(speed),
      delay_(delay),
      position_(Eigen::Vector2d::Zero()),
      velocity_(Eigen::Vector2d::Zero()) {
  if (!std::isfinite(speed) || speed <= 0.0) {
    throw InvalidArgument("DynamicMotion.speed: must be finite and > 0 (got " +
                          format_number(speed) + ")");
  }
  if (!std::isfinite(delay) || delay < 0.0) {
    throw InvalidArgument("DynamicMotion.delay: must be finite and >= 0 (got " +
                          format_number(delay) + ")");
  }
  if (spec.path.size() < 2) {
    throw InvalidArgument("DynamicMotion.path: needs at least 2 waypoints (got " +
                          std::to_string(spec.path.size()) + ")");
  }
  cumulative_.push_back(0.0);
  for (std::size_t k = 1; k < spec.path.size(); ++k) {
    cumulative_.push_back(cumulative_.back() + (spec.path[k] - spec.path[k - 1]).norm());
  }
  const double open_length = cumulative_.back();
  if (spec.mode == PathMode::loop)
    cumulative_.push_back(open_length + (spec.path.front() - spec.path.back()).norm());
  if (!(cumulative_.back() > 0.0) || !(open_length > 0.0)) {
    throw InvalidArgument("DynamicMotion.path: has zero length");
  }
  position_ = spec.path.front();
  if (!spec.has_trigger()) start_time_ = delay_;
}

void DynamicMotion::place(double s, bool closed, Eigen::Vector2d& position,
                          Eigen::Vector2d& direction) const {
  const std::size_t n = spec_.path.size();
  const std::size_t segments = closed ? n : n - 1;
  // The segment holding s; zero-length segments (only the loop's closing one
  // can be) are skipped by the search.
  std::size_t k = 0;
  while (k + 1 < segments && s >= cumulative_[k + 1]) ++k;
  const Eigen::Vector2d& a = spec_.path[k];
  const Eigen::Vector2d& b = spec_.path[(k + 1) % n];
  const double length = cumulative_[k + 1] - cumulative_[k];
  if (length <= 0.0) {
    position = a;
    direction.setZero();
    return;
  }
  const double u = std::clamp((s - cumulative_[k]) / length, 0.0, 1.0);
  position = a + u * (b - a);
  direction = (b - a) / length;
}

Eigen::Vector2d DynamicMotion::update(double t, const Eigen::Vector3d& uav) {
  if (!start_time_ && spec_.trigger_holds(uav)) start_time_ = t + delay_;
  if (!start_time_ || t < *start_time_) {
    position_ = spec_.path.front();
    velocity_.setZero();
    moving_ = false;
    return position_;
  }
  const double travelled = speed_ * (t - *start_time_);
  Eigen::Vector2d direction = Eigen::Vector2d::Zero();
  switch (spec_.mode) {
    case PathMode::once: {
      const double length = cumulative_.back();
      if (travelled >= length) {
        position_ = spec_.path.back();
        velocity_.setZero();
        moving_ = false;
        return position_;
      }
      place(travelled, false, position_, direction);
      break;
    }
    case PathMode::loop: {
      place(std::fmod(travelled, cumulative_.back()), true, position_, direction);
      break;
    }
    case PathMode::pingpong: {
      const double length = cumulative_.back();
      const double u = std::fmod(travelled, 2.0 * length);
      if (u <= length) {
        place(u, false, position_, direction);
      } else {
        place(2.0 * length - u, false, position_, direction);
        direction = -direction;
      }
      break;
    }
  }
  velocity_ = speed_ * direction;
  moving_ = true;
  return position_;
}

std::vector<DynamicMotion> make_motions(const Scenario& scenario, std::uint64_t seed) {
  std::vector<DynamicMotion> motions;
  motions.reserve(scenario.dynamics.size());
  const Randomize& r = scenario.randomize;
  for (std::size_t i = 0; i < scenario.dynamics.size(); ++i) {
    const DynamicSpec& spec = scenario.dynamics[i];
    // One independent stream per obstacle: the index goes through a
    // splitmix64 step of its own so that neighbouring indices (and seeds) do
    // not give correlated streams.
    Rng index_stream(static_cast<std::uint64_t>(i) * 0xD1B54A32D192ED03ULL + 1);
    Rng rng(seed ^ r.seed_offset ^ index_stream.next());
    const double speed = spec.speed * (1.0 + rng.uniform(-r.speed_jitter, r.speed_jitter));
    const double delay = spec.start_delay + rng.uniform(0.0, r.phase_jitter);
    motions.emplace_back(spec, speed, delay);
  }
  return motions;
}

}  // namespace spot::sim
