// Regression for the fast U_p kernel's per-thread buffers
// (kernels/urgency/potential_urgency_simd.cc): its OpenMP team must not be
// larger than the number of accumulators prepare() sized. LLVM's libomp (14)
// gives the next plain `#pragma omp parallel` of a thread the team size of an
// earlier `num_threads(2) if (false)` region (the planner's own pattern,
// kernels/planner/planner.cc, with one planner thread), although
// omp_get_max_threads() stays 1: before the fix thread 1 stored its row
// accumulator past the workspace's buffer (found by sim.eval_tsan; see
// docs/testing.md, "ThreadSanitizer"). GCC's libgomp does not carry the
// clause over, so there this checks only the result. Kept in its own file so
// that it builds with clang 14 (label tsan).
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <string>
#include <vector>

#include "spot/grid.hpp"
#include "spot/trajectory.hpp"
#include "spot/urgency.hpp"
#include "tests/common/targets.hpp"

namespace spot {
namespace {

// A region with a num_threads(2) clause that does not fork (if false when one
// thread is allowed), as kernels/planner/planner.cc runs them.
int serialized_region_with_num_threads_clause() {
  int team = 0;
#pragma omp parallel num_threads(2) if (omp_get_max_threads() > 1)
  { team = omp_get_num_threads(); }
  return team;
}

// Team size of the next plain parallel region (1 per the OpenMP spec here).
int next_plain_team() {
  int team = 0;
#pragma omp parallel
  {
#pragma omp single
    team = omp_get_num_threads();
  }
  return team;
}

TEST(PotentialUrgency, TeamLargerThanMaxThreadsStaysInItsBuffers) {
  // 64 × 64 cells (one accumulator row is as large as a per-row table, as in
  // the eval that found it); M_p = 0.2 on a 3-cell checkerboard.
  GridGeometry g;
  g.nx = 64;
  g.ny = 64;
  g.resolution = 0.1;
  g.origin_x = -3.2;
  g.origin_y = -3.2;
  Grid mp(g, 0.0f);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) mp(i, j) = (i / 3 + j / 3) % 2 == 0 ? 0.2f : 0.0f;
  // 1.6 m/s through the grid centre.
  std::vector<Eigen::Vector3d> q;
  const double ts = 3.0 / 17;
  for (int k = 0; k < 20; ++k) q.emplace_back(0.013 + (k - 1) * ts * 1.6, 0.031, 1.5);
  const UniformBSpline tr(q, ts);
  Grid ref(g, -1.0f);
  potential_urgency_reference(mp.view(), tr, {}, ref.view());
  double ref_l1 = 0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) ref_l1 += ref(i, j);
  ASSERT_GT(ref_l1, 0.0);
  test::for_each_target([&](const std::string&) {
    test::with_threads(1, [&] {
      EXPECT_EQ(serialized_region_with_num_threads_clause(), 1);
      RecordProperty("team_after_serialized_num_threads_2", next_plain_team());
      for (int call = 0; call < 2; ++call) {  // a fresh workspace, then reused
        SCOPED_TRACE("call " + std::to_string(call));
        PotentialUrgency ws;
        Grid out(g, -1.0f);
        for (int k = 0; k <= call; ++k) {
          serialized_region_with_num_threads_clause();
          potential_urgency(mp.view(), tr, {}, out.view(), ws);
        }
        double e = 0;
        for (int j = 0; j < g.ny; ++j)
          for (int i = 0; i < g.nx; ++i) e += std::abs(static_cast<double>(out(i, j)) - ref(i, j));
        EXPECT_LE(e, 1e-5 * ref_l1);
      }
    });
  });
}

}  // namespace
}  // namespace spot
