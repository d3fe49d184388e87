// Output folders of the CLI: created up front, so that a path that cannot be
// made is reported as bad input (spot::InvalidArgument, exit status 2) naming
// the option, before any work is done.
#pragma once

#include <string>

namespace spot::tools {

// Creates `dir` (and its parents); throws InvalidArgument
// "<option>: cannot create <dir> (<reason>)".
void make_output_dir(const std::string& dir, const std::string& option);

}  // namespace spot::tools
