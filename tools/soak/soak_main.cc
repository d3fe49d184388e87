// spot_soak — a long run of the planner in closed loop over generated worlds
// (issue #17 item 4; docs/performance.md "Soak"). It flies method SPOT
// (tools/sim/trial.hpp's method_params at the simulator's defaults) through
// the worlds of tools/sim/family.hpp, one Planner per episode, until
// --cycles planner steps have run, and writes a JSON report:
//
//  - heap allocations per step: every malloc/calloc/realloc/memalign/
//    posix_memalign/aligned_alloc/valloc (so operator new too) of any
//    thread — the OpenMP and TBB helpers included — counted while a
//    Planner::step is running on the main thread, nowhere else. Steady
//    state = steps with index >= --warmup (default 60, 2 s of frames) of
//    each Planner instance; the first --warmup steps of each instance are
//    reported apart as warm-up allocations.
//  - RSS (/proc/self/statm) sampled every --rss-every steps; the baseline is
//    the sample at the end of the warm-up phase (the first 10 % of the
//    cycles, and at least the first episode's warm-up); growth = last −
//    baseline, max_growth = max − baseline.
//  - the wall time of each step (steady_clock around Planner::step), all
//    steps and replanning steps apart: p50, p99, p99.9, max and a histogram
//    on log-spaced bins (10 per decade from 1 µs). Timings only inform; the
//    test of this tool asserts the allocation and RSS properties, never a
//    time.
//  - tail-latency attribution (JSON `tail`, tools/soak/tail_report.hpp;
//    docs/performance.md "Tail latency"): per cycle the stage times and work
//    counters of PlannerOutput, the minor page faults (getrusage) and Embree
//    commits of the step; the --slowest K slowest replans with their
//    breakdown, a log2 histogram, each counter's correlation with the cycle
//    time. --records FILE writes one CSV line per replan (for the plot of
//    tools/soak/tail_plot.py).
//
// It is a separate executable, not a `spot` subcommand, because it replaces
// the process's allocator entry points (below) to count; the `spot` CLI keeps
// the plain allocator. Under AddressSanitizer (which owns malloc) only
// operator new/delete are replaced, so C-level allocations are not counted
// there; the JSON says which ("counter").
//
// Embree's BVH build is counted apart: this executable defines
// rtcCommitScene (found before libembree3's for the whole process; it
// forwards to the library's through dlsym(RTLD_NEXT)), and the steady-state
// allocations made, on any thread, while a commit runs are reported as
// `steady_in_embree_commit` beside the number of commits — what the planner
// cannot remove without giving up Embree (docs/performance.md "Soak").
// Likewise __cxa_throw: a C++ exception object is heap-allocated, so the
// allocations outside Embree's commits of a step during which an exception
// was thrown (the optimizer's error paths: time budget, a line search that
// stepped to a non-finite point) are reported apart as
// `steady_in_throwing_steps`; `steady_other` is what is left.
//
// SPOT_SOAK_SITES=FILE also records the call stack of every steady-state
// allocation and writes them to FILE, resolved to file:line by addr2line
// (build with -g for lines, docs/performance.md "Soak"),
// grouped by the innermost frame in kernels/ or include/spot/.
//
// Exit status: 0 ok, 2 bad option (one line naming it), 1 internal failure.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <omp.h>
#include <dlfcn.h>
#include <execinfo.h>
#include <sys/resource.h>
#include <unistd.h>

#include "spot/angle.hpp"
#include "spot/error.hpp"
#include "spot/planner.hpp"
#include "spot/version.hpp"
#include "tools/common/atomic_file.hpp"
#include "tools/common/box_world.hpp"
#include "tools/sim/family.hpp"
#include "tools/sim/rng.hpp"
#include "tools/sim/trial.hpp"
#include "tools/sim/world.hpp"
#include "tools/soak/tail_report.hpp"

// ------------------------------------------------------------ allocation hook
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
std::atomic<long> g_bytes{0};
std::atomic<bool> g_steady{false};
std::atomic<bool> g_in_commit{false};       // an Embree rtcCommitScene is running
std::atomic<long> g_commit_allocations{0};  // steady-state ones made during a commit
std::atomic<long> g_commits{0};             // steady-state commits
std::atomic<long> g_commits_all{0};         // every commit (warm-up too)
std::atomic<long> g_throws{0};              // exceptions thrown while counting
}  // namespace
// Called for each allocation counted in steady state: a place for a
// debugger's breakpoint (gdb -ex 'break spot_soak_steady_allocation') to
// find which call allocates.
extern "C" __attribute__((noinline)) void spot_soak_steady_allocation() { asm volatile(""); }
namespace {
// Allocation sites (SPOT_SOAK_SITES=FILE): each steady-state allocation's
// call stack (backtrace(3), kSiteDepth frames) is counted in a fixed table
// (no allocation inside the hook); at the end the sites are resolved with
// addr2line (file:line, inlined frames too; a -g build gives lines) and
// written to FILE, most frequent first, with counts per steady-state cycle.
constexpr int kSiteDepth = 24, kSiteSlots = 4096;  // deep enough to leave Embree/TBB
struct Site {
  std::atomic<std::uint64_t> key{0};
  void* frames[kSiteDepth] = {};
  int depth = 0;
  std::atomic<long> count{0};
};
Site g_sites[kSiteSlots];
std::atomic<bool> g_record_sites{false};
std::atomic<long> g_sites_dropped{0};
thread_local bool t_in_hook = false;

__attribute__((noinline)) void record_site() {
  if (t_in_hook) return;
  t_in_hook = true;
  void* frames[kSiteDepth + 2];
  const int n = backtrace(frames, kSiteDepth + 2);
  const int skip = std::min(n, 2);  // record_site and count's caller (the hooked entry point)
  std::uint64_t h = 0x9e3779b97f4a7c15ULL;
  for (int i = skip; i < n; ++i)
    h = (h ^ reinterpret_cast<std::uintptr_t>(frames[i])) * 0x100000001b3ULL;
  if (h == 0) h = 1;
  for (int probe = 0; probe < kSiteSlots; ++probe) {
    Site& s = g_sites[(h + static_cast<std::uint64_t>(probe)) % kSiteSlots];
    std::uint64_t expected = 0;
    if (s.key.load(std::memory_order_acquire) == h) {
      s.count.fetch_add(1, std::memory_order_relaxed);
      t_in_hook = false;
      return;
    }
    if (s.key.compare_exchange_strong(expected, ~std::uint64_t{0})) {  // claim, then fill
      s.depth = n - skip;
      for (int i = skip; i < n; ++i) s.frames[i - skip] = frames[i];
      s.count.store(1, std::memory_order_relaxed);
      s.key.store(h, std::memory_order_release);
      t_in_hook = false;
      return;
    }
  }
  g_sites_dropped.fetch_add(1, std::memory_order_relaxed);
  t_in_hook = false;
}

inline void count(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    g_bytes.fetch_add(static_cast<long>(n), std::memory_order_relaxed);
    if (g_steady.load(std::memory_order_relaxed)) {
      if (g_in_commit.load(std::memory_order_relaxed))
        g_commit_allocations.fetch_add(1, std::memory_order_relaxed);
      spot_soak_steady_allocation();
      if (g_record_sites.load(std::memory_order_relaxed)) record_site();
    }
  }
}
}  // namespace

// ------------------------------------------------- Embree's commit, apart
struct RTCSceneTy;  // embree3/rtcore_scene.h: typedef struct RTCSceneTy* RTCScene
namespace {
using CommitFn = void (*)(RTCSceneTy*);
CommitFn g_real_commit = nullptr;  // libembree3's, resolved in run() before counting
}  // namespace
extern "C" void rtcCommitScene(RTCSceneTy* scene) {
  if (g_real_commit == nullptr) {  // a commit before run() (none in this tool)
    g_real_commit = reinterpret_cast<CommitFn>(dlsym(RTLD_NEXT, "rtcCommitScene"));
    if (g_real_commit == nullptr) std::abort();
  }
  const bool counting = g_counting.load() && g_steady.load();
  if (counting) g_commits.fetch_add(1);
  g_commits_all.fetch_add(1);
  g_in_commit.store(true);
  g_real_commit(scene);
  g_in_commit.store(false);
}

// ------------------------------------------------- exceptions thrown, counted
namespace {
using ThrowFn = void (*)(void*, void*, void (*)(void*));
ThrowFn g_real_throw = nullptr;  // libstdc++'s, resolved in run() before counting
}  // namespace
// The signature GCC declares (ext/concurrence.h; <cxxabi.h> has std::type_info*).
extern "C" void __cxa_throw(void* object, void* type, void (*destructor)(void*)) {
  if (g_real_throw == nullptr) {
    g_real_throw = reinterpret_cast<ThrowFn>(dlsym(RTLD_NEXT, "__cxa_throw"));
    if (g_real_throw == nullptr) std::abort();
  }
  if (g_counting.load()) g_throws.fetch_add(1);
  g_real_throw(object, type, destructor);
  std::abort();  // not reached: the real __cxa_throw does not return
}

#if defined(__SANITIZE_ADDRESS__)
constexpr const char* kCounter = "operator new (AddressSanitizer build: malloc not hooked)";
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  count(n);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
// The nothrow forms too (std::stable_sort's temporary buffer): otherwise
// ASan's nothrow new allocates and the replaced delete above frees with
// free(), an alloc-dealloc mismatch.
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  count(n);
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return operator new(n, std::nothrow);
}
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
#pragma GCC diagnostic pop
#else
constexpr const char* kCounter = "malloc family (glibc __libc_* forwarding), every thread";
// glibc's own entry points; the definitions below replace the public names
// for the whole process (libstdc++'s operator new, Embree, TBB, OpenMP).
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t n) {
  count(n);
  return __libc_malloc(n);
}
void* calloc(std::size_t k, std::size_t n) {
  count(k * n);
  return __libc_calloc(k, n);
}
void* realloc(void* p, std::size_t n) {
  count(n);
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t a, std::size_t n) {
  count(n);
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  count(n);
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  if (a % sizeof(void*) != 0 || (a & (a - 1)) != 0) return EINVAL;
  count(n);
  void* p = __libc_memalign(a, n);
  if (p == nullptr && n != 0) return ENOMEM;
  *out = p;
  return 0;
}
void* valloc(std::size_t n) {
  count(n);
  return __libc_memalign(static_cast<std::size_t>(sysconf(_SC_PAGESIZE)), n);
}
}
#endif

namespace {

using spot::InvalidArgument;
using Clock = std::chrono::steady_clock;

long rss_bytes() {
  long pages = 0, resident = 0;
  if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return resident * sysconf(_SC_PAGESIZE);
}

// Step wall times: exact percentiles from the stored samples (reserved up
// front) and a log-spaced histogram, 10 bins per decade from 1 µs to 100 s.
struct Times {
  std::vector<double> samples;
  static constexpr int kPerDecade = 10, kDecades = 8;
  std::vector<long> bins = std::vector<long>(kPerDecade * kDecades + 2, 0);  // [under, ..., over]
  void add(double s) {
    samples.push_back(s);
    const double b = std::floor(std::log10(std::max(s, 1e-300) / 1e-6) * kPerDecade);
    const int i = b < 0                        ? 0
                  : b >= kPerDecade * kDecades ? kPerDecade * kDecades + 1
                                               : 1 + static_cast<int>(b);
    ++bins[static_cast<std::size_t>(i)];
  }
  nlohmann::json json() const {
    nlohmann::json j;
    j["count"] = samples.size();
    if (samples.empty()) return j;
    std::vector<double> s = samples;
    std::sort(s.begin(), s.end());
    const auto q = [&](double p) {  // nearest rank
      const std::size_t k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(s.size())));
      return s[std::min(s.size() - 1, k == 0 ? 0 : k - 1)];
    };
    j["p50_s"] = q(0.5);
    j["p99_s"] = q(0.99);
    j["p999_s"] = q(0.999);
    j["max_s"] = s.back();
    double sum = 0;
    for (double x : s) sum += x;
    j["mean_s"] = sum / static_cast<double>(s.size());
    nlohmann::json h = nlohmann::json::array();
    for (std::size_t i = 0; i < bins.size(); ++i) {
      if (bins[i] == 0) continue;
      const double lo =
          i == 0 ? 0.0 : 1e-6 * std::pow(10.0, (static_cast<double>(i) - 1) / kPerDecade);
      const double hi = i + 1 == bins.size()
                            ? INFINITY
                            : 1e-6 * std::pow(10.0, static_cast<double>(i) / kPerDecade);
      h.push_back({{"lo_s", lo},
                   {"hi_s", std::isinf(hi) ? nlohmann::json(nullptr) : nlohmann::json(hi)},
                   {"count", bins[i]}});
    }
    j["histogram"] = h;
    return j;
  }
};

struct Options {
  long cycles = 100000;
  int worlds = 8;  // distinct worlds, flown in turn (world i: family i mod 4, index i)
  std::uint64_t world_seed = 1;
  std::uint64_t seed = 1;
  int warmup = 60;
  int rss_every = 100;
  int threads = 1;
  double episode_time = 20.0;        // s of simulated time per episode at most
  int slowest = 20;                  // replans listed with their breakdown in `tail`
  int reallocation_iterations = -1;  // PlannerParams::reallocation_max_iterations; -1: default
  int escape_directions = -1;        // PlannerParams::escape_directions; -1: default (12)
  std::string out;
  std::string records;  // CSV of the replans (empty: none)
};

struct Episode {
  std::string world;
  long steps = 0, replans = 0, warmup_allocations = 0, steady_allocations = 0;
  std::string end;
};

// The steady-state allocation sites recorded by record_site(), resolved with
// addr2line (one call per module) and written to `path`, most frequent first.
// "project frame" is the innermost frame in kernels/ or include/spot/: the
// line of the library that made the allocating call.
void write_sites(const std::string& path, long steady_steps) {
  std::vector<const Site*> sites;
  for (const Site& s : g_sites)
    if (s.key.load() != 0 && s.count.load() > 0) sites.push_back(&s);
  std::sort(sites.begin(), sites.end(),
            [](const Site* a, const Site* b) { return a->count.load() > b->count.load(); });
  Dl_info self{};
  dladdr(reinterpret_cast<void*>(&write_sites), &self);
  char exe[4096] =
      {};  // this executable's path for addr2line (not /proc/self/exe: that is addr2line's)
  if (readlink("/proc/self/exe", exe, sizeof exe - 1) <= 0)
    std::snprintf(exe, sizeof exe, "%s", self.dli_fname);
  // module -> offsets; (module, offset) -> resolved lines.
  std::map<std::string, std::vector<std::uintptr_t>> wanted;
  const auto locate = [&](void* frame) {
    Dl_info info{};
    // A return address: the call is the byte before it.
    void* at = reinterpret_cast<void*>(reinterpret_cast<std::uintptr_t>(frame) - 1);
    if (dladdr(at, &info) == 0 || info.dli_fname == nullptr)
      return std::make_pair(std::string("?"), std::uintptr_t{0});
    std::string module = info.dli_fbase == self.dli_fbase ? std::string(exe) : info.dli_fname;
    return std::make_pair(module, reinterpret_cast<std::uintptr_t>(at) -
                                      reinterpret_cast<std::uintptr_t>(info.dli_fbase));
  };
  for (const Site* s : sites)
    for (int i = 0; i < s->depth; ++i) {
      const auto [module, offset] = locate(s->frames[i]);
      if (module != "?") wanted[module].push_back(offset);
    }
  std::map<std::pair<std::string, std::uintptr_t>, std::string> resolved;
  for (auto& [module, offsets] : wanted) {
    std::sort(offsets.begin(), offsets.end());
    offsets.erase(std::unique(offsets.begin(), offsets.end()), offsets.end());
    for (std::size_t b = 0; b < offsets.size(); b += 200) {
      std::string cmd = "addr2line -C -f -i -p -e '" + module + "'";
      const std::size_t e = std::min(offsets.size(), b + 200);
      char hex[32];
      for (std::size_t i = b; i < e; ++i) {
        std::snprintf(hex, sizeof hex, " 0x%lx", static_cast<unsigned long>(offsets[i]));
        cmd += hex;
      }
      std::FILE* p = popen(cmd.c_str(), "r");
      if (p == nullptr) continue;
      std::size_t i = b - 1;
      char line[4096];
      while (std::fgets(line, sizeof line, p) != nullptr) {
        std::string l(line);
        if (!l.empty() && l.back() == '\n') l.pop_back();
        if (l.rfind(" (inlined by) ", 0) != 0) ++i;
        if (i >= e) break;
        std::string& r = resolved[{module, offsets[i]}];
        r += (r.empty() ? "" : "\n        ") + l;
      }
      pclose(p);
    }
  }
  std::string text;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "# spot_soak steady-state allocation sites: %zu call stacks, %ld steady steps%s\n",
                sites.size(), steady_steps,
                g_sites_dropped.load() > 0 ? " (table full: some dropped)" : "");
  text += buf;
  // Per project frame (the library line that allocates), then every stack.
  std::map<std::string, long> by_line;
  std::vector<std::string> project(sites.size());
  for (std::size_t k = 0; k < sites.size(); ++k) {
    for (int i = 0; i < sites[k]->depth && project[k].empty(); ++i) {
      const auto key = locate(sites[k]->frames[i]);
      const std::string& r = resolved[key];
      std::size_t pos = 0;
      while (pos < r.size()) {
        std::size_t end = r.find('\n', pos);
        if (end == std::string::npos) end = r.size();
        const std::string l = r.substr(pos, end - pos);
        if (l.find("/kernels/") != std::string::npos ||
            l.find("/include/spot/") != std::string::npos) {
          project[k] = l.substr(l.find_first_not_of(' '));
          if (project[k].rfind("(inlined by) ", 0) == 0) project[k] = project[k].substr(13);
          break;
        }
        pos = end + 1;
      }
    }
    if (project[k].empty()) project[k] = "(no kernels/ frame)";
    by_line[project[k]] += sites[k]->count.load();
  }
  std::vector<std::pair<long, std::string>> lines;
  for (const auto& [l, c] : by_line) lines.emplace_back(c, l);
  std::sort(lines.rbegin(), lines.rend());
  text += "\n## by project frame (allocations per steady cycle, total)\n";
  for (const auto& [c, l] : lines) {
    std::snprintf(buf, sizeof buf, "%10.4f %10ld  ",
                  steady_steps ? static_cast<double>(c) / steady_steps : 0.0, c);
    text += buf + l + "\n";
  }
  text += "\n## call stacks\n";
  for (std::size_t k = 0; k < sites.size(); ++k) {
    std::snprintf(buf, sizeof buf, "\n[%zu] %.4f per steady cycle (%ld)  ", k,
                  steady_steps ? static_cast<double>(sites[k]->count.load()) / steady_steps : 0.0,
                  sites[k]->count.load());
    text += buf + project[k] + "\n";
    for (int i = 0; i < sites[k]->depth; ++i) {
      const auto key = locate(sites[k]->frames[i]);
      const auto it = resolved.find(key);
      std::snprintf(buf, sizeof buf, "  #%-2d %s+0x%lx  ", i, key.first.c_str(),
                    static_cast<unsigned long>(key.second));
      text += buf + (it == resolved.end() ? std::string("??") : it->second) + "\n";
    }
  }
  spot::tools::write_file_atomic(path, text);
}

int run(const Options& o) {
  if (o.cycles < 1) throw InvalidArgument("--cycles: must be >= 1");
  if (o.worlds < 1 || o.worlds > 10000) throw InvalidArgument("--worlds: must be in [1, 10000]");
  if (o.warmup < 0) throw InvalidArgument("--warmup: must be >= 0");
  if (o.rss_every < 1) throw InvalidArgument("--rss-every: must be >= 1");
  if (o.threads < 1 || o.threads > 256) throw InvalidArgument("--threads: must be in [1, 256]");
  if (!(std::isfinite(o.episode_time) && o.episode_time > 0.0))
    throw InvalidArgument("--episode-time: must be finite and > 0");
  if (o.out.empty()) throw InvalidArgument("--out: required (the JSON report)");
  if (o.slowest < 0 || o.slowest > 100000)
    throw InvalidArgument("--slowest: must be in [0, 100000]");

  const char* sites_path = std::getenv("SPOT_SOAK_SITES");
  if (sites_path != nullptr && *sites_path != '\0') {
    void* prime[4];
    backtrace(prime, 4);  // loads libgcc_s's unwinder (which allocates) before counting
    g_record_sites.store(true);
  }
  g_real_commit = reinterpret_cast<CommitFn>(dlsym(RTLD_NEXT, "rtcCommitScene"));
  g_real_throw = reinterpret_cast<ThrowFn>(dlsym(RTLD_NEXT, "__cxa_throw"));
  spot::sim::SimConfig config;
  config.planner_threads = o.threads;
  config.reallocation_iterations = o.reallocation_iterations;
  config.escape_directions = o.escape_directions;
  config.validate();
  omp_set_num_threads(o.threads);
  const spot::PlannerParams params = spot::sim::method_params(spot::sim::Method::spot, config);
  const spot::DepthIntrinsics intrinsics = spot::tools::intrinsics_for_hfov(
      params.sensor.hfov_deg, config.image_width, config.image_height);
  std::vector<spot::sim::Scenario> worlds;
  const std::vector<std::string>& families = spot::sim::family_names();
  for (int i = 0; i < o.worlds; ++i)
    worlds.push_back(spot::sim::generate_world(
        families[static_cast<std::size_t>(i) % families.size()], i, o.world_seed));

  Times all, replans;
  all.samples.reserve(static_cast<std::size_t>(o.cycles));
  replans.samples.reserve(static_cast<std::size_t>(o.cycles));
  std::vector<long> rss;
  rss.reserve(static_cast<std::size_t>(o.cycles / o.rss_every + 2));
  std::vector<Episode> episodes;
  // Written in place (resize: the pages are touched here, before the RSS
  // baseline and outside the timed steps).
  std::vector<spot::soak::CycleRecord> records(static_cast<std::size_t>(o.cycles));
  std::vector<std::string> episode_world;
  long warmup_allocs = 0, steady_allocs = 0, warmup_bytes = 0, steady_bytes = 0, steady_steps = 0;
  long steps_with_alloc = 0, max_step_allocs = 0;
  long in_throwing_steps = 0, throwing_steps = 0;  // outside Embree's commits
  long baseline_at = std::max(o.cycles / 10, 1L);
  long baseline = -1;
  long cycle = 0;
  spot::sim::Rng rng(spot::sim::splitmix64_mix(o.seed));
  const double frame_dt = 1.0 / config.frame_rate, h = frame_dt / config.substeps;

  for (int e = 0; cycle < o.cycles; ++e) {
    const spot::sim::Scenario& scenario = worlds[static_cast<std::size_t>(e % o.worlds)];
    spot::sim::SimWorld world(scenario);
    std::vector<spot::sim::DynamicMotion> motions =
        spot::sim::make_motions(scenario, o.seed + static_cast<std::uint64_t>(e));
    std::vector<Eigen::Vector2d> positions(motions.size());
    spot::sim::DepthRender render;
    std::vector<spot::Detection> detections;
    detections.reserve(motions.size());
    Episode ep;
    ep.world = scenario.name;
    episode_world.push_back(scenario.name);
    ep.end = "cycles";
    spot::Planner planner(params, scenario.start);
    Eigen::Vector3d p = scenario.start, v = Eigen::Vector3d::Zero(), a = Eigen::Vector3d::Zero();
    double yaw = std::atan2(scenario.goal.y() - p.y(), scenario.goal.x() - p.x()), yaw_target = yaw;
    const spot::UniformBSpline* trajectory = nullptr;
    double trajectory_start = 0.0;
    const int frames =
        static_cast<int>(std::ceil(std::min(o.episode_time, scenario.time_limit) / frame_dt));
    for (int k = 0; k <= frames && cycle < o.cycles; ++k) {
      const double t = k * frame_dt;
      bool collided = false;
      for (int s = 1; k > 0 && s <= config.substeps; ++s) {  // the trial's tracking controller
        Eigen::Vector3d pr = p, vr = Eigen::Vector3d::Zero(), ar = Eigen::Vector3d::Zero();
        if (trajectory != nullptr) {
          const double tl = std::clamp((k - 1) * frame_dt + s * h - trajectory_start, 0.0,
                                       trajectory->duration());
          pr = trajectory->position(tl);
          vr = trajectory->velocity(tl);
          ar = trajectory->acceleration(tl);
        }
        Eigen::Vector3d acc = ar + config.tracking_kp * (pr - p) + config.tracking_kd * (vr - v);
        if (acc.norm() > config.accel_limit) acc *= config.accel_limit / acc.norm();
        const Eigen::Vector3d p0 = p;
        v += h * acc;
        if (v.norm() > config.speed_limit) v *= config.speed_limit / v.norm();
        p += h * v;
        a = acc;
        yaw = spot::wrap_angle(yaw + std::clamp(spot::wrap_angle(yaw_target - yaw),
                                                -config.servo_rate * h, config.servo_rate * h));
        for (std::size_t i = 0; i < motions.size(); ++i)
          positions[i] = motions[i].update((k - 1) * frame_dt + s * h, p);
        world.set_dynamic_positions(positions);
        if (world.swept_clearance(p0.head<2>(), p.head<2>(), config.uav_radius) < 0.0)
          collided = true;
      }
      if (k == 0) {
        for (std::size_t i = 0; i < motions.size(); ++i) positions[i] = motions[i].update(0.0, p);
        world.set_dynamic_positions(positions);
      }
      if (collided) {
        ep.end = "collision";
        break;
      }
      if ((p.head<2>() - scenario.goal.head<2>()).norm() < params.goal_tolerance) {
        ep.end = "goal";
        break;
      }
      const spot::CameraPose3D camera{p.x(), p.y(), p.z() + params.camera_height, yaw};
      world.render(camera, intrinsics, params.sensor.range_min, params.sensor.range_max, render);
      detections.clear();
      for (std::size_t i = 0; i < motions.size(); ++i) {
        if (render.dynamic_hits[i] < config.min_hits) continue;
        const Eigen::Vector3d c = render.hit_sum[i] / render.dynamic_hits[i];
        spot::Detection d;
        d.x = c.x() + config.detection_noise * rng.normal();
        d.y = c.y() + config.detection_noise * rng.normal();
        d.cov_xx = d.cov_yy = std::max(config.detection_noise * config.detection_noise, 1e-6);
        d.radius = scenario.dynamics[i].radius;
        detections.push_back(d);
      }
      spot::SensorFrame frame;
      frame.time = t;
      frame.camera = camera;
      frame.depth = render.depth.data();
      frame.depth_stride = config.image_width;
      frame.intrinsics = intrinsics;
      frame.dynamic_mask = render.dynamic_mask.data();
      frame.detections = detections;
      spot::PlannerInput in;
      in.time = t;
      in.position = p;
      in.velocity = v;
      in.acceleration = a;
      in.camera_yaw = yaw;
      in.goal = scenario.goal;
      in.frames = std::span(&frame, 1);

      const long a0 = g_allocations.load(), b0 = g_bytes.load();
      const long c0 = g_commit_allocations.load(), x0 = g_throws.load();
      const long commits0 = g_commits_all.load();
      rusage u0{};
      getrusage(RUSAGE_SELF, &u0);
      const auto t0 = Clock::now();
      g_steady.store(ep.steps >= o.warmup);
      g_counting.store(true);
      const spot::PlannerOutput& out = planner.step(in);
      g_counting.store(false);
      const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
      rusage u1{};
      getrusage(RUSAGE_SELF, &u1);
      spot::soak::CycleRecord& rec = records[static_cast<std::size_t>(cycle)];
      rec.seconds = dt;
      rec.replan = out.status != spot::PlanStatus::no_replan;
      rec.episode = e;
      rec.step = static_cast<int>(ep.steps);
      rec.threads = out.threads;
      rec.status = out.status;
      rec.guide_status = out.guide_status;
      rec.optimizer_status = out.optimizer.status;
      rec.dodge_attempts = out.dodge_attempts;
      rec.feasibility_rounds = out.feasibility_rounds;
      rec.times = out.times;
      rec.counters = out.counters;
      rec.minor_faults = u1.ru_minflt - u0.ru_minflt;
      rec.major_faults = u1.ru_majflt - u0.ru_majflt;
      rec.embree_commits = g_commits_all.load() - commits0;
      const long n = g_allocations.load() - a0, bytes = g_bytes.load() - b0;

      all.add(dt);
      if (out.status != spot::PlanStatus::no_replan) {
        replans.add(dt);
        ++ep.replans;
      }
      if (ep.steps < o.warmup) {
        warmup_allocs += n;
        warmup_bytes += bytes;
        ep.warmup_allocations += n;
      } else {
        steady_allocs += n;
        steady_bytes += bytes;
        ep.steady_allocations += n;
        if (g_throws.load() != x0) {
          in_throwing_steps += n - (g_commit_allocations.load() - c0);
          ++throwing_steps;
        }
        ++steady_steps;
        if (n > 0) ++steps_with_alloc;
        max_step_allocs = std::max(max_step_allocs, n);
      }
      ++ep.steps;
      ++cycle;
      trajectory = out.trajectory;
      trajectory_start = out.trajectory_start;
      if (out.status != spot::PlanStatus::no_replan) yaw_target = out.camera_yaw_target;
      if (cycle % o.rss_every == 0) rss.push_back(rss_bytes());
      if (baseline < 0 && cycle >= baseline_at && (e > 0 || ep.steps >= o.warmup)) {
        baseline = rss_bytes();
        baseline_at = cycle;
      }
      if (k == frames) ep.end = "time";
    }
    episodes.push_back(ep);
  }
  const long last = rss_bytes();
  rss.push_back(last);
  if (baseline < 0) {  // fewer cycles than the warm-up of the first episode
    baseline = rss.front();
    baseline_at = 0;
  }
  const long rss_max = *std::max_element(rss.begin(), rss.end());

  nlohmann::json j;
  j["tool"] = "spot_soak";
  j["version"] = spot::version();
  j["method"] = "spot";
  j["options"] = {{"cycles", o.cycles},         {"worlds", o.worlds},
                  {"world_seed", o.world_seed}, {"seed", o.seed},
                  {"warmup", o.warmup},         {"rss_every", o.rss_every},
                  {"threads", o.threads},       {"episode_time", o.episode_time},
                  {"slowest", o.slowest}};
  if (o.reallocation_iterations >= 0)
    j["options"]["reallocation_iterations"] = o.reallocation_iterations;
  if (o.escape_directions >= 0) j["options"]["escape_directions"] = o.escape_directions;
  j["cycles"] = cycle;
  j["episodes"] = episodes.size();
  j["definitions"] = {
      {"cycle", "one Planner::step (one 30 Hz depth frame; a replan every replan_period)"},
      {"steady_state", "steps with index >= warmup of each Planner instance (one per episode)"},
      {"counter", kCounter},
      {"rss_baseline", "RSS after the first 10 % of the cycles (and the first episode's warm-up)"}};
  j["allocations"] = {
      {"warmup_total", warmup_allocs},
      {"warmup_bytes", warmup_bytes},
      {"warmup_per_episode",
       episodes.empty() ? 0.0 : static_cast<double>(warmup_allocs) / episodes.size()},
      {"steady_steps", steady_steps},
      {"steady_total", steady_allocs},
      {"steady_bytes", steady_bytes},
      {"steady_per_cycle",
       steady_steps == 0 ? 0.0 : static_cast<double>(steady_allocs) / steady_steps},
      {"steady_in_embree_commit", g_commit_allocations.load()},
      {"steady_embree_commits", g_commits.load()},
      {"steady_outside_embree_commit", steady_allocs - g_commit_allocations.load()},
      {"steady_in_throwing_steps", in_throwing_steps},
      {"steady_throwing_steps", throwing_steps},
      {"steady_other", steady_allocs - g_commit_allocations.load() - in_throwing_steps},
      {"steady_steps_with_allocations", steps_with_alloc},
      {"steady_max_per_step", max_step_allocs}};
  j["rss"] = {{"baseline_bytes", baseline},
              {"baseline_cycle", baseline_at},
              {"last_bytes", last},
              {"max_bytes", rss_max},
              {"growth_bytes", last - baseline},
              {"max_growth_bytes", rss_max - baseline},
              {"samples_every", o.rss_every},
              {"samples", rss}};
  j["step_time"] = all.json();
  j["replan_time"] = replans.json();
  nlohmann::json eps = nlohmann::json::array();
  for (const Episode& ep : episodes)
    eps.push_back({{"world", ep.world},
                   {"steps", ep.steps},
                   {"replans", ep.replans},
                   {"end", ep.end},
                   {"warmup_allocations", ep.warmup_allocations},
                   {"steady_allocations", ep.steady_allocations}});
  j["episode_list"] = eps;
  records.resize(static_cast<std::size_t>(cycle));
  j["tail"] = spot::soak::tail_report(records, episode_world, o.slowest);
  double p999_ratio = 0.0, max_ratio = 0.0;  // of the replans, over their p50 (issue #18 targets)
  if (!replans.samples.empty()) {
    const nlohmann::json& r = j["replan_time"];
    p999_ratio = r["p999_s"].get<double>() / r["p50_s"].get<double>();
    max_ratio = r["max_s"].get<double>() / r["p50_s"].get<double>();
    j["tail"]["p999_over_p50"] = p999_ratio;
    j["tail"]["max_over_p50"] = max_ratio;
  }
  if (!o.records.empty())
    spot::tools::write_file_atomic(o.records, spot::soak::records_csv(records, episode_world));
  spot::tools::write_file_atomic(o.out, j.dump(1) + "\n");
  if (g_record_sites.load()) {
    g_record_sites.store(false);
    write_sites(sites_path, steady_steps);
  }
  std::printf(
      "%ld cycles, %zu episodes: steady-state allocations %.3g per cycle (%ld in %ld steps, %ld "
      "of them in %ld Embree commits, %ld in %ld steps that threw; warm-up %ld), RSS growth %+ld "
      "KiB (max %+ld KiB), replan p50 "
      "%.2f ms p99 %.2f ms p99.9 %.2f ms max %.2f "
      "ms (p99.9/p50 %.2f, max/p50 %.2f); %s\n",
      cycle, episodes.size(),
      steady_steps == 0 ? 0.0 : static_cast<double>(steady_allocs) / steady_steps, steady_allocs,
      steady_steps, g_commit_allocations.load(), g_commits.load(), in_throwing_steps,
      throwing_steps, warmup_allocs, (last - baseline) / 1024, (rss_max - baseline) / 1024,
      replans.samples.empty() ? 0.0 : 1e3 * j["replan_time"]["p50_s"].get<double>(),
      replans.samples.empty() ? 0.0 : 1e3 * j["replan_time"]["p99_s"].get<double>(),
      replans.samples.empty() ? 0.0 : 1e3 * j["replan_time"]["p999_s"].get<double>(),
      replans.samples.empty() ? 0.0 : 1e3 * j["replan_time"]["max_s"].get<double>(), p999_ratio,
      max_ratio, o.out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "spot_soak — the planner (method SPOT) for many cycles in closed loop over generated worlds: "
      "steady-state heap allocations, RSS growth and step-time percentiles as JSON"};
  Options o;
  app.add_option("--cycles", o.cycles, "planner steps in all (default 100000)");
  app.add_option("--worlds", o.worlds,
                 "distinct generated worlds, flown in turn (default 8; world i is "
                 "family i mod 4, index i)");
  app.add_option("--world-seed", o.world_seed, "seed of the generated worlds (default 1)");
  app.add_option("--seed", o.seed, "seed of pedestrian motion and detection noise (default 1)");
  app.add_option("--warmup", o.warmup,
                 "steps per Planner instance counted as warm-up (default 60)");
  app.add_option("--rss-every", o.rss_every, "RSS sample period in steps (default 100)");
  app.add_option("--threads", o.threads, "OpenMP threads of the planner (default 1)");
  app.add_option("--episode-time", o.episode_time,
                 "simulated seconds per episode at most (default 20)");
  app.add_option("--slowest", o.slowest,
                 "replans listed with their stage times and counters in the report's `tail` "
                 "(default 20)");
  app.add_option("--records", o.records, "CSV file: one line per replan (stages, counters)");
  app.add_option("--reallocation-iterations", o.reallocation_iterations,
                 "PlannerParams::reallocation_max_iterations (docs/model.md O5; default the "
                 "planner's 0: the optimizer's own limit)");
  app.add_option("--escape", o.escape_directions,
                 "PlannerParams::escape_directions (docs/model.md O11; default the planner's 12; "
                 "0: off)");
  app.add_option("--out", o.out, "the JSON report (required)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "spot_soak: %s\n", e.what());
    return 2;
  }
  try {
    return run(o);
  } catch (const InvalidArgument& e) {
    std::fprintf(stderr, "spot_soak: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "spot_soak: internal error: %s\n", e.what());
    return 1;
  }
}
