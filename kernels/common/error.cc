// Validation helpers behind spot::InvalidArgument (include/spot/error.hpp).
#include "spot/error.hpp"

#include <cmath>
#include <sstream>

namespace spot::detail {

void fail(std::string_view owner, std::string_view field, std::string_view rule, double value) {
  std::ostringstream os;
  os << owner << "." << field << ": " << rule << " (got " << value << ")";
  throw InvalidArgument(os.str());
}

void require_finite(const char* owner, const char* field, double value) {
  if (!std::isfinite(value)) fail(owner, field, "must be finite", value);
}

void require_range(const char* owner, const char* field, double value, double lo, double hi) {
  if (!std::isfinite(value) || value < lo || value > hi) {
    std::ostringstream rule;
    rule << "must be finite and in [" << lo << ", " << hi << "]";
    fail(owner, field, rule.str(), value);
  }
}

void require_positive(const char* owner, const char* field, double value) {
  if (!std::isfinite(value) || !(value > 0)) fail(owner, field, "must be finite and > 0", value);
}

void require_non_negative(const char* owner, const char* field, double value) {
  if (!std::isfinite(value) || value < 0) fail(owner, field, "must be finite and >= 0", value);
}

}  // namespace spot::detail
