// Tests for the recognized-obstacle tracker (K1–K7) on synthetic detection
// streams at 30 Hz with σ 0.05 m centroid noise (SPEC 4): convergence,
// crossing identities, occlusion gaps, the replace rule and its FoV margin,
// age dropping, the measurement-noise adaptation (K8), bad inputs,
// determinism, allocation-free steady state.
#include "spot/tracker.hpp"

#include <gtest/gtest.h>

#include "tests/common/targets.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "common/allocation_counter.hpp"
#include "spot/error.hpp"

namespace spot {
namespace {

constexpr double kFrame = 1.0 / 30.0;
constexpr double kSigma = 0.05;

struct Walker {
  double x0, y0, vx, vy;
  double x(double t) const { return x0 + vx * t; }
  double y(double t) const { return y0 + vy * t; }
};

Detection detect(double x, double y, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, kSigma);
  Detection d;
  d.x = x + n(rng);
  d.y = y + n(rng);
  d.cov_xx = d.cov_yy = kSigma * kSigma;
  return d;
}

const VisibilityPredicate kAllVisible = [](double, double) { return true; };
const VisibilityPredicate kNothingVisible = [](double, double) { return false; };

// A camera at the origin looking along +x: 87° HFOV, range [0.2, 6] m.
bool in_fov(double x, double y) {
  const double r = std::hypot(x, y);
  const double half = 87.0 / 2.0 * std::numbers::pi / 180.0;
  return r >= 0.2 && r <= 6.0 && std::abs(std::atan2(y, x)) <= half;
}

using test::expect_throws_naming;

TEST(Tracker, SinglePedestrianVelocityConvergesAndCovarianceShrinks) {
  const Walker w{-1.0, 2.0, 1.2 * std::cos(0.3), 1.2 * std::sin(0.3)};
  double sum_err2 = 0.0;
  const int seeds = 40;
  for (int seed = 0; seed < seeds; ++seed) {
    std::mt19937 rng(seed);
    Tracker tracker;
    double first_cov = 0.0, prev_cov = std::numeric_limits<double>::infinity();
    int shrinking = 0;
    for (int k = 0; k <= 30; ++k) {
      const double t = k * kFrame;
      const Detection d = detect(w.x(t), w.y(t), rng);
      tracker.update(t, std::span<const Detection>(&d, 1), kAllVisible);
      const auto obs = tracker.obstacles(t);
      ASSERT_EQ(obs.size(), 1u);
      EXPECT_EQ(tracker.obstacle_ids()[0], 0u);
      EXPECT_EQ(obs[0].age_s, 0.0);
      if (k == 0) first_cov = obs[0].cov_xx;
      shrinking += obs[0].cov_xx < prev_cov;
      prev_cov = obs[0].cov_xx;
    }
    const auto o = tracker.obstacles(1.0)[0];
    const double err = std::hypot(o.vx - w.vx, o.vy - w.vy);
    sum_err2 += err * err;
    EXPECT_LT(err, 0.2) << "seed " << seed;
    // The position covariance shrinks below the measurement noise.
    EXPECT_NEAR(first_cov, kSigma * kSigma, 1e-15);
    EXPECT_LT(o.cov_xx, 0.5 * first_cov);
    EXPECT_LT(o.cov_yy, 0.5 * first_cov);
    EXPECT_GE(shrinking, 28);
    EXPECT_LT(std::hypot(o.x - w.x(1.0), o.y - w.y(1.0)), 0.1);
  }
  // RMS velocity error after 1 s: within 0.1 m/s.
  EXPECT_LT(std::sqrt(sum_err2 / seeds), 0.1);
}

TEST(Tracker, CrossingPedestriansKeepTheirIdentities) {
  // A walks +x at 1.2 m/s, B walks +y at 0.7 m/s; their paths cross at the
  // origin `lag` s apart: closest approach 0.605·lag m (0.6 m: two 0.3 m
  // bodies touching; 0.3 m: overlapping). Detections come in either order.
  for (const double lag : {1.0, 0.5}) {
    for (int seed = 0; seed < 20; ++seed) {
      SCOPED_TRACE("lag " + std::to_string(lag) + " seed " + std::to_string(seed));
      std::mt19937 rng(100 + seed);
      const Walker a{-3.6, 0.0, 1.2, 0.0};
      const Walker b{0.0, -0.7 * (3.0 + lag), 0.0, 0.7};
      Tracker tracker;
      std::uint32_t id_a = kNoTrack, id_b = kNoTrack;
      for (int k = 0; k <= 180; ++k) {
        const double t = k * kFrame;
        Detection d[2] = {detect(a.x(t), a.y(t), rng), detect(b.x(t), b.y(t), rng)};
        const bool swap = k % 2 == 1;
        if (swap) std::swap(d[0], d[1]);
        tracker.update(t, d, kAllVisible);
        ASSERT_EQ(tracker.size(), 2u) << "t=" << t;
        const auto ids = tracker.detection_track_ids();
        const std::uint32_t got_a = ids[swap ? 1 : 0], got_b = ids[swap ? 0 : 1];
        if (k == 0) {
          id_a = got_a;
          id_b = got_b;
          ASSERT_NE(id_a, id_b);
        }
        ASSERT_EQ(got_a, id_a) << "t=" << t;
        ASSERT_EQ(got_b, id_b) << "t=" << t;
      }
      // Velocities are still the right ones after the crossing.
      const auto obs = tracker.obstacles(6.0);
      const auto ids = tracker.obstacle_ids();
      for (std::size_t k = 0; k < obs.size(); ++k) {
        const Walker& w = ids[k] == id_a ? a : b;
        EXPECT_LT(std::hypot(obs[k].vx - w.vx, obs[k].vy - w.vy), 0.25);
      }
    }
  }
}

TEST(Tracker, OcclusionGapTrackSurvivesAndIsReassociated) {
  const Walker w{0.0, 0.0, 1.2, 0.0};
  std::mt19937 rng(7);
  Tracker tracker;
  double t = 0.0;
  for (int k = 0; k <= 60; ++k) {  // 2 s of detections
    t = k * kFrame;
    const Detection d = detect(w.x(t), w.y(t), rng);
    tracker.update(t, std::span<const Detection>(&d, 1), kAllVisible);
  }
  const double last_seen = t;
  const std::uint32_t id = tracker.tracks()[0].id;
  double prev_cov = tracker.obstacles(t)[0].cov_xx, prev_age = 0.0;
  for (int k = 61; k <= 90; ++k) {  // 1 s occluded: no detections, not visible
    t = k * kFrame;
    tracker.update(t, {}, kNothingVisible);
    const auto obs = tracker.obstacles(t);
    ASSERT_EQ(obs.size(), 1u);
    EXPECT_NEAR(obs[0].age_s, t - last_seen, 1e-12);
    EXPECT_GT(obs[0].age_s, prev_age);
    EXPECT_GT(obs[0].cov_xx, prev_cov);
    prev_age = obs[0].age_s;
    prev_cov = obs[0].cov_xx;
    // Predicted along the velocity.
    EXPECT_LT(std::abs(obs[0].x - w.x(t)), 0.15);
  }
  for (int k = 91; k <= 120; ++k) {
    t = k * kFrame;
    const Detection d = detect(w.x(t), w.y(t), rng);
    tracker.update(t, std::span<const Detection>(&d, 1), kAllVisible);
    ASSERT_EQ(tracker.size(), 1u);
    EXPECT_EQ(tracker.detection_track_ids()[0], id);
  }
  EXPECT_EQ(tracker.obstacles(t)[0].age_s, 0.0);
  EXPECT_LT(tracker.obstacles(t)[0].cov_xx, prev_cov);
}

TEST(Tracker, IntermediateFramesDoNotChangeThePrediction) {
  // Predictions are taken from the last posterior in one step (K1, K2), so
  // empty, invisible frames in between leave the result unchanged.
  std::mt19937 rng(2);
  Tracker a, b;
  for (int k = 0; k <= 20; ++k) {
    const Detection d = detect(0.9 * k * kFrame, 0.3 * k * kFrame, rng);
    a.update(k * kFrame, std::span<const Detection>(&d, 1), kAllVisible);
    b.update(k * kFrame, std::span<const Detection>(&d, 1), kAllVisible);
  }
  for (int k = 21; k < 50; ++k) a.update(k * kFrame, {}, kNothingVisible);
  const Detection d = detect(0.9 * 50 * kFrame, 0.3 * 50 * kFrame, rng);
  a.update(50 * kFrame, std::span<const Detection>(&d, 1), kAllVisible);
  b.update(50 * kFrame, std::span<const Detection>(&d, 1), kAllVisible);
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(a.tracks()[0].state, b.tracks()[0].state);
  EXPECT_EQ(a.tracks()[0].cov, b.tracks()[0].cov);
}

TEST(Tracker, MahalanobisGateWidensForLongUnobservedTracks) {
  for (const double sigmas : {3.0, 0.0}) {
    TrackerParams p;
    p.gate_sigmas = sigmas;
    Tracker tracker(p);
    std::mt19937 rng(5);
    for (int k = 0; k <= 60; ++k) {
      const Detection d = detect(1.2 * k * kFrame, 0.0, rng);
      tracker.update(k * kFrame, std::span<const Detection>(&d, 1), kAllVisible);
    }
    tracker.predict_to(6.0);  // 4 s unobserved
    const auto predicted = tracker.obstacles(6.0)[0];
    ASSERT_GT(std::sqrt(predicted.cov_yy), 0.3);
    // Re-detected 1.5 m off the prediction: outside gate_distance.
    const Detection d{predicted.x, predicted.y + 1.5};
    tracker.update(6.0, std::span<const Detection>(&d, 1), kNothingVisible);
    if (sigmas > 0) {
      EXPECT_EQ(tracker.size(), 1u);
      EXPECT_EQ(tracker.detection_track_ids()[0], 0u);
    } else {
      EXPECT_EQ(tracker.size(), 2u);
      EXPECT_EQ(tracker.detection_track_ids()[0], 1u);
    }
  }
}

TEST(Tracker, ReportedCovarianceWithAndWithoutProcessNoise) {
  TrackerParams with;
  with.report_process_noise = true;
  Tracker a, b(with);
  std::mt19937 rng(1);
  for (int k = 0; k <= 30; ++k) {
    const Detection d = detect(1.0 + 0.5 * k * kFrame, 2.0, rng);
    a.update(k * kFrame, std::span<const Detection>(&d, 1), kAllVisible);
    b.update(k * kFrame, std::span<const Detection>(&d, 1), kAllVisible);
  }
  const auto oa = a.obstacles(2.0)[0], ob = b.obstacles(2.0)[0];
  EXPECT_EQ(oa.x, ob.x);
  EXPECT_EQ(oa.vx, ob.vx);
  // Q(t_o) adds q·t_o³/3 to each position variance (K2).
  const double q = with.accel_noise * with.accel_noise, to = 1.0;
  EXPECT_NEAR(ob.cov_xx - oa.cov_xx, q * to * to * to / 3.0, 1e-12);
  EXPECT_NEAR(ob.cov_yy - oa.cov_yy, q * to * to * to / 3.0, 1e-12);
  EXPECT_NEAR(ob.cov_xy, oa.cov_xy, 1e-15);
  // Both satisfy the obstacle contract of M_r.
  validate_obstacles(a.obstacles(2.0));
  validate_obstacles(b.obstacles(2.0));
}

TEST(Tracker, ReplaceRuleRemovesUndetectedVisibleTrack) {
  Tracker tracker;
  const Detection d{2.0, 0.0};
  tracker.update(0.0, std::span<const Detection>(&d, 1), in_fov);
  ASSERT_EQ(tracker.size(), 1u);
  tracker.update(kFrame, {}, in_fov);  // 1st missed frame
  EXPECT_EQ(tracker.size(), 1u);
  EXPECT_EQ(tracker.tracks()[0].missed_frames, 1);
  tracker.update(2 * kFrame, {}, in_fov);  // 2nd: removed
  EXPECT_EQ(tracker.size(), 0u);
  EXPECT_TRUE(tracker.obstacles(2 * kFrame).empty());
}

TEST(Tracker, ReplaceRuleNeedsConsecutiveFrames) {
  Tracker tracker;
  const Detection d{2.0, 0.0};
  tracker.update(0.0, std::span<const Detection>(&d, 1), in_fov);
  tracker.update(kFrame, {}, in_fov);               // missed, visible
  tracker.update(2 * kFrame, {}, kNothingVisible);  // occluded: count restarts
  tracker.update(3 * kFrame, {}, in_fov);           // missed, visible
  EXPECT_EQ(tracker.size(), 1u);
  tracker.update(4 * kFrame, {}, in_fov);
  EXPECT_EQ(tracker.size(), 0u);
  // A detection in between also restarts the count.
  tracker.update(5 * kFrame, std::span<const Detection>(&d, 1), in_fov);
  tracker.update(6 * kFrame, {}, in_fov);
  tracker.update(7 * kFrame, std::span<const Detection>(&d, 1), in_fov);
  tracker.update(8 * kFrame, {}, in_fov);
  EXPECT_EQ(tracker.size(), 1u);
}

TEST(Tracker, TrackAtFovEdgeIsNotRemoved) {
  const double half = 87.0 / 2.0 * std::numbers::pi / 180.0;
  // Positions at 3 m range: on the edge, just inside (0.1 m < radius 0.3 m),
  // just outside, and well inside (0.8 m from the edge).
  struct Case {
    double inside_m;
    bool removed;
  };
  for (const Case c : {Case{0.0, false}, Case{0.1, false}, Case{-0.1, false}, Case{0.8, true}}) {
    SCOPED_TRACE("inside by " + std::to_string(c.inside_m) + " m");
    // Point at range 3 m whose distance to the edge ray is inside_m.
    const double angle = half - std::asin(c.inside_m / 3.0);
    const Detection d{3.0 * std::cos(angle), 3.0 * std::sin(angle)};
    Tracker tracker;
    tracker.update(0.0, std::span<const Detection>(&d, 1), in_fov);
    for (int k = 1; k <= 10; ++k) tracker.update(k * kFrame, {}, in_fov);
    EXPECT_EQ(tracker.size(), c.removed ? 0u : 1u);
  }
  // With no margin at all the point just inside is removed.
  TrackerParams p;
  p.max_visibility_margin = 0.0;
  Tracker tracker(p);
  const double angle = half - std::asin(0.1 / 3.0);
  const Detection d{3.0 * std::cos(angle), 3.0 * std::sin(angle)};
  tracker.update(0.0, std::span<const Detection>(&d, 1), in_fov);
  tracker.update(kFrame, {}, in_fov);
  tracker.update(2 * kFrame, {}, in_fov);
  EXPECT_EQ(tracker.size(), 0u);
}

TEST(Tracker, EmptyPredicateNeverRemoves) {
  Tracker tracker;
  const Detection d{2.0, 0.0};
  tracker.update(0.0, std::span<const Detection>(&d, 1), nullptr);
  for (int k = 1; k <= 20; ++k) tracker.update(k * kFrame, {}, VisibilityPredicate{});
  EXPECT_EQ(tracker.size(), 1u);
}

TEST(Tracker, TracksOlderThanMaxAgeAreDropped) {
  Tracker tracker;
  const Detection d{10.0, 0.0};
  tracker.update(1.0, std::span<const Detection>(&d, 1), kNothingVisible);
  tracker.predict_to(5.9);
  EXPECT_EQ(tracker.size(), 1u);
  EXPECT_EQ(tracker.obstacles(6.0).size(), 1u);   // age exactly max_age: kept
  EXPECT_EQ(tracker.obstacles(6.01).size(), 0u);  // left out of the report
  EXPECT_EQ(tracker.size(), 1u);
  tracker.update(6.05, {}, kNothingVisible);
  EXPECT_EQ(tracker.size(), 0u);
}

TEST(Tracker, NewPedestrianStartsNewTrackAndSplitDetectionsDoNot) {
  Tracker tracker;
  const Detection d1[1] = {{1.0, 1.0}};
  tracker.update(0.0, d1, kAllVisible);
  // A second body 3 m away, and a split detection 0.2 m from the new one.
  const Detection d2[3] = {{1.0, 1.0}, {4.0, 1.0}, {4.2, 1.0}};
  tracker.update(kFrame, d2, kAllVisible);
  ASSERT_EQ(tracker.size(), 2u);
  EXPECT_EQ(tracker.tracks()[0].id, 0u);
  EXPECT_EQ(tracker.tracks()[1].id, 1u);
  const auto ids = tracker.detection_track_ids();
  EXPECT_EQ(ids[0], 0u);
  EXPECT_EQ(ids[1], 1u);
  EXPECT_EQ(ids[2], kNoTrack);
  // A detection far outside the gate replaces the track in view: new id.
  const Detection d3[2] = {{1.0, 1.0}, {5.5, 1.0}};
  tracker.update(2 * kFrame, d3, kAllVisible);
  tracker.update(3 * kFrame, d3, kAllVisible);
  EXPECT_EQ(tracker.size(), 2u);
  EXPECT_EQ(tracker.tracks()[0].id, 0u);
  EXPECT_EQ(tracker.tracks()[1].id, 2u);
}

TEST(Tracker, ReversingPedestrianKeepsIdAndFollows) {
  std::mt19937 rng(3);
  Tracker tracker;
  for (int k = 0; k <= 180; ++k) {
    const double t = k * kFrame;
    const double x = t < 3.0 ? 1.2 * t : 3.6 - 1.2 * (t - 3.0);
    const Detection d = detect(x, 0.0, rng);
    tracker.update(t, std::span<const Detection>(&d, 1), kAllVisible);
    ASSERT_EQ(tracker.size(), 1u);
    ASSERT_EQ(tracker.detection_track_ids()[0], 0u) << t;
  }
  EXPECT_NEAR(tracker.obstacles(6.0)[0].vx, -1.2, 0.2);
}

// K8's misreported detector: detections with σ = √(0.05² + 0.15²) m (the
// simulator's detection_noise:moderate) that report R = kSigma² I = 0.05² I.
class MisreportedDetector {
 public:
  explicit MisreportedDetector(unsigned seed) : rng_(seed) {}
  Detection operator()(double x, double y) {
    Detection d;
    d.x = x + noise_(rng_);
    d.y = y + noise_(rng_);
    d.cov_xx = d.cov_yy = kSigma * kSigma;
    return d;
  }

 private:
  std::mt19937 rng_;
  std::normal_distribution<double> noise_{0.0, std::hypot(0.05, 0.15)};
};

// K8: a walker seen by the misreported detector. Returns the RMS velocity
// error over [2 s, 6 s] across `seeds` walks; *ratio: the mean r̂ at 6 s.
double misreported_walker_velocity_rms(const TrackerParams& params, int seeds, double* ratio) {
  const Walker w{-1.0, 2.0, 1.2 * std::cos(0.3), 1.2 * std::sin(0.3)};
  double sum_err2 = 0.0, sum_ratio = 0.0;
  int n = 0;
  for (int seed = 0; seed < seeds; ++seed) {
    MisreportedDetector noisy(100 + seed);
    Tracker tracker(params);
    for (int k = 0; k <= 180; ++k) {
      const double t = k * kFrame;
      const Detection d = noisy(w.x(t), w.y(t));
      tracker.update(t, std::span<const Detection>(&d, 1), kAllVisible);
      if (t < 2.0) continue;
      const auto obs = tracker.obstacles(t);
      EXPECT_EQ(obs.size(), 1u);
      if (obs.empty()) return INFINITY;
      sum_err2 += std::pow(obs[0].vx - w.vx, 2) + std::pow(obs[0].vy - w.vy, 2);
      ++n;
    }
    sum_ratio += tracker.tracks()[0].noise_ratio;
  }
  *ratio = sum_ratio / seeds;
  return std::sqrt(sum_err2 / n);
}

TEST(Tracker, NoiseAdaptationLowersVelocityErrorUnderMisreportedNoise) {
  TrackerParams off;
  off.noise_adaptation_rate = 0.0;
  double ratio_off = 0.0, ratio_on = 0.0;
  const double rms_off = misreported_walker_velocity_rms(off, 20, &ratio_off);
  const double rms_on = misreported_walker_velocity_rms(TrackerParams{}, 20, &ratio_on);
  EXPECT_EQ(ratio_off, 1.0);  // off: r̂ stays at its initial value
  // The actual variance is (0.05² + 0.15²) / 0.05² = 10 times R; r̂ finds
  // it to within its spread (std ≈ 0.2·10 per track).
  EXPECT_GT(ratio_on, 8.0);
  EXPECT_LT(ratio_on, 12.0);
  // Filter gains for the right R: the velocity error falls by more than a
  // third (measured: 0.20 → 0.09 m/s RMS).
  EXPECT_LT(rms_on, 0.65 * rms_off) << rms_on << " vs " << rms_off;
}

TEST(Tracker, NoiseAdaptationCarriesOverToNewTracks) {
  // A walker under the misreported noise for 3 s, then a second one is born:
  // it starts from the tracker-wide r̂, with s·R as its position covariance.
  MisreportedDetector noisy(7);
  Tracker tracker;
  EXPECT_EQ(tracker.shared_noise_ratio(), 1.0);
  for (int k = 0; k <= 90; ++k) {
    const Detection d = noisy(1.2 * k * kFrame, 0.0);
    tracker.update(k * kFrame, std::span<const Detection>(&d, 1), kAllVisible);
  }
  const double shared = tracker.shared_noise_ratio();
  EXPECT_GT(shared, TrackerParams{}.noise_scale_threshold);
  const Detection d[2] = {noisy(1.2 * 91 * kFrame, 0.0), noisy(2.0, 4.0)};
  tracker.update(91 * kFrame, d, kAllVisible);
  ASSERT_EQ(tracker.size(), 2u);
  const TrackState& born = tracker.tracks()[1];
  EXPECT_GT(born.noise_scale, TrackerParams{}.noise_scale_threshold);
  EXPECT_EQ(born.noise_ratio, born.noise_scale);
  EXPECT_EQ(born.cov[0], kSigma * kSigma * born.noise_scale);
  tracker.reset();
  EXPECT_EQ(tracker.shared_noise_ratio(), 1.0);
  // Off: no shared estimate, new tracks take R as it is.
  TrackerParams off;
  off.noise_adaptation_rate = 0.0;
  Tracker unadapted(off);
  for (int k = 0; k <= 90; ++k) {
    const Detection e = noisy(1.2 * k * kFrame, 0.0);
    unadapted.update(k * kFrame, std::span<const Detection>(&e, 1), kAllVisible);
  }
  EXPECT_EQ(unadapted.shared_noise_ratio(), 1.0);
  EXPECT_EQ(unadapted.tracks()[0].noise_scale, 1.0);
}

// K8: RMS velocity error over the first second of a walker born at 3 s
// under the misreported noise, in a tracker that saw (`warm`) or did not
// see another such walker during those 3 s.
double newborn_velocity_rms(bool warm, int seeds) {
  const Walker w{2.0, 4.0, -1.2, 0.3};
  double sum_err2 = 0.0;
  int n = 0;
  for (int seed = 0; seed < seeds; ++seed) {
    MisreportedDetector noisy(500 + seed);
    Tracker tracker;
    for (int k = 0; k <= 120; ++k) {
      const double t = k * kFrame;
      std::vector<Detection> d;
      if (warm) d.push_back(noisy(1.2 * t - 6.0, -3.0));
      if (k >= 90) d.push_back(noisy(w.x(t - 3.0), w.y(t - 3.0)));
      tracker.update(t, d, kAllVisible);
      if (k < 92) continue;  // from the third detection of the newborn
      const auto obs = tracker.obstacles(t);
      const auto& o = obs.back();
      sum_err2 += std::pow(o.vx - w.vx, 2) + std::pow(o.vy - w.vy, 2);
      ++n;
    }
  }
  return std::sqrt(sum_err2 / n);
}

TEST(Tracker, NoiseAdaptationHelpsTracksBornUnderANoisyDetector) {
  const double cold = newborn_velocity_rms(false, 40), warm = newborn_velocity_rms(true, 40);
  // Started from the tracker-wide r̂ (K8), the newborn weighs its first
  // detections right (measured: 0.57 against 0.96 m/s RMS, the latter
  // mostly velocity swings from trusting 0.16 m noise as 0.05 m).
  EXPECT_LT(warm, 0.8 * cold) << warm << " vs " << cold;
}

// K8: streams whose noise is what their covariance says: r̂ stays below the
// threshold, so s = 1 exactly and every state is the unadapted filter's.
void expect_bit_identical_to_unadapted(const std::function<std::vector<Detection>(int)>& frame,
                                       int frames, const VisibilityPredicate& visible) {
  TrackerParams off;
  off.noise_adaptation_rate = 0.0;
  Tracker on_tracker, off_tracker(off);
  double max_ratio = 0.0;
  for (int k = 0; k < frames; ++k) {
    const double t = k * kFrame;
    const std::vector<Detection> d = frame(k);
    on_tracker.update(t, d, visible);
    off_tracker.update(t, d, visible);
    ASSERT_EQ(on_tracker.size(), off_tracker.size()) << t;
    for (std::size_t i = 0; i < on_tracker.size(); ++i) {
      const TrackState &a = on_tracker.tracks()[i], &b = off_tracker.tracks()[i];
      ASSERT_EQ(a.noise_scale, 1.0) << t;
      ASSERT_EQ(a.id, b.id);
      ASSERT_EQ(a.state, b.state) << t;  // bit for bit
      ASSERT_EQ(a.cov, b.cov) << t;
      max_ratio = std::max(max_ratio, a.noise_ratio);
    }
  }
  EXPECT_GT(max_ratio, 1.0);  // the estimate moved, below the threshold
  EXPECT_LT(max_ratio, TrackerParams{}.noise_scale_threshold);
  EXPECT_LT(on_tracker.shared_noise_ratio(), TrackerParams{}.noise_scale_threshold);
}

TEST(Tracker, NoiseAdaptationKeepsScaleOneWhenCovarianceIsRight) {
  for (int seed = 0; seed < 20; ++seed) {
    std::mt19937 rng(seed);
    // A reversing walker (the manoeuvre does not count as noise) …
    expect_bit_identical_to_unadapted(
        [&](int k) {
          const double t = k * kFrame;
          const double x = t < 3.0 ? 1.2 * t : 3.6 - 1.2 * (t - 3.0);
          return std::vector<Detection>{detect(x, 0.0, rng)};
        },
        180, kAllVisible);
    // … and five walkers with gaps in a field of view.
    expect_bit_identical_to_unadapted(
        [&](int k) {
          const double t = k * kFrame;
          std::vector<Detection> d;
          for (int p = 0; p < 5; ++p) {
            if ((k + p) % 7 == 0) continue;
            d.push_back(detect(p * 1.5 + 0.8 * t, std::sin(p + t), rng));
          }
          return d;
        },
        120, in_fov);
  }
}

TEST(Tracker, DeterministicOnTheSameStream) {
  auto run = [] {
    std::mt19937 rng(9);
    Tracker tracker;
    std::vector<RecognizedObstacle> out;
    for (int k = 0; k < 120; ++k) {
      const double t = k * kFrame;
      std::vector<Detection> d;
      for (int p = 0; p < 5; ++p) {
        if ((k + p) % 7 == 0) continue;
        d.push_back(detect(p * 1.5 + 0.8 * t, std::sin(p + t), rng));
      }
      tracker.update(t, d, in_fov);
      for (const auto& o : tracker.obstacles(t)) out.push_back(o);
    }
    return out;
  };
  const auto a = run(), b = run();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].x, b[k].x);
    EXPECT_EQ(a[k].vy, b[k].vy);
    EXPECT_EQ(a[k].cov_xy, b[k].cov_xy);
  }
}

TEST(Tracker, SteadyStateDoesNotAllocate) {
  Tracker tracker;
  std::mt19937 rng(4);
  const VisibilityPredicate visible = in_fov;
  std::vector<Detection> d(8);
  auto fill = [&](double t) {
    for (int p = 0; p < 8; ++p) d[p] = detect(1.0 + 0.5 * p, -2.0 + 0.6 * p + 0.3 * t, rng);
  };
  for (int k = 0; k < 10; ++k) {
    fill(k * kFrame);
    tracker.update(k * kFrame, d, visible);
  }
  ASSERT_EQ(tracker.size(), 8u);
  const long before = test::allocation_count();
  for (int k = 10; k < 40; ++k) {
    fill(k * kFrame);
    tracker.update(k * kFrame, d, visible);
    ASSERT_EQ(tracker.obstacles(k * kFrame).size(), 8u);
  }
  EXPECT_EQ(test::allocation_count() - before, 0);
}

TEST(Tracker, BadInputsThrowNamingTheField) {
  Tracker tracker;
  Detection d[2] = {{1.0, 1.0}, {2.0, 2.0}};
  d[1].x = std::nan("");
  expect_throws_naming([&] { tracker.update(0.0, d, kAllVisible); }, "detections[1].x");
  EXPECT_EQ(tracker.size(), 0u);  // nothing changed
  d[1] = {2.0, 2.0};
  d[0].cov_xx = -1.0;
  expect_throws_naming([&] { tracker.update(0.0, d, kAllVisible); }, "detections[0].cov_xx");
  d[0] = {1.0, 1.0};
  d[0].cov_yy = 0.0;
  expect_throws_naming([&] { tracker.update(0.0, d, kAllVisible); }, "detections[0].cov_yy");
  d[0] = {1.0, 1.0};
  d[0].cov_xy = 0.0025;  // = sqrt(cov_xx·cov_yy): singular
  expect_throws_naming([&] { tracker.update(0.0, d, kAllVisible); }, "detections[0].cov_xy");
  d[0] = {1.0, 1.0};
  d[0].radius = -0.1;
  expect_throws_naming([&] { tracker.update(0.0, d, kAllVisible); }, "detections[0].radius");
  d[0] = {1.0, INFINITY};
  expect_throws_naming([&] { tracker.update(0.0, d, kAllVisible); }, "detections[0].y");

  d[0] = {1.0, 1.0};
  tracker.update(1.0, d, kAllVisible);
  expect_throws_naming([&] { tracker.update(0.5, d, kAllVisible); }, "Tracker.time");
  expect_throws_naming([&] { tracker.predict_to(std::nan("")); }, "Tracker.time");
  expect_throws_naming([&] { tracker.obstacles(0.9); }, "Tracker.now");

  TrackerParams p;
  p.accel_noise = -1.0;
  expect_throws_naming([&] { Tracker t(p); }, "TrackerParams.accel_noise");
  p = {};
  p.initial_velocity_sigma = 0.0;
  expect_throws_naming([&] { p.validate(); }, "TrackerParams.initial_velocity_sigma");
  p = {};
  p.gate_distance = std::nan("");
  expect_throws_naming([&] { p.validate(); }, "TrackerParams.gate_distance");
  p = {};
  p.gate_sigmas = -3.0;
  expect_throws_naming([&] { p.validate(); }, "TrackerParams.gate_sigmas");
  p = {};
  p.missed_frames_to_remove = 0;
  expect_throws_naming([&] { p.validate(); }, "TrackerParams.missed_frames_to_remove");
  p = {};
  p.max_age = 0.0;
  expect_throws_naming([&] { p.validate(); }, "TrackerParams.max_age");
  p = {};
  p.min_separation = -1.0;
  expect_throws_naming([&] { p.validate(); }, "TrackerParams.min_separation");
  p = {};
  p.visibility_margin_sigmas = INFINITY;
  expect_throws_naming([&] { p.validate(); }, "TrackerParams.visibility_margin_sigmas");
  p = {};
  p.max_visibility_margin = -0.5;
  expect_throws_naming([&] { p.validate(); }, "TrackerParams.max_visibility_margin");
  p = {};
  p.noise_adaptation_rate = 1.0;
  expect_throws_naming([&] { p.validate(); }, "TrackerParams.noise_adaptation_rate");
  p.noise_adaptation_rate = -0.1;
  expect_throws_naming([&] { p.validate(); }, "TrackerParams.noise_adaptation_rate");
  p.noise_adaptation_rate = std::nan("");
  expect_throws_naming([&] { p.validate(); }, "TrackerParams.noise_adaptation_rate");
  p = {};
  p.noise_scale_threshold = 0.5;
  expect_throws_naming([&] { p.validate(); }, "TrackerParams.noise_scale_threshold");
  p = {};
  p.noise_max_scale = INFINITY;
  expect_throws_naming([&] { p.validate(); }, "TrackerParams.noise_max_scale");
  p = {};
  p.noise_max_scale = 0.5 * p.noise_scale_threshold;  // below the threshold: names both
  expect_throws_naming([&] { p.validate(); }, "TrackerParams.noise_max_scale");
  expect_throws_naming([&] { p.validate(); }, "TrackerParams.noise_scale_threshold");
  p = {};
  p.noise_max_span = 0.0;
  expect_throws_naming([&] { p.validate(); }, "TrackerParams.noise_max_span");
  p = {};
  p.velocity_shrinkage_sigmas = -1.0;
  expect_throws_naming([&] { p.validate(); }, "TrackerParams.velocity_shrinkage_sigmas");
  p.velocity_shrinkage_sigmas = std::nan("");
  expect_throws_naming([&] { p.validate(); }, "TrackerParams.velocity_shrinkage_sigmas");
}

// (K9) A track of two detections has a velocity made of their noise
// (σ ≈ 1.2 m/s per axis); extrapolated for 3 s it puts a standing person
// metres from where the camera saw them. With the shrinkage the report
// stays near the last detection.
TEST(Tracker, VelocityShrinkageHoldsAYoungTrackNearWhereItWasSeen) {
  TrackerParams off, on;
  off.velocity_shrinkage_sigmas = 0.0;
  on.velocity_shrinkage_sigmas = 2.0;
  const int seeds = 40;
  double err_off = 0.0, err_on = 0.0;
  for (int seed = 0; seed < seeds; ++seed) {
    std::mt19937 rng(seed);
    Tracker a(off), b(on);
    for (int k = 0; k < 2; ++k) {
      const Detection d = detect(2.0, 1.0, rng);
      a.update(k * kFrame, std::span<const Detection>(&d, 1), kNothingVisible);
      b.update(k * kFrame, std::span<const Detection>(&d, 1), kNothingVisible);
    }
    const double t = kFrame + 3.0;
    const auto oa = a.obstacles(t)[0], ob = b.obstacles(t)[0];
    err_off += std::hypot(oa.x - 2.0, oa.y - 1.0) / seeds;
    err_on += std::hypot(ob.x - 2.0, ob.y - 1.0) / seeds;
    // The filter is the same; only the report differs, and not its covariance.
    EXPECT_EQ(a.tracks()[0].state, b.tracks()[0].state);
    EXPECT_EQ(oa.cov_xx, ob.cov_xx);
    // The reported position is the extrapolation of the reported velocity.
    EXPECT_NEAR(ob.x, b.tracks()[0].state[0] + ob.vx * 3.0, 1e-12);
    EXPECT_NEAR(ob.y, b.tracks()[0].state[1] + ob.vy * 3.0, 1e-12);
    EXPECT_LE(std::hypot(ob.vx, ob.vy), std::hypot(oa.vx, oa.vy));
  }
  EXPECT_GT(err_off, 2.0);  // metres off after 3 s without the shrinkage
  EXPECT_LT(err_on, 0.35 * err_off);
}

// (K9) A walker tracked for 1 s (σ ≈ 0.1 m/s) keeps its velocity: the
// shrinkage s = |v|²/(|v|² + k²σ²) is above 0.97; k = 0 reports the
// filter's velocity bit for bit.
TEST(Tracker, VelocityShrinkageKeepsAWellTrackedWalker) {
  const Walker w{-1.0, 2.0, 1.2 * std::cos(0.3), 1.2 * std::sin(0.3)};
  TrackerParams off, on;
  off.velocity_shrinkage_sigmas = 0.0;
  on.velocity_shrinkage_sigmas = 2.0;
  for (int seed = 0; seed < 20; ++seed) {
    std::mt19937 rng(seed);
    Tracker a(off), b(on);
    for (int k = 0; k <= 30; ++k) {
      const double t = k * kFrame;
      const Detection d = detect(w.x(t), w.y(t), rng);
      a.update(t, std::span<const Detection>(&d, 1), kAllVisible);
      b.update(t, std::span<const Detection>(&d, 1), kAllVisible);
    }
    const auto oa = a.obstacles(1.5)[0], ob = b.obstacles(1.5)[0];
    EXPECT_EQ(oa.vx, a.tracks()[0].state[2]);
    EXPECT_EQ(oa.vy, a.tracks()[0].state[3]);
    const double ratio = std::hypot(ob.vx, ob.vy) / std::hypot(oa.vx, oa.vy);
    EXPECT_GT(ratio, 0.97) << "seed " << seed;
    EXPECT_LE(ratio, 1.0) << "seed " << seed;
    EXPECT_NEAR(std::atan2(ob.vy, ob.vx), std::atan2(oa.vy, oa.vx), 1e-12);
  }
}

}  // namespace
}  // namespace spot
