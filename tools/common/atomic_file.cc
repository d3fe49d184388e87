// Atomic output files (tools/common/atomic_file.hpp).
#include "tools/common/atomic_file.hpp"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <unistd.h>

#include "spot/error.hpp"

namespace spot::tools {
namespace {

[[noreturn]] void fail(const std::string& path, int err) {
  throw InvalidArgument(path + ": cannot write (" + std::strerror(err != 0 ? err : EIO) + ")");
}

}  // namespace

std::string temp_path_for(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + ".tmp-" + std::to_string(static_cast<long>(::getpid())) + "-" +
         std::to_string(counter.fetch_add(1));
}

void commit_temp_file(const std::string& temp, const std::string& path) {
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(temp.c_str());
    fail(path, err);
  }
}

void write_file_atomic(const std::string& path, std::string_view bytes) {
  AtomicFile file(path, std::ios::out | std::ios::binary);
  file.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  file.commit();
}

AtomicFile::AtomicFile(std::string path, std::ios::openmode mode)
    : path_(std::move(path)), temp_(temp_path_for(path_)) {
  errno = 0;
  out_.open(temp_, mode | std::ios::out | std::ios::trunc);
  if (!out_) fail(path_, errno);
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    if (out_.is_open()) out_.close();
    std::remove(temp_.c_str());
  }
}

void AtomicFile::commit() {
  errno = 0;
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  const int err = errno;
  out_.close();
  if (!ok || out_.fail()) {
    std::remove(temp_.c_str());
    committed_ = true;
    fail(path_, err);
  }
  committed_ = true;
  commit_temp_file(temp_, path_);
}

}  // namespace spot::tools
