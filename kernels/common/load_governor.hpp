// How many threads a planner step should use on a shared computer (issue
// #18 item 1; docs/planner.md "Threads under load"). Internal.
//
// A parallel region of OpenMP ends in a barrier: the caller waits until
// every thread of the team has done its share. When another process keeps
// a CPU busy (VIO, perception), the OS runs the team's second thread only
// now and then, and each region waits for it: measured at a28c66e on 2
// vCPUs with one busy process, the 2-thread cycle's p99 was 26× the
// 1-thread one. No result depends on the thread count (every kernel is
// bit-identical for any team size), so the cheap answer is not to start a
// team that the machine cannot run: before each step the governor samples
// how many other tasks are runnable and gives the step only the CPUs they
// leave free.
//
// The sample (Linux): /proc/loadavg's count of runnable tasks, minus this
// process's own runnable threads (/proc/self/task/*/stat state 'R': an
// OpenMP worker still spinning after the last region is not a competitor),
// against the CPUs this process may run on (sched_getaffinity). Elsewhere,
// or when /proc cannot be read, there is no sample and the step gets every
// thread (today's behaviour). A sample costs a few small reads of /proc.
//
// Decision: of the last `window` samples, when at least `trigger` say that
// fewer than `max_threads − 1` CPUs are free for helpers, the step gets
// 1 + (the fewest free CPUs among those samples) threads, else max_threads.
// So a busy process that stays is answered within `trigger` steps, and a
// short burst (a compile job's link) is forgotten after `window` steps.
#pragma once

#include <functional>
#include <vector>

namespace spot::detail {

struct LoadSample {
  int cpus = 0;             // CPUs this process may run on
  int others_runnable = 0;  // runnable tasks that are not this process's threads
};

// The Linux sampler above; false when no sample could be taken.
bool sample_load(LoadSample& out);

class LoadGovernor {
 public:
  using Sampler = std::function<bool(LoadSample&)>;
  // window ≥ 1, 1 ≤ trigger ≤ window (the caller validates them).
  LoadGovernor(int window, int trigger, Sampler sampler = sample_load);

  // Threads for the next step, in [1, max_threads]; takes one sample.
  int threads(int max_threads);

 private:
  int window_, trigger_;
  Sampler sampler_;
  std::vector<int> free_;  // ring of the last samples' free helper CPUs (-1: none)
  int next_ = 0, count_ = 0;
};

}  // namespace spot::detail
