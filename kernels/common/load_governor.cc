#include "kernels/common/load_governor.hpp"

#ifdef __linux__
#include <fcntl.h>
#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace spot::detail {
#ifdef __linux__
namespace {

// Reads a small /proc file into buf (NUL-terminated); false on failure.
bool read_small(const char* path, char* buf, std::size_t size) {
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const ssize_t n = ::read(fd, buf, size - 1);
  ::close(fd);
  if (n <= 0) return false;
  buf[n] = '\0';
  return true;
}

// The entries of /proc/self/task are read with getdents64 into a buffer on
// the stack (opendir would allocate: a step allocates nothing). A record of
// struct linux_dirent64: u64 d_ino, s64 d_off, u16 d_reclen, u8 d_type,
// then the NUL-terminated name.
constexpr std::size_t kReclenOffset = 16, kNameOffset = 19;

// This process's threads in state R (running or runnable), or -1.
int own_runnable() {
  const int dir = ::open("/proc/self/task", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir < 0) return -1;
  int running = 0;
  alignas(8) char entries[4096];
  char path[64], stat[512];
  for (;;) {
    const long n = ::syscall(SYS_getdents64, dir, entries, sizeof entries);
    if (n <= 0) break;
    for (long off = 0; off < n;) {
      unsigned short reclen = 0;
      std::memcpy(&reclen, entries + off + kReclenOffset, sizeof reclen);
      const char* name = entries + off + kNameOffset;
      off += reclen;
      if (reclen == 0) break;
      if (name[0] < '0' || name[0] > '9') continue;
      std::snprintf(path, sizeof path, "/proc/self/task/%.20s/stat", name);
      if (!read_small(path, stat, sizeof stat)) continue;  // the thread ended meanwhile
      const char* close_paren = std::strrchr(stat, ')');   // the name may hold spaces or ')'
      if (close_paren != nullptr && close_paren[1] == ' ' && close_paren[2] == 'R') ++running;
    }
  }
  ::close(dir);
  return running;
}

}  // namespace
#endif

bool sample_load(LoadSample& out) {
#ifdef __linux__
  char buf[128];
  if (!read_small("/proc/loadavg", buf, sizeof buf)) return false;
  // "0.50 0.40 0.30 R/T last_pid": R counts the runnable tasks, this one too.
  double l1 = 0, l5 = 0, l15 = 0;
  int runnable = 0, total = 0;
  if (std::sscanf(buf, "%lf %lf %lf %d/%d", &l1, &l5, &l15, &runnable, &total) != 5) return false;
  const int own = own_runnable();
  if (own < 1) return false;  // at least the calling thread is running
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) != 0) return false;
  out.cpus = CPU_COUNT(&set);
  // The two reads are not one snapshot: clamp a count that moved between.
  out.others_runnable = std::max(0, runnable - own);
  return out.cpus > 0;
#else
  (void)out;
  return false;
#endif
}

LoadGovernor::LoadGovernor(int window, int trigger, Sampler sampler)
    : window_(window), trigger_(trigger), sampler_(std::move(sampler)), free_(window, -1) {}

int LoadGovernor::threads(int max_threads) {
  if (max_threads <= 1) return 1;
  LoadSample s;
  int free_cpus = -1;  // no sample: counts as "all free"
  if (sampler_ && sampler_(s)) free_cpus = std::max(0, s.cpus - 1 - s.others_runnable);
  free_[next_] = free_cpus;
  next_ = (next_ + 1) % window_;
  count_ = std::min(count_ + 1, window_);
  const int helpers = max_threads - 1;
  int short_samples = 0, fewest = helpers;
  for (int k = 0; k < count_; ++k) {
    const int f = free_[k];
    if (f >= 0 && f < helpers) {
      ++short_samples;
      fewest = std::min(fewest, f);
    }
  }
  return short_samples >= trigger_ ? 1 + fewest : max_threads;
}

}  // namespace spot::detail
