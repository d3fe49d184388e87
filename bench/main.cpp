// spot_bench entry point: Google Benchmark's main plus context lines saying
// which SIMD target and how many threads the run used.
//
// `--spot_load=N` runs the benchmarks on a loaded machine, on purpose and
// bounded: N busy-loop child processes (each spins on its own, as a VIO or
// perception process would keep a core busy) start before the first
// benchmark and are killed after the last one; each also ends by itself
// after `--spot_load_seconds` (default 900 s) and when spot_bench dies
// (PR_SET_PDEATHSIG), so none outlives the run. The context line
// `spot_load_processes` says how many ran. Issue #18: "with one competing
// busy process" rows of docs/performance.md.
#include <benchmark/benchmark.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "spot/dispatch.hpp"

namespace {

// Removes `--name=VALUE` from argv and returns VALUE, or nullptr.
const char* take_flag(int& argc, char** argv, const char* name) {
  const std::size_t n = std::strlen(name);
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], name, n) == 0 && argv[i][n] == '=') {
      const char* value = argv[i] + n + 1;
      for (int j = i; j + 1 < argc; ++j) argv[j] = argv[j + 1];
      --argc;
      return value;
    }
  }
  return nullptr;
}

int parse_count(const char* flag, const char* text, int max) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || v < 0 || v > max) {
    std::fprintf(stderr, "spot_bench: %s=%s: must be an integer in [0, %d]\n", flag, text, max);
    std::exit(2);
  }
  return static_cast<int>(v);
}

std::vector<pid_t> start_load(int processes, int seconds) {
  std::vector<pid_t> children;
  const pid_t parent = getpid();
  for (int k = 0; k < processes; ++k) {
    const pid_t pid = fork();
    if (pid < 0) {
      std::perror("spot_bench: fork");
      break;
    }
    if (pid == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() != parent) _exit(0);  // the parent died before prctl
      alarm(static_cast<unsigned>(seconds));
      volatile unsigned long spin = 0;
      for (;;) spin = spin + 1;
    }
    children.push_back(pid);
  }
  return children;
}

void stop_load(const std::vector<pid_t>& children) {
  for (pid_t pid : children) kill(pid, SIGKILL);
  for (pid_t pid : children) waitpid(pid, nullptr, 0);
}

}  // namespace

int main(int argc, char** argv) {
  const char* load_flag = take_flag(argc, argv, "--spot_load");
  const char* load_seconds_flag = take_flag(argc, argv, "--spot_load_seconds");
  const int load = load_flag ? parse_count("--spot_load", load_flag, 64) : 0;
  const int load_seconds =
      load_seconds_flag ? parse_count("--spot_load_seconds", load_seconds_flag, 86400) : 900;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("spot_simd_target", spot::current_target());
  std::string targets;
  for (const auto& t : spot::available_targets()) targets += (targets.empty() ? "" : ",") + t;
  benchmark::AddCustomContext("spot_available_targets", targets);
  benchmark::AddCustomContext("spot_load_processes", std::to_string(load));
  const std::vector<pid_t> children = start_load(load, load_seconds);
  benchmark::RunSpecifiedBenchmarks();
  stop_load(children);
  benchmark::Shutdown();
  return 0;
}
