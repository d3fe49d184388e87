// Tracker of recognized dynamic obstacles (include/spot/tracker.hpp,
// docs/model.md K1–K8): constant-velocity Kalman filter per track, gated
// greedy global-nearest-neighbour association, the replace rule with a
// visibility margin, track creation, age-based dropping and the adaptation
// of the measurement noise to what the detections show (K8).
#include "spot/tracker.hpp"

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "spot/error.hpp"

namespace spot {
namespace {

using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;
using Mat2 = Eigen::Matrix2d;
using Mat42 = Eigen::Matrix<double, 4, 2>;

Eigen::Map<Vec4> as_vec(std::array<double, 4>& a) { return Eigen::Map<Vec4>(a.data()); }
Eigen::Map<const Vec4> as_vec(const std::array<double, 4>& a) {
  return Eigen::Map<const Vec4>(a.data());
}
Eigen::Map<Mat4> as_mat(std::array<double, 16>& a) { return Eigen::Map<Mat4>(a.data()); }
Eigen::Map<const Mat4> as_mat(const std::array<double, 16>& a) {
  return Eigen::Map<const Mat4>(a.data());
}

// K1: F(Δt) = [[I, Δt·I], [0, I]] for the state (x, y, vx, vy).
Mat4 transition(double dt) {
  Mat4 f = Mat4::Identity();
  f(0, 2) = dt;
  f(1, 3) = dt;
  return f;
}

// K2: continuous white-acceleration noise of density q integrated over Δt:
// Q = q·[[Δt³/3·I, Δt²/2·I], [Δt²/2·I, Δt·I]]. Q(a) + F(a)Q(b)F(a)ᵀ = Q(a+b),
// so predicting in one step or several gives the same covariance.
Mat4 process_noise(double q, double dt) {
  Mat4 m = Mat4::Zero();
  const double a = q * dt * dt * dt / 3.0, b = q * dt * dt / 2.0, c = q * dt;
  m(0, 0) = m(1, 1) = a;
  m(0, 2) = m(2, 0) = m(1, 3) = m(3, 1) = b;
  m(2, 2) = m(3, 3) = c;
  return m;
}

Mat2 measurement_cov(const Detection& d) {
  Mat2 r;
  r << d.cov_xx, d.cov_xy, d.cov_xy, d.cov_yy;
  return r;
}

[[noreturn]] void bad_detection(std::size_t k, const char* field, const char* rule, double v) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "detections[%zu].%s: %s (got %g)", k, field, rule, v);
  throw InvalidArgument(buf);
}

void check_detections(std::span<const Detection> detections) {
  for (std::size_t k = 0; k < detections.size(); ++k) {
    const Detection& d = detections[k];
    const char* coord = "must be finite and in [-1e+09, 1e+09]";
    if (!std::isfinite(d.x) || std::abs(d.x) > 1e9) bad_detection(k, "x", coord, d.x);
    if (!std::isfinite(d.y) || std::abs(d.y) > 1e9) bad_detection(k, "y", coord, d.y);
    const char* var = "must be finite and in (0, 1e+12]";
    if (!std::isfinite(d.cov_xx) || !(d.cov_xx > 0) || d.cov_xx > 1e12) {
      bad_detection(k, "cov_xx", var, d.cov_xx);
    }
    if (!std::isfinite(d.cov_yy) || !(d.cov_yy > 0) || d.cov_yy > 1e12) {
      bad_detection(k, "cov_yy", var, d.cov_yy);
    }
    if (!std::isfinite(d.cov_xy) || !(d.cov_xy * d.cov_xy < d.cov_xx * d.cov_yy)) {
      bad_detection(k, "cov_xy", "must be finite with cov_xy^2 < cov_xx*cov_yy", d.cov_xy);
    }
    if (!std::isfinite(d.radius) || d.radius < 0 || d.radius > 1e3) {
      bad_detection(k, "radius", "must be finite and in [0, 1000]", d.radius);
    }
  }
}

// Largest eigenvalue of the symmetric 2×2 [[a, b], [b, c]].
double max_eigenvalue(double a, double b, double c) {
  const double mean = 0.5 * (a + c), half = 0.5 * (a - c);
  return mean + std::sqrt(half * half + b * b);
}

// K1, K2: the track's posterior predicted to `time` (constant velocity,
// white-noise acceleration of variance q).
void predict_track(const TrackState& track, double time, double q, std::array<double, 4>& state,
                   std::array<double, 16>& cov) {
  const double dt = time - track.last_detection_time;
  const Mat4 f = transition(dt);
  as_vec(state) = f * as_vec(track.state);
  as_mat(cov) = f * as_mat(track.cov) * f.transpose() + process_noise(q, dt);
}

// K3: whether detection d may be associated with the prediction (state,
// cov): within gate_distance (gate2 = its square), or within gate_sigmas
// (sigmas2 = its square) in the innovation's Mahalanobis distance under the
// track's scaled measurement noise noise_scale·R (K8). *d2: the squared
// Euclidean distance.
bool gated(const Detection& d, const std::array<double, 4>& state,
           const std::array<double, 16>& cov, double noise_scale, double gate2, double sigmas2,
           double* d2) {
  const double ex = d.x - state[0], ey = d.y - state[1];
  *d2 = ex * ex + ey * ey;
  if (*d2 <= gate2) return true;
  const Mat2 s = as_mat(cov).topLeftCorner<2, 2>() + measurement_cov(d) * noise_scale;
  const Eigen::Vector2d e(ex, ey);
  return e.dot(s.inverse() * e) <= sigmas2;
}

// K3: the gated pairs sorted by distance (ties: track, detection), then
// taken greedily: each track and each detection at most once. A template
// only so that it can take the Tracker's private Pair (distance2, track,
// detection).
template <class PairT>
void associate_greedy(std::vector<PairT>& pairs, std::size_t n_tracks, std::size_t n_det,
                      std::vector<std::uint8_t>& track_taken,
                      std::vector<std::int32_t>& detection_taken) {
  std::sort(pairs.begin(), pairs.end(), [](const PairT& a, const PairT& b) {
    if (a.distance2 != b.distance2) return a.distance2 < b.distance2;
    if (a.track != b.track) return a.track < b.track;
    return a.detection < b.detection;
  });
  track_taken.assign(n_tracks, 0);
  detection_taken.assign(n_det, -1);
  for (const PairT& pair : pairs) {
    if (track_taken[pair.track] || detection_taken[pair.detection] >= 0) continue;
    track_taken[pair.track] = 1;
    detection_taken[pair.detection] = static_cast<std::int32_t>(pair.track);
  }
}

// Removes the tracks flagged in `remove`, keeping the others in id order.
void remove_flagged(const std::vector<std::uint8_t>& remove, std::vector<TrackState>& tracks) {
  std::size_t w = 0;
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    if (!remove[t]) tracks[w++] = tracks[t];
  }
  tracks.resize(w);
}

// K4: the Kalman update (Joseph form) of `track` from its prediction
// (state, cov) with detection d at `time`, under R scaled by the track's
// noise_scale (K8; 1 exactly: the unscaled filter bit for bit).
void kalman_update(const std::array<double, 4>& state, const std::array<double, 16>& cov,
                   const Detection& d, double time, TrackState& track) {
  const Mat2 r = measurement_cov(d) * track.noise_scale;
  const Mat4 pm = as_mat(cov);
  const Mat2 s = pm.topLeftCorner<2, 2>() + r;
  const Mat42 k = pm.leftCols<2>() * s.inverse();
  const Eigen::Vector2d innovation(d.x - state[0], d.y - state[1]);
  as_vec(track.state) = as_vec(state) + k * innovation;
  Mat4 ikh = Mat4::Identity();
  ikh.leftCols<2>() -= k;
  Mat4 post = ikh * pm * ikh.transpose() + k * r * k.transpose();
  as_mat(track.cov) = 0.5 * (post + post.transpose());
  track.last_detection_time = time;
  track.radius = d.radius;
  track.missed_frames = 0;
  ++track.detections;
}

// K8: a normalised residual c/2 larger than this many times the current r̂
// counts as this much: one association error (a swap, a false positive
// taken) moves r̂ by at most α·(kOutlierClip − 1)·r̂, so only a sustained
// excess crosses noise_scale_threshold. For the Exp(1) law of c/2 with R
// right, 0.7 % of samples are clipped (e⁻⁵) and r̂'s mean drops by 0.7 %.
constexpr double kOutlierClip = 5.0;

// K8: appends detection d at `time` to the track's last two detections.
void remember_detection(const Detection& d, double time, TrackState& track) {
  if (track.previous_count == 2) {
    track.previous[0] = track.previous[1];
    track.previous_time[0] = track.previous_time[1];
    track.previous_count = 1;
  }
  track.previous[static_cast<std::size_t>(track.previous_count)] = d;
  track.previous_time[static_cast<std::size_t>(track.previous_count)] = time;
  ++track.previous_count;
}

// K8: the normalised residual c/2 = ½ dᵀ C⁻¹ d of the middle one of the
// detections z₀, z₁ (the track's last two) and z₂ = d at `time`:
// d = z₁ − a z₀ − b z₂, a = (t₂−t₁)/(t₂−t₀), b = (t₁−t₀)/(t₂−t₀),
// C = R₁ + a² R₀ + b² R₂. Motion at constant velocity cancels exactly; the
// mean of c/2 is the ratio of the actual to the reported variance. A
// negative result: no triplet (fewer than two earlier detections, or a span
// t₂ − t₀ not in (0, max_span]).
double triplet_residual(const TrackState& track, const Detection& d, double time, double max_span) {
  if (track.previous_count < 2) return -1.0;
  const double t0 = track.previous_time[0], t1 = track.previous_time[1];
  const double span = time - t0;
  if (!(span > 0.0) || span > max_span) return -1.0;
  const double a = (time - t1) / span, b = (t1 - t0) / span;
  const Detection &z0 = track.previous[0], &z1 = track.previous[1];
  const Eigen::Vector2d e(z1.x - a * z0.x - b * d.x, z1.y - a * z0.y - b * d.y);
  const Mat2 c = measurement_cov(z1) + a * a * measurement_cov(z0) + b * b * measurement_cov(d);
  return 0.5 * e.dot(c.inverse() * e);
}

// K8: one step of r̂ ← r̂ + α (min(c/2, kOutlierClip·r̂) − r̂), clamped to
// noise_max_scale.
double ratio_step(double ratio, double residual, const TrackerParams& params) {
  const double sample = std::min(residual, kOutlierClip * ratio);
  return std::min(ratio + params.noise_adaptation_rate * (sample - ratio), params.noise_max_scale);
}

// K8: s = r̂ when r̂ > noise_scale_threshold, else 1 exactly.
double noise_scale_of(double ratio, const TrackerParams& params) {
  return ratio > params.noise_scale_threshold ? ratio : 1.0;
}

// K8: the track's r̂ and s, and the tracker-wide r̂ that new tracks start
// from (*shared_ratio), from the triplet ending at detection d. Runs after
// the update with d, so the gate and the update of a frame use one s.
// α = 0: off.
void adapt_measurement_noise(const Detection& d, double time, const TrackerParams& params,
                             TrackState& track, double* shared_ratio) {
  if (params.noise_adaptation_rate == 0.0) return;
  const double residual = triplet_residual(track, d, time, params.noise_max_span);
  if (residual >= 0.0) {
    track.noise_ratio = ratio_step(track.noise_ratio, residual, params);
    track.noise_scale = noise_scale_of(track.noise_ratio, params);
    *shared_ratio = ratio_step(*shared_ratio, residual, params);
  }
  remember_detection(d, time, track);
}

// K5: whether the predicted disk is visible: its centre and the eight
// points at the margin min(radius + visibility_margin_sigmas·σ,
// max_visibility_margin) around it (σ² the largest eigenvalue of the
// position covariance). is_visible must not be empty.
bool predicted_visible(const std::array<double, 4>& state, const std::array<double, 16>& cov,
                       double radius, const TrackerParams& params,
                       const VisibilityPredicate& is_visible) {
  const double px = state[0], py = state[1];
  const double sigma = std::sqrt(std::max(0.0, max_eigenvalue(cov[0], cov[1], cov[5])));
  const double margin =
      std::min(radius + params.visibility_margin_sigmas * sigma, params.max_visibility_margin);
  bool visible = is_visible(px, py);
  constexpr double kDiag = 0.70710678118654752;  // cos 45°
  constexpr double kDirX[8] = {1, kDiag, 0, -kDiag, -1, -kDiag, 0, kDiag};
  constexpr double kDirY[8] = {0, kDiag, 1, kDiag, 0, -kDiag, -1, -kDiag};
  for (int k = 0; k < 8 && visible && margin > 0; ++k) {
    visible = is_visible(px + margin * kDirX[k], py + margin * kDirY[k]);
  }
  return visible;
}

// K6: a new track at detection `det`, at rest, with the detection's
// position covariance and initial_velocity_sigma² on the velocity. K8: when
// the tracker-wide r̂ (shared_ratio) is above noise_scale_threshold, the
// track starts from it (r̂₀ = s₀ = shared_ratio, position covariance s₀·R);
// else from r̂₀ = 1, s₀ = 1.
TrackState new_track(const Detection& det, std::uint32_t id, double time, double shared_ratio,
                     const TrackerParams& params) {
  TrackState track;
  track.id = id;
  track.state = {det.x, det.y, 0.0, 0.0};
  track.cov.fill(0.0);
  const double v2 = params.initial_velocity_sigma * params.initial_velocity_sigma;
  if (params.noise_adaptation_rate != 0.0 && shared_ratio > params.noise_scale_threshold) {
    track.noise_ratio = shared_ratio;
    track.noise_scale = shared_ratio;
  }
  track.cov[0] = det.cov_xx * track.noise_scale;
  track.cov[1] = track.cov[4] = det.cov_xy * track.noise_scale;
  track.cov[5] = det.cov_yy * track.noise_scale;
  track.cov[10] = track.cov[15] = v2;
  track.last_detection_time = time;
  track.radius = det.radius;
  track.detections = 1;
  if (params.noise_adaptation_rate != 0.0) remember_detection(det, time, track);
  return track;
}

}  // namespace

void TrackerParams::validate() const {
  detail::require_range("TrackerParams", "accel_noise", accel_noise, 0.0, 1e3);
  detail::require_range("TrackerParams", "initial_velocity_sigma", initial_velocity_sigma, 0.0,
                        1e3);
  detail::require_positive("TrackerParams", "initial_velocity_sigma", initial_velocity_sigma);
  detail::require_non_negative("TrackerParams", "gate_distance", gate_distance);
  detail::require_non_negative("TrackerParams", "gate_sigmas", gate_sigmas);
  detail::require_range("TrackerParams", "missed_frames_to_remove", missed_frames_to_remove, 1.0,
                        1000.0);
  detail::require_positive("TrackerParams", "max_age", max_age);
  detail::require_non_negative("TrackerParams", "min_separation", min_separation);
  detail::require_non_negative("TrackerParams", "visibility_margin_sigmas",
                               visibility_margin_sigmas);
  detail::require_non_negative("TrackerParams", "max_visibility_margin", max_visibility_margin);
  if (!(noise_adaptation_rate >= 0.0 && noise_adaptation_rate < 1.0)) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "TrackerParams.noise_adaptation_rate: must be in [0, 1) (got %g)",
                  noise_adaptation_rate);
    throw InvalidArgument(buf);
  }
  detail::require_range("TrackerParams", "noise_scale_threshold", noise_scale_threshold, 1.0, 1e6);
  detail::require_range("TrackerParams", "noise_max_scale", noise_max_scale, 1.0, 1e6);
  if (noise_max_scale < noise_scale_threshold) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "TrackerParams.noise_max_scale: must be >= TrackerParams.noise_scale_threshold "
                  "%g (got %g)",
                  noise_scale_threshold, noise_max_scale);
    throw InvalidArgument(buf);
  }
  detail::require_range("TrackerParams", "velocity_shrinkage_sigmas", velocity_shrinkage_sigmas,
                        0.0, 1e3);
  detail::require_range("TrackerParams", "noise_max_span", noise_max_span, 0.0, 1e3);
  detail::require_positive("TrackerParams", "noise_max_span", noise_max_span);
}

Tracker::Tracker(const TrackerParams& params, std::size_t capacity)
    : params_(params), time_(-std::numeric_limits<double>::infinity()) {
  params_.validate();
  capacity = std::max<std::size_t>(capacity, 1);
  tracks_.reserve(capacity);
  predictions_.reserve(capacity);
  pairs_.reserve(capacity * capacity);
  track_taken_.reserve(capacity);
  detection_taken_.reserve(capacity);
  detection_ids_.reserve(capacity);
  remove_.reserve(capacity);
  obstacles_.reserve(capacity);
  obstacle_ids_.reserve(capacity);
}

void Tracker::reset() {
  tracks_.clear();
  obstacles_.clear();
  obstacle_ids_.clear();
  detection_ids_.clear();
  shared_noise_ratio_ = 1.0;
  time_ = -std::numeric_limits<double>::infinity();
}

void Tracker::predict_to(double time) {
  if (!std::isfinite(time) || time < time_) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "Tracker.time: must be finite and >= the tracker's time %g (got %g)", time_,
                  time);
    throw InvalidArgument(buf);
  }
  time_ = time;
  const double max_age = params_.max_age;
  std::erase_if(tracks_, [time, max_age](const TrackState& t) {
    return time - t.last_detection_time > max_age;
  });
}

void Tracker::update(double time, std::span<const Detection> detections,
                     const VisibilityPredicate& is_visible) {
  check_detections(detections);
  predict_to(time);
  const double q = params_.accel_noise * params_.accel_noise;
  const std::size_t n_tracks = tracks_.size(), n_det = detections.size();

  // K1, K2: prediction of every track to `time` from its posterior.
  predictions_.resize(n_tracks);
  for (std::size_t t = 0; t < n_tracks; ++t) {
    predict_track(tracks_[t], time, q, predictions_[t].state, predictions_[t].cov);
  }

  // K3: gated candidate pairs, sorted by distance (ties: track, detection).
  pairs_.clear();
  const double gate2 = params_.gate_distance * params_.gate_distance;
  const double sigmas2 = params_.gate_sigmas * params_.gate_sigmas;
  for (std::size_t t = 0; t < n_tracks; ++t) {
    const Prediction& p = predictions_[t];
    for (std::size_t d = 0; d < n_det; ++d) {
      double d2 = 0.0;
      if (gated(detections[d], p.state, p.cov, tracks_[t].noise_scale, gate2, sigmas2, &d2)) {
        pairs_.push_back({d2, static_cast<std::uint32_t>(t), static_cast<std::uint32_t>(d)});
      }
    }
  }
  associate_greedy(pairs_, n_tracks, n_det, track_taken_, detection_taken_);

  // K4: Kalman update (Joseph form) of the associated tracks; K8: their
  // measurement-noise scale from the new detection.
  for (std::size_t d = 0; d < n_det; ++d) {
    if (detection_taken_[d] < 0) continue;
    const std::size_t t = static_cast<std::size_t>(detection_taken_[d]);
    kalman_update(predictions_[t].state, predictions_[t].cov, detections[d], time, tracks_[t]);
    adapt_measurement_noise(detections[d], time, params_, tracks_[t], &shared_noise_ratio_);
  }

  // K5: replace rule for the tracks no detection updated.
  remove_.assign(n_tracks, 0);
  for (std::size_t t = 0; t < n_tracks; ++t) {
    if (track_taken_[t]) continue;
    TrackState& track = tracks_[t];
    const bool visible = is_visible && predicted_visible(predictions_[t].state, predictions_[t].cov,
                                                         track.radius, params_, is_visible);
    if (visible) {
      if (++track.missed_frames >= params_.missed_frames_to_remove) remove_[t] = 1;
    } else {
      track.missed_frames = 0;  // no evidence this frame: the count restarts
    }
  }

  // K6: new tracks for detections no track took, unless one is near.
  detection_ids_.assign(n_det, kNoTrack);
  for (std::size_t d = 0; d < n_det; ++d) {
    if (detection_taken_[d] >= 0) {
      detection_ids_[d] = tracks_[static_cast<std::size_t>(detection_taken_[d])].id;
    }
  }
  const double sep2 = params_.min_separation * params_.min_separation;
  const std::size_t existing = n_tracks;
  for (std::size_t d = 0; d < n_det; ++d) {
    if (detection_taken_[d] >= 0) continue;
    const Detection& det = detections[d];
    bool near = false;
    for (std::size_t t = 0; t < tracks_.size() && !near; ++t) {
      if (t < existing && remove_[t]) continue;  // replaced: the detection takes its place
      // Current position: posterior if updated now, else the prediction.
      const bool fresh = t >= existing || track_taken_[t];
      const double tx = fresh ? tracks_[t].state[0] : predictions_[t].state[0];
      const double ty = fresh ? tracks_[t].state[1] : predictions_[t].state[1];
      near = (det.x - tx) * (det.x - tx) + (det.y - ty) * (det.y - ty) <= sep2;
    }
    if (near) continue;
    tracks_.push_back(new_track(det, next_id_++, time, shared_noise_ratio_, params_));
    remove_.push_back(0);
    detection_ids_[d] = tracks_.back().id;
  }

  remove_flagged(remove_, tracks_);
}

namespace {

// (K9) s = |v|² / (|v|² + k² σ²), σ² = vᵀ P_vv v / |v|² (the variance of
// the velocity estimate along itself); 1 when k = 0 or v = 0.
double velocity_shrinkage(const Vec4& x, const Mat4& cov, double k) {
  const double vx = x(2), vy = x(3);
  const double v2 = vx * vx + vy * vy;
  if (k == 0.0 || v2 == 0.0) return 1.0;
  const double along = (vx * vx * cov(2, 2) + 2.0 * vx * vy * cov(2, 3) + vy * vy * cov(3, 3)) / v2;
  return v2 / (v2 + k * k * std::max(0.0, along));
}

}  // namespace

std::span<const RecognizedObstacle> Tracker::obstacles(double now) {
  if (!std::isfinite(now) || now < time_) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "Tracker.now: must be finite and >= the tracker's time %g (got %g)", time_, now);
    throw InvalidArgument(buf);
  }
  const double q = params_.accel_noise * params_.accel_noise;
  obstacles_.clear();
  obstacle_ids_.clear();
  for (const TrackState& track : tracks_) {
    const double age = now - track.last_detection_time;
    if (age > params_.max_age) continue;
    // K7: p̂ = F(t_o)·x⁺, P_o = [F(t_o) P⁺ F(t_o)ᵀ (+ Q(t_o))]_pos; K9: the
    // velocity shrunk by its significance before it is extrapolated.
    const Mat4 f = transition(age);
    Vec4 posterior = as_vec(track.state);
    const Mat4 cov = as_mat(track.cov);
    const double shrink = velocity_shrinkage(posterior, cov, params_.velocity_shrinkage_sigmas);
    posterior(2) *= shrink;
    posterior(3) *= shrink;
    const Vec4 x = f * posterior;
    Mat4 p = f * cov * f.transpose();
    if (params_.report_process_noise) p += process_noise(q, age);
    RecognizedObstacle o;
    o.x = x(0);
    o.y = x(1);
    o.vx = x(2);
    o.vy = x(3);
    o.cov_xx = p(0, 0);
    o.cov_xy = 0.5 * (p(0, 1) + p(1, 0));
    o.cov_yy = p(1, 1);
    o.age_s = age;
    o.radius = track.radius;
    obstacles_.push_back(o);
    obstacle_ids_.push_back(track.id);
  }
  return obstacles_;
}

}  // namespace spot
