// spot::version(): the library's own version, fixed when it was compiled.
#include "spot/version.hpp"

namespace spot {

const char* version() noexcept { return SPOT_VERSION_STRING; }

}  // namespace spot
