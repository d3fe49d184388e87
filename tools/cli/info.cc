// `spot info`: the build, the SIMD targets this CPU can run and the threads.
#include <cstdio>

#include "spot/dispatch.hpp"
#include "spot/version.hpp"
#include "tools/cli/commands.hpp"
#include "tools/common/build_info.hpp"

namespace spot::cli {

void register_info(CLI::App& app, Action& action) {
  CLI::App* cmd =
      app.add_subcommand("info", "Print the version, the SIMD targets and the thread count in use");
  cmd->callback([&action] {
    action = [] {
      const tools::BuildInfo& build = tools::build_info();
      std::printf("spot kernels %s (commit %s%s)\n", version(), build.commit,
                  build.dirty ? ", modified" : "");
      std::printf("simd target : %s\n", current_target().c_str());
      std::printf("available   :");
      for (const auto& t : available_targets()) std::printf(" %s", t.c_str());
      std::printf("\nthreads     : %d\n", num_threads());
      std::printf("(pin a target with SPOT_TARGET=scalar|sse4|avx2|avx512|best)\n");
      return 0;
    };
  });
}

}  // namespace spot::cli
