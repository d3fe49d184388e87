// libFuzzer target: the `spot` command line (tools/cli, CLI11), parsed as
// main() parses it (tools/cli/app.cc's build_app) but without running the
// command's work. Input: the arguments after "spot", separated by NUL bytes.
// Contract: parsing succeeds and selects a command (the action is set), or
// throws a CLI::ParseError (help and --version included; the help text is
// formatted as main() would print it); never another exception or a crash.
#include <cstdint>
#include <string>
#include <vector>

#include "tests/fuzz/fuzz_common.hpp"
#include "tools/cli/commands.hpp"

namespace spot::fuzz {

int cli_one_input(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> args{"spot"};
  std::string current;
  for (std::size_t k = 0; k < size; ++k) {
    if (data[k] == 0) {
      args.push_back(current);
      current.clear();
    } else {
      current.push_back(static_cast<char>(data[k]));
    }
  }
  if (!current.empty() || args.size() == 1) args.push_back(current);
  if (args.size() > 64) args.resize(64);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  CLI::App app;
  cli::Action action;
  cli::build_app(app, action);
  try {
    app.parse(static_cast<int>(args.size()), argv.data());
  } catch (const CLI::CallForHelp&) {
    check(!app.help().empty(), "help text");
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    check(!app.help("", CLI::AppFormatMode::All).empty(), "help text");
    return 0;
  } catch (const CLI::ParseError&) {
    return 0;
  }
  check(static_cast<bool>(action), "a parsed command line selects an action");
  return 0;
}

}  // namespace spot::fuzz

#ifndef SPOT_FUZZ_NO_MAIN
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return spot::fuzz::cli_one_input(data, size);
}
#endif
