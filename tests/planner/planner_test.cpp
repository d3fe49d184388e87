// Tests of the planner loop (docs/model.md §5) in closed loop on a small box
// world (tools/common/flight.hpp: perfect tracking, analytic depth
// rendering): reaching the goal without collision, no heap allocation in
// steady state, bit-identical behaviour for 1 and 2 threads, bad input, and
// the paper's Fig. 1 effect (λ_v > 0 keeps away from a blind corner).
#include "spot/planner.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "spot/distance_field.hpp"
#include "spot/error.hpp"
#include "tests/common/planner_params.hpp"
#include "tests/common/allocation_counter.hpp"
#include "tests/common/targets.hpp"
#include "tools/common/flight.hpp"

namespace spot {
namespace {

tools::BoxWorld corner_world() {
  tools::BoxWorld w;  // corridor 3 m wide along +x, left turn around the inner corner (6, 1.5)
  w.boxes = {{-4, -2.0, 9.5, -1.5}, {-4, 1.5, 6.0, 2.0}, {9.0, -2.0, 9.5, 16}, {5.5, 1.5, 6.0, 16}};
  return w;
}

TEST(Planner, FliesDownTheCorridorToTheGoal) {
  tools::FlightConfig cfg;
  cfg.start = {0, 0, 1.2};
  cfg.goal = {4.5, 0, 1.2};
  cfg.duration = 10;
  const tools::FlightResult r =
      tools::fly(corner_world(), test::deterministic_planner_params(), cfg);
  EXPECT_FALSE(r.collided) << "min clearance " << r.min_clearance;
  EXPECT_TRUE(r.reached_goal) << "stopped at " << r.samples.back().position.transpose();
  EXPECT_GT(r.replans, 10);
}

// The start is held to the bound of every later position (the planner_step
// fuzzer found a start at 1e300 m overflowing the window's cell index).
TEST(Planner, StartBeyondMaxAbsPositionIsRejected) {
  PlannerParams p = test::deterministic_planner_params();
  EXPECT_THROW(Planner(p, Eigen::Vector3d(1e300, 0, 1)), InvalidArgument);
  EXPECT_THROW(Planner(p, Eigen::Vector3d(0, -2 * p.max_abs_position, 1)), InvalidArgument);
  EXPECT_NO_THROW(Planner(p, Eigen::Vector3d(0.5 * p.max_abs_position, 0, 1)));
}

TEST(Planner, SameFlightWithOneAndTwoThreads) {
  tools::FlightConfig cfg;
  cfg.start = {0, 0, 1.2};
  cfg.goal = {4.5, 0, 1.2};
  cfg.duration = 2;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const tools::FlightResult one =
      tools::fly(corner_world(), test::deterministic_planner_params(), cfg);
  omp_set_num_threads(2);
  const tools::FlightResult two =
      tools::fly(corner_world(), test::deterministic_planner_params(), cfg);
  omp_set_num_threads(saved);
  ASSERT_EQ(one.samples.size(), two.samples.size());
  for (std::size_t k = 0; k < one.samples.size(); ++k) {
    ASSERT_EQ(one.samples[k].position, two.samples[k].position) << "sample " << k;
    ASSERT_EQ(one.samples[k].camera_yaw, two.samples[k].camera_yaw) << "sample " << k;
  }
}

// With a pedestrian walking toward the UAV the warm-started and dodge solves
// run in pairs; the flight is the same with 1 thread, 2 threads, and 2
// threads asked for inside a caller's parallel region (where the pair's
// team has one thread, which must then run both solves).
TEST(Planner, SameFlightWithAPedestrianInsideACallersParallelRegion) {
  tools::BoxWorld world = corner_world();
  world.dynamics.push_back({4.0, 0.3, 0.3});
  tools::FlightConfig cfg;
  cfg.start = {0, 0, 1.2};
  cfg.goal = {4.5, 0, 1.2};
  cfg.duration = 2.5;
  cfg.animate = [](double t, const Eigen::Vector3d&, tools::BoxWorld& w) {
    w.dynamics[0].x = 4.0 - 0.8 * t;
  };
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const tools::FlightResult one = tools::fly(world, test::deterministic_planner_params(), cfg);
  omp_set_num_threads(2);
  const tools::FlightResult two = tools::fly(world, test::deterministic_planner_params(), cfg);
  tools::FlightResult nested;
#pragma omp parallel num_threads(2)
  {
#pragma omp single
    nested = tools::fly(world, test::deterministic_planner_params(), cfg);
  }
  omp_set_num_threads(saved);
  ASSERT_EQ(one.samples.size(), two.samples.size());
  ASSERT_EQ(one.samples.size(), nested.samples.size());
  for (std::size_t k = 0; k < one.samples.size(); ++k) {
    ASSERT_EQ(one.samples[k].position, two.samples[k].position) << "sample " << k;
    ASSERT_EQ(one.samples[k].position, nested.samples[k].position) << "sample " << k;
  }
}

// One 160×90 depth frame of the corner world from a fixed pose at `start`
// looking along +x (the frame's time is the caller's).
struct FixedView {
  tools::DepthFrameBuffers buffers;
  SensorFrame frame;
  FixedView(const PlannerParams& params, const Eigen::Vector3d& start) {
    const DepthIntrinsics in = tools::intrinsics_for_hfov(params.sensor.hfov_deg, 160, 90);
    corner_world().render({start.x(), start.y(), start.z(), 0.0}, in, params.sensor.range_max,
                          buffers);
    frame.camera = {start.x(), start.y(), start.z(), 0.0};
    frame.depth = buffers.depth.data();
    frame.depth_stride = 160;
    frame.intrinsics = in;
    frame.dynamic_mask = buffers.dynamic_mask.data();
  }
};

// Heap allocations counted through operator new (Embree's BVH rebuilds, via
// TBB, happen only when the static map changes; none here after warm-up).
class PlannerRegion : public ::testing::TestWithParam<ObservationRegion> {};
TEST_P(PlannerRegion, NoHeapAllocationInSteadyState) {
  // A straight corridor, per-azimuth returns and depth frames from a fixed
  // pose: after warm-up, steps (replans included) must not allocate, with
  // J_v on either region.
  PlannerParams params = test::deterministic_planner_params();
  params.optimizer.observation_region = GetParam();
  const Eigen::Vector3d start(0, 0, 1.2), goal(5, 0, 1.2);
  Planner planner(params, start);
  FixedView view(params, start);
  SensorFrame& frame = view.frame;
  std::vector<Detection> detections(1);
  detections[0].x = 3.0;
  detections[0].y = 0.5;
  frame.detections = detections;
  PlannerInput input;
  input.position = start;
  input.goal = goal;
  long before = 0;
  int replans = 0;
  for (int k = 0; k < 60; ++k) {
    if (k == 30) before = test::allocation_count();
    frame.time = input.time = k / 30.0;
    detections[0].x = 3.0 - 0.02 * k;
    input.frames = std::span(&frame, 1);
    const PlannerOutput& out = planner.step(input);
    if (k >= 30 && out.status != PlanStatus::no_replan) ++replans;
  }
  EXPECT_GT(replans, 5);
  EXPECT_EQ(test::allocation_count() - before, 0) << "heap allocations in 30 steady-state steps";
}
INSTANTIATE_TEST_SUITE_P(Planner, PlannerRegion,
                         ::testing::Values(ObservationRegion::disk, ObservationRegion::visible),
                         [](const ::testing::TestParamInfo<ObservationRegion>& info) {
                           return std::string(to_string(info.param));
                         });

// The first replan of a new Planner allocates only what the first call of
// sector_yaw does (its SectorYawResult, sized on first use inside the camera
// stage): the other kernels' first calls (disk sums' prefix tables, lattice
// nodes, U_p's workspace, the guide heap's pages) run at construction
// (docs/performance.md "Tail latency"; they made the first replan the
// slowest of its episode). Nothing is seen, so no BVH rebuild.
TEST(Planner, FirstReplanAllocatesOnlySectorYawResult) {
  const PlannerParams params = test::deterministic_planner_params();
  const Eigen::Vector3d start(0, 0, 1.2);
  Planner planner(params, start);
  std::vector<float> returns(static_cast<std::size_t>(std::ceil(params.sensor.hfov_deg)),
                             std::numeric_limits<float>::infinity());
  SensorFrame frame;
  frame.camera = {start.x(), start.y(), start.z(), 0.0};
  frame.returns = returns;
  PlannerInput input;
  input.position = start;
  input.goal = Eigen::Vector3d(5, 0, 1.2);
  input.frames = std::span(&frame, 1);
  // What a fresh SectorYawResult's first sector_yaw allocates, on the same grid.
  const OcclusionScene scene;
  const Grid urgency(planner.potential_urgency().geometry(), 0.0f);
  SectorYawResult sector;
  long before = test::allocation_count();
  sector_yaw(scene, urgency.view(), {}, {start.x(), start.y(), 0.0}, planner.params().sector,
             sector);
  const long sector_first = test::allocation_count() - before;
  before = test::allocation_count();
  const PlannerOutput& out = planner.step(input);
  const long allocations = test::allocation_count() - before;
  ASSERT_EQ(out.status, PlanStatus::replanned);
  EXPECT_TRUE(out.counters.urgency_refreshed);
  EXPECT_GE(out.counters.solves, 1);
  EXPECT_EQ(allocations, sector_first) << "heap allocations in the first replan";
}

// replan_budget: with none left the solves stop after their first
// evaluation (best point so far) and the planner still returns a finite
// trajectory; with a generous one the same steps run their solves out.
TEST(Planner, ReplanBudgetBoundsTheSolves) {
  for (const double budget : {1e-9, 100.0}) {
    PlannerParams params = test::deterministic_planner_params();
    params.replan_budget = budget;
    const Eigen::Vector3d start(0, 0, 1.2), goal(5, 0, 1.2);
    Planner planner(params, start);
    FixedView view(params, start);
    SensorFrame& frame = view.frame;
    PlannerInput input;
    input.position = start;
    input.goal = goal;
    int replans = 0, cut = 0;
    for (int k = 0; k < 12; ++k) {
      frame.time = input.time = k / 30.0;
      input.frames = std::span(&frame, 1);
      const PlannerOutput& out = planner.step(input);
      if (out.status == PlanStatus::no_replan) continue;
      ++replans;
      if (out.optimizer.status == OptimizerStatus::time_budget) {
        ++cut;
        EXPECT_LE(out.optimizer.evaluations, 1);
      }
      EXPECT_EQ(out.dodge_attempts, 0);
      for (double t = 0.0; t <= out.trajectory->duration(); t += 0.1) {
        EXPECT_TRUE(out.trajectory->position(t).allFinite());
      }
    }
    EXPECT_GT(replans, 2);
    if (budget < 1.0) {
      EXPECT_EQ(cut, replans) << "every solve should have hit the budget";
    } else {
      EXPECT_EQ(cut, 0);
    }
  }
}

// distance_window: the signed distance field covers that square around the
// UAV (clamped to the window), the same size every replan; a window of the
// whole map gives the whole map.
TEST(Planner, DistanceFieldCoversTheDistanceWindowAroundTheUAV) {
  for (const double side : {16.0, 100.0}) {
    PlannerParams params = test::deterministic_planner_params();  // 24 m window
    params.distance_window = side;
    const Eigen::Vector3d start(0.3, -0.2, 1.2);
    Planner planner(params, start);
    FixedView view(params, start);
    PlannerInput input;
    input.position = start;
    input.goal = {5, 0, 1.2};
    input.frames = std::span(&view.frame, 1);
    planner.step(input);
    const GridGeometry& g = planner.distance_field().geometry();
    const int expected = side < params.window_size ? 160 : params.window_cells();
    EXPECT_EQ(g.nx, expected);
    EXPECT_EQ(g.ny, expected);
    const double cx = g.origin_x + 0.5 * g.nx * g.resolution,
                 cy = g.origin_y + 0.5 * g.ny * g.resolution;
    if (side < params.window_size) {
      EXPECT_NEAR(cx, start.x(), g.resolution);
      EXPECT_NEAR(cy, start.y(), g.resolution);
    }
    // The field matches a transform of the inflated map computed on its own.
    DistanceField whole(params.window_cells(), params.window_cells());
    whole.compute(planner.inflated_occupancy(), true);
    for (const double x : {cx - 3.0, cx, cx + 2.5}) {
      EXPECT_NEAR(planner.distance_field().distance(x, -1.2), whole.distance(x, -1.2), 1e-5) << x;
    }
  }
  PlannerParams params = test::deterministic_planner_params();
  params.distance_window = params.horizon_m;  // < 2·horizon_m
  try {
    Planner planner(params, {0, 0, 1});
    ADD_FAILURE() << "distance_window = horizon_m accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("PlannerParams.distance_window"), std::string::npos)
        << e.what();
  }
}

TEST(Planner, BadInputIsRejected) {
  // A parameter set from the defaults by `set` is rejected at construction
  // with a message naming `field`.
  const auto rejected = [](auto set, const std::string& field) {
    PlannerParams params = test::deterministic_planner_params();
    set(params);
    SCOPED_TRACE(field);
    test::expect_throws_naming([&] { Planner planner(params, {0, 0, 1}); }, field);
  };
  rejected([](PlannerParams& p) { p.replan_period = -1; }, "PlannerParams.replan_period");
  for (const double budget : {0.0, -1.0, std::nan("")}) {
    rejected([&](PlannerParams& p) { p.replan_budget = budget; }, "PlannerParams.replan_budget");
  }
  // below resolution/4
  rejected([](PlannerParams& p) { p.optimizer.urgency_lattice = 0.01; }, "urgency_lattice");
  // one step's σ: 1000 cells at 0.1 s and 0.1 m
  rejected([](PlannerParams& p) { p.belief.sigma_v = 1e5; }, "PlannerParams.belief.sigma_v");
  rejected([](PlannerParams& p) { p.rebound_weight_factor = 0.5; },
           "PlannerParams.rebound_weight_factor");
  rejected([](PlannerParams& p) { p.max_rebound_rounds = -1; }, "PlannerParams.max_rebound_rounds");
  rejected([](PlannerParams& p) { p.optimizer.v_max = 0; }, "OptimizerParams.v_max");
  Planner planner(test::deterministic_planner_params(), {0, 0, 1});
  PlannerInput in;
  in.position = {NAN, 0, 1};
  EXPECT_THROW(planner.step(in), InvalidArgument);
  in.position = {0, 0, 1};
  in.time = 1.0;
  planner.step(in);
  in.time = 0.5;
  EXPECT_THROW(planner.step(in), InvalidArgument);  // time went backwards
}

// One sensor and vehicle model: PlannerParams::sensor and uav_radius are set
// once and derived() copies them into every nested struct; a nested copy set
// to another value is rejected, naming both fields.
TEST(Planner, SensorModelMismatchNamesBothFields) {
  EXPECT_NO_THROW(test::deterministic_planner_params().validate());
  const auto rejects = [](void (*edit)(PlannerParams&), const std::string& field,
                          const std::string& owner) {
    PlannerParams p = test::deterministic_planner_params();
    edit(p);
    try {
      p.validate();
      ADD_FAILURE() << field << " mismatch accepted";
    } catch (const InvalidArgument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("PlannerParams." + field + ":"), std::string::npos) << what;
      EXPECT_NE(what.find("PlannerParams." + owner), std::string::npos) << what;
    }
  };
  rejects([](PlannerParams& p) { p.fov.hfov_deg = 90.0; }, "fov.hfov_deg", "sensor.hfov_deg");
  rejects([](PlannerParams& p) { p.sector.fov.hfov_deg = 90.0; }, "sector.fov.hfov_deg",
          "sensor.hfov_deg");
  rejects([](PlannerParams& p) { p.fov.range_min = 0.3; }, "fov.range_min", "sensor.range_min");
  rejects([](PlannerParams& p) { p.sector.fov.range_min = 0.3; }, "sector.fov.range_min",
          "sensor.range_min");
  rejects([](PlannerParams& p) { p.fov.range_max = 5.0; }, "fov.range_max", "sensor.range_max");
  rejects([](PlannerParams& p) { p.sector.fov.range_max = 5.0; }, "sector.fov.range_max",
          "sensor.range_max");
  rejects([](PlannerParams& p) { p.sector.range = 5.0; }, "sector.range", "sensor.range_max");
  rejects([](PlannerParams& p) { p.disk.radius = 5.0; }, "disk.radius", "sensor.range_max");
  rejects([](PlannerParams& p) { p.occupancy.max_range = 5.0; }, "occupancy.max_range",
          "sensor.range_max");
  rejects([](PlannerParams& p) { p.occupancy.z_min = 0.2; }, "occupancy.z_min", "sensor.z_min");
  rejects([](PlannerParams& p) { p.occupancy.z_max = 2.0; }, "occupancy.z_max", "sensor.z_max");
  rejects([](PlannerParams& p) { p.optimizer.uav_radius = 0.3; }, "optimizer.uav_radius",
          "uav_radius");
  rejects([](PlannerParams& p) { p.occupancy.inflation_radius = 0.3; },
          "occupancy.inflation_radius", "uav_radius");
  // The owner changed, the copies left alone: accepted. A copy set to the
  // owner's value is accepted too.
  PlannerParams p = test::deterministic_planner_params();
  p.sensor.range_max = 5.0;
  p.disk.radius = 5.0;
  EXPECT_NO_THROW(p.validate());
  // The owner's own fields are validated under its name.
  p.sensor.z_max = p.sensor.z_min;
  test::expect_throws_naming([&] { p.validate(); }, "SensorModel.z_max");
}

// derived() sets every copy of the sensor model and the UAV radius from the
// one field, is idempotent, and is what the Planner runs on.
TEST(Planner, DerivedCopiesTheSensorModelIntoEveryNestedStruct) {
  PlannerParams p = test::deterministic_planner_params();
  p.sensor.hfov_deg = 90.0;
  p.sensor.range_min = 0.25;
  p.sensor.range_max = 8.0;
  p.sensor.z_min = 0.5;
  p.sensor.z_max = 2.0;
  p.uav_radius = 0.3;
  p.validate();
  const PlannerParams d = p.derived();
  EXPECT_EQ(d.fov.hfov_deg, 90.0);
  EXPECT_EQ(d.sector.fov.hfov_deg, 90.0);
  EXPECT_EQ(d.fov.range_min, 0.25);
  EXPECT_EQ(d.sector.fov.range_min, 0.25);
  EXPECT_EQ(d.fov.range_max, 8.0);
  EXPECT_EQ(d.sector.fov.range_max, 8.0);
  EXPECT_EQ(d.sector.sensing_range(), 8.0);
  EXPECT_EQ(d.disk.radius, 8.0);
  EXPECT_EQ(d.occupancy.max_range, 8.0);
  EXPECT_EQ(d.occupancy.z_min, 0.5);
  EXPECT_EQ(d.occupancy.z_max, 2.0);
  EXPECT_EQ(d.optimizer.uav_radius, 0.3);
  EXPECT_EQ(d.occupancy.inflation_radius, 0.3);
  EXPECT_NO_THROW(d.validate());
  const PlannerParams dd = d.derived();
  EXPECT_EQ(dd.disk.radius, d.disk.radius);
  EXPECT_EQ(dd.sector.range, d.sector.range);
  const Planner planner(p, {0, 0, 1});
  EXPECT_EQ(planner.params().disk.radius, 8.0);
  EXPECT_EQ(planner.params().sector.fov.hfov_deg, 90.0);
  EXPECT_EQ(planner.params().occupancy.inflation_radius, 0.3);
}

}  // namespace
}  // namespace spot

namespace spot {
namespace {

// J_v on the visible region (OptimizerParams::observation_region, docs/model.md
// "Observation region"): the planner binds it on U_p and the known occupancy,
// flies the blind corner without collision, the same with 1 and 2 threads,
// and not the disk region's flight (the option is used).
TEST(Planner, VisibleRegionFliesTheBlindCornerTheSameOnAnyThreadCount) {
  tools::FlightConfig cfg;
  cfg.start = {0, 0, 1.2};
  cfg.goal = {7.2, 5.0, 1.2};
  cfg.duration = 14;
  PlannerParams visible = test::deterministic_planner_params();
  visible.optimizer.observation_region = ObservationRegion::visible;
  visible.optimizer.lambda_v = 1.0;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const tools::FlightResult one = tools::fly(corner_world(), visible, cfg);
  const tools::FlightResult disk =
      tools::fly(corner_world(), test::deterministic_planner_params(), cfg);
  omp_set_num_threads(2);
  const tools::FlightResult two = tools::fly(corner_world(), visible, cfg);
  omp_set_num_threads(saved);
  EXPECT_FALSE(one.collided) << "min clearance " << one.min_clearance;
  EXPECT_TRUE(one.reached_goal) << "stopped at " << one.samples.back().position.transpose();
  ASSERT_EQ(one.samples.size(), two.samples.size());
  bool differs_from_disk = one.samples.size() != disk.samples.size();
  for (std::size_t k = 0; k < one.samples.size(); ++k) {
    ASSERT_EQ(one.samples[k].position, two.samples[k].position) << "sample " << k;
    if (k < disk.samples.size() && one.samples[k].position != disk.samples[k].position) {
      differs_from_disk = true;
    }
  }
  EXPECT_TRUE(differs_from_disk);
}

TEST(Planner, VisibleLatticeSpacingIsValidated) {
  PlannerParams p = test::deterministic_planner_params();
  p.optimizer.visible_lattice = 0.5 * p.resolution;
  test::expect_throws_naming([&] { p.validate(); }, "optimizer.visible_lattice");
  p = test::deterministic_planner_params();
  p.visible.rays = 20;
  test::expect_throws_naming([&] { p.validate(); }, "VisibleRegionParams.rays");
}

}  // namespace
}  // namespace spot
