// libFuzzer target: Planner::step (include/spot/planner.hpp) fed arbitrary
// sensor frames, states and times. Contract: step() returns an output whose
// numbers (trajectory control points, camera yaw target and command, sector
// value, ahead yaw, tracks and their urgency) are finite, or throws
// spot::InvalidArgument for out-of-contract input; never another exception,
// a crash, an out-of-bounds read of the depth buffer or undefined behaviour.
// After an InvalidArgument the input ends (the planner's state is then
// unspecified).
//
// Input format (read by Reader, tests/fuzz/fuzz_common.hpp: little endian,
// zeros past the end; "num" = Reader::num(): tag byte, then int16/100 or a
// special value NaN, ±inf, 1e300, 1e-300 or 8 raw bytes):
//   u8 flags: bits 0-1 camera policy (0, 3 sector_urgency; 1 trajectory_ahead;
//             2 external), bit 2 urgency_update_period 0.2 s (else 0),
//             bit 3 dodge_clearance 0.5 m (else 0), bit 4 budgets (below)
//   num ×3   start position
//   then up to kMaxSteps steps, while input is left:
//     num      dt: the step's time is the previous one + dt (any sign)
//     num ×13  position xyz, velocity xyz, acceleration xyz, camera yaw, goal xyz
//     u8       frames (mod 4), each:
//       num       time offset from the step's time
//       num ×4    camera x, y, z, yaw
//       u8 kind:  (kind & 3) 0: depth image, 1: returns, 2 or 3: neither;
//                 bit 6: a valid 32×18 image (fx = fy = 16.8, cx = 16, cy = 9,
//                 stride 32) instead of the fields below; bit 5: a dynamic
//                 mask (one byte per pixel, & 1) after the pixels; bit 7
//                 (returns): u8 count follows instead of the FoV's bin count
//       depth:    i8 width, i8 height, i8 extra (stride = width + extra),
//                 num ×4 fx, fy, cx, cy; then one code per pixel (stride ×
//                 height): 0 → 0, 1 → NaN, 2 → +inf, 3 → −inf, 4 → −1,
//                 5 → 4 raw bytes (a float), else (code − 5) × 0.05 m
//       returns:  one code per bin, as pixels
//       u8        detections (mod 5), each num ×6: x, y, cov_xx, cov_xy,
//                 cov_yy, radius
// The depth buffer holds exactly stride × (height − 1) + width floats when
// the geometry is valid (one float otherwise), so ASan sees any read past
// the image. The planner is small (12 m window at 0.2 m) to keep inputs fast.
// Budgets: the planner's wall-time budgets would make a run depend on the
// machine's speed (a crash found in CI could not be replayed). So they are
// either never binding (flags bit 4 clear: replan_budget 1000 s, per solve
// 10 s, as the simulator does) or always exhausted (bit 4 set: replan_budget
// 1e-9 s, so every solve stops after its first evaluation, the planner's path
// on an overloaded computer). Either way a run is a function of its input.
// For exploratory runs only, SPOT_FUZZ_REPLAN_BUDGET=S in the environment
// gives every input the real budgets (replan_budget S, the optimizer's
// default per solve): budgets that run out part-way, as in flight, at the
// price of runs that depend on the machine's speed.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "spot/error.hpp"
#include "spot/planner.hpp"
#include "tests/fuzz/fuzz_common.hpp"

namespace spot::fuzz {
namespace {

constexpr int kMaxSteps = 12;

float code_value(Reader& in) {
  const std::uint8_t c = in.u8();
  switch (c) {
    case 0:
      return 0.0f;
    case 1:
      return std::numeric_limits<float>::quiet_NaN();
    case 2:
      return std::numeric_limits<float>::infinity();
    case 3:
      return -std::numeric_limits<float>::infinity();
    case 4:
      return -1.0f;
    case 5:
      return in.f32();
    default:
      return static_cast<float>((c - 5) * 0.05);
  }
}

bool finite_output(const PlannerOutput& out) {
  if (!std::isfinite(out.camera_yaw_target) || !std::isfinite(out.camera_yaw_command) ||
      !std::isfinite(out.sector_value) || !std::isfinite(out.ahead_yaw) ||
      !std::isfinite(out.trajectory_start)) {
    return false;
  }
  if (out.trajectory != nullptr) {
    for (const Eigen::Vector3d& q : out.trajectory->control_points()) {
      if (!q.allFinite()) return false;
    }
    if (!out.trajectory->empty() && !(out.trajectory->knot_span() > 0.0)) return false;
  }
  for (const RecognizedObstacle& o : out.obstacles) {
    if (!std::isfinite(o.x) || !std::isfinite(o.y) || !std::isfinite(o.vx) || !std::isfinite(o.vy))
      return false;
  }
  for (double u : out.obstacle_urgency) {
    if (!std::isfinite(u)) return false;
  }
  return true;
}

struct FrameStorage {
  std::vector<float> depth, returns;
  std::vector<std::uint8_t> mask;
  std::vector<Detection> detections;
};

}  // namespace

int planner_step_one_input(const std::uint8_t* data, std::size_t size) {
  Reader in(data, size);
  const std::uint8_t flags = in.u8();
  PlannerParams params;
  params.window_size = 12.0;
  params.resolution = 0.2;
  params.horizon_m = 4.0;
  params.distance_window = 12.0;
  const int policy = flags & 3;
  params.camera_policy = policy == 1   ? CameraPolicy::trajectory_ahead
                         : policy == 2 ? CameraPolicy::external
                                       : CameraPolicy::sector_urgency;
  if (flags & 4) params.urgency_update_period = 0.2;
  if (flags & 8) params.dodge_clearance = 0.5;
  static const char* const real_budget = std::getenv("SPOT_FUZZ_REPLAN_BUDGET");
  if (real_budget != nullptr) {
    params.replan_budget = std::atof(real_budget);
  } else if (flags & 16) {
    params.replan_budget = 1e-9;
  } else {
    params.replan_budget = 1e3;
    params.optimizer.time_budget_s = 10.0;
  }
  const double sx = in.num(), sy = in.num(), sz = in.num();
  const Eigen::Vector3d start(sx, sy, sz);
  std::unique_ptr<Planner> planner;
  try {
    planner = std::make_unique<Planner>(params, start);
  } catch (const InvalidArgument&) {
    return 0;
  }
  const std::size_t bins = static_cast<std::size_t>(std::ceil(params.sensor.hfov_deg));
  double time = 0.0;
  std::vector<FrameStorage> storage(3);
  std::vector<SensorFrame> frames(3);
  for (int step = 0; step < kMaxSteps && !in.empty(); ++step) {
    PlannerInput input;
    time += in.num();
    input.time = time;
    input.position = {in.num(), in.num(), in.num()};
    input.velocity = {in.num(), in.num(), in.num()};
    input.acceleration = {in.num(), in.num(), in.num()};
    input.camera_yaw = in.num();
    input.goal = {in.num(), in.num(), in.num()};
    const int n_frames = in.u8() % 4;
    for (int k = 0; k < n_frames; ++k) {
      SensorFrame& f = frames[k];
      FrameStorage& s = storage[k];
      f = SensorFrame{};
      f.time = time + in.num();
      f.camera = {in.num(), in.num(), in.num(), in.num()};
      const std::uint8_t kind = in.u8();
      if ((kind & 3) == 0) {
        int w = 32, h = 18, stride = 32;
        DepthIntrinsics intr;
        intr.width = 32;
        intr.height = 18;
        intr.fx = intr.fy = 16.8;
        intr.cx = 16.0;
        intr.cy = 9.0;
        if (!(kind & 64)) {
          w = static_cast<std::int8_t>(in.u8());
          h = static_cast<std::int8_t>(in.u8());
          stride = w + static_cast<std::int8_t>(in.u8());
          intr.width = w;
          intr.height = h;
          intr.fx = in.num();
          intr.fy = in.num();
          intr.cx = in.num();
          intr.cy = in.num();
        }
        const bool valid = w > 0 && h > 0 && stride >= w;
        const std::size_t n = valid ? static_cast<std::size_t>(stride) * (h - 1) + w : 1;
        s.depth.assign(n, 0.0f);
        for (float& d : s.depth) d = code_value(in);
        f.depth = s.depth.data();
        f.depth_stride = stride;
        f.intrinsics = intr;
        if (kind & 32) {
          s.mask.assign(n, 0);
          for (std::uint8_t& m : s.mask) m = in.u8() & 1;
          f.dynamic_mask = s.mask.data();
        }
      } else if ((kind & 3) == 1) {
        const std::size_t count = (kind & 128) ? in.u8() : bins;
        s.returns.assign(count, 0.0f);
        for (float& r : s.returns) r = code_value(in);
        f.returns = s.returns;
      }
      const int n_det = in.u8() % 5;
      s.detections.assign(n_det, Detection{});
      for (Detection& d : s.detections) {
        d.x = in.num();
        d.y = in.num();
        d.cov_xx = in.num();
        d.cov_xy = in.num();
        d.cov_yy = in.num();
        d.radius = in.num();
      }
      f.detections = s.detections;
    }
    input.frames = std::span<const SensorFrame>(frames.data(), n_frames);
    try {
      const PlannerOutput& out = planner->step(input);
      check(finite_output(out), "Planner::step returned a non-finite output");
    } catch (const InvalidArgument&) {
      return 0;
    }
  }
  return 0;
}

}  // namespace spot::fuzz

#ifndef SPOT_FUZZ_NO_MAIN
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return spot::fuzz::planner_step_one_input(data, size);
}
#endif
