// Scenarios of the simulator (tools/sim/scenario.hpp): the shipped scenarios
// parse and are geometrically sound, bad files fail with a message naming the
// file, the key and the reason, pedestrian motion is exact, and the seeded
// jitter is deterministic and bounded.
#include "tools/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <queue>
#include <sstream>
#include <string>
#include <vector>

#include "spot/error.hpp"

namespace spot::sim {
namespace {

// Like EXPECT_THAT(text, HasSubstr(part)), without linking gmock.
::testing::AssertionResult HasSubstr(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

// ---------------------------------------------------------------- builtins

TEST(Builtin, NamesInThePapersOrder) {
  EXPECT_EQ(builtin_scenario_names(),
            (std::vector<std::string>{"street", "corner", "museum", "forest", "street_patrol",
                                      "museum_patrol", "corner_near"}));
  EXPECT_EQ(default_scenario_names(),
            (std::vector<std::string>{"street", "corner", "museum", "forest"}));
}

TEST(Builtin, EveryScenarioParsesAndValidates) {
  for (const std::string& name : builtin_scenario_names()) {
    SCOPED_TRACE(name);
    const Scenario s = builtin_scenario(name);
    EXPECT_EQ(s.name, name);
    EXPECT_EQ(s.source, "builtin:" + name);
    EXPECT_GT(s.time_limit, 0.0);
    EXPECT_DOUBLE_EQ(s.start.z(), 1.2);
    EXPECT_DOUBLE_EQ(s.goal.z(), 1.2);
    EXPECT_FALSE(s.dynamics.empty());
    EXPECT_DOUBLE_EQ(s.randomize.speed_jitter, 0.2);
    EXPECT_DOUBLE_EQ(s.randomize.phase_jitter, 1.0);
    for (const DynamicSpec& d : s.dynamics) {
      EXPECT_DOUBLE_EQ(d.radius, 0.3);
      EXPECT_DOUBLE_EQ(d.height, 1.8);
      // The patrol variants patrol from t = 0 (the paper's wording).
      EXPECT_EQ(d.has_trigger(), name.find("_patrol") == std::string::npos);
    }
    // resolve_scenario takes the name too.
    EXPECT_EQ(resolve_scenario(name).dynamics.size(), s.dynamics.size());
  }
}

TEST(Builtin, SeedOffsetsDiffer) {
  std::vector<std::uint64_t> offsets;
  for (const std::string& name : builtin_scenario_names()) {
    offsets.push_back(builtin_scenario(name).randomize.seed_offset);
  }
  std::sort(offsets.begin(), offsets.end());
  EXPECT_EQ(std::adjacent_find(offsets.begin(), offsets.end()), offsets.end());
}

TEST(Builtin, CornerFollowsThePaper) {
  const Scenario s = builtin_scenario("corner");
  EXPECT_EQ(s.start, Eigen::Vector3d(0, 0, 1.2));
  EXPECT_EQ(s.goal, Eigen::Vector3d(7.5, 12, 1.2));
  EXPECT_DOUBLE_EQ(s.time_limit, 30.0);
  ASSERT_EQ(s.dynamics.size(), 1u);
  EXPECT_EQ(s.dynamics[0].mode, PathMode::once);
  ASSERT_TRUE(s.dynamics[0].trigger_uav_x_greater.has_value());
  EXPECT_DOUBLE_EQ(*s.dynamics[0].trigger_uav_x_greater, 5.0);
}

TEST(Builtin, UnknownNameIsNamed) {
  try {
    builtin_scenario("moon");
    ADD_FAILURE() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_TRUE(HasSubstr(e.what(), "moon"));
    EXPECT_TRUE(HasSubstr(e.what(), "street, corner, museum, forest"));
  }
  try {
    resolve_scenario("no/such/file.yaml");
    ADD_FAILURE() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_TRUE(HasSubstr(e.what(), "no/such/file.yaml"));
    EXPECT_TRUE(HasSubstr(e.what(), "not a scenario file"));
  }
}

// The embedded text is the file in the source tree (the configure step
// regenerates it when a file changes).
TEST(Builtin, EmbeddedTextMatchesTheSourceFiles) {
  const std::filesystem::path dir = std::filesystem::path(SPOT_SOURCE_DIR) / "tools/sim/scenarios";
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
  for (const std::string& name : builtin_scenario_names()) {
    const std::filesystem::path file = dir / (name + ".yaml");
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_EQ(builtin_scenario_yaml(name), text.str()) << name;
    EXPECT_EQ(load_scenario_file(file.string()).dynamics.size(),
              builtin_scenario(name).dynamics.size());
  }
}

// ------------------------------------------------------------- geometry

double footprint_distance(const Scenario& s, const Eigen::Vector2d& p, double min_height = 0.0) {
  double d = 1e30;
  for (const StaticBox& b : s.boxes) {
    if (b.max.z() < min_height) continue;
    const double dx = std::max({b.min.x() - p.x(), 0.0, p.x() - b.max.x()});
    const double dy = std::max({b.min.y() - p.y(), 0.0, p.y() - b.max.y()});
    d = std::min(d, std::hypot(dx, dy));
  }
  for (const StaticCylinder& c : s.cylinders) {
    if (c.height < min_height) continue;
    d = std::min(d, std::max(0.0, (p - c.center).norm() - c.radius));
  }
  return d;
}

// A 4-connected BFS on a 0.1 m grid of the static footprints inflated by
// 0.35 m (UAV radius 0.25 m + 0.1 m): start and goal are connected.
TEST(Builtin, StartAndGoalAreConnected) {
  constexpr double kCell = 0.1, kInflate = 0.35;
  for (const std::string& name : builtin_scenario_names()) {
    SCOPED_TRACE(name);
    const Scenario s = builtin_scenario(name);
    const int nx = static_cast<int>(std::lround((s.bounds[2] - s.bounds[0]) / kCell));
    const int ny = static_cast<int>(std::lround((s.bounds[3] - s.bounds[1]) / kCell));
    std::vector<char> free(static_cast<std::size_t>(nx * ny));
    for (int i = 0; i < nx; ++i) {
      for (int j = 0; j < ny; ++j) {
        const Eigen::Vector2d c(s.bounds[0] + (i + 0.5) * kCell, s.bounds[1] + (j + 0.5) * kCell);
        free[static_cast<std::size_t>(i * ny + j)] = footprint_distance(s, c) > kInflate;
      }
    }
    const auto cell = [&](const Eigen::Vector3d& p) {
      return static_cast<int>((p.x() - s.bounds[0]) / kCell) * ny +
             static_cast<int>((p.y() - s.bounds[1]) / kCell);
    };
    const int from = cell(s.start), to = cell(s.goal);
    ASSERT_TRUE(free[static_cast<std::size_t>(from)]);
    ASSERT_TRUE(free[static_cast<std::size_t>(to)]);
    std::vector<char> seen(free.size(), 0);
    std::queue<int> queue;
    queue.push(from);
    seen[static_cast<std::size_t>(from)] = 1;
    while (!queue.empty() && !seen[static_cast<std::size_t>(to)]) {
      const int c = queue.front();
      queue.pop();
      const int i = c / ny, j = c % ny;
      const int next[4][2] = {{i + 1, j}, {i - 1, j}, {i, j + 1}, {i, j - 1}};
      for (const auto& n : next) {
        if (n[0] < 0 || n[0] >= nx || n[1] < 0 || n[1] >= ny) continue;
        const auto k = static_cast<std::size_t>(n[0] * ny + n[1]);
        if (free[k] && !seen[k]) {
          seen[k] = 1;
          queue.push(static_cast<int>(k));
        }
      }
    }
    EXPECT_TRUE(seen[static_cast<std::size_t>(to)]) << "no path from start to goal";
  }
}

// Pedestrians walk clear of the static world.
TEST(Builtin, PedestrianPathsAreClearOfStaticObstacles) {
  for (const std::string& name : builtin_scenario_names()) {
    const Scenario s = builtin_scenario(name);
    for (std::size_t i = 0; i < s.dynamics.size(); ++i) {
      SCOPED_TRACE(name + " dynamic[" + std::to_string(i) + "]");
      const DynamicSpec& d = s.dynamics[i];
      for (std::size_t k = 0; k + 1 < d.path.size(); ++k) {
        for (int step = 0; step <= 100; ++step) {
          const Eigen::Vector2d p = d.path[k] + (d.path[k + 1] - d.path[k]) * (step / 100.0);
          EXPECT_GE(footprint_distance(s, p), d.radius) << p.transpose();
        }
      }
    }
  }
}

// The occlusion the scenarios are built for: from where the UAV is when a
// pedestrian's trigger fires (on its direct route), the straight sight line
// to the pedestrian's first waypoint crosses a static obstacle at least
// 2.2 m tall (taller than the camera and the pedestrian).
TEST(Builtin, PedestriansStartHiddenFromTheUav) {
  struct Case {
    const char* scenario;
    std::size_t pedestrian;
    Eigen::Vector2d uav;
  };
  const std::vector<Case> cases = {
      {"corner", 0, {5.0, 0.0}},  {"street", 0, {4.0, 0.0}},   {"street", 1, {11.0, 0.0}},
      {"street", 2, {13.0, 0.0}}, {"street", 3, {20.0, 0.0}},  {"museum", 0, {2.5, 2.0}},
      {"museum", 1, {6.5, 8.65}}, {"museum", 2, {10.0, 8.65}}, {"museum", 3, {20.0, 8.65}},
      {"forest", 0, {0.5, 0.0}},  {"forest", 1, {4.0, 0.0}},   {"forest", 2, {10.0, 0.0}},
      {"forest", 3, {16.0, 0.0}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.scenario) + " dynamic[" + std::to_string(c.pedestrian) + "]");
    const Scenario s = builtin_scenario(c.scenario);
    ASSERT_LT(c.pedestrian, s.dynamics.size());
    const Eigen::Vector2d target = s.dynamics[c.pedestrian].path.front();
    bool blocked = false;
    for (int step = 0; step <= 1000 && !blocked; ++step) {
      const Eigen::Vector2d p = c.uav + (target - c.uav) * (step / 1000.0);
      blocked = footprint_distance(s, p, 2.2) == 0.0;
    }
    EXPECT_TRUE(blocked);
  }
}

// ------------------------------------------------------------- bad input

const std::string kValid = R"(name: test
bounds: [-5, -5, 5, 5]
start: [-3, 0, 1.2]
goal: [3, 0, 1.2]
time_limit: 20
static:
  - box: {min: [-1, 1, 0], max: [1, 2, 3]}
  - cylinder: {center: [0, -2], radius: 0.5, height: 4}
dynamic:
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[0, 3], [0, -3]]
    speed: 1.0
    mode: pingpong
    trigger: {uav_x_greater: 1.0}
    start_delay: 0.5
randomize: {speed_jitter: 0.2, phase_jitter: 1.0, seed_offset: 7}
)";

std::string replaced(const std::string& from, const std::string& to) {
  std::string text = kValid;
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// parse_scenario(text, "bad.yaml") throws a message naming the file, the key
// and the reason.
void expect_error(const std::string& text, const std::string& key, const std::string& reason) {
  try {
    parse_scenario(text, "bad.yaml");
    ADD_FAILURE() << "no exception; expected " << key << ": " << reason;
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_TRUE(HasSubstr(what, "bad.yaml: ")) << what;
    EXPECT_TRUE(HasSubstr(what, key)) << what;
    EXPECT_TRUE(HasSubstr(what, reason)) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "not one line: " << what;
  }
}

TEST(Parse, ValidBaseParses) {
  const Scenario s = parse_scenario(kValid, "ok.yaml");
  EXPECT_EQ(s.name, "test");
  EXPECT_EQ(s.source, "ok.yaml");
  ASSERT_EQ(s.boxes.size(), 1u);
  ASSERT_EQ(s.cylinders.size(), 1u);
  EXPECT_EQ(s.cylinders[0].center, Eigen::Vector2d(0, -2));
  ASSERT_EQ(s.dynamics.size(), 1u);
  EXPECT_EQ(s.dynamics[0].path.size(), 2u);
  EXPECT_DOUBLE_EQ(*s.dynamics[0].trigger_uav_x_greater, 1.0);
  EXPECT_DOUBLE_EQ(s.dynamics[0].start_delay, 0.5);
  EXPECT_EQ(s.randomize.seed_offset, 7u);
  EXPECT_DOUBLE_EQ(s.time_limit, 20.0);
}

TEST(Parse, OptionalKeysHaveDefaults) {
  const Scenario s = parse_scenario(
      "name: bare\nbounds: [0, 0, 4, 4]\nstart: [1, 1, 1.2]\ngoal: [3, 3, 1.2]\n"
      "dynamic:\n  - path: [[0.5, 3], [3, 3]]\n    speed: 2\n",
      "bare.yaml");
  EXPECT_DOUBLE_EQ(s.time_limit, 40.0);
  EXPECT_TRUE(s.boxes.empty());
  ASSERT_EQ(s.dynamics.size(), 1u);
  EXPECT_EQ(s.dynamics[0].mode, PathMode::pingpong);
  EXPECT_DOUBLE_EQ(s.dynamics[0].radius, 0.3);
  EXPECT_FALSE(s.dynamics[0].has_trigger());
  EXPECT_DOUBLE_EQ(s.randomize.speed_jitter, 0.0);
}

TEST(Parse, OtherTriggers) {
  const Scenario x_less =
      parse_scenario(replaced("uav_x_greater: 1.0", "uav_x_less: -1.0"), "t.yaml");
  EXPECT_FALSE(x_less.dynamics[0].trigger_uav_x_greater.has_value());
  EXPECT_DOUBLE_EQ(*x_less.dynamics[0].trigger_uav_x_less, -1.0);
  const Scenario y_greater =
      parse_scenario(replaced("uav_x_greater: 1.0", "uav_y_greater: 2.5"), "t.yaml");
  EXPECT_DOUBLE_EQ(*y_greater.dynamics[0].trigger_uav_y_greater, 2.5);
  const Scenario y_less = parse_scenario(replaced("uav_x_greater: 1.0", "uav_y_less: 0"), "t.yaml");
  EXPECT_DOUBLE_EQ(*y_less.dynamics[0].trigger_uav_y_less, 0.0);
  EXPECT_TRUE(y_less.dynamics[0].trigger_holds({0, -0.1, 1.2}));
  EXPECT_FALSE(y_less.dynamics[0].trigger_holds({0, 0.0, 1.2}));
}

TEST(Parse, UnknownKey) {
  expect_error(kValid + "colour: red\n", "colour", "unknown key");
  expect_error(replaced("speed: 1.0", "speed: 1.0\n    sped: 2"), "dynamic[0].sped", "unknown key");
  expect_error(replaced("uav_x_greater: 1.0", "uav_z_greater: 1.0"),
               "dynamic[0].trigger.uav_z_greater", "unknown key");
}

TEST(Parse, MissingRequiredKey) {
  expect_error(replaced("goal: [3, 0, 1.2]\n", ""), "goal", "required key missing");
  expect_error(replaced("    speed: 1.0\n", ""), "dynamic[0].speed", "required key missing");
  expect_error(replaced("name: test\n", ""), "name", "required key missing");
}

TEST(Parse, NonFiniteNumbers) {
  expect_error(replaced("start: [-3, 0, 1.2]", "start: [.nan, 0, 1.2]"), "start[0]",
               "must be finite");
  expect_error(replaced("radius: 0.5", "radius: .inf"), "static[1].cylinder.radius",
               "must be finite");
  expect_error(replaced("speed: 1.0", "speed: fast"), "dynamic[0].speed", "expected a number");
}

TEST(Parse, WrongShapes) {
  expect_error(replaced("min: [-1, 1, 0]", "min: [-1, 1]"), "static[0].box.min",
               "expected 3 numbers");
  expect_error(replaced("bounds: [-5, -5, 5, 5]", "bounds: [-5, -5, 5]"), "bounds",
               "expected 4 numbers");
  const std::string box = "  - box: {min: [-1, 1, 0], max: [1, 2, 3]}";
  expect_error(replaced(box, box + "\n    cylinder: {center: [0, 0], radius: 1, height: 1}"),
               "static[0]", "exactly one of box, cylinder");
}

TEST(Parse, NegativeOrZeroSizes) {
  expect_error(replaced("radius: 0.5", "radius: -0.5"), "static[1].cylinder.radius", "must be > 0");
  expect_error(replaced("height: 4", "height: 0"), "static[1].cylinder.height", "must be > 0");
  expect_error(replaced("{radius: 0.3, height: 1.8}", "{radius: 0, height: 1.8}"),
               "dynamic[0].cylinder.radius", "must be > 0");
}

TEST(Parse, BoxMinAboveMax) {
  expect_error(replaced("max: [1, 2, 3]", "max: [-2, 2, 3]"), "static[0].box", "min must be < max");
  expect_error(replaced("max: [1, 2, 3]", "max: [1, 2, 0]"), "static[0].box", "z: 0 >= 0");
  expect_error(replaced("bounds: [-5, -5, 5, 5]", "bounds: [5, -5, -5, 5]"), "bounds",
               "xmin < xmax");
}

TEST(Parse, PathNeedsTwoWaypoints) {
  expect_error(replaced("path: [[0, 3], [0, -3]]", "path: [[0, 3]]"), "dynamic[0].path",
               "at least 2 waypoints");
  expect_error(replaced("path: [[0, 3], [0, -3]]", "path: [[0, 3], [0, 3]]"), "dynamic[0].path[1]",
               "repeats the previous waypoint");
  expect_error(replaced("path: [[0, 3], [0, -3]]", "path: [[0, 3], [0, -9]]"), "dynamic[0].path[1]",
               "outside bounds");
}

TEST(Parse, SpeedMustBePositive) {
  expect_error(replaced("speed: 1.0", "speed: 0"), "dynamic[0].speed", "must be > 0");
  expect_error(replaced("speed: 1.0", "speed: -1"), "dynamic[0].speed", "must be > 0");
}

TEST(Parse, BadMode) {
  expect_error(replaced("mode: pingpong", "mode: bounce"), "dynamic[0].mode",
               "expected pingpong, loop or once");
}

TEST(Parse, TriggerNeedsExactlyOneCondition) {
  expect_error(replaced("{uav_x_greater: 1.0}", "{uav_x_greater: 1.0, uav_y_less: 2}"),
               "dynamic[0].trigger", "exactly one of");
  expect_error(replaced("{uav_x_greater: 1.0}", "{}"), "dynamic[0].trigger", "exactly one of");
  expect_error(replaced("start_delay: 0.5", "start_delay: -1"), "dynamic[0].start_delay",
               "must be >= 0");
}

TEST(Parse, StartOrGoalOutsideBounds) {
  expect_error(replaced("start: [-3, 0, 1.2]", "start: [-6, 0, 1.2]"), "start", "outside bounds");
  // Inside the bounds but closer to the edge than the UAV radius.
  expect_error(replaced("goal: [3, 0, 1.2]", "goal: [4.9, 0, 1.2]"), "goal", "outside bounds");
}

TEST(Parse, StartOrGoalInsideAnObstacle) {
  expect_error(replaced("goal: [3, 0, 1.2]", "goal: [0, 1.5, 1.2]"), "goal",
               "inside (or within the UAV radius");
  expect_error(replaced("goal: [3, 0, 1.2]", "goal: [0, 1.5, 1.2]"), "goal", "static[0] (box)");
  // 0.1 m from the box: within the UAV radius.
  expect_error(replaced("start: [-3, 0, 1.2]", "start: [0, 0.9, 1.2]"), "start", "static[0] (box)");
  expect_error(replaced("start: [-3, 0, 1.2]", "start: [0, -2.6, 1.2]"), "start",
               "static[1] (cylinder)");
  // With a zero UAV radius 0.1 m off is fine.
  EXPECT_NO_THROW(
      parse_scenario(replaced("start: [-3, 0, 1.2]", "start: [0, 0.9, 1.2]"), "ok.yaml", 0.0));
}

TEST(Parse, TimeLimitMustBePositive) {
  expect_error(replaced("time_limit: 20", "time_limit: 0"), "time_limit", "must be > 0");
  expect_error(replaced("time_limit: 20", "time_limit: -5"), "time_limit", "must be > 0");
}

TEST(Parse, RandomizeRanges) {
  expect_error(replaced("speed_jitter: 0.2", "speed_jitter: 1.5"), "randomize.speed_jitter",
               "must be in [0, 1)");
  expect_error(replaced("phase_jitter: 1.0", "phase_jitter: -1"), "randomize.phase_jitter",
               "must be >= 0");
  expect_error(replaced("seed_offset: 7", "seed_offset: 1.5"), "randomize.seed_offset",
               "must be an integer");
}

TEST(Parse, SyntaxErrorAndEmptyFile) {
  expect_error("name: [unclosed\n", "bad.yaml", "YAML syntax error at line");
  expect_error("", "(top level)", "expected a map");
}

TEST(Parse, MissingFileNamesThePath) {
  try {
    load_scenario_file("/nonexistent/dir/scenario.yaml");
    ADD_FAILURE() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_TRUE(HasSubstr(e.what(), "/nonexistent/dir/scenario.yaml"));
    EXPECT_TRUE(HasSubstr(e.what(), "cannot open"));
  }
}

TEST(Parse, FileErrorsNameTheFile) {
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / "spot_scenario_test_bad.yaml";
  {
    std::ofstream out(file);
    out << replaced("speed: 1.0", "speed: 0");
  }
  try {
    resolve_scenario(file.string());
    ADD_FAILURE() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_TRUE(HasSubstr(e.what(), file.string() + ": dynamic[0].speed: must be > 0"));
  }
  std::filesystem::remove(file);
}

// ------------------------------------------------------------- motion

DynamicSpec spec_of(std::vector<Eigen::Vector2d> path, PathMode mode) {
  DynamicSpec d;
  d.path = std::move(path);
  d.mode = mode;
  return d;
}

const Eigen::Vector3d kUav(0, 0, 1.2);

TEST(Motion, ToString) {
  EXPECT_STREQ(to_string(PathMode::pingpong), "pingpong");
  EXPECT_STREQ(to_string(PathMode::loop), "loop");
  EXPECT_STREQ(to_string(PathMode::once), "once");
}

TEST(Motion, PingpongGoesBackAndForth) {
  DynamicMotion m(spec_of({{0, 0}, {4, 0}}, PathMode::pingpong), 2.0, 0.0);
  EXPECT_EQ(m.update(0.0, kUav), Eigen::Vector2d(0, 0));
  EXPECT_EQ(m.update(1.0, kUav), Eigen::Vector2d(2, 0));
  EXPECT_EQ(m.velocity(), Eigen::Vector2d(2, 0));
  EXPECT_TRUE(m.moving());
  EXPECT_EQ(m.update(2.0, kUav), Eigen::Vector2d(4, 0));
  EXPECT_EQ(m.update(3.0, kUav), Eigen::Vector2d(2, 0));
  EXPECT_EQ(m.velocity(), Eigen::Vector2d(-2, 0));
  EXPECT_EQ(m.update(4.0, kUav), Eigen::Vector2d(0, 0));
  EXPECT_EQ(m.update(4.5, kUav), Eigen::Vector2d(1, 0));
  EXPECT_EQ(m.velocity(), Eigen::Vector2d(2, 0));
}

TEST(Motion, PingpongAlongThreeWaypoints) {
  DynamicMotion m(spec_of({{0, 0}, {2, 0}, {2, 2}}, PathMode::pingpong), 1.0, 0.0);
  EXPECT_EQ(m.update(3.0, kUav), Eigen::Vector2d(2, 1));
  EXPECT_EQ(m.velocity(), Eigen::Vector2d(0, 1));
  EXPECT_EQ(m.update(5.0, kUav), Eigen::Vector2d(2, 1));  // on the way back
  EXPECT_EQ(m.velocity(), Eigen::Vector2d(0, -1));
  EXPECT_EQ(m.update(7.0, kUav), Eigen::Vector2d(1, 0));
  EXPECT_EQ(m.velocity(), Eigen::Vector2d(-1, 0));
}

TEST(Motion, LoopClosesTheLoop) {
  DynamicMotion m(spec_of({{0, 0}, {2, 0}, {2, 2}, {0, 2}}, PathMode::loop), 1.0, 0.0);
  EXPECT_EQ(m.update(1.0, kUav), Eigen::Vector2d(1, 0));
  EXPECT_EQ(m.update(3.0, kUav), Eigen::Vector2d(2, 1));
  EXPECT_EQ(m.update(5.0, kUav), Eigen::Vector2d(1, 2));
  EXPECT_EQ(m.velocity(), Eigen::Vector2d(-1, 0));
  EXPECT_EQ(m.update(7.0, kUav), Eigen::Vector2d(0, 1));  // the closing segment, last → first
  EXPECT_EQ(m.velocity(), Eigen::Vector2d(0, -1));
  EXPECT_EQ(m.update(8.0, kUav), Eigen::Vector2d(0, 0));
  EXPECT_EQ(m.update(9.0, kUav), Eigen::Vector2d(1, 0));
  EXPECT_EQ(m.velocity(), Eigen::Vector2d(1, 0));
}

TEST(Motion, OnceStopsAtTheEnd) {
  DynamicMotion m(spec_of({{0, 0}, {3, 0}, {3, 4}}, PathMode::once), 1.0, 0.0);
  EXPECT_EQ(m.update(2.0, kUav), Eigen::Vector2d(2, 0));
  EXPECT_EQ(m.update(5.0, kUav), Eigen::Vector2d(3, 2));
  EXPECT_EQ(m.velocity(), Eigen::Vector2d(0, 1));
  EXPECT_TRUE(m.moving());
  EXPECT_EQ(m.update(7.0, kUav), Eigen::Vector2d(3, 4));
  EXPECT_EQ(m.velocity(), Eigen::Vector2d(0, 0));
  EXPECT_FALSE(m.moving());
  EXPECT_EQ(m.update(100.0, kUav), Eigen::Vector2d(3, 4));
  EXPECT_EQ(m.position(), Eigen::Vector2d(3, 4));
}

TEST(Motion, WaitsTheDelay) {
  DynamicMotion m(spec_of({{0, 0}, {4, 0}}, PathMode::once), 1.0, 1.5);
  EXPECT_EQ(m.update(0.0, kUav), Eigen::Vector2d(0, 0));
  EXPECT_EQ(m.update(1.0, kUav), Eigen::Vector2d(0, 0));
  EXPECT_FALSE(m.moving());
  EXPECT_EQ(m.velocity(), Eigen::Vector2d(0, 0));
  EXPECT_EQ(m.update(2.5, kUav), Eigen::Vector2d(1, 0));
  EXPECT_TRUE(m.moving());
  ASSERT_TRUE(m.start_time().has_value());
  EXPECT_DOUBLE_EQ(*m.start_time(), 1.5);
}

TEST(Motion, TriggerFiresOnlyAfterTheUavCrosses) {
  DynamicSpec d = spec_of({{0, 0}, {4, 0}}, PathMode::once);
  d.trigger_uav_x_greater = 5.0;
  DynamicMotion m(d, 1.0, 0.5);
  EXPECT_EQ(m.update(0.0, {0, 0, 1.2}), Eigen::Vector2d(0, 0));
  EXPECT_EQ(m.update(3.0, {5.0, 0, 1.2}), Eigen::Vector2d(0, 0));  // x = 5 is not > 5
  EXPECT_FALSE(m.moving());
  EXPECT_FALSE(m.start_time().has_value());
  EXPECT_EQ(m.update(4.0, {5.25, 0, 1.2}), Eigen::Vector2d(0, 0));  // fires now, waits 0.5 s
  ASSERT_TRUE(m.start_time().has_value());
  EXPECT_DOUBLE_EQ(*m.start_time(), 4.5);
  EXPECT_FALSE(m.moving());
  EXPECT_EQ(m.update(5.5, {6, 0, 1.2}), Eigen::Vector2d(1, 0));
  // Once fired it keeps going whatever the UAV does.
  EXPECT_EQ(m.update(6.5, {0, 0, 1.2}), Eigen::Vector2d(2, 0));
  EXPECT_EQ(m.velocity(), Eigen::Vector2d(1, 0));
}

TEST(Motion, YTrigger) {
  DynamicSpec d = spec_of({{0, 0}, {0, 2}}, PathMode::pingpong);
  d.trigger_uav_y_less = -1.0;
  DynamicMotion m(d, 1.0, 0.0);
  EXPECT_EQ(m.update(1.0, {0, 0, 1.2}), Eigen::Vector2d(0, 0));
  EXPECT_EQ(m.update(2.0, {0, -1.5, 1.2}), Eigen::Vector2d(0, 0));
  EXPECT_EQ(m.update(3.0, {0, -1.5, 1.2}), Eigen::Vector2d(0, 1));
}

TEST(Motion, RejectsBadArguments) {
  const DynamicSpec d = spec_of({{0, 0}, {1, 0}}, PathMode::loop);
  EXPECT_THROW(DynamicMotion(d, 0.0, 0.0), InvalidArgument);
  EXPECT_THROW(DynamicMotion(d, 1.0, -1.0), InvalidArgument);
  EXPECT_THROW(DynamicMotion(d, std::nan(""), 0.0), InvalidArgument);
  EXPECT_THROW(DynamicMotion(spec_of({{0, 0}}, PathMode::once), 1.0, 0.0), InvalidArgument);
  EXPECT_THROW(DynamicMotion(spec_of({{1, 1}, {1, 1}}, PathMode::once), 1.0, 0.0), InvalidArgument);
}

// ------------------------------------------------------------- make_motions

TEST(Motions, DeterministicPerSeed) {
  for (const std::string& name : builtin_scenario_names()) {
    SCOPED_TRACE(name);
    const Scenario s = builtin_scenario(name);
    const auto a = make_motions(s, 42), b = make_motions(s, 42), c = make_motions(s, 43);
    ASSERT_EQ(a.size(), s.dynamics.size());
    bool any_different = false;
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].speed(), b[i].speed());
      EXPECT_EQ(a[i].delay(), b[i].delay());
      any_different = any_different || a[i].speed() != c[i].speed() || a[i].delay() != c[i].delay();
    }
    EXPECT_TRUE(any_different);
    // Different obstacles get different draws.
    if (a.size() >= 2) {
      EXPECT_NE(a[0].delay(), a[1].delay());
    }
  }
}

// The exact draws are fixed by splitmix64, not by the standard library:
// pin one so a change in the generator shows up.
TEST(Motions, DrawsArePinned) {
  Scenario s = parse_scenario(kValid, "ok.yaml");
  const auto a = make_motions(s, 0);
  const auto b = make_motions(s, 0);
  EXPECT_EQ(a[0].speed(), b[0].speed());
  // Recompute the first draws by hand from the documented recipe.
  const auto splitmix = [](std::uint64_t& state) {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  };
  std::uint64_t index_state = 1;
  std::uint64_t state = 0 ^ 7 ^ splitmix(index_state);
  const double u1 = static_cast<double>(splitmix(state) >> 11) * 0x1.0p-53;
  const double u2 = static_cast<double>(splitmix(state) >> 11) * 0x1.0p-53;
  EXPECT_DOUBLE_EQ(a[0].speed(), 1.0 * (1.0 + (-0.2 + 0.4 * u1)));
  EXPECT_DOUBLE_EQ(a[0].delay(), 0.5 + 1.0 * u2);
}

TEST(Motions, JitterWithinBounds) {
  for (const std::string& name : builtin_scenario_names()) {
    SCOPED_TRACE(name);
    const Scenario s = builtin_scenario(name);
    double lo = 1.0, hi = 0.0;
    for (std::uint64_t seed = 0; seed < 300; ++seed) {
      const auto motions = make_motions(s, seed);
      for (std::size_t i = 0; i < motions.size(); ++i) {
        const DynamicSpec& d = s.dynamics[i];
        const double rel = motions[i].speed() / d.speed - 1.0;
        EXPECT_GE(rel, -s.randomize.speed_jitter - 1e-12);
        EXPECT_LE(rel, s.randomize.speed_jitter + 1e-12);
        EXPECT_GE(motions[i].delay(), d.start_delay);
        EXPECT_LE(motions[i].delay(), d.start_delay + s.randomize.phase_jitter);
        lo = std::min(lo, rel);
        hi = std::max(hi, rel);
      }
    }
    // The draws use the range, not a sliver of it.
    EXPECT_LT(lo, -0.15);
    EXPECT_GT(hi, 0.15);
  }
}

TEST(Motions, NoJitterKeepsTheSpec) {
  Scenario s = parse_scenario(kValid, "ok.yaml");
  s.randomize = Randomize{};
  const auto motions = make_motions(s, 123);
  ASSERT_EQ(motions.size(), 1u);
  EXPECT_EQ(motions[0].speed(), 1.0);
  EXPECT_EQ(motions[0].delay(), 0.5);
}

}  // namespace
}  // namespace spot::sim
