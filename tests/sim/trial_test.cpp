// Closed-loop trials (tools/sim/trial.hpp, evaluate.hpp, aasa.hpp):
// determinism whatever the thread count, the CI regression on the corner
// (SPOT against EGO), the AASA policy and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "common/targets.hpp"
#include "spot/error.hpp"
#include <gif_lib.h>

#include <filesystem>
#include <set>
#include <unistd.h>

#include "tools/sim/aasa.hpp"
#include "tools/sim/animation.hpp"
#include "tools/sim/evaluate.hpp"
#include "tools/sim/trial.hpp"

namespace spot::sim {
namespace {

void expect_same_log(const TrialLog& a, const TrialLog& b) {
  ASSERT_EQ(a.time.size(), b.time.size());
  EXPECT_EQ(a.outcome, b.outcome);
  EXPECT_EQ(a.end_time, b.end_time);
  for (std::size_t i = 0; i < a.time.size(); ++i) {
    ASSERT_EQ(a.position[i], b.position[i]) << "sample " << i;
    ASSERT_EQ(a.camera_yaw[i], b.camera_yaw[i]) << "sample " << i;
  }
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (std::size_t o = 0; o < a.obstacles.size(); ++o)
    EXPECT_EQ(a.obstacles[o].detected, b.obstacles[o].detected);
}

TEST(Trial, SameResultForOneAndTwoPlannerThreads) {
  Scenario corner = builtin_scenario("corner");
  corner.time_limit = 12.0;  // past the encounter, short under ASan
  SimConfig one, two;
  one.planner_threads = 1;
  two.planner_threads = 2;
  two.adapt_planner_threads = false;  // two threads, also on a busy machine
  for (Method m : {Method::spot, Method::aasa}) {
    const TrialLog a = run_trial(corner, m, 3, one);
    const TrialLog b = run_trial(corner, m, 3, two);
    expect_same_log(a, b);
    // And the run did something: the UAV moved and saw the pedestrian.
    EXPECT_GT((a.position.back() - a.position.front()).norm(), 5.0);
    int seen = 0;
    for (std::uint8_t d : a.obstacles[0].detected) seen += d;
    EXPECT_GT(seen, 0) << to_string(m);
  }
}

TEST(Trial, SeedChangesThePedestrianAndTheNoise) {
  Scenario corner = builtin_scenario("corner");
  corner.time_limit = 10.0;
  const TrialLog a = run_trial(corner, Method::ego, 1, {});
  const TrialLog b = run_trial(corner, Method::ego, 2, {});
  bool differs = a.time.size() != b.time.size();
  for (std::size_t i = 0; !differs && i < a.time.size(); ++i)
    differs = a.position[i] != b.position[i];
  EXPECT_TRUE(differs);
}

// The CI regression (issue #5): the corner with 3 trials, SPOT against EGO,
// evaluated on two worker threads and compared with one worker. The numbers
// are deterministic, so the bounds are regression bounds of this
// implementation (measured: SPOT 3/3 or 2/3 successes, EGO fewer), not
// statistics.
TEST(Trial, CornerRegressionSpotAgainstEgo) {
  EvalOptions o;
  o.scenarios = {builtin_scenario("corner")};
  o.methods = {Method::spot, Method::ego};
  o.trials = 3;
  o.seed = 1;
  o.jobs = 2;
  o.keep_logs = false;
  const EvalRun two = evaluate(o);
  o.jobs = 1;
  const EvalRun one = evaluate(o);
  ASSERT_EQ(two.records.size(), 6u);
  int spot_success = 0, ego_success = 0;
  for (std::size_t i = 0; i < two.records.size(); ++i) {
    const TrialRecord& r = two.records[i];
    EXPECT_EQ(r.metrics.outcome, one.records[i].metrics.outcome) << i;
    EXPECT_EQ(r.metrics.path_length, one.records[i].metrics.path_length) << i;
    EXPECT_EQ(r.trial, static_cast<int>(i % 3));
    EXPECT_EQ(r.seed, 1u + static_cast<std::uint64_t>(i % 3));
    EXPECT_EQ(r.metrics.encounters, 1) << "the pedestrian comes within d_f in every trial";
    (r.method == "spot" ? spot_success : ego_success) += r.metrics.success ? 1 : 0;
  }
  EXPECT_GE(spot_success, 2);
  EXPECT_GE(spot_success, ego_success);
}

TEST(Trial, ShardsPartitionTheJobs) {
  EvalOptions o;
  Scenario corner = builtin_scenario("corner");
  corner.time_limit = 2.0;
  o.scenarios = {corner};
  o.methods = {Method::ego};
  o.trials = 5;
  o.keep_logs = false;
  o.shard_count = 2;
  o.shard_index = 0;
  const EvalRun a = evaluate(o);
  o.shard_index = 1;
  const EvalRun b = evaluate(o);
  ASSERT_EQ(a.records.size(), 3u);
  ASSERT_EQ(b.records.size(), 2u);
  EXPECT_EQ(a.records[0].trial, 0);
  EXPECT_EQ(a.records[1].trial, 2);
  EXPECT_EQ(b.records[0].trial, 1);
  EXPECT_EQ(b.records[1].trial, 3);
}

TEST(Trial, BadInputNamesTheField) {
  test::expect_throws_naming([] { parse_method("rrt"); }, "--methods: unknown method 'rrt'");
  SimConfig c;
  c.frame_rate = std::nan("");
  test::expect_throws_naming([&] { c.validate(); }, "SimConfig.frame_rate");
  EvalOptions o;
  o.scenarios = {builtin_scenario("corner")};
  o.methods = {Method::spot};
  o.trials = 0;
  test::expect_throws_naming([&] { evaluate(o); }, "--trials");
  o.trials = 1;
  o.shard_count = 2;
  o.shard_index = 2;
  test::expect_throws_naming([&] { evaluate(o); }, "--shard");
}

TEST(Animation, WritesAFrameEveryOtherReplanThatDecodes) {
  Scenario corner = builtin_scenario("corner");
  corner.time_limit = 3.0;
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("spot_anim_" + std::to_string(::getpid()) + ".gif"))
                               .string();
  Animation animation(corner, path);
  int replans = 0;
  run_trial(corner, Method::spot, 1, {}, [&](const ReplanView& v) {
    ++replans;
    animation.add(v);
  });
  ASSERT_GT(replans, 10);
  EXPECT_EQ(animation.frames(), (replans + 1) / 2);
  animation.finish();
  int err = 0;
  GifFileType* gif = DGifOpenFileName(path.c_str(), &err);
  ASSERT_NE(gif, nullptr);
  ASSERT_EQ(DGifSlurp(gif), GIF_OK);
  EXPECT_EQ(gif->ImageCount, animation.frames());
  EXPECT_EQ(gif->SWidth, 2 * 400 + 4);  // belief | urgency, 400² cells at one pixel each
  EXPECT_EQ(gif->SHeight, 400);
  std::set<int> colours;
  const SavedImage& last = gif->SavedImages[gif->ImageCount - 1];
  for (int i = 0; i < gif->SWidth * gif->SHeight; i += 7) colours.insert(last.RasterBits[i]);
  EXPECT_GT(colours.size(), 5u) << "a drawn frame, not a blank one";
  DGifCloseFile(gif, &err);
  std::filesystem::remove(path);
  Animation empty(corner, path);
  EXPECT_THROW(empty.finish(), std::runtime_error);
}

TEST(Rng, DeterministicAndInRange) {
  Rng a(42), b(42);
  double sum = 0.0, sq = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const double u = a.uniform();
    ASSERT_EQ(u, b.uniform());
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    const double n = a.normal();
    b.normal();
    sum += n;
    sq += n * n;
  }
  EXPECT_NEAR(sum / 20000, 0.0, 0.03);
  EXPECT_NEAR(sq / 20000, 1.0, 0.05);
}

TEST(Aasa, StalenessGrowsWithSpeedAndResetsWhenSeen) {
  AasaPolicy p;
  p.observe(0.0, 0.0, 0.0);               // sees the sectors around +x
  EXPECT_EQ(p.staleness(0), 0.0);         // centre 11.25°
  EXPECT_EQ(p.staleness(15), 0.0);        // centre −11.25°
  EXPECT_EQ(p.staleness(8), 1.0);         // behind: never seen
  p.observe(1.0, 0.0, std::numbers::pi);  // look back, hovering
  EXPECT_EQ(p.staleness(8), 0.0);
  EXPECT_EQ(p.staleness(0), 0.0) << "no ageing at zero speed";
  p.observe(1.0, 3.0, std::numbers::pi);  // 3 m/s for 1 s: +0.5 of the 6 m range
  EXPECT_NEAR(p.staleness(0), 0.5, 1e-12);
  EXPECT_EQ(p.staleness(8), 0.0);
}

TEST(Aasa, DecisionFollowsVelocityTurnsAtMostMaxTurnAndLooksAtCloseTracks) {
  AasaPolicy p;
  p.observe(0.0, 0.0, 0.0);
  const Eigen::Vector2d pos(0, 0), vel(2, 0), plan(1, 0);
  // Flying along +x and looking along it: stay.
  EXPECT_NEAR(p.decide(pos, vel, plan, 0.0, {}), 0.0, 1e-12);
  // Looking backwards: turn toward the velocity by at most 0.5 rad.
  const double back = p.decide(pos, vel, plan, 3.0, {});
  EXPECT_NEAR(std::abs(std::remainder(back - 3.0, 2 * std::numbers::pi)), 0.5, 1e-12);
  // A close track at +90°: the head keeps it in view (the velocity term
  // pulls toward +x, so it ends near the FoV edge), and without the track
  // it turns away toward the velocity.
  RecognizedObstacle o;
  o.x = 0.0;
  o.y = 2.0;
  const double half = 0.5 * 87.0 * std::numbers::pi / 180.0;
  const double toward = p.decide(pos, vel, plan, 1.2, std::span(&o, 1));
  EXPECT_LE(std::abs(toward - 0.5 * std::numbers::pi), half + 1e-9);
  const double away = p.decide(pos, vel, plan, 1.2, {});
  EXPECT_NEAR(away, 0.7, 1e-12) << "full turn toward the velocity";
  // From looking ahead: the track pulls the head left by a full turn; no
  // track, no turn.
  EXPECT_NEAR(p.decide(pos, vel, plan, 0.0, std::span(&o, 1)), 0.5, 1e-12);
  EXPECT_NEAR(p.decide(pos, vel, plan, 0.0, {}), 0.0, 1e-12);
}

}  // namespace
}  // namespace spot::sim
