// Helpers shared by the libFuzzer targets (tests/fuzz/*.cc, docs/testing.md
// "Fuzzing"): a byte reader that never runs out (zeros past the end), a
// per-process temporary file for loaders that take a path, and a check that
// aborts with a message (libFuzzer reports the abort with the input).
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>

#include <unistd.h>

namespace spot::fuzz {

// Aborts (a crash libFuzzer saves) when `ok` is false.
inline void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz check failed: %s\n", what);
    std::abort();
  }
}

// Reads little-endian values from the input; past its end every read gives 0.
class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool empty() const { return pos_ >= size_; }
  std::uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }
  void bytes(void* out, std::size_t n) {
    auto* o = static_cast<std::uint8_t*>(out);
    for (std::size_t k = 0; k < n; ++k) o[k] = u8();
  }
  std::int16_t i16() {
    std::int16_t v;
    bytes(&v, sizeof v);
    return v;
  }
  double f64() {
    double v;
    bytes(&v, sizeof v);
    return v;
  }
  float f32() {
    float v;
    bytes(&v, sizeof v);
    return v;
  }
  // A number, mostly of a plausible size: tag 0–249 → int16 / 100 (±327.67,
  // 0.01 steps); 250 → NaN, 251 → +inf, 252 → −inf, 253 → 1e300,
  // 254 → 1e-300, 255 → 8 raw bytes (any double).
  double num() {
    const std::uint8_t tag = u8();
    switch (tag) {
      case 250:
        return std::numeric_limits<double>::quiet_NaN();
      case 251:
        return std::numeric_limits<double>::infinity();
      case 252:
        return -std::numeric_limits<double>::infinity();
      case 253:
        return 1e300;
      case 254:
        return 1e-300;
      case 255:
        return f64();
      default:
        return i16() / 100.0;
    }
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

// A file in /tmp named after the process and target, rewritten with each
// input and removed at exit.
class TempFile {
 public:
  explicit TempFile(const std::string& suffix)
      : path_("/tmp/spot_fuzz_" + std::to_string(::getpid()) + suffix) {}
  ~TempFile() { std::remove(path_.c_str()); }
  const std::string& write(const std::uint8_t* data, std::size_t size) {
    std::ofstream f(path_, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    check(static_cast<bool>(f), "cannot write the temporary file");
    return path_;
  }

 private:
  std::string path_;
};

}  // namespace spot::fuzz
