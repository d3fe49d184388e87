// Subcommands of the `spot` CLI. Each registers itself on the CLI11 app and
// returns the process exit status: 0 success, 2 bad input (one-line reason
// on stderr naming the file and key), 1 internal failure (SPEC 7).
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace spot::cli {

// Set by a subcommand's callback; main() returns it.
using Action = std::function<int()>;

void register_info(CLI::App& app, Action& action);
void register_demo(CLI::App& app, Action& action);
void register_kernels(CLI::App& app, Action& action);
void register_eval(CLI::App& app, Action& action);  // eval, run, merge, generate
void register_profile(CLI::App& app, Action& action);

// The whole CLI on `app`: description, --version, one required subcommand,
// every register_* above. Parsing sets `action` and runs nothing else
// (main.cc runs it; tests/fuzz/fuzz_cli.cc only parses).
void build_app(CLI::App& app, Action& action);

}  // namespace spot::cli
