// spot/tracker.hpp — tracker of recognized dynamic obstacles (SPEC 3.1 Tracks,
// docs/model.md K1–K8): a constant-velocity Kalman filter per obstacle fed
// with detected centroids, gated greedy global-nearest-neighbour association,
// the paper's replace rule (a track predicted inside the visible region but
// not detected for 2 frames is removed), age-based dropping, and a
// measurement noise R scaled up per track when its detections scatter more
// than R says (K8). Its output,
// RecognizedObstacle (spot/belief.hpp), feeds M_r (B4) and U_r.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "spot/belief.hpp"
#include "spot/export.hpp"

namespace spot SPOT_API {

// Tracker parameters. validate() throws spot::InvalidArgument naming the field.
struct TrackerParams {
  // √q in m/s^1.5: q = accel_noise² (m²/s³) is the power spectral density of
  // the white acceleration of the constant-velocity model (K2); over Δt the
  // velocity variance grows by q·Δt (0.15 → σ 0.15 m/s after 1 s). Not
  // BeliefParams::sigma_a (10 m²/s², the belief's growth ½σ_a t_o² of B4):
  // as process noise (accel_noise ≈ 2) a 0.05 m / 30 Hz detection stream
  // gives a velocity error of ~0.44 m/s RMS. 0.15 gives ~0.06 m/s RMS after
  // 1 s for a steady walker and follows a 1.2 m/s reversal to within 0.3 m/s
  // in ~0.6 s (0.05: 0.04 m/s, 1.0 s). Finite in [0, 1e3].
  double accel_noise = 0.15;
  // m/s: standard deviation of the (unknown, zero-mean) velocity of a new
  // track, per axis (K6). Finite in (0, 1e3].
  double initial_velocity_sigma = 1.5;
  // Gate (K3). A detection can update a track when its distance to the
  // track's predicted position is <= gate_distance (m), or its Mahalanobis
  // distance under the innovation covariance S = P⁻_pos + R is <=
  // gate_sigmas. The Euclidean part tolerates manoeuvres the Gaussian model
  // does not (a reversal leaves ~0.45 m residuals); the Mahalanobis part
  // widens the gate for tracks long unobserved. Both finite >= 0.
  double gate_distance = 1.0;
  double gate_sigmas = 3.0;
  // Replace rule (K5): consecutive frames in which a track is predicted
  // inside the visible region (with margin) but not detected before it is
  // removed. [1, 1000].
  int missed_frames_to_remove = 2;
  // s: t_o,max; a track whose last detection is older is dropped. > 0.
  double max_age = 5.0;
  // m: a detection no track took starts a new track only if it is farther
  // than this from every track (a split detection of one body does not spawn
  // a second track). Finite >= 0.
  double min_separation = 0.4;
  // Visibility margin (K5): the predicted position counts as inside the
  // visible region only if the centre and 8 points on a circle of radius
  // min(radius + visibility_margin_sigmas·σ_max, max_visibility_margin)
  // around it are all visible (σ_max: largest std of the predicted
  // position). Both finite >= 0.
  double visibility_margin_sigmas = 1.0;
  double max_visibility_margin = 1.0;  // m
  // false (default): obstacles() reports P_o without the process noise
  // accumulated since the last detection (K7), because M_r adds ½σ_a t_o² I
  // for that (B4); true: the full Kalman prediction.
  bool report_process_noise = false;
  // Measurement-noise adaptation (K8). Per track, r̂ (initially 1) is an
  // exponentially weighted mean, weight noise_adaptation_rate per detection,
  // of min(c/2, 5 r̂), where c = dᵀ C⁻¹ d is the normalised residual of each
  // detection between the two around it: d = z₁ − a z₀ − b z₂,
  // a = (t₂−t₁)/(t₂−t₀), b = 1 − a, C = R₁ + a² R₀ + b² R₂. r̂ estimates the
  // ratio of the detections' actual variance to their reported R (1 when R
  // is right: c ~ χ²₂), blind to constant-velocity motion and to manoeuvres
  // (a 2.4 m/s velocity step at 30 Hz adds 0.04 m to d, once). When
  // r̂ > noise_scale_threshold the track's gate (K3) and update (K4) use s·R
  // with s = r̂ (r̂ <= noise_max_scale), else s = 1 exactly. The noise is
  // the detector's, not the body's: a tracker-wide r̂ runs the same
  // recursion over every track's triplets, and while it is above the
  // threshold a new track starts from it (r̂₀ = s₀ = it, initial position
  // covariance s₀·R; else r̂₀ = s₀ = 1), so a track born under a noisy
  // detector is adapted from its first detection.
  // 1/detection: the EWMA weight α (time constant ≈ 1/α detections: 0.05 →
  // 20 frames, 0.7 s at 30 Hz). 0: off, the filter of K1–K7 bit for bit.
  // In [0, 1).
  double noise_adaptation_rate = 0.05;
  // Ratio r̂ (actual / reported variance) above which R is scaled. Well
  // above r̂'s spread when R is right (mean 1, std ≈ 0.2 at α = 0.05 for
  // Gaussian noise; ≤ 3.1 in the simulator's nominal runs, whose centroids
  // jitter in bursts), so such tracks keep s = 1; the detection_noise
  // fault's σ 0.15 m on top of 0.05 m gives r̂ ≈ 10. Finite in [1, 1e6].
  double noise_scale_threshold = 5.0;
  // Largest r̂, so the largest scale s on R. Finite in
  // [noise_scale_threshold, 1e6].
  double noise_max_scale = 100.0;
  // s: a triplet of detections spanning t₂ − t₀ longer than this is not
  // used (an acceleration a adds a·(t₁−t₀)(t₂−t₁)/2 to d: 0.016 m at
  // 2 m/s² over 0.25 s). Finite in (0, 1e3].
  double noise_max_span = 0.25;
  // (K9) Velocity significance, k: obstacles() extrapolates and reports
  // the velocity v⁺ scaled by s = |v⁺|² / (|v⁺|² + k²σ²), σ² the variance
  // of v⁺ along itself (from P⁺). A track of two or three detections
  // (σ ≈ 1.2 m/s) is then predicted near where it was seen instead of
  // walking off at its noise-made velocity for up to max_age; a walker
  // tracked for 1 s (σ ≈ 0.1 m/s) keeps ~98 % of its speed. The filter
  // itself (K1–K8) is unchanged; 0 reports v⁺ bit for bit (K7). Finite in
  // [0, 1e3].
  double velocity_shrinkage_sigmas = 0.0;
  void validate() const;
};

// A detected obstacle: centroid and its measurement covariance R (m²).
// Preconditions (checked by Tracker::update): x, y finite with |·| <= 1e9;
// cov_xx, cov_yy in (0, 1e12]; cov_xy² < cov_xx·cov_yy (positive definite);
// radius finite in [0, 1e3].
struct Detection {
  double x = 0.0, y = 0.0;
  double cov_xx = 0.0025, cov_xy = 0.0, cov_yy = 0.0025;  // default: σ 0.05 m (SPEC 4)
  double radius = 0.3;  // m, footprint radius (from the detection's extent)
};

// Internal state of one track, for inspection.
struct TrackState {
  std::uint32_t id = 0;              // stable, unique, increasing in creation order
  std::array<double, 4> state{};     // posterior (x, y, vx, vy) at last_detection_time
  std::array<double, 16> cov{};      // posterior covariance, row-major, same order
  double last_detection_time = 0.0;  // s
  double radius = 0.3;               // m, radius of the last associated detection
  int missed_frames = 0;             // consecutive visible-but-undetected frames
  int detections = 0;                // detections associated so far
  // K8: the last two associated detections (oldest first) and their times
  // (s); the first `previous_count` entries are valid.
  std::array<Detection, 2> previous{};
  std::array<double, 2> previous_time{};
  int previous_count = 0;
  double noise_ratio = 1.0;  // r̂: estimated actual / reported variance of R
  double noise_scale = 1.0;  // s >= 1: the factor on R at the next update
};

// Returns true when world point (x, y) is in the visible region of the current
// frame (in FoV, in range, not occluded). An empty function means "no
// visibility information": the replace rule does not fire.
using VisibilityPredicate = std::function<bool(double x, double y)>;

// Id reported for a detection that neither updated nor started a track.
inline constexpr std::uint32_t kNoTrack = 0xffffffffu;

class Tracker {
 public:
  // Throws spot::InvalidArgument unless params.validate() passes. Reserves
  // room for `capacity` tracks and detections per frame: with no more than
  // that, update() and obstacles() do not allocate.
  explicit Tracker(const TrackerParams& params = {}, std::size_t capacity = 16);

  // Advances the tracker's clock to `time` (s) and drops the tracks whose
  // last detection is older than max_age. Throws spot::InvalidArgument if
  // `time` is not finite or is earlier than time().
  void predict_to(double time);

  // One frame at `time` (K1–K6, K8): predict_to(time); predict every track;
  // gate; associate greedily by increasing distance (ties: lower track id,
  // then lower detection index); Kalman update of the associated tracks,
  // then their measurement-noise scale (in detection order); replace rule for the others
  // (is_visible is called only for them, at 9 points each); new tracks for the remaining
  // detections. Throws spot::InvalidArgument naming detections[k].field for a bad detection (before
  // any change of state). Cost O(T·D log(T·D)) for T tracks and D detections.
  void update(double time, std::span<const Detection> detections,
              const VisibilityPredicate& is_visible);

  // The tracks at time `now` (>= time(), finite), in id order (K7):
  // position p̂ + v̂·t_o, velocity v̂, covariance P_o, age_s = t_o = now −
  // last detection, radius. Tracks with t_o > max_age are left out. The span
  // stays valid until the next call of a non-const member.
  std::span<const RecognizedObstacle> obstacles(double now);
  // Ids of the obstacles of the last obstacles() call, same order.
  std::span<const std::uint32_t> obstacle_ids() const { return obstacle_ids_; }
  // For each detection of the last update(): the id of the track it updated
  // or started, or kNoTrack.
  std::span<const std::uint32_t> detection_track_ids() const { return detection_ids_; }

  std::span<const TrackState> tracks() const { return tracks_; }
  // K8: the tracker-wide r̂ that new tracks start from (1 before any
  // triplet and after reset()).
  double shared_noise_ratio() const { return shared_noise_ratio_; }
  std::size_t size() const { return tracks_.size(); }
  // The clock: the latest time given to predict_to() / update() (−inf before).
  double time() const { return time_; }
  const TrackerParams& params() const { return params_; }
  // Removes every track, resets the clock and the tracker-wide r̂ (K8); ids
  // keep increasing.
  void reset();

 private:
  struct Prediction {
    std::array<double, 4> state;
    std::array<double, 16> cov;
  };
  struct Pair {
    double distance2;
    std::uint32_t track;      // index into tracks_
    std::uint32_t detection;  // index into the detections
  };

  TrackerParams params_;
  double time_;
  std::uint32_t next_id_ = 0;
  double shared_noise_ratio_ = 1.0;  // K8: r̂ over every track's triplets
  std::vector<TrackState> tracks_;
  std::vector<Prediction> predictions_;
  std::vector<Pair> pairs_;
  std::vector<std::uint8_t> track_taken_;
  std::vector<std::int32_t> detection_taken_;  // track index, or −1
  std::vector<std::uint32_t> detection_ids_;
  std::vector<std::uint8_t> remove_;
  std::vector<RecognizedObstacle> obstacles_;
  std::vector<std::uint32_t> obstacle_ids_;
};

}  // namespace SPOT_API
