// The planner's decisions without flight (kernels/planner/acceptance.hpp):
// a table from (candidate, previous, braking) to PlanStatus with one row per
// status decide() can return and one per rule that separates two of them,
// and the tables of the warm/cold (O9) and dodge-side (O8) choices.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "kernels/planner/acceptance.hpp"

namespace spot::planner {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

CandidateSummary none() { return {}; }
CandidateSummary passed() { return {true, true, -1.0, 0.3, 0.4}; }
// Fails at `failure` s; clear of the map; `dyn` m from the obstacles.
CandidateSummary failing(double failure, double stat = 0.1, double dyn = -0.1) {
  return {true, false, failure, stat, dyn};
}
PreviousSummary unsafe() { return {false, 0.0}; }
PreviousSummary safe_moving() { return {true, 2.0}; }
PreviousSummary safe_holding() { return {true, 0.1}; }  // within previous_progress_min of its end

struct Row {
  std::string name;
  Alternatives alternatives;
  PlanStatus expected;
  bool braking_read;  // needs_braking()
};

TEST(Acceptance, DecisionTable) {
  const AcceptanceParams p;  // min_safe_horizon 1 s, previous_progress_min 0.3 m
  ASSERT_EQ(p.min_safe_horizon, 1.0);
  ASSERT_EQ(p.previous_progress_min, 0.3);
  const std::vector<Row> rows = {
      {"candidate passed beats a moving previous",
       {passed(), safe_moving(), true, kInf},
       PlanStatus::replanned,
       false},
      {"candidate passed, nothing else",
       {passed(), unsafe(), false, 0.0},
       PlanStatus::replanned,
       false},
      {"moving previous beats a partial candidate",
       {failing(2.0), safe_moving(), false, 0.0},
       PlanStatus::kept_previous,
       false},
      {"partial candidate beats a holding previous",
       {failing(1.0), safe_holding(), false, 0.0},
       PlanStatus::replanned_partial,
       false},
      {"partial candidate beats braking",
       {failing(1.5), unsafe(), true, 0.0},
       PlanStatus::replanned_partial,
       false},
      {"too short a safe prefix: holding previous",
       {failing(0.99), safe_holding(), false, 0.0},
       PlanStatus::kept_previous,
       false},
      {"no candidate: holding previous",
       {none(), safe_holding(), false, 0.0},
       PlanStatus::kept_previous,
       false},
      {"no candidate, nothing safe: braking",
       {none(), unsafe(), true, -5.0},
       PlanStatus::braking,
       true},
      {"wall: candidate in the map brakes",
       {failing(0.2, -0.01, 1.0), unsafe(), true, -1.0},
       PlanStatus::braking,
       true},
      {"no obstacles: braking",
       {failing(0.2, 0.1, 1.0), unsafe(), false, -1.0},
       PlanStatus::braking,
       true},
      {"candidate keeps more distance: evasive",
       {failing(0.2, 0.0, -0.1), unsafe(), true, -0.2},
       PlanStatus::evasive,
       true},
      {"candidate keeps as much as braking: braking",
       {failing(0.2, 0.0, -0.2), unsafe(), true, -0.2},
       PlanStatus::braking,
       true},
  };
  for (const Row& r : rows) {
    EXPECT_EQ(to_string(decide(r.alternatives, p)), std::string(to_string(r.expected))) << r.name;
    EXPECT_EQ(needs_braking(r.alternatives, p), r.braking_read) << r.name;
  }
}

TEST(Acceptance, ThresholdsAreTheParameters) {
  AcceptanceParams p;
  const Alternatives partial{failing(0.6), safe_holding(), false, 0.0};
  EXPECT_EQ(decide(partial, p), PlanStatus::kept_previous);
  p.min_safe_horizon = 0.5;
  EXPECT_EQ(decide(partial, p), PlanStatus::replanned_partial);
  // The holding previous (0.1 m to go) counts as progress below 0.1 m.
  p.previous_progress_min = 0.05;
  EXPECT_EQ(decide(partial, p), PlanStatus::kept_previous);
}

TEST(Acceptance, FromPlannerParams) {
  PlannerParams pp;
  pp.min_safe_horizon = 0.7;
  pp.previous_progress_min = 0.45;
  const AcceptanceParams a = acceptance_params(pp);
  EXPECT_EQ(a.min_safe_horizon, 0.7);
  EXPECT_EQ(a.previous_progress_min, 0.45);
}

TEST(Acceptance, WarmOrColdTable) {
  const SolveOutcome safe_cheap{true, 1.0, 0.1, 0.1}, safe_dear{true, 2.0, 0.1, 0.1};
  const SolveOutcome unsafe_cheap{false, 0.5, -0.1, 0.1}, unsafe_dear{false, 3.0, -0.1, 0.1};
  EXPECT_TRUE(take_warm(unsafe_cheap, safe_dear));  // safety first
  EXPECT_FALSE(take_warm(safe_dear, unsafe_cheap));
  EXPECT_TRUE(take_warm(safe_dear, safe_cheap));  // equally safe: cost
  EXPECT_FALSE(take_warm(safe_cheap, safe_dear));
  EXPECT_FALSE(take_warm(safe_cheap, safe_cheap));  // a tie keeps the cold one
  EXPECT_TRUE(take_warm(unsafe_dear, unsafe_cheap));
}

// (O5) A rebound's result replaces its start only when it is safer:
// failure times in s, −1 = passed.
TEST(Acceptance, ReboundTable) {
  EXPECT_TRUE(take_rebound(0.8, -1.0));  // now passes
  EXPECT_TRUE(take_rebound(0.8, 1.2));   // fails later
  EXPECT_FALSE(take_rebound(0.8, 0.8));  // a tie keeps the first
  EXPECT_FALSE(take_rebound(0.8, 0.3));  // fails earlier
  EXPECT_FALSE(take_rebound(0.0, 0.0));  // fails at once, both
  EXPECT_TRUE(take_rebound(0.0, 0.05));
  EXPECT_FALSE(take_rebound(-1.0, -1.0));  // the first passed: nothing to replace
  EXPECT_FALSE(take_rebound(-1.0, 0.5));
}

// (P2) The previous trajectory's point at now against the UAV's, as signed
// distances to the inflated map (> 0 outside): unusable only when it is
// inside (<= 0, NaN counts as inside) and the UAV is outside.
TEST(Acceptance, PreviousPointUsableTable) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(previous_point_usable(0.5, 0.5));    // both outside
  EXPECT_TRUE(previous_point_usable(0.5, -0.2));   // the UAV inside: following it out
  EXPECT_TRUE(previous_point_usable(-0.1, -0.2));  // both inside: nothing better known
  EXPECT_TRUE(previous_point_usable(-0.1, 0.0));   // the UAV on the boundary is not outside
  EXPECT_FALSE(previous_point_usable(-0.1, 0.3));  // into the map the UAV is outside of
  EXPECT_FALSE(previous_point_usable(0.0, 0.3));   // on the boundary is inside
  EXPECT_FALSE(previous_point_usable(nan, 0.3));
  EXPECT_TRUE(previous_point_usable(nan, nan));
  EXPECT_TRUE(previous_point_usable(1e-12, 0.3));
}

TEST(Acceptance, DodgeSideTable) {
  const double first = -0.3;  // the first candidate's dynamic clearance
  using Sides = std::array<SolveOutcome, 2>;
  // The safe side, even if dearer.
  EXPECT_EQ(choose_dodge(Sides{{{false, 1.0, 0.1, 0.0}, {true, 5.0, 0.1, 0.1}}}, first), 1);
  // Both safe: the cheaper.
  EXPECT_EQ(choose_dodge(Sides{{{true, 2.0, 0.1, 0.1}, {true, 1.0, 0.1, 0.1}}}, first), 1);
  EXPECT_EQ(choose_dodge(Sides{{{true, 1.0, 0.1, 0.1}, {true, 1.0, 0.1, 0.1}}}, first), 0);
  // None safe: only those clear of the map that gain on the first.
  EXPECT_EQ(choose_dodge(Sides{{{false, 1.0, 0.1, -0.3}, {false, 2.0, 0.1, -0.2}}}, first), 1);
  EXPECT_EQ(choose_dodge(Sides{{{false, 1.0, -0.01, 0.5}, {false, 2.0, 0.1, -0.4}}}, first), -1);
  EXPECT_EQ(choose_dodge(Sides{{{false, 3.0, 0.0, -0.1}, {false, 2.0, 0.0, -0.2}}}, first), 1);
}

}  // namespace
}  // namespace spot::planner
