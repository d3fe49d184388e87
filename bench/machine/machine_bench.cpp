// Machine-limit probes: what the kernels are held against (SPEC 6.1). They
// use the same Highway dynamic dispatch as the kernels (the chosen target,
// SPOT_TARGET included), and each run's label names the ISA it measured.
//   BM_Machine/fma_peak/1[/threads:2]       independent FMA chains in registers
//                                           (no memory traffic). Counter flop/s
//                                           (an FMA = 2 flops).
//   BM_Machine/exp_throughput/2048[/threads:2]  hwy::Exp over an L1-resident
//                                           buffer of 2048 floats per thread.
//                                           Counter exp/s.
//   BM_Machine/bandwidth/96MiB[/threads:2]  STREAM triad a = b + s·c over three
//                                           32 MiB arrays (≫ L2 and L3),
//                                           allocated and first touched once.
//                                           Counter bytes/s (12 bytes per
//                                           element, STREAM's convention: the
//                                           write-allocate read is not counted).
//   BM_Machine/core_to_core/64/threads:2    two threads bounce one 64-byte cache
//                                           line (a counter each writes in turn,
//                                           the other spins on it). Counter
//                                           round_trip_ns; the label names the
//                                           two CPUs the threads ran on and
//                                           whether the OS says they share an L3
//                                           (sysfs cache/index3/shared_cpu_list).
//                                           Same CCX/L3 on Zen: ~50–100 ns; across
//                                           CCDs or sockets: several times more.
//   BM_Machine/handoff/<size>/threads:2     thread 0 writes <size> bytes, thread 1
//                                           then reads them, and back (the halo
//                                           and band hand-offs of the kernels,
//                                           enlarged). Counter bytes/s of what
//                                           moved between the cores: 256 KiB
//                                           fits a core's L2, 4 MiB a shared
//                                           L3 (if there is one), else it moves
//                                           through memory.
// The size field is the per-thread working set: 1 = registers only. Threads
// are OpenMP threads (omp parallel num_threads(N)), as in the kernels.
// tools/bench_report.py divides the kernels' rates by these (frac_of_limit).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <sched.h>

#include "bench/common/bench_util.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "bench/machine/machine_bench.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"
#include "hwy/contrib/math/math-inl.h"
#include "hwy/targets.h"

HWY_BEFORE_NAMESPACE();
namespace spot_machine {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Twelve independent chains acc_k ← acc_k·m + a: enough to cover FMA latency
// (4 cycles) × 2 FMA pipes with margin; 12 accumulators + 2 constants fit the
// 16 registers of AVX2 as well as AVX-512's 32. m < 1 keeps values bounded.
// Returns the flops done; *sink receives a sum so nothing is optimised away.
std::int64_t FmaChains(std::int64_t rounds, float* sink) {
  const hn::ScalableTag<float> d;
  const auto m = hn::Set(d, 0.999999f);
  const auto a = hn::Set(d, 1e-6f);
  auto c0 = hn::Set(d, 1.0f), c1 = hn::Set(d, 1.1f), c2 = hn::Set(d, 1.2f), c3 = hn::Set(d, 1.3f);
  auto c4 = hn::Set(d, 1.4f), c5 = hn::Set(d, 1.5f), c6 = hn::Set(d, 1.6f), c7 = hn::Set(d, 1.7f);
  auto c8 = hn::Set(d, 1.8f), c9 = hn::Set(d, 1.9f), c10 = hn::Set(d, 2.0f), c11 = hn::Set(d, 2.1f);
  for (std::int64_t r = 0; r < rounds; ++r) {
    c0 = hn::MulAdd(c0, m, a);
    c1 = hn::MulAdd(c1, m, a);
    c2 = hn::MulAdd(c2, m, a);
    c3 = hn::MulAdd(c3, m, a);
    c4 = hn::MulAdd(c4, m, a);
    c5 = hn::MulAdd(c5, m, a);
    c6 = hn::MulAdd(c6, m, a);
    c7 = hn::MulAdd(c7, m, a);
    c8 = hn::MulAdd(c8, m, a);
    c9 = hn::MulAdd(c9, m, a);
    c10 = hn::MulAdd(c10, m, a);
    c11 = hn::MulAdd(c11, m, a);
  }
  const auto s = hn::Add(
      hn::Add(hn::Add(hn::Add(c0, c1), hn::Add(c2, c3)), hn::Add(hn::Add(c4, c5), hn::Add(c6, c7))),
      hn::Add(hn::Add(c8, c9), hn::Add(c10, c11)));
  *sink = hn::GetLane(hn::SumOfLanes(d, s));
  return rounds * 12 * 2 * static_cast<std::int64_t>(hn::Lanes(d));
}

// `rounds` passes of y = exp(x) over n floats (n a multiple of the lanes);
// returns the exps computed.
std::int64_t ExpPasses(const float* HWY_RESTRICT x, float* HWY_RESTRICT y, int n, int rounds) {
  const hn::ScalableTag<float> d;
  const int L = static_cast<int>(hn::Lanes(d));
  for (int r = 0; r < rounds; ++r) {
    for (int i = 0; i + L <= n; i += L) hn::StoreU(hn::Exp(d, hn::LoadU(d, x + i)), d, y + i);
  }
  return static_cast<std::int64_t>(rounds) * (n / L) * L;
}

// a[i] = b[i] + s·c[i] for i in [begin, end).
void Triad(float* HWY_RESTRICT a, const float* HWY_RESTRICT b, const float* HWY_RESTRICT c, float s,
           std::size_t begin, std::size_t end) {
  const hn::ScalableTag<float> d;
  const std::size_t L = hn::Lanes(d);
  const auto vs = hn::Set(d, s);
  std::size_t i = begin;
  for (; i + L <= end; i += L) {
    hn::StoreU(hn::MulAdd(vs, hn::LoadU(d, c + i), hn::LoadU(d, b + i)), d, a + i);
  }
  for (; i < end; ++i) a[i] = b[i] + s * c[i];
}

// Name of the target this copy was compiled for.
const char* Target() { return hwy::TargetName(HWY_TARGET); }

}  // namespace HWY_NAMESPACE
}  // namespace spot_machine
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace spot_machine {
HWY_EXPORT(FmaChains);
HWY_EXPORT(ExpPasses);
HWY_EXPORT(Triad);
HWY_EXPORT(Target);
}  // namespace spot_machine

namespace {

const char* measured_target() { return HWY_DYNAMIC_DISPATCH(spot_machine::Target)(); }

constexpr std::int64_t kFmaRounds = 1 << 16;  // ~0.1–0.2 ms per call per thread

void BM_FmaPeak(benchmark::State& state, int threads) {
  std::vector<float> sinks(threads * 16);
  std::int64_t flops = 0;
  for (auto _ : state) {
    std::int64_t done = 0;
#pragma omp parallel num_threads(threads) reduction(+ : done)
    done += HWY_DYNAMIC_DISPATCH(spot_machine::FmaChains)(
        kFmaRounds, &sinks[static_cast<std::size_t>(omp_get_thread_num()) * 16]);
    flops += done;
    benchmark::DoNotOptimize(sinks.data());
  }
  state.counters["flop/s"] =
      benchmark::Counter(static_cast<double>(flops), benchmark::Counter::kIsRate);
  state.SetLabel(measured_target());
}

constexpr int kExpFloats = 2048;  // 8 KiB in + 8 KiB out per thread: L1
constexpr int kExpRounds = 50;

void BM_ExpThroughput(benchmark::State& state, int threads) {
  std::vector<std::vector<float>> x(threads, std::vector<float>(kExpFloats)), y = x;
  for (auto& v : x)
    for (int i = 0; i < kExpFloats; ++i) v[i] = -12.0f * static_cast<float>(i) / kExpFloats;
  std::int64_t exps = 0;
  for (auto _ : state) {
    std::int64_t done = 0;
#pragma omp parallel num_threads(threads) reduction(+ : done)
    {
      const int t = omp_get_thread_num();
      done += HWY_DYNAMIC_DISPATCH(spot_machine::ExpPasses)(x[t].data(), y[t].data(), kExpFloats,
                                                            kExpRounds);
    }
    exps += done;
    benchmark::DoNotOptimize(y[0].data());
    benchmark::ClobberMemory();
  }
  state.counters["exp/s"] =
      benchmark::Counter(static_cast<double>(exps), benchmark::Counter::kIsRate);
  state.SetLabel(measured_target());
}

constexpr std::size_t kTriadFloats = std::size_t{8} << 20;  // 32 MiB per array

// The three arrays, allocated and first touched once for all thread counts
// (a fresh page costs ~14 µs on this VM: SPEC 6.1).
struct TriadArrays {
  std::vector<float> a, b, c;
  TriadArrays() : a(kTriadFloats, 0.0f), b(kTriadFloats, 1.0f), c(kTriadFloats, 2.0f) {}
};

TriadArrays& triad_arrays() {
  static TriadArrays arrays;
  return arrays;
}

void BM_Bandwidth(benchmark::State& state, int threads) {
  TriadArrays& t = triad_arrays();
  const auto pass = [&] {
#pragma omp parallel num_threads(threads)
    {
      const std::size_t k = static_cast<std::size_t>(omp_get_thread_num());
      const std::size_t p = static_cast<std::size_t>(omp_get_num_threads());
      HWY_DYNAMIC_DISPATCH(spot_machine::Triad)
      (t.a.data(), t.b.data(), t.c.data(), 0.5f, kTriadFloats * k / p, kTriadFloats * (k + 1) / p);
    }
  };
  pass();  // warm-up: threads
  for (auto _ : state) {
    pass();
    benchmark::DoNotOptimize(t.a.data());
    benchmark::ClobberMemory();
  }
  state.counters["bytes/s"] = benchmark::Counter(
      12.0 * static_cast<double>(kTriadFloats) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
  state.SetLabel(measured_target());
}

// The CPUs sharing `cpu`'s L3 as the OS reports it ("" when unknown).
std::string l3_shared_list(int cpu) {
  std::ifstream in("/sys/devices/system/cpu/cpu" + std::to_string(cpu) +
                   "/cache/index3/shared_cpu_list");
  std::string s;
  std::getline(in, s);
  return s;
}

// Whether `other` is in a sysfs CPU list such as "0-3,8".
bool in_cpu_list(const std::string& list, int other) {
  std::stringstream ss(list);
  std::string part;
  while (std::getline(ss, part, ',')) {
    const std::size_t dash = part.find('-');
    try {
      const int lo = std::stoi(part.substr(0, dash));
      const int hi = dash == std::string::npos ? lo : std::stoi(part.substr(dash + 1));
      if (other >= lo && other <= hi) return true;
    } catch (const std::exception&) {
      return false;
    }
  }
  return false;
}

std::string placement_label(const int cpus[2]) {
  const std::string list = l3_shared_list(cpus[0]);
  const char* l3 = list.empty()                 ? "L3 unknown"
                   : cpus[0] == cpus[1]         ? "same CPU"
                   : in_cpu_list(list, cpus[1]) ? "L3 shared"
                                                : "L3 separate";
  return "cpus " + std::to_string(cpus[0]) + "," + std::to_string(cpus[1]) + " " + l3;
}

constexpr std::int64_t kBounces = 20000;  // round trips per iteration

// Runs body(t) on a team of two OpenMP threads, t = 0, 1, after recording
// the CPU each runs on; false (nothing run) when the team has one thread.
template <typename Body>
bool on_two_threads(int cpus[2], Body&& body) {
  bool two = true;
#pragma omp parallel num_threads(2)
  {
    const int t = omp_get_thread_num();
    if (omp_get_num_threads() < 2) {
      two = false;
    } else {
      cpus[t] = sched_getcpu();
      body(t);
    }
  }
  return two;
}

void BM_CoreToCore(benchmark::State& state) {
  alignas(64) std::atomic<std::int64_t> line{0};
  int cpus[2] = {-1, -1};
  std::int64_t trips = 0;
  double seconds = 0.0;
  for (auto _ : state) {
    line.store(0, std::memory_order_relaxed);
    const auto start = std::chrono::steady_clock::now();
    const bool two = on_two_threads(cpus, [&](int t) {
      // Thread 0 writes odd values, thread 1 even ones: each waits for the
      // other's last write, so every step is one cache-line transfer.
      for (std::int64_t k = 0; k < kBounces; ++k) {
        const std::int64_t mine = 2 * k + t;
        while (line.load(std::memory_order_acquire) != mine) {
        }
        line.store(mine + 1, std::memory_order_release);
      }
    });
    if (!two) {
      state.SkipWithError("needs two OpenMP threads");
      break;
    }
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    trips += kBounces;
  }
  // Includes the region's fork and join once per 20 000 round trips.
  state.counters["round_trip_ns"] = trips > 0 ? 1e9 * seconds / static_cast<double>(trips) : 0.0;
  state.SetLabel(placement_label(cpus));
}

void BM_Handoff(benchmark::State& state, std::size_t bytes) {
  std::vector<float> buffer(bytes / sizeof(float), 1.0f);
  std::vector<double> sums(2 * 8, 0.0);
  int cpus[2] = {-1, -1};
  std::int64_t moved = 0;
  for (auto _ : state) {
    const bool two = on_two_threads(cpus, [&](int t) {
      for (int turn = 0; turn < 2; ++turn) {
        if (t == turn) {  // the writer of this turn
          for (float& x : buffer) x += 1.0f;
        }
#pragma omp barrier
        if (t != turn) {  // the reader: every byte crosses from the writer's core
          double sum = 0.0;
          for (float x : buffer) sum += x;
          sums[static_cast<std::size_t>(t) * 8] += sum;
        }
#pragma omp barrier
      }
    });
    if (!two) {
      state.SkipWithError("needs two OpenMP threads");
      break;
    }
    moved += 2 * static_cast<std::int64_t>(bytes);
    benchmark::DoNotOptimize(sums.data());
  }
  state.counters["bytes/s"] =
      benchmark::Counter(static_cast<double>(moved), benchmark::Counter::kIsRate);
  state.SetLabel(placement_label(cpus));
}

int register_all() {
  using spot::bench::name;
  for (int threads : {1, 2}) {
    const int suffix = threads == 1 ? 0 : threads;
    benchmark::RegisterBenchmark(name("Machine", "fma_peak", 1, suffix).c_str(), BM_FmaPeak,
                                 threads)
        ->Unit(benchmark::kMicrosecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(name("Machine", "exp_throughput", kExpFloats, suffix).c_str(),
                                 BM_ExpThroughput, threads)
        ->Unit(benchmark::kMicrosecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(name("Machine", "bandwidth", "96MiB", suffix).c_str(),
                                 BM_Bandwidth, threads)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  benchmark::RegisterBenchmark(name("Machine", "core_to_core", 64, 2).c_str(), BM_CoreToCore)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  for (const auto& [label, bytes] :
       {std::pair<const char*, std::size_t>{"256KiB", std::size_t{256} << 10},
        std::pair<const char*, std::size_t>{"4MiB", std::size_t{4} << 20}}) {
    benchmark::RegisterBenchmark(name("Machine", "handoff", label, 2).c_str(), BM_Handoff, bytes)
        ->Unit(benchmark::kMicrosecond)
        ->UseRealTime();
  }
  return 0;
}
const int registered = register_all();

}  // namespace
#endif  // HWY_ONCE
