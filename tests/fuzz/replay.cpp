// Replays every fuzz target (tests/fuzz/fuzz_<target>.cc) on its seed corpus
// and its regressions, in the ordinary test suites (release, asan): an input
// that once crashed a target, kept in tests/fuzz/regressions/<target>/, must
// pass through it under every preset. A target aborts (spot::fuzz::check) or
// lets an exception escape when its contract breaks, which fails this test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace spot::fuzz {
int scenario_one_input(const std::uint8_t* data, std::size_t size);
int npy_one_input(const std::uint8_t* data, std::size_t size);
int kernel_inputs_one_input(const std::uint8_t* data, std::size_t size);
int planner_step_one_input(const std::uint8_t* data, std::size_t size);
int cli_one_input(const std::uint8_t* data, std::size_t size);
}  // namespace spot::fuzz

namespace {

namespace fs = std::filesystem;
using OneInput = int (*)(const std::uint8_t*, std::size_t);

// Runs `one` on every file of corpus/<target> and regressions/<target>;
// returns how many files there were.
int replay(const std::string& target, OneInput one) {
  int files = 0;
  for (const char* kind : {"corpus", "regressions"}) {
    const fs::path dir = fs::path(SPOT_FUZZ_DIR) / kind / target;
    if (!fs::is_directory(dir)) continue;
    std::vector<fs::path> paths;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.is_regular_file()) paths.push_back(e.path());
    }
    std::sort(paths.begin(), paths.end());
    for (const fs::path& p : paths) {
      SCOPED_TRACE(p.string());
      std::ifstream f(p, std::ios::binary);
      const std::vector<char> bytes((std::istreambuf_iterator<char>(f)),
                                    std::istreambuf_iterator<char>());
      EXPECT_EQ(one(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), 0);
      ++files;
    }
  }
  return files;
}

TEST(FuzzReplay, Scenario) { EXPECT_GE(replay("scenario", spot::fuzz::scenario_one_input), 7); }
TEST(FuzzReplay, Npy) { EXPECT_GE(replay("npy", spot::fuzz::npy_one_input), 2); }
TEST(FuzzReplay, KernelInputs) {
  EXPECT_GE(replay("kernel_inputs", spot::fuzz::kernel_inputs_one_input), 2);
}
TEST(FuzzReplay, PlannerStep) {
  EXPECT_GE(replay("planner_step", spot::fuzz::planner_step_one_input), 2);
}
TEST(FuzzReplay, Cli) { EXPECT_GE(replay("cli", spot::fuzz::cli_one_input), 3); }

}  // namespace
