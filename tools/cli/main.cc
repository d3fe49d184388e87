// The `spot` command line tool: subcommand dispatch and the exit-status
// convention (0 ok, 2 bad input, 1 internal failure).
#include <cstdio>
#include <exception>
#include <string>

#include "spot/error.hpp"
#include "tools/cli/commands.hpp"

// LeakSanitizer (asan preset): fontconfig keeps its caches, filled by cairo's
// text rendering in the pictures, until exit by design.
extern "C" const char* __lsan_default_suppressions() { return "leak:libfontconfig.so\n"; }

int main(int argc, char** argv) {
  CLI::App app;
  spot::cli::Action action;
  spot::cli::build_app(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  try {
    return action ? action() : 0;
  } catch (const spot::InvalidArgument& e) {
    std::fprintf(stderr, "spot: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "spot: internal error: %s\n", e.what());
    return 1;
  }
}
