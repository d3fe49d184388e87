// Test helpers shared by every domain: run a check once per SIMD target the
// CPU supports, and with a given OpenMP thread count.
#pragma once

#include <gtest/gtest.h>
#include <omp.h>

#include <string>

#include "spot/error.hpp"

#include "spot/dispatch.hpp"

namespace spot::test {

// Calls fn(target_name) once per target of spot::available_targets(), with
// that target pinned; restores "best" afterwards.
template <typename F>
void for_each_target(F&& fn) {
  for (const std::string& target : spot::available_targets()) {
    spot::set_target(target);
    SCOPED_TRACE("SIMD target " + target);
    fn(target);
  }
  spot::set_target("best");
}

// Runs fn with `threads` OpenMP threads, restoring the previous count.
template <typename F>
void with_threads(int threads, F&& fn) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  fn();
  omp_set_num_threads(saved);
}

// Expects fn() to throw spot::InvalidArgument whose message contains `field`
// (the library's errors name the field, e.g. "FovParams.hfov_deg: ...").
template <typename F>
void expect_throws_naming(F&& fn, const std::string& field) {
  try {
    fn();
    ADD_FAILURE() << "no exception; expected one naming " << field;
  } catch (const spot::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

}  // namespace spot::test
