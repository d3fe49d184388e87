// What built this binary, for reports: the git commit (and whether the tree
// had uncommitted changes), the compiler and the flags.
#pragma once

namespace spot::tools {

struct BuildInfo {
  const char* commit;      // short hash, or "unknown" outside a git checkout
  bool dirty;              // tracked files differed from the commit
  const char* compiler;    // e.g. "GNU 12.2.0"
  const char* build_type;  // e.g. "Release"
  const char* flags;       // CMAKE_CXX_FLAGS + the build type's flags
};

const BuildInfo& build_info();

}  // namespace spot::tools
