// The YAML inputs of `spot kernels urgency` (tools/common/kernel_inputs.hpp).
#include "tools/common/kernel_inputs.hpp"

#include <utility>

#include "tools/common/yaml_input.hpp"

namespace spot::tools {

UniformBSpline load_trajectory_yaml(const std::string& path) {
  const YamlNode root = load_yaml(path);
  root.only_keys({"knot_span", "control_points"});
  const double ts = root["knot_span"].number();
  if (!(ts > 0.0)) root["knot_span"].fail("must be > 0");
  const YamlNode cps = root["control_points"];
  if (cps.size() < 4) cps.fail("need at least 4 control points [x, y, z]");
  std::vector<Eigen::Vector3d> q;
  for (std::size_t k = 0; k < cps.size(); ++k) {
    const std::vector<double> v = cps.at(k).numbers(3);
    q.emplace_back(v[0], v[1], v[2]);
  }
  return UniformBSpline(std::move(q), ts);
}

std::vector<RecognizedObstacle> load_obstacles_yaml(const std::string& path) {
  std::vector<RecognizedObstacle> out;
  if (path.empty()) return out;
  const YamlNode root = load_yaml(path);
  root.only_keys({"obstacles"});
  const YamlNode list = root["obstacles"];
  for (std::size_t k = 0; k < list.size(); ++k) {
    const YamlNode o = list.at(k);
    o.only_keys({"position", "velocity", "covariance", "age", "radius"});
    RecognizedObstacle r;
    const auto p = o["position"].numbers(2);
    r.x = p[0];
    r.y = p[1];
    if (o.has("velocity")) {
      const auto v = o["velocity"].numbers(2);
      r.vx = v[0];
      r.vy = v[1];
    }
    if (o.has("covariance")) {
      const auto c = o["covariance"].numbers(3);
      r.cov_xx = c[0];
      r.cov_xy = c[1];
      r.cov_yy = c[2];
    }
    if (o.has("age")) r.age_s = o["age"].number(0.0, 1e6);
    if (o.has("radius")) r.radius = o["radius"].number(0.0, 100.0);
    out.push_back(r);
  }
  return out;
}

}  // namespace spot::tools
