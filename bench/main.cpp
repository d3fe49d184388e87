// spot_bench entry point: Google Benchmark's main plus context lines saying
// which SIMD target and how many threads the run used.
#include <benchmark/benchmark.h>

#include "spot/dispatch.hpp"

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("spot_simd_target", spot::current_target());
  std::string targets;
  for (const auto& t : spot::available_targets()) targets += (targets.empty() ? "" : ",") + t;
  benchmark::AddCustomContext("spot_available_targets", targets);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
