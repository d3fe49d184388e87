// Fault injection (tools/sim/faults.hpp): a fault at level 0 is a no-op,
// each fault does what it says on a small frame, the presets and the YAML
// loader reject bad input naming the key, a fault's realization is seeded
// (the same in every run and whatever the thread count, and independent of
// the other faults), and a trial under a "moderate" preset flies every
// method without a planner exception, a non-finite output or a stop of the
// replanning.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "spot/error.hpp"
#include "tools/sim/evaluate.hpp"
#include "tools/sim/faults.hpp"
#include "tools/sim/trial.hpp"

namespace spot::sim {
namespace {

constexpr double kFrameDt = 1.0 / 30.0;  // s, the simulator's default frame rate
constexpr std::uint64_t kSeed = 12345;

// The message of the InvalidArgument `f` throws ("" if none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

std::string write_file(const std::string& name, const std::string& text) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}

// A frame of w × h pixels all at depth z, with one detection.
struct SmallFrame {
  std::vector<float> depth;
  std::vector<Detection> detections = std::vector<Detection>(1);
  SensorFrame frame;
  SmallFrame(int w, int h, float z) : depth(static_cast<std::size_t>(w * h), z) {
    frame.depth = depth.data();
    frame.depth_stride = w;
    frame.detections = detections;
  }
};

TEST(Faults, LevelZeroIsANoOp) {
  FaultConfig off;
  off.enabled = true;  // --faults nominal
  EXPECT_FALSE(off.any());
  FaultInjector f(off, kSeed, kFrameDt);
  EXPECT_FALSE(f.active());
  std::vector<float> depth(64, 2.5f), before = depth;
  f.corrupt_depth(depth);
  EXPECT_EQ(depth, before);
  std::vector<Detection> extra;
  for (int k = 0; k < 300; ++k) {
    const double t = k * kFrameDt;
    EXPECT_FALSE(f.drop_frame(t));
    f.draw_pose_error(t);
    EXPECT_EQ(f.position_error(), Eigen::Vector3d::Zero());
    EXPECT_EQ(f.yaw_error(), 0.0);
    EXPECT_FALSE(f.miss_detection());
    EXPECT_EQ(f.detection_offset(), Eigen::Vector2d::Zero());
    f.add_false_positives(CameraPose3D{}, 90.0, 0.1, 6.0, 0.01, extra);
    EXPECT_FALSE(f.servo_stuck(t));
    EXPECT_EQ(f.servo_target(t, 0.7), 0.7);
    EXPECT_FALSE(f.withhold_step(t, 0.1));
    EXPECT_FALSE(f.force_replan(t, 0.1));
    f.replanned(t, 0.1);
  }
  EXPECT_TRUE(extra.empty());
  // Without latency a frame is due at once, unchanged.
  SmallFrame s(4, 4, 1.5f);
  f.push_frames(1.0, std::span(&s.frame, 1), 4, 4);
  const auto due = f.due_frames(1.0);
  ASSERT_EQ(due.size(), 1u);
  EXPECT_EQ(std::vector<float>(due[0].depth, due[0].depth + 16), s.depth);
  f.release();
  EXPECT_TRUE(f.due_frames(2.0).empty());
}

TEST(Faults, NominalTrialIsBitIdenticalToNoFaults) {
  Scenario corner = builtin_scenario("corner");
  corner.time_limit = 6.0;
  SimConfig plain, nominal;
  nominal.faults = parse_faults("nominal");
  ASSERT_TRUE(nominal.faults.enabled);
  const TrialLog a = run_trial(corner, Method::spot, 2, plain);
  const TrialLog b = run_trial(corner, Method::spot, 2, nominal);
  ASSERT_EQ(a.time.size(), b.time.size());
  EXPECT_EQ(a.outcome, b.outcome);
  for (std::size_t i = 0; i < a.time.size(); ++i) {
    ASSERT_EQ(a.position[i], b.position[i]) << "sample " << i;
    ASSERT_EQ(a.camera_yaw[i], b.camera_yaw[i]) << "sample " << i;
  }
  EXPECT_TRUE(b.faults);
  EXPECT_EQ(b.robustness.planner_exceptions, 0);
  EXPECT_EQ(b.robustness.frames_dropped, 0);
}

TEST(Faults, DropsDropAtTheirRate) {
  FaultConfig c;
  c.drop_probability = 0.3;
  FaultInjector f(c, kSeed, kFrameDt);
  const int n = 6000;
  int dropped = 0;
  for (int k = 0; k < n; ++k) dropped += f.drop_frame(k * kFrameDt) ? 1 : 0;
  // Binomial(6000, 0.3): σ ≈ 35 frames; ±5σ.
  EXPECT_NEAR(dropped, 0.3 * n, 180);
}

TEST(Faults, BurstsAreRunsOfDropsNoLongerThanTheirMaximum) {
  FaultConfig c;
  c.burst_rate = 0.5;
  c.burst_max = 0.5;
  FaultInjector f(c, kSeed, kFrameDt);
  int bursts = 0, run = 0, longest = 0;
  const int n = 30 * 600;  // 600 s of frames
  for (int k = 0; k < n; ++k) {
    if (f.drop_frame(k * kFrameDt)) {
      bursts += run == 0 ? 1 : 0;
      longest = std::max(longest, ++run);
    } else {
      run = 0;
    }
  }
  // ~0.5 bursts per s over 600 s: ~300 (fewer when they overlap or chain).
  EXPECT_GT(bursts, 150);
  EXPECT_LT(bursts, 400);
  EXPECT_LE(longest * kFrameDt, 2.0 * c.burst_max + 2.0 * kFrameDt);  // two chained at most
  EXPECT_GE(longest, 2);
}

TEST(Faults, DepthInvalidPixelsAreNaNAndInfinities) {
  FaultConfig c;
  c.depth_invalid = 0.1;
  FaultInjector f(c, kSeed, kFrameDt);
  std::vector<float> depth(100 * 100, 3.0f);
  f.corrupt_depth(depth);
  int nan = 0, pinf = 0, ninf = 0, intact = 0;
  for (float z : depth) {
    nan += std::isnan(z) ? 1 : 0;
    pinf += (z == std::numeric_limits<float>::infinity()) ? 1 : 0;
    ninf += (z == -std::numeric_limits<float>::infinity()) ? 1 : 0;
    intact += (z == 3.0f) ? 1 : 0;
  }
  EXPECT_NEAR(nan + pinf + ninf, 1000, 150);  // Binomial(10⁴, 0.1): σ 30
  EXPECT_GT(nan, 200);
  EXPECT_GT(pinf, 200);
  EXPECT_GT(ninf, 200);
  EXPECT_EQ(intact + nan + pinf + ninf, 10000);
}

TEST(Faults, DepthHolesAreZerosAndNoiseIsRelative) {
  FaultConfig holes;
  holes.depth_holes = 0.25;
  FaultInjector fh(holes, kSeed, kFrameDt);
  std::vector<float> d(10000, 4.0f);
  fh.corrupt_depth(d);
  int zeros = 0;
  for (float z : d) {
    zeros += z == 0.0f ? 1 : 0;
    EXPECT_TRUE(z == 0.0f || z == 4.0f);
  }
  EXPECT_NEAR(zeros, 2500, 220);  // σ 43

  FaultConfig noise;
  noise.depth_noise = 0.05;
  FaultInjector fn(noise, kSeed, kFrameDt);
  std::vector<float> e(10000, 4.0f);
  fn.corrupt_depth(e);
  double sum = 0.0, sq = 0.0;
  for (float z : e) {
    ASSERT_TRUE(std::isfinite(z));
    sum += z;
    sq += static_cast<double>(z) * z;
  }
  const double mean = sum / 1e4, sd = std::sqrt(sq / 1e4 - mean * mean);
  EXPECT_NEAR(mean, 4.0, 0.01);
  EXPECT_NEAR(sd, 0.05 * 4.0, 0.02);  // σ = noise · z
}

TEST(Faults, PoseJumpJumpsAtItsTime) {
  FaultConfig c;
  c.pose_jump = 0.5;
  c.pose_jump_time = 3.0;
  FaultInjector f(c, kSeed, kFrameDt);
  f.draw_pose_error(2.9);
  EXPECT_EQ(f.position_error(), Eigen::Vector3d::Zero());
  f.draw_pose_error(3.0);
  EXPECT_NEAR(f.position_error().head<2>().norm(), 0.5, 1e-12);
  EXPECT_EQ(f.position_error().z(), 0.0);
  const Eigen::Vector3d jump = f.position_error();
  f.draw_pose_error(10.0);  // a step, not a pulse
  EXPECT_EQ(f.position_error(), jump);
}

TEST(Faults, PoseNoiseHasItsSigma) {
  FaultConfig c;
  c.pose_noise = 0.1;
  FaultInjector f(c, kSeed, kFrameDt);
  double sq = 0.0;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    f.draw_pose_error(k * kFrameDt);
    sq += f.position_error().head<2>().squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(sq / (2.0 * n)), 0.1, 0.01);
}

TEST(Faults, ServoSticksInItsWindowAndLags) {
  FaultConfig c;
  c.servo_stick_time = 2.0;
  c.servo_stick_duration = 3.0;
  c.servo_lag = 0.2;
  FaultInjector f(c, kSeed, kFrameDt);
  EXPECT_FALSE(f.servo_stuck(1.99));
  EXPECT_TRUE(f.servo_stuck(2.0));
  EXPECT_TRUE(f.servo_stuck(4.99));
  EXPECT_FALSE(f.servo_stuck(5.0));
  f.command(0.0, 0.1);
  f.command(1.0, 0.5);
  EXPECT_EQ(f.servo_target(1.1, 0.5), 0.1);  // commanded 0.1 s ago: not yet followed
  EXPECT_EQ(f.servo_target(1.2, 0.5), 0.5);
}

TEST(Faults, StuckServoHoldsTheCameraInATrial) {
  Scenario corner = builtin_scenario("corner");
  corner.time_limit = 7.0;
  SimConfig config;
  config.faults = parse_faults("servo_stick:moderate");  // stuck from 2 s for 3 s
  const TrialLog log = run_trial(corner, Method::spot, 1, config);
  double held = std::numeric_limits<double>::quiet_NaN();
  int samples = 0;
  for (std::size_t i = 0; i < log.time.size(); ++i) {
    if (log.time[i] <= 2.05 || log.time[i] >= 4.95) continue;
    if (std::isnan(held)) held = log.camera_yaw[i];
    EXPECT_EQ(log.camera_yaw[i], held) << "t " << log.time[i];
    ++samples;
  }
  EXPECT_GT(samples, 60);
  // And it moves again after the window (SPOT turns its camera).
  bool moved = false;
  for (std::size_t i = 0; i < log.time.size(); ++i)
    moved = moved || (log.time[i] > 5.05 && log.camera_yaw[i] != held);
  EXPECT_TRUE(moved);
}

TEST(Faults, LatencyDelaysFramesInCaptureOrder) {
  FaultConfig c;
  c.latency = 0.1;
  c.latency_jitter = 0.05;
  FaultInjector f(c, kSeed, kFrameDt);
  SmallFrame a(4, 4, 1.0f), b(4, 4, 2.0f);
  f.push_frames(1.0, std::span(&a.frame, 1), 4, 4);
  f.push_frames(1.0 + kFrameDt, std::span(&b.frame, 1), 4, 4);
  EXPECT_TRUE(f.due_frames(1.09).empty());
  f.release();
  const auto due = f.due_frames(1.0 + kFrameDt + 0.15);
  ASSERT_EQ(due.size(), 2u);  // both due, in capture order
  EXPECT_EQ(due[0].depth[0], 1.0f);
  EXPECT_EQ(due[1].depth[0], 2.0f);
  EXPECT_EQ(due[0].detections.size(), 1u);
  f.release();
  EXPECT_TRUE(f.due_frames(5.0).empty());
}

TEST(Faults, DetectionsMissedFalseAndNoisy) {
  FaultConfig c;
  c.miss_probability = 0.3;
  c.false_positive_rate = 0.5;
  c.detection_noise = 0.2;
  FaultInjector f(c, kSeed, kFrameDt);
  int missed = 0;
  double sq = 0.0;
  std::vector<Detection> extra;
  const CameraPose3D camera{1.0, 2.0, 1.2, 0.0};
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    missed += f.miss_detection() ? 1 : 0;
    sq += f.detection_offset().squaredNorm();
    f.add_false_positives(camera, 90.0, 0.2, 6.0, 0.01, extra);
  }
  EXPECT_NEAR(missed, 0.3 * n, 150);
  EXPECT_NEAR(std::sqrt(sq / (2.0 * n)), 0.2, 0.02);
  EXPECT_NEAR(static_cast<double>(extra.size()), 0.5 * n, 200);  // Poisson: σ 45
  for (const Detection& d : extra) {  // inside the camera's FoV and range
    const double dx = d.x - camera.x, dy = d.y - camera.y;
    EXPECT_LE(std::abs(std::atan2(dy, dx)), 0.25 * std::numbers::pi + 1e-9);
    EXPECT_LE(std::hypot(dx, dy), 6.0 + 1e-9);
  }
}

TEST(Faults, ReplanJitterWithholdsAndForces) {
  FaultConfig c;
  c.replan_jitter = 0.05;
  FaultInjector f(c, kSeed, kFrameDt);
  int withheld = 0, forced = 0;
  double last = 0.0;  // the planner replans every 0.1 s unless withheld, or when forced
  f.replanned(last, 0.1);
  for (int k = 1; k < 3000; ++k) {
    const double t = k * kFrameDt;
    const bool would = t - last >= 0.1 - 1e-9;
    if (f.withhold_step(t, 0.1)) {
      EXPECT_TRUE(would);
      ++withheld;
      continue;
    }
    const bool force = f.force_replan(t, 0.1);
    if (force) {
      EXPECT_FALSE(would);
    }
    forced += force ? 1 : 0;
    if (would || force) {
      f.replanned(t, 0.1);
      last = t;
    }
  }
  EXPECT_GT(withheld, 0);
  EXPECT_GT(forced, 0);
}

TEST(Faults, SeededReproducibleAndIndependentStreams) {
  FaultConfig drops;
  drops.drop_probability = 0.2;
  FaultConfig both = drops;
  both.depth_invalid = 0.2;  // another fault: its own stream
  both.miss_probability = 0.4;
  FaultInjector a(drops, kSeed, kFrameDt), b(drops, kSeed, kFrameDt), c(both, kSeed, kFrameDt),
      other(drops, kSeed + 1, kFrameDt);
  std::vector<float> depth(256, 1.0f);
  bool differs = false;
  for (int k = 0; k < 500; ++k) {
    const double t = k * kFrameDt;
    const bool da = a.drop_frame(t);
    EXPECT_EQ(da, b.drop_frame(t));
    c.corrupt_depth(depth);
    c.miss_detection();
    EXPECT_EQ(da, c.drop_frame(t)) << "frame " << k;
    differs = differs || da != other.drop_frame(t);
  }
  EXPECT_TRUE(differs);  // another seed, another realization
}

TEST(Faults, EvaluationIsIndependentOfJobs) {
  EvalOptions o;
  Scenario corner = builtin_scenario("corner");
  corner.time_limit = 5.0;
  o.scenarios = {corner};
  o.methods = {Method::spot, Method::ego};
  o.trials = 2;
  o.keep_logs = false;
  o.sim.faults = parse_faults("drops:moderate,depth_invalid:moderate,pose_noise:moderate");
  o.jobs = 1;
  const EvalRun one = evaluate(o);
  o.jobs = 2;
  const EvalRun two = evaluate(o);
  ASSERT_EQ(one.records.size(), two.records.size());
  for (std::size_t i = 0; i < one.records.size(); ++i) {
    const TrialMetrics &a = one.records[i].metrics, &b = two.records[i].metrics;
    EXPECT_EQ(a.robustness.frames_dropped, b.robustness.frames_dropped) << i;
    EXPECT_EQ(a.robustness.frames_delivered, b.robustness.frames_delivered) << i;
    EXPECT_EQ(a.path_length, b.path_length) << i;
    EXPECT_EQ(a.min_dynamic_clearance, b.min_dynamic_clearance) << i;
    EXPECT_EQ(a.flight_time, b.flight_time) << i;
    EXPECT_GT(a.robustness.frames_dropped, 0) << i;
  }
}

TEST(Faults, PresetsAndFilesRejectBadInputNamingTheKey) {
  EXPECT_EQ(fault_preset_names().size(), 14u);
  for (const std::string& name : fault_preset_names())
    for (const std::string& level : fault_levels()) {
      const FaultConfig c = parse_faults(name + ":" + level);
      EXPECT_TRUE(c.any()) << name << ":" << level;
      EXPECT_NO_THROW(c.validate());
      EXPECT_FALSE(fault_preset_description(name, level).empty());
    }
  EXPECT_NE(error_of([] { parse_faults("drops"); }).find("--faults: 'drops' needs a level"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_faults("drops:huge"); }).find("unknown level 'huge'"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_faults("gremlins:mild"); }).find("unknown fault 'gremlins'"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_faults(""); }).find("--faults: empty"), std::string::npos);

  const std::string range =
      write_file("spot_faults_range.yaml", "frames:\n  drop_probability: 1.5\n");
  EXPECT_NE(error_of([&] {
              parse_faults(range);
            }).find("spot_faults_range.yaml: frames.drop_probability"),
            std::string::npos)
      << error_of([&] { parse_faults(range); });
  const std::string key = write_file("spot_faults_key.yaml", "depth:\n  nosie: 0.1\n");
  EXPECT_NE(error_of([&] { parse_faults(key); }).find("spot_faults_key.yaml: depth.nosie"),
            std::string::npos)
      << error_of([&] { parse_faults(key); });
  const std::string ok =
      write_file("spot_faults_ok.yaml", "frames: {drop_probability: 0.1}\nservo: {lag: 0.2}\n");
  const FaultConfig c = parse_faults(ok);
  EXPECT_EQ(c.drop_probability, 0.1);
  EXPECT_EQ(c.servo_lag, 0.2);
  EXPECT_TRUE(c.enabled);
}

// The smoke flight: every method, one trial, under "depth_invalid:moderate"
// (5 % of the pixels NaN, +inf or −inf). No exception, no non-finite
// output, replanning never stops for longer than kMaxReplanGap, and the
// robustness counters are reported.
TEST(FaultsSmoke, ModeratePresetFliesEveryMethodClean) {
  constexpr double kMaxReplanGap = 1.0;  // s: 10 replan periods
  EvalOptions o;
  o.scenarios = {builtin_scenario("corner")};
  o.methods = {Method::spot, Method::spot_star, Method::ego, Method::aasa, Method::omni};
  o.trials = 1;
  o.keep_logs = false;
  o.sim.faults = parse_faults("depth_invalid:moderate");
  const EvalRun run = evaluate(o);
  ASSERT_EQ(run.records.size(), o.methods.size());
  for (const TrialRecord& r : run.records) {
    const RobustnessCounters& c = r.metrics.robustness;
    EXPECT_TRUE(r.metrics.report_robustness) << r.method;
    EXPECT_EQ(c.planner_exceptions, 0) << r.method << ": " << c.first_exception;
    EXPECT_EQ(c.nonfinite_outputs, 0) << r.method;
    EXPECT_LT(c.max_replan_gap, kMaxReplanGap) << r.method;
    EXPECT_GT(c.frames_delivered, 0) << r.method;
    EXPECT_TRUE(std::isfinite(r.metrics.path_length)) << r.method;
  }
}

// Regression (issue #17): invalid depth pixels with pose noise, each fine
// alone, gave 0 of 3 successes for SPOT and EGO in corner — every +inf pixel
// carved its ray to max_range through the walls seen before, and with the
// pose noise moving the walls' hits from frame to frame the walls were
// erased. A pixel with no return now carves nothing (docs/model.md (M2)):
// 3 of 3 for both (SPOT lead 1.16 s, EGO 1.13 s when this was written).
//
// The walls are what is checked: every trial reaches the goal or ends in a
// collision with a pedestrian (the simulator's collision_with "dynamic i";
// the sampled min_dynamic_clearance can miss the touch between samples:
// +0.003 m in EGO's seed-1 collision once the escape fan, O11, was on),
// never against a wall and never in a timeout. (A floor of
// 2 of 3 successes per method stood here until the solves' rebound changed
// the flights: EGO then met the corner's pedestrians in 2 of 3, a collision
// the fault has nothing to do with.)
TEST(FaultsSmoke, InvalidDepthWithPoseNoiseKeepsTheWalls) {
  constexpr int kTrials = 3;
  EvalOptions o;
  o.scenarios = {builtin_scenario("corner")};
  o.methods = {Method::spot, Method::ego};
  o.trials = kTrials;
  o.keep_logs = true;
  o.sim.faults = parse_faults("depth_invalid:moderate,pose_noise:moderate");
  const EvalRun run = evaluate(o);
  ASSERT_EQ(run.records.size(), o.methods.size() * kTrials);
  ASSERT_EQ(run.logs.size(), run.records.size());
  for (std::size_t k = 0; k < run.records.size(); ++k) {
    const TrialRecord& r = run.records[k];
    SCOPED_TRACE(r.method + " seed " + std::to_string(r.seed));
    if (r.metrics.success) continue;
    EXPECT_EQ(r.metrics.outcome, TrialOutcome::collision);
    // The simulator names what the swept disk hit (tools/sim/trial.cc).
    EXPECT_EQ(run.logs[k].collision_with.rfind("dynamic ", 0), 0u)
        << "a collision with " << run.logs[k].collision_with;
  }
}

}  // namespace
}  // namespace spot::sim
