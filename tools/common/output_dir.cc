// Output folders of the CLI (tools/common/output_dir.hpp).
#include "tools/common/output_dir.hpp"

#include <filesystem>
#include <system_error>

#include "spot/error.hpp"

namespace spot::tools {

void make_output_dir(const std::string& dir, const std::string& option) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InvalidArgument(option + ": cannot create " + dir + " (" + ec.message() + ")");
}

}  // namespace spot::tools
