// `spot info`: the build, the SIMD targets this CPU can run and the threads.
#include <cstdio>

#include "spot/dispatch.hpp"
#include "tools/cli/commands.hpp"

namespace spot::cli {

void register_info(CLI::App& app, Action& action) {
  CLI::App* cmd = app.add_subcommand("info", "Print the SIMD targets and thread count in use");
  cmd->callback([&action] {
    action = [] {
      std::printf("spot kernels\n");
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
