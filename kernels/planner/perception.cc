// Integrating a sensor frame (kernels/planner/perception.hpp).
#include "kernels/planner/perception.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <string>

#include "kernels/common/parallel.hpp"
#include "kernels/planner/stage_clock.hpp"
#include "kernels/visibility/point_visibility.hpp"
#include "spot/error.hpp"

namespace spot::planner {

namespace {
// Cells: the largest σ the diffusion's buffers are reserved for at
// construction (a larger one grows them once; spot::kMaxDiffusionSigmaCells
// is the limit, checked by PlannerParams::validate for one belief step).
constexpr double kReservedSigmaCells = 16.0;
// s: frame times are sums of 1/30 s, so three frames after a predict the
// elapsed time can round to just under Δt = 0.1 s; without it the predicts
// fell every 4th frame, at Δt = 0.133 s (docs/performance.md, history).
constexpr double kTimeEpsilon = 1e-9;
}  // namespace

Perception::Perception(const PlannerParams& p, const GridGeometry& geometry)
    : params_(p),
      potential_(geometry, p.belief.prior),
      diffusion_(geometry.nx, geometry.ny, kReservedSigmaCells, p.belief.truncation_sigmas),
      depth_filter_(p.depth_filter),
      occupancy_(geometry, p.occupancy),
      tracker_(p.tracker),
      returns_(static_cast<std::size_t>(std::ceil(p.fov.hfov_deg))),
      last_predict_(-std::numeric_limits<double>::infinity()) {
  warm_up();
}

// The first predict_potential_belief sized and first touched the
// diffusion's scratch in the second frame (194 minor page faults on the VM
// of docs/performance.md "Tail latency"). One predict here, on a copy of
// the prior belief that is then dropped, moves that to construction; the
// diffusion's result depends only on its inputs, so every later frame is
// what it was.
void Perception::warm_up() {
  Grid scratch(potential_.geometry(), params_.belief.prior);
  predict_potential_belief(scratch.view(), params_.belief, params_.belief.dt, diffusion_);
}

void Perception::shift(const WindowShift& s) {
  potential_.shift(s, params_.belief.prior);
  occupancy_.shift(s);
}

void Perception::predict(double time, StageTimes& times) {
  const auto t0 = Clock::now();
  if (!std::isfinite(time)) throw InvalidArgument("SensorFrame.time: must be finite");
  if (time - last_predict_ >= params_.belief.dt - kTimeEpsilon || !std::isfinite(last_predict_)) {
    if (std::isfinite(last_predict_)) {
      predict_potential_belief(potential_.view(), params_.belief, time - last_predict_, diffusion_);
    }
    last_predict_ = time;
  }
  times.predict += seconds_since(t0);
}

// Visibility clearing (M_p) and the occupancy update (log-odds) read the
// same frame and write different maps: one thread each.
void Perception::clear_and_map(const SensorFrame& f, const CameraPose2D& cam, StageTimes& times) {
  std::exception_ptr errors[2];
  double visibility_s = 0.0, occupancy_s = 0.0;
  const auto visibility = [&]() {
    {
      const auto ts = Clock::now();
      try {
        if (f.depth != nullptr) {
          depth_to_azimuth_returns(f.depth, f.depth_stride, f.intrinsics, f.camera,
                                   params_.sensor.z_min, params_.sensor.z_max, params_.fov,
                                   returns_);
        } else {
          std::copy(f.returns.begin(), f.returns.end(), returns_.begin());
        }
        clear_visible(potential_.view(), cam, params_.fov, returns_);
      } catch (...) {
        errors[0] = std::current_exception();
      }
      visibility_s = seconds_since(ts);
    }
  };
  const auto occupancy = [&]() {
    {
      const auto ts = Clock::now();
      try {
        if (f.depth != nullptr) {
          occupancy_.integrate_depth(f.depth, f.depth_stride, f.intrinsics, f.camera,
                                     f.dynamic_mask);
        }
      } catch (...) {
        errors[1] = std::current_exception();
      }
      occupancy_s = seconds_since(ts);
    }
  };
  // A region that would run on one thread is not entered (libgomp allocates
  // a team for each one; LLVM's libomp carries a non-forking region's
  // num_threads(2) over to this thread's next plain region): the two in
  // sequence, in the order a one-thread team runs them.
  if (f.depth != nullptr && spot::detail::team_worthwhile()) {
#pragma omp parallel sections num_threads(2)
    {
#pragma omp section
      visibility();
#pragma omp section
      occupancy();
    }
  } else {
    visibility();
    occupancy();
  }
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  times.visibility += visibility_s;
  times.occupancy += occupancy_s;
}

void Perception::integrate(const SensorFrame& frame, StageTimes& times, StepCounters& counters) {
  predict(frame.time, times);
  SensorFrame f = frame;
  if (f.depth != nullptr) {
    // (M0) the map and the returns read the median of a noisy image.
    const auto t0 = Clock::now();
    f.intrinsics.validate();
    f.depth = depth_filter_.apply(frame.depth, frame.depth_stride, f.intrinsics.width,
                                  f.intrinsics.height, &f.depth_stride);
    counters.filtered_frames += depth_filter_.filtered() ? 1 : 0;
    times.depth_filter += seconds_since(t0);
  }
  const CameraPose2D cam{f.camera.x, f.camera.y, f.camera.yaw};
  if (f.depth == nullptr) {
    if (f.returns.empty()) {
      throw InvalidArgument("SensorFrame: needs a depth image or per-azimuth returns");
    }
    if (f.returns.size() != returns_.size()) {
      throw InvalidArgument("SensorFrame.returns: expected " + std::to_string(returns_.size()) +
                            " bins (one per degree of the FoV)");
    }
  }
  clear_and_map(f, cam, times);
  const auto t0 = Clock::now();
  // The tracker's replace rule asks V2 at points: the FoV test of
  // clear_visible, on this frame's returns.
  const visibility_internal::PointVisibility fov(cam, params_.fov, returns_);
  tracker_.update(f.time, f.detections, [&fov](double x, double y) { return fov.visible(x, y); });
  times.tracks += seconds_since(t0);
}

}  // namespace spot::planner
