// Safety invariants of spot::Planner as property tests over generated worlds
// (issue #17 item 5). Each case is one replanning step of a planner flying a
// world of tools/sim/family.hpp (street, corridors, corner, forest in turn)
// from states that follow its own trajectory with noise, pose jumps and
// random camera yaws, with depth frames and detections rendered from the
// true world:
//
//  (P1) if the previous trajectory is still safe at this step, the output is
//       safe — "safe" as the planner's dense check defines it (docs/model.md
//       O5, kernels/planner/planner.cc Impl::check, re-derived below as in
//       tests/planner/safety_check_test.cpp) on the map and tracks of this
//       step, from the current local time — unless the previous trajectory
//       at the current time is inside the inflated map while the UAV is
//       outside it: the check passes such a trajectory (its margin goes
//       negative), the planner does not keep it (P2), and what it flies
//       instead is only as safe as a fresh replan;
//  (P2) when the current position is outside the inflated map, the output
//       trajectory at the current time is outside it too
//       (OutputStartsOutsideTheInflatedMap; the first test counts and prints
//       violations);
//  (P3) every output is finite (trajectory, yaw target and command, clearances
//       not NaN);
//  (P4) step() with out-of-contract input (NaN or infinite state, negative
//       time, time going backwards, frames after the step time or out of
//       order, bad intrinsics or stride, wrong-size returns, NaN or negative
//       detections) returns or throws spot::InvalidArgument, nothing else,
//       and the planner still steps normally afterwards.
//
// Every case prints its seed on failure; SPOT_PROPERTY_SEED=<world seed>
// runs only that world (the case is the world seed and the step index, both
// printed). SPOT_PROPERTY_WORLDS=<n> sets the number of worlds (default 200
// in release, 12 under AddressSanitizer or ThreadSanitizer).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <sstream>
#include <span>
#include <string>
#include <vector>

#include "spot/distance_field.hpp"
#include "spot/error.hpp"
#include "spot/planner.hpp"
#include "tools/common/box_world.hpp"
#include "tools/sim/family.hpp"
#include "tools/sim/rng.hpp"
#include "tools/sim/trial.hpp"
#include "tools/sim/world.hpp"

namespace spot {
namespace {

// Worlds per run: SPOT_PROPERTY_WORLDS=<n> overrides (e.g. 2000 for a long
// run); scaled down under AddressSanitizer and ThreadSanitizer (~10× slower).
#if defined(__has_feature)
#if __has_feature(thread_sanitizer) || __has_feature(address_sanitizer)
#define SPOT_PROPERTY_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__) || \
    defined(SPOT_PROPERTY_SANITIZED)
constexpr int kDefaultWorlds = 12;
#else
constexpr int kDefaultWorlds = 200;
#endif
int world_count() {
  const char* n = std::getenv("SPOT_PROPERTY_WORLDS");
  const int w = n == nullptr ? kDefaultWorlds : std::atoi(n);
  return w > 0 ? w : kDefaultWorlds;
}
const int kWorlds = world_count();
constexpr int kStepsPerWorld = 26;  // one replan per step (dt > replan_period)
constexpr double kDt = 0.1;         // s between steps

// The check's sampling (kernels/planner/planner.cc, Impl::check).
constexpr double kSampleStep = 0.05;

struct Check {
  double static_clearance = std::numeric_limits<double>::infinity();
  double dynamic_clearance = std::numeric_limits<double>::infinity();
  double failure = -1.0;
  bool ok() const { return failure < 0.0; }
};

// The planner's dense check of `traj` from local time t_from (O5).
Check check(const PlannerParams& params, const DistanceField& distance, const UniformBSpline& traj,
            double t_from, std::span<const RecognizedObstacle> obstacles) {
  Check r;
  const double t_end = t_from + params.safety_fraction * std::max(0.0, traj.duration() - t_from);
  const Eigen::Vector3d p0 = traj.position(t_from);
  const double margin = std::min(params.safety_margin, distance.distance(p0.x(), p0.y()) - 0.02);
  for (double t = t_from; t <= t_end + 1e-9; t += kSampleStep) {
    const Eigen::Vector3d p = traj.position(t);
    r.static_clearance = std::min(r.static_clearance, distance.distance(p.x(), p.y()) - margin);
    const double dt = t - t_from;
    for (const RecognizedObstacle& o : obstacles) {
      const double gap = std::hypot(p.x() - (o.x + o.vx * dt), p.y() - (o.y + o.vy * dt)) -
                         o.radius - params.optimizer.uav_radius - params.dynamic_margin;
      r.dynamic_clearance = std::min(r.dynamic_clearance, gap);
    }
    if (r.failure < 0.0 && (r.static_clearance < 0.0 || r.dynamic_clearance < 0.0)) r.failure = t;
  }
  return r;
}

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

std::uint64_t world_seed(int w) {
  return sim::splitmix64_mix(0x5afe7e57ULL + static_cast<std::uint64_t>(w));
}

// A world, its renderer and one planner flying it from random states.
struct Flight {
  sim::Scenario scenario;
  sim::SimWorld world;
  sim::SimConfig config;
  PlannerParams params;
  DepthIntrinsics intrinsics;
  std::vector<sim::DynamicMotion> motions;
  std::vector<Eigen::Vector2d> positions;
  sim::DepthRender render;
  std::vector<Detection> detections;
  sim::Rng rng;
  SensorFrame frame;
  PlannerInput input;

  Flight(int w, std::uint64_t seed)
      : scenario(
            sim::generate_world(sim::family_names()[static_cast<std::size_t>(w) % 4], w, seed)),
        world(scenario),
        params(sim::method_params(sim::Method::spot, config)),
        intrinsics(tools::intrinsics_for_hfov(params.sensor.hfov_deg, config.image_width,
                                              config.image_height)),
        motions(sim::make_motions(scenario, seed)),
        positions(motions.size()),
        rng(seed) {
    // The state's jumps below are true moves (the frames are rendered from
    // the new pose), which the pose-jump correction (F1) would take for an
    // error of the estimate and undo; the properties are about the planner's
    // own frame, so it is off here (tests/planner/pose_jump_test.cpp has it).
    params.pose_jump.threshold = 0.0;
  }

  // The step input at time t from state (p, v, yaw): the world moved to t,
  // one rendered frame with the detections of the pedestrians in view.
  void prepare(double t, const Eigen::Vector3d& p, const Eigen::Vector3d& v, double yaw) {
    for (std::size_t i = 0; i < motions.size(); ++i) positions[i] = motions[i].update(t, p);
    world.set_dynamic_positions(positions);
    const CameraPose3D camera{p.x(), p.y(), p.z() + params.camera_height, yaw};
    world.render(camera, intrinsics, params.sensor.range_min, params.sensor.range_max, render);
    detections.clear();
    for (std::size_t i = 0; i < motions.size(); ++i) {
      if (render.dynamic_hits[i] < config.min_hits) continue;
      const Eigen::Vector3d c = render.hit_sum[i] / render.dynamic_hits[i];
      Detection d;
      d.x = c.x() + 0.05 * rng.normal();
      d.y = c.y() + 0.05 * rng.normal();
      d.radius = scenario.dynamics[i].radius;
      detections.push_back(d);
    }
    frame = SensorFrame{};
    frame.time = t;
    frame.camera = camera;
    frame.depth = render.depth.data();
    frame.depth_stride = intrinsics.width;
    frame.intrinsics = intrinsics;
    frame.dynamic_mask = render.dynamic_mask.data();
    frame.detections = detections;
    input = PlannerInput{};
    input.time = t;
    input.position = p;
    input.velocity = v;
    input.camera_yaw = yaw;
    input.goal = scenario.goal;
    input.frames = std::span(&frame, 1);
  }
};

struct Tally {
  int cases = 0, previous_safe = 0, partial_while_previous_safe = 0, outside = 0;
  int p2_violations = 0;
  std::string p2_first;  // the first violation, printed
};

// Flies world w: P1 and P3 at every replan; P2 asserted when strict_p2, else
// counted in the tally (see OutputStartsOutsideTheInflatedMap).
void fly(int w, Tally& tally, bool strict_p2) {
  const std::uint64_t seed = world_seed(w);
  SCOPED_TRACE("world " + std::to_string(w) + ", seed " + std::to_string(seed) +
               " (SPOT_PROPERTY_SEED=" + std::to_string(seed) + ")");
  Flight f(w, seed);
  Planner planner(f.params, f.scenario.start);
  Eigen::Vector3d p = f.scenario.start, v = Eigen::Vector3d::Zero();
  double yaw = std::atan2(f.scenario.goal.y() - p.y(), f.scenario.goal.x() - p.x());
  UniformBSpline previous;
  double previous_start = 0.0;
  bool has_previous = false;
  for (int k = 0; k < kStepsPerWorld; ++k) {
    const double t = k * kDt;
    SCOPED_TRACE("step " + std::to_string(k) + " (t = " + std::to_string(t) + " s)");
    if (has_previous) {
      // The state: the previous trajectory's, with tracking noise, now and
      // then a pose jump (kept out of the true obstacles), a random yaw.
      const double tl = std::clamp(t - previous_start, 0.0, previous.duration());
      Eigen::Vector3d q = previous.position(tl);
      v = previous.velocity(tl) + Eigen::Vector3d(0.2 * f.rng.normal(), 0.2 * f.rng.normal(), 0.0);
      q.x() += 0.05 * f.rng.normal();
      q.y() += 0.05 * f.rng.normal();
      if (f.rng.uniform() < 0.1) {
        const Eigen::Vector3d jump(f.rng.uniform(-0.6, 0.6), f.rng.uniform(-0.6, 0.6), 0.0);
        if (f.world.static_clearance((q + jump).head<2>(), f.config.uav_radius) > 0.05) q += jump;
      }
      if (f.world.static_clearance(q.head<2>(), f.config.uav_radius) > 0.0) p = q;
      yaw = f.rng.uniform() < 0.3
                ? f.rng.uniform(-std::numbers::pi, std::numbers::pi)
                : std::remainder(yaw + 0.3 * f.rng.normal(), 2 * std::numbers::pi);
    }
    f.prepare(t, p, v, yaw);
    const PlannerOutput* out = nullptr;
    try {
      out = &planner.step(f.input);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "step threw on valid input: " << e.what();
      return;
    }
    if (out->status == PlanStatus::no_replan || out->status == PlanStatus::at_goal) continue;
    ++tally.cases;
    ASSERT_NE(out->trajectory, nullptr);
    const UniformBSpline& traj = *out->trajectory;
    const double now = t - out->trajectory_start;
    const DistanceField& distance = planner.distance_field();

    // (P3) finite outputs.
    EXPECT_TRUE(std::isfinite(traj.duration()) && traj.duration() >= 0.0) << traj.duration();
    for (const Eigen::Vector3d& c : traj.control_points()) EXPECT_TRUE(finite(c)) << c.transpose();
    for (double s = 0.0; s <= traj.duration(); s += 0.1) {
      EXPECT_TRUE(finite(traj.position(s)) && finite(traj.velocity(s))) << "at local " << s;
    }
    EXPECT_TRUE(std::isfinite(out->trajectory_start));
    EXPECT_TRUE(std::isfinite(out->camera_yaw_target)) << out->camera_yaw_target;
    EXPECT_TRUE(std::isfinite(out->camera_yaw_command)) << out->camera_yaw_command;
    EXPECT_TRUE(std::isfinite(out->sector_value));
    EXPECT_TRUE(std::isfinite(out->ahead_yaw));
    EXPECT_FALSE(std::isnan(out->candidate_static_clearance));
    EXPECT_FALSE(std::isnan(out->candidate_dynamic_clearance));
    for (double u : out->obstacle_urgency) EXPECT_TRUE(std::isfinite(u));

    // (P2) outside the inflated map now → the output starts outside it.
    if (distance.distance(p.x(), p.y()) > 0.0) {
      ++tally.outside;
      const Eigen::Vector3d s = traj.position(std::max(0.0, now));
      if (!(distance.distance(s.x(), s.y()) > 0.0)) {
        std::ostringstream m;
        m << "world " << w << " (SPOT_PROPERTY_SEED=" << seed << ") t = " << t << " s, "
          << to_string(out->status) << ": starts at (" << s.x() << ", " << s.y() << "), "
          << distance.distance(s.x(), s.y()) << " m inside the inflated map; UAV at (" << p.x()
          << ", " << p.y() << "), " << distance.distance(p.x(), p.y()) << " m outside";
        if (strict_p2) ADD_FAILURE() << m.str();
        if (tally.p2_violations++ == 0) tally.p2_first = m.str();
      }
    }

    // (P1) the previous trajectory still safe → the output is safe; not
    // for a previous trajectory that is inside the inflated map now while
    // the UAV is outside it (the planner does not keep it, see P2).
    const double previous_t = t - previous_start;
    const auto outside = [&](const Eigen::Vector3d& x) {
      return distance.distance(x.x(), x.y()) > 0.0;
    };
    const bool previous_enters_map = has_previous && previous_t < previous.duration() &&
                                     !outside(previous.position(std::max(0.0, previous_t))) &&
                                     outside(p);
    if (has_previous && previous_t < previous.duration() && !previous_enters_map &&
        check(f.params, distance, previous, previous_t, out->obstacles).ok()) {
      ++tally.previous_safe;
      const Check c = check(f.params, distance, traj, now, out->obstacles);
      if (out->status == PlanStatus::replanned_partial) {
        // (O10) taken over a safe previous trajectory that no longer moves
        // the UAV: safe for min_safe_horizon by construction, not over the
        // whole checked span (counted and reported below).
        ++tally.partial_while_previous_safe;
        EXPECT_TRUE(c.ok() || c.failure - now >= f.params.min_safe_horizon - 1e-9)
            << "replanned_partial fails at " << c.failure;
      } else {
        EXPECT_TRUE(c.ok()) << to_string(out->status) << ": output fails the check at local "
                            << c.failure << " (static " << c.static_clearance << ", dynamic "
                            << c.dynamic_clearance << ")";
      }
    }
    previous = traj;
    previous_start = out->trajectory_start;
    has_previous = true;
  }
}

std::vector<int> worlds_to_run() {
  std::vector<int> ws;
  const char* only = std::getenv("SPOT_PROPERTY_SEED");
  for (int w = 0; w < kWorlds; ++w)
    if (only == nullptr || std::to_string(world_seed(w)) == only) ws.push_back(w);
  return ws;
}

TEST(SafetyProperty, PreviousSafeImpliesOutputSafeAndFinite) {
  Tally tally;
  for (int w : worlds_to_run()) fly(w, tally, false);
  std::printf(
      "%d replanning cases over %d worlds: previous still safe in %d (of which %d took "
      "O10's partial trajectory), UAV outside the inflated map in %d\n",
      tally.cases, kWorlds, tally.previous_safe, tally.partial_while_previous_safe, tally.outside);
  if (std::getenv("SPOT_PROPERTY_SEED") == nullptr) {
    EXPECT_GE(tally.cases, kWorlds * kStepsPerWorld / 2);  // most steps replan
    EXPECT_GT(tally.previous_safe, tally.cases / 4);       // P1 is exercised, not vacuous
    EXPECT_GT(tally.outside, tally.cases / 2);
  }
  if (tally.p2_violations > 0)
    std::printf(
        "P2 (not asserted here): %d outputs start inside the inflated map with the UAV "
        "outside it; first: %s\n",
        tally.p2_violations, tally.p2_first.c_str());
}

// (P2) asserted. Regression (issue #17): it failed in 2 of the first 200
// worlds (e.g. SPOT_PROPERTY_SEED=7521646604888730188) when the planner
// started from the previous trajectory's state at `now` whenever that was
// within start_snap_distance of the UAV, and kept the previous trajectory
// when its check passed, without asking whether that point was inside the
// inflated map the UAV is outside of (the map grows as walls are seen; the
// check's margin min(safety_margin, d(p0) − 0.02) goes negative there). The
// planner now starts from the measured state and does not keep the previous
// trajectory then (kernels/planner/acceptance.hpp, previous_point_usable).
TEST(SafetyProperty, OutputStartsOutsideTheInflatedMap) {
  Tally tally;
  for (int w : worlds_to_run()) fly(w, tally, true);
  EXPECT_EQ(tally.p2_violations, 0) << tally.p2_first;
}

// (P4) Out-of-contract input: one corruption per case, drawn at random.
enum Corruption {
  nan_position,
  inf_velocity,
  nan_acceleration,
  nan_yaw,
  nan_goal,
  negative_time,
  time_backwards,
  frame_after_step,
  frames_out_of_order,
  nan_camera,
  short_stride,
  zero_width,
  nan_focal,
  returns_wrong_size,
  nan_detection,
  negative_radius,
  nan_covariance,
  bad_pixels,
  kCorruptions,
  huge_position,  // not drawn (kept out of the draw order): see HugePositionReturns
};

struct Corrupted {
  int thrown = 0, returned = 0, cases = 0;
};

// Eight corrupted steps in world w, each after a valid one. draw_huge: also
// draw huge_position (in the draw order it had first, so the case below
// replays).
void corrupted_steps(int w, bool draw_huge, Corrupted& n) {
  int& thrown = n.thrown;
  int& returned = n.returned;
  int& cases = n.cases;
  {
    const std::uint64_t seed = world_seed(w) ^ 0xbadULL;
    SCOPED_TRACE("world " + std::to_string(w) + ", seed " + std::to_string(world_seed(w)));
    Flight f(w, seed);
    Planner planner(f.params, f.scenario.start);
    const Eigen::Vector3d p = f.scenario.start;
    const double yaw = std::atan2(f.scenario.goal.y() - p.y(), f.scenario.goal.x() - p.x());
    double t = 0.0;
    std::vector<SensorFrame> two(2);
    std::vector<float> returns(7, 3.0f);
    std::vector<float> pixels;
    double latest_stamp = 0.0;  // the latest frame time given to the planner, valid or not
    for (int k = 0; k < 8; ++k, t += kDt) {
      // A valid step first (the planner keeps working after a bad one). Its
      // time is after every frame stamp given so far (kept from when a frame
      // stamped after its step time was integrated before the step threw;
      // the draws, and so the huge_position case below, depend on it; see
      // RejectedStepLeavesThePlannerAsItWas).
      t = std::max(t, latest_stamp + kDt);
      f.prepare(t, p, Eigen::Vector3d::Zero(), yaw);
      try {
        const PlannerOutput& out = planner.step(f.input);
        if (out.trajectory != nullptr) {
          EXPECT_TRUE(finite(out.trajectory->position(0.0)));
        }
      } catch (const std::exception& e) {
        ADD_FAILURE() << "valid step after a corrupted one threw: " << e.what();
      }
      t += kDt;
      f.prepare(t, p, Eigen::Vector3d::Zero(), yaw);
      int c = static_cast<int>(f.rng.next() % (kCorruptions + (draw_huge ? 1 : 0)));
      if (draw_huge && c >= bad_pixels) c = c == bad_pixels ? huge_position : bad_pixels;
      SCOPED_TRACE("case " + std::to_string(k) + ", corruption " + std::to_string(c));
      const double nan = std::numeric_limits<double>::quiet_NaN();
      const double inf = std::numeric_limits<double>::infinity();
      PlannerInput& in = f.input;
      SensorFrame& fr = f.frame;
      switch (static_cast<Corruption>(c)) {
        case nan_position:
          in.position[static_cast<int>(f.rng.next() % 3)] = nan;
          break;
        case inf_velocity:
          in.velocity.x() = -inf;
          break;
        case nan_acceleration:
          in.acceleration.y() = nan;
          break;
        case nan_yaw:
          in.camera_yaw = nan;
          break;
        case nan_goal:
          in.goal.x() = nan;
          break;
        case negative_time:
          in.time = fr.time = -1.0 - t;
          break;
        case time_backwards:
          in.time = fr.time = t - 3 * kDt;
          break;
        case frame_after_step:
          fr.time = t + 1.0;
          break;
        case frames_out_of_order:
          two[0] = fr;
          two[1] = fr;
          two[1].time = t - 0.05;
          in.frames = two;
          break;
        case nan_camera:
          fr.camera.yaw = nan;
          break;
        case short_stride:
          fr.depth_stride = fr.intrinsics.width / 2;
          break;
        case zero_width:
          fr.intrinsics.width = 0;
          break;
        case nan_focal:
          fr.intrinsics.fx = nan;
          break;
        case returns_wrong_size:
          fr.depth = nullptr;
          fr.returns = returns;
          break;
        case nan_detection:
          f.detections.push_back(Detection{});
          f.detections.back().x = nan;
          fr.detections = f.detections;
          break;
        case negative_radius:
          f.detections.push_back(Detection{});
          f.detections.back().radius = -0.3;
          fr.detections = f.detections;
          break;
        case nan_covariance:
          f.detections.push_back(Detection{});
          f.detections.back().cov_xx = nan;
          fr.detections = f.detections;
          break;
        case huge_position:
          in.position.x() = 1e12;
          break;
        case bad_pixels: {  // in contract: 0/NaN/inf = no return, negative too
          pixels.assign(f.render.depth.begin(), f.render.depth.end());
          for (std::size_t i = 0; i < pixels.size(); i += 3) {
            const float bad[] = {0.0f, std::numeric_limits<float>::quiet_NaN(),
                                 std::numeric_limits<float>::infinity(), -1.0f};
            pixels[i] = bad[(i / 3) % 4];
          }
          fr.depth = pixels.data();
          break;
        }
        case kCorruptions:
          break;
      }
      ++cases;
      if (std::getenv("SPOT_PROPERTY_VERBOSE") != nullptr)
        std::fprintf(stderr, "world %d case %d corruption %d t %.2f\n", w, k, c, t);
      for (const SensorFrame& x : in.frames)
        if (std::isfinite(x.time)) latest_stamp = std::max(latest_stamp, x.time);
      try {
        const PlannerOutput& out = planner.step(in);
        ++returned;
        if (out.trajectory != nullptr) {
          for (double s = 0.0; s <= out.trajectory->duration(); s += 0.25) {
            EXPECT_TRUE(finite(out.trajectory->position(s))) << "returned a non-finite trajectory";
          }
        }
        EXPECT_TRUE(std::isfinite(out.camera_yaw_target) && std::isfinite(out.camera_yaw_command));
      } catch (const InvalidArgument& e) {
        ++thrown;
        EXPECT_GT(std::string(e.what()).size(), 5u);
      } catch (const std::exception& e) {
        ADD_FAILURE() << "threw something other than spot::InvalidArgument: " << e.what();
      } catch (...) {
        ADD_FAILURE() << "threw a non-std exception";
      }
    }
  }
}

TEST(SafetyProperty, OutOfContractInputReturnsOrThrowsInvalidArgument) {
  Corrupted n;
  for (int w : worlds_to_run()) corrupted_steps(w, false, n);
  std::printf("%d corrupted steps: %d threw InvalidArgument, %d returned\n", n.cases, n.thrown,
              n.returned);
  EXPECT_GT(n.thrown, n.cases / 2);
}

// A step that throws InvalidArgument leaves the planner as it was (strong
// guarantee), so the next valid step at the next time works. Disabled: a
// frame stamped after the step time is integrated (belief predicted to it,
// tracks advanced to it) before the step throws from the tracker, and every
// later step throws "Tracker.time: must be ... >= the tracker's time" until
// the clock passes the bad stamp. The fix is in Planner::step (validate every
// frame — finite, not after in.time, in order, not before the last one —
// before integrating any); enable it then.
// A finite but absurd position (1e12 m) returns or throws. Disabled: in
// world 181's corrupted steps, case 3 (t = 0.8 s, position.x = 1e12) step()
// does not return (seen still running after minutes, in
// Planner::Impl::run_solves; in 40 other worlds the same corruption returns
// at once). Fix in the planner: reject positions (and goals) farther than
// the window can follow with InvalidArgument, or bound the work of a solve;
// enable then. Run it with a timeout: SPOT_PROPERTY_SEED is not used here.
TEST(SafetyProperty, HugePositionReturns) {
  Corrupted n;
  corrupted_steps(181, true, n);
  EXPECT_EQ(n.cases, 8);
}

TEST(SafetyProperty, RejectedStepLeavesThePlannerAsItWas) {
  Flight f(3, world_seed(3));
  Planner planner(f.params, f.scenario.start);
  const Eigen::Vector3d p = f.scenario.start;
  f.prepare(0.0, p, Eigen::Vector3d::Zero(), 0.0);
  planner.step(f.input);
  f.prepare(kDt, p, Eigen::Vector3d::Zero(), 0.0);
  f.frame.time = 5.0;  // after the step time: out of contract
  EXPECT_THROW(planner.step(f.input), InvalidArgument);
  f.prepare(2 * kDt, p, Eigen::Vector3d::Zero(), 0.0);
  EXPECT_NO_THROW(planner.step(f.input));
}

}  // namespace
}  // namespace spot
