// libFuzzer target: the scenario YAML loader (tools/sim/scenario.cc, SPEC
// §4.1), also the form generated worlds are written in (scenario_to_yaml).
// Input: the YAML text. Contract: parse_scenario returns a scenario or throws
// spot::InvalidArgument; an accepted scenario is written back by
// scenario_to_yaml into text the loader accepts again and writes identically
// (the round trip spot generate relies on; the same source name, which the
// text's first comment line carries), and its motions can be made.
// The path loader (load_scenario_file) reads the same text from a file.
#include <cstdint>
#include <string>

#include "spot/error.hpp"
#include "tests/fuzz/fuzz_common.hpp"
#include "tools/sim/family.hpp"
#include "tools/sim/scenario.hpp"

namespace spot::fuzz {

int scenario_one_input(const std::uint8_t* data, std::size_t size) {
  static TempFile file(".scenario.yaml");
  const std::string text(reinterpret_cast<const char*>(data), size);
  sim::Scenario s;
  try {
    s = sim::parse_scenario(text, "fuzz.yaml");
  } catch (const InvalidArgument&) {
    // From the file too: the same verdict.
    try {
      sim::load_scenario_file(file.write(data, size));
    } catch (const InvalidArgument&) {
      return 0;
    }
    check(false, "load_scenario_file accepted what parse_scenario rejected");
  }
  sim::load_scenario_file(file.write(data, size));
  const std::string yaml = sim::scenario_to_yaml(s);
  const sim::Scenario again = sim::parse_scenario(yaml, "fuzz.yaml");
  check(sim::scenario_to_yaml(again) == yaml, "scenario_to_yaml round trip differs");
  const auto motions = sim::make_motions(s, 7);
  check(motions.size() == s.dynamics.size(), "one motion per dynamic obstacle");
  return 0;
}

}  // namespace spot::fuzz

#ifndef SPOT_FUZZ_NO_MAIN
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return spot::fuzz::scenario_one_input(data, size);
}
#endif
