// Pins the closed-loop behaviour: `spot eval --trials 1 --seed 1` (the four
// shipped scenarios × spot, spot_star, ego, aasa) must reproduce, to the last
// bit, every trial's deterministic metrics recorded in
// tests/sim/golden/default_trial0.json (taken at a28c66e; re-pinned for the
// guide path's passed-corner fix, GuidePath.PlanReusingDropsAPassedSharpCorner,
// and for the solves' rebound, SolvePool.ReboundClearsATightCornerTheFirstSolveCuts). A change of
// behaviour anywhere in the planner, the kernels or the simulator shows up
// here; when it is deliberate, regenerate the file (its "what" says how)
// and say why in the commit.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "tools/sim/evaluate.hpp"
#include "tools/sim/report.hpp"
#include "tools/sim/scenario.hpp"

namespace spot::sim {
namespace {

// SPOT's trials (λ_v > 0: the J_v disk sums and lattice) are bit-identical
// for one build, not across optimisation levels: GCC contracts a·b + c into
// an FMA inside the Highway per-target code (C++'s default
// -ffp-contract=fast), and where it does depends on inlining, which differs
// between the release preset's -O3 and the asan preset's -O2. The golden
// values are the release build's; under the sanitizers SPOT is left out and
// the other methods must still match to the last bit.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kReleaseFloatingPoint = false;
#else
constexpr bool kReleaseFloatingPoint = true;
#endif

TEST(Golden, DefaultEvaluationTrialZeroIsBitIdentical) {
  const std::filesystem::path file =
      std::filesystem::path(SPOT_SOURCE_DIR) / "tests/sim/golden/default_trial0.json";
  std::ifstream in(file);
  ASSERT_TRUE(in) << file;
  const nlohmann::json golden = nlohmann::json::parse(in);

  EvalOptions o;
  for (const char* name : {"street", "corner", "museum", "forest"})
    o.scenarios.push_back(builtin_scenario(name));
  o.methods = {Method::spot, Method::spot_star, Method::ego, Method::aasa};
  o.trials = 1;
  o.seed = 1;
  o.keep_logs = false;
  const EvalRun run = evaluate(o);
  const Results results = summarize(run.records, nlohmann::json::object(), {}, {});
  const nlohmann::json now = to_json(results)["trials"];

  std::map<std::string, const nlohmann::json*> by_key;
  for (const nlohmann::json& t : now)
    by_key[t["scenario"].get<std::string>() + "/" + t["method"].get<std::string>()] = &t;
  ASSERT_EQ(golden["trials"].size(), 16u);
  ASSERT_EQ(now.size(), 16u);
  for (const nlohmann::json& want : golden["trials"]) {
    const std::string key =
        want["scenario"].get<std::string>() + "/" + want["method"].get<std::string>();
    ASSERT_TRUE(by_key.count(key)) << key;
    if (!kReleaseFloatingPoint && want["method"] == "spot") continue;
    const nlohmann::json& got = *by_key.at(key);
    for (const auto& [field, value] : want.items()) {
      // JSON numbers are read and written round-trip exact: == is bitwise.
      EXPECT_EQ(got[field], value) << key << " " << field;
    }
  }
}

}  // namespace
}  // namespace spot::sim
