// The `spot` CLI's App: every subcommand registered (tools/cli/commands.hpp).
#include <string>

#include "spot/version.hpp"
#include "tools/cli/commands.hpp"

namespace spot::cli {

void build_app(CLI::App& app, Action& action) {
  app.description(
      "spot — observation-aware planning kernels for a UAV with a steerable depth camera");
  app.set_version_flag("--version", std::string("spot ") + spot::version());
  app.require_subcommand(1);
  register_info(app, action);
  register_demo(app, action);
  register_kernels(app, action);
  register_eval(app, action);
  register_profile(app, action);
}

}  // namespace spot::cli
