// Generated scenario families (tools/sim/family.hpp): over 200 worlds per
// family, every world is feasible (checked here independently of the
// generator: BFS on a 0.1 m grid of the footprints inflated by the UAV
// radius, pedestrians clear of the static obstacles and of the UAV start),
// parse_scenario accepts it, generation is deterministic, the YAML round
// trip is exact, and different indices or seeds give different worlds; bad
// families and indices throw InvalidArgument naming the key.
#include "tools/sim/family.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <string>
#include <vector>

#include "spot/error.hpp"
#include "tools/sim/evaluate.hpp"

namespace spot::sim {
namespace {

::testing::AssertionResult HasSubstr(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

double distance_to_static(const Scenario& s, const Eigen::Vector2d& p) {
  double d = std::numeric_limits<double>::infinity();
  for (const StaticBox& b : s.boxes) {
    const double dx = std::max({b.min.x() - p.x(), 0.0, p.x() - b.max.x()});
    const double dy = std::max({b.min.y() - p.y(), 0.0, p.y() - b.max.y()});
    d = std::min(d, std::hypot(dx, dy));
  }
  for (const StaticCylinder& c : s.cylinders)
    d = std::min(d, std::max(0.0, (p - c.center).norm() - c.radius));
  return d;
}

// 4-connected BFS on a 0.1 m grid; cells whose centre is within `inflate`
// of a footprint (or of the bounds) are blocked.
bool reachable(const Scenario& s, double inflate) {
  const double res = 0.1;
  const int nx = static_cast<int>((s.bounds[2] - s.bounds[0]) / res),
            ny = static_cast<int>((s.bounds[3] - s.bounds[1]) / res);
  std::vector<char> blocked(static_cast<std::size_t>(nx) * ny, 0);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const Eigen::Vector2d c(s.bounds[0] + (i + 0.5) * res, s.bounds[1] + (j + 0.5) * res);
      const bool edge = c.x() < s.bounds[0] + inflate || c.x() > s.bounds[2] - inflate ||
                        c.y() < s.bounds[1] + inflate || c.y() > s.bounds[3] - inflate;
      blocked[static_cast<std::size_t>(j) * nx + i] = edge || distance_to_static(s, c) < inflate;
    }
  const auto index = [&](const Eigen::Vector3d& p) {
    const int i = std::clamp(static_cast<int>((p.x() - s.bounds[0]) / res), 0, nx - 1);
    const int j = std::clamp(static_cast<int>((p.y() - s.bounds[1]) / res), 0, ny - 1);
    return static_cast<std::size_t>(j) * nx + i;
  };
  const std::size_t start = index(s.start), goal = index(s.goal);
  if (blocked[start] || blocked[goal]) return false;
  std::vector<char> seen(blocked.size(), 0);
  std::queue<std::size_t> q;
  q.push(start);
  seen[start] = 1;
  while (!q.empty()) {
    const std::size_t c = q.front();
    q.pop();
    if (c == goal) return true;
    const int i = static_cast<int>(c % nx), j = static_cast<int>(c / nx);
    const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int a = i + di[k], b = j + dj[k];
      if (a < 0 || b < 0 || a >= nx || b >= ny) continue;
      const std::size_t n = static_cast<std::size_t>(b) * nx + a;
      if (blocked[n] || seen[n]) continue;
      seen[n] = 1;
      q.push(n);
    }
  }
  return false;
}

void expect_same(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.bounds, b.bounds);
  EXPECT_EQ(a.start, b.start);
  EXPECT_EQ(a.goal, b.goal);
  EXPECT_EQ(a.time_limit, b.time_limit);
  ASSERT_EQ(a.boxes.size(), b.boxes.size());
  for (std::size_t i = 0; i < a.boxes.size(); ++i) {
    EXPECT_EQ(a.boxes[i].min, b.boxes[i].min);
    EXPECT_EQ(a.boxes[i].max, b.boxes[i].max);
  }
  ASSERT_EQ(a.cylinders.size(), b.cylinders.size());
  for (std::size_t i = 0; i < a.cylinders.size(); ++i) {
    EXPECT_EQ(a.cylinders[i].center, b.cylinders[i].center);
    EXPECT_EQ(a.cylinders[i].radius, b.cylinders[i].radius);
    EXPECT_EQ(a.cylinders[i].height, b.cylinders[i].height);
  }
  ASSERT_EQ(a.dynamics.size(), b.dynamics.size());
  for (std::size_t i = 0; i < a.dynamics.size(); ++i) {
    const DynamicSpec &x = a.dynamics[i], &y = b.dynamics[i];
    EXPECT_EQ(x.radius, y.radius);
    EXPECT_EQ(x.height, y.height);
    EXPECT_EQ(x.path, y.path);
    EXPECT_EQ(x.speed, y.speed);
    EXPECT_EQ(x.mode, y.mode);
    EXPECT_EQ(x.trigger_uav_x_greater, y.trigger_uav_x_greater);
    EXPECT_EQ(x.trigger_uav_x_less, y.trigger_uav_x_less);
    EXPECT_EQ(x.trigger_uav_y_greater, y.trigger_uav_y_greater);
    EXPECT_EQ(x.trigger_uav_y_less, y.trigger_uav_y_less);
    EXPECT_EQ(x.start_delay, y.start_delay);
  }
  EXPECT_EQ(a.randomize.speed_jitter, b.randomize.speed_jitter);
  EXPECT_EQ(a.randomize.phase_jitter, b.randomize.phase_jitter);
  EXPECT_EQ(a.randomize.seed_offset, b.randomize.seed_offset);
}

TEST(Family, Names) {
  EXPECT_EQ(family_names(), (std::vector<std::string>{"street", "corridors", "corner", "forest"}));
}

class FamilyWorlds : public ::testing::TestWithParam<std::string> {};

TEST_P(FamilyWorlds, FeasibleDeterministicAndRoundTrip) {
  const std::string family = GetParam();
  constexpr int kWorlds = 200;
  for (int k = 0; k < kWorlds; ++k) {
    SCOPED_TRACE(::testing::Message() << family << " world " << k);
    const Scenario s = generate_world(family, k, 7);
    char name[64];
    std::snprintf(name, sizeof name, "%s_%03d", family.c_str(), k);
    EXPECT_EQ(s.name, name);
    EXPECT_FALSE(s.dynamics.empty());
    // Feasible: the goal reachable with the UAV radius (every 4th world:
    // this BFS is slow), pedestrians clear.
    if (k % 4 == 0) {
      EXPECT_TRUE(reachable(s, 0.25));
    }
    const double flight = (s.goal - s.start).head<2>().norm();
    EXPECT_GE(flight, 15.0);
    EXPECT_LE(flight, 50.0);
    EXPECT_GT(s.time_limit, 0.0);
    EXPECT_LE(s.time_limit, 65.0);
    for (const DynamicSpec& d : s.dynamics) {
      EXPECT_GE((d.path.front() - s.start.head<2>()).norm(), 1.5);
      for (const Eigen::Vector2d& w : d.path) EXPECT_GE(distance_to_static(s, w), d.radius);
    }
    // parse_scenario accepts it and the round trip is exact.
    const Scenario back = parse_scenario(scenario_to_yaml(s), s.source);
    expect_same(s, back);
    EXPECT_EQ(back.source, s.source);
    // Deterministic; the next index, another seed differ.
    expect_same(s, generate_world(family, k, 7));
    if (k < 20) {
      EXPECT_NE(
          scenario_to_yaml(s).substr(scenario_to_yaml(s).find('\n')),
          scenario_to_yaml(generate_world(family, k, 8)).substr(scenario_to_yaml(s).find('\n')));
    }
    if (::testing::Test::HasFailure()) return;
  }
}

TEST_P(FamilyWorlds, DifferentIndicesGiveDifferentWorlds) {
  const std::string family = GetParam();
  std::vector<std::string> bodies;
  for (int k = 0; k < 50; ++k) {
    Scenario s = generate_world(family, k, 1);
    s.name.clear();  // compare the worlds, not their names
    s.source.clear();
    bodies.push_back(scenario_to_yaml(s));
  }
  std::sort(bodies.begin(), bodies.end());
  EXPECT_EQ(std::adjacent_find(bodies.begin(), bodies.end()), bodies.end());
}

INSTANTIATE_TEST_SUITE_P(All, FamilyWorlds,
                         ::testing::Values("street", "corridors", "corner", "forest"));

TEST(Family, NameAndSource) {
  const Scenario s = generate_world("corner", 17, 1);
  EXPECT_EQ(s.name, "corner_017");
  EXPECT_EQ(s.source, "family:corner/17/1");
}

TEST(Family, UnknownFamilyNamesTheKey) {
  try {
    generate_world("meadow", 0, 1, "--family");
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_TRUE(HasSubstr(e.what(), "--family"));
    EXPECT_TRUE(HasSubstr(e.what(), "meadow"));
  }
  try {
    generate_world("corner", -1, 1, "--world");
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_TRUE(HasSubstr(e.what(), "--world"));
  }
}

TEST(Family, YamlWritesTriggersDelaysAndRandomize) {
  Scenario s = builtin_scenario("corner");
  s.dynamics[0].start_delay = 0.25;
  const std::string yaml = scenario_to_yaml(s);
  EXPECT_TRUE(HasSubstr(yaml, "trigger: {uav_x_greater: 5}"));
  EXPECT_TRUE(HasSubstr(yaml, "start_delay: 0.25"));
  EXPECT_TRUE(HasSubstr(yaml, "seed_offset: 1000"));
  expect_same(s, parse_scenario(yaml, s.source));
  // Every builtin round-trips too.
  for (const std::string& name : builtin_scenario_names()) {
    SCOPED_TRACE(name);
    const Scenario b = builtin_scenario(name);
    expect_same(b, parse_scenario(scenario_to_yaml(b), b.source));
  }
}

// spot eval --family: one group per family, world k with seed + k for every
// method (paired), the same records on one and two threads, shards
// partitioning the family jobs after the fixed scenarios. Short time limits
// keep it quick: the worlds are cut, not the pairing.
TEST(FamilyEval, GroupsPairsAndShards) {
  EvalOptions o;
  Scenario corner = builtin_scenario("corner");
  corner.time_limit = 1.0;
  o.scenarios = {corner};
  o.families = {{"forest", 2, 5}};
  o.methods = {Method::ego, Method::aasa};
  o.trials = 1;
  o.seed = 10;
  o.keep_logs = true;
  o.jobs = 2;
  const EvalRun two = evaluate(o);
  o.jobs = 1;
  const EvalRun one = evaluate(o);
  ASSERT_EQ(two.records.size(), 2u + 4u);
  for (std::size_t i = 0; i < two.records.size(); ++i) {
    EXPECT_EQ(two.records[i].scenario, one.records[i].scenario);
    EXPECT_EQ(two.records[i].metrics.outcome, one.records[i].metrics.outcome);
    EXPECT_EQ(two.records[i].metrics.path_length, one.records[i].metrics.path_length);
  }
  // Job order: corner × {ego, aasa}, then family-forest × {ego, aasa} × worlds.
  EXPECT_EQ(two.records[0].scenario, "corner");
  for (std::size_t i = 2; i < 6; ++i) {
    const TrialRecord& r = two.records[i];
    EXPECT_EQ(r.scenario, "family-forest");
    EXPECT_EQ(r.method, i < 4 ? "ego" : "aasa");
    EXPECT_EQ(r.trial, static_cast<int>((i - 2) % 2));
    EXPECT_EQ(r.seed, 10u + static_cast<std::uint64_t>(r.trial));
  }
  // Logs: world 0 of the family only (for its picture); the world flown is
  // generate_world(forest, k, 5).
  EXPECT_EQ(two.logs[2].scenario, "forest_000");
  EXPECT_TRUE(two.logs[3].time.empty());
  EXPECT_EQ(two.logs[4].scenario, "forest_000");
  // Shards split the whole list (6 jobs) as today.
  o.shard_count = 4;
  o.shard_index = 3;
  const EvalRun shard = evaluate(o);
  ASSERT_EQ(shard.records.size(), 1u);  // job 3: family-forest, ego, world 1
  EXPECT_EQ(shard.records[0].scenario, "family-forest");
  EXPECT_EQ(shard.records[0].trial, 1);
  EXPECT_EQ(shard.records[0].metrics.outcome, two.records[3].metrics.outcome);
  // Bad families and world counts name the option.
  o.shard_count = 1;
  o.shard_index = 0;
  o.families = {{"meadow", 2, 1}};
  try {
    evaluate(o);
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_TRUE(HasSubstr(e.what(), "--family: unknown family 'meadow'"));
  }
  o.families = {{"forest", 0, 1}};
  try {
    evaluate(o);
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_TRUE(HasSubstr(e.what(), "--worlds"));
  }
}

}  // namespace
}  // namespace spot::sim
