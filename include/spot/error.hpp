// spot/error.hpp — the one exception type the library throws at its boundary.
//
// Every public function that takes parameters validates them first and throws
// spot::InvalidArgument with a one-line message naming the field and the
// allowed range, e.g. "BeliefParams.sigma_v: must be finite and >= 0 (got -1)".
// Nothing past validation throws; kernels never see NaN from bad parameters.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

#include "spot/export.hpp"

namespace spot SPOT_API {

class InvalidArgument : public std::invalid_argument {
 public:
  explicit InvalidArgument(const std::string& what) : std::invalid_argument(what) {}
};

namespace detail {
// Helpers for validate(): throw InvalidArgument naming `field` unless the
// condition holds. `owner` is the struct name, e.g. "BeliefParams".
void require_finite(const char* owner, const char* field, double value);
void require_range(const char* owner, const char* field, double value, double lo, double hi);
void require_positive(const char* owner, const char* field, double value);
void require_non_negative(const char* owner, const char* field, double value);
// Throws InvalidArgument("<owner>.<field>: <rule> (got <value>)"), the
// message the helpers above and every kernel's own checks use.
[[noreturn]] void fail(std::string_view owner, std::string_view field, std::string_view rule,
                       double value);
}  // namespace detail

}  // namespace SPOT_API
