// LoadGovernor (kernels/common/load_governor.hpp): the thread count a step
// gets from samples of the machine's load, with a scripted sampler; the
// Linux sampler against a machine made busy on purpose; and the planner's
// use of it (PlannerOutput::threads, the caller's thread count restored).
#include "kernels/common/load_governor.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <csignal>
#include <deque>
#include <vector>

#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "spot/error.hpp"
#include "spot/planner.hpp"

namespace spot::detail {
namespace {

// A sampler that replays `others` (runnable tasks besides ours) on `cpus`
// CPUs; -1 = no sample.
LoadGovernor::Sampler scripted(int cpus, std::deque<int>* others) {
  return [cpus, others](LoadSample& s) {
    if (others->empty()) return false;
    const int o = others->front();
    others->pop_front();
    if (o < 0) return false;
    s.cpus = cpus;
    s.others_runnable = o;
    return true;
  };
}

TEST(LoadGovernor, QuietMachineGetsEveryThread) {
  std::deque<int> others{0, 0, 0, 0, 0, 0};
  LoadGovernor g(4, 2, scripted(2, &others));
  for (int k = 0; k < 6; ++k) EXPECT_EQ(g.threads(2), 2) << k;
}

TEST(LoadGovernor, BusyProcessThatStaysMakesStepsSerialWithinTriggerSamples) {
  std::deque<int> others{0, 1, 1, 1, 1};
  LoadGovernor g(4, 2, scripted(2, &others));
  EXPECT_EQ(g.threads(2), 2);  // quiet
  EXPECT_EQ(g.threads(2), 2);  // one busy sample: not yet (trigger 2)
  EXPECT_EQ(g.threads(2), 1);  // two: serial
  EXPECT_EQ(g.threads(2), 1);
  EXPECT_EQ(g.threads(2), 1);
}

TEST(LoadGovernor, ShortBurstIsForgottenAfterTheWindow) {
  std::deque<int> others{1, 1, 0, 0, 0, 0};
  LoadGovernor g(4, 2, scripted(2, &others));
  EXPECT_EQ(g.threads(2), 2);
  EXPECT_EQ(g.threads(2), 1);
  EXPECT_EQ(g.threads(2), 1);  // the burst is still in the window
  EXPECT_EQ(g.threads(2), 1);
  EXPECT_EQ(g.threads(2), 2);  // one busy sample left of four: below the trigger
  EXPECT_EQ(g.threads(2), 2);
}

TEST(LoadGovernor, GivesTheFreeCpusOnALargerMachine) {
  // 8 CPUs, 3 busy others: 8 − 1 (the caller) − 3 = 4 free helpers → 5 threads.
  std::deque<int> others{3, 3, 3, 9, 9};
  LoadGovernor g(2, 1, scripted(8, &others));
  EXPECT_EQ(g.threads(8), 5);
  EXPECT_EQ(g.threads(8), 5);
  EXPECT_EQ(g.threads(4), 4);  // 4 free: enough for 3 helpers
  EXPECT_EQ(g.threads(8), 1);  // 9 others: none free
}

TEST(LoadGovernor, NoSampleMeansEveryThread) {
  std::deque<int> others{-1, -1, -1};
  LoadGovernor g(1, 1, scripted(2, &others));
  EXPECT_EQ(g.threads(2), 2);
  EXPECT_EQ(g.threads(2), 2);
  EXPECT_EQ(g.threads(1), 1);  // one thread asked: one, without a sample
}

// Busy child processes, killed when the fixture ends (and with the test).
class BusyChildren {
 public:
  explicit BusyChildren(int n) {
    const pid_t parent = getpid();
    for (int k = 0; k < n; ++k) {
      const pid_t pid = fork();
      if (pid == 0) {
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (getppid() != parent) _exit(0);
        alarm(120);
        volatile unsigned long spin = 0;
        for (;;) spin = spin + 1;
      }
      if (pid > 0) pids_.push_back(pid);
    }
    usleep(100000);  // let them become runnable
  }
  ~BusyChildren() {
    for (pid_t p : pids_) kill(p, SIGKILL);
    for (pid_t p : pids_) waitpid(p, nullptr, 0);
  }
  BusyChildren(const BusyChildren&) = delete;
  BusyChildren& operator=(const BusyChildren&) = delete;

 private:
  std::vector<pid_t> pids_;
};

#ifdef __linux__
TEST(LoadGovernor, LinuxSamplerSeesBusyProcesses) {
  LoadSample s;
  ASSERT_TRUE(sample_load(s));
  EXPECT_GE(s.cpus, 1);
  const int before = s.others_runnable;
  // As many busy processes as CPUs: at least that many others are runnable
  // in most samples (whatever else the machine runs).
  BusyChildren busy(s.cpus);
  int seen = 0;
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE(sample_load(s));
    if (s.others_runnable >= s.cpus) ++seen;
    usleep(2000);
  }
  EXPECT_GE(seen, 15) << "others runnable before: " << before;
}

TEST(LoadGovernor, PlannerStepsRunSerialOnABusyMachineAndRestoreTheThreadCount) {
  if (omp_get_num_procs() < 2) GTEST_SKIP() << "one CPU";
  omp_set_num_threads(2);
  PlannerParams p;
  p.window_size = 12.0;
  p.resolution = 0.2;
  p.horizon_m = 4.0;
  p.distance_window = 12.0;
  p.replan_budget = 100.0;
  Planner planner(p, Eigen::Vector3d(0, 0, 1));
  PlannerInput in;
  in.position = Eigen::Vector3d(0, 0, 1);
  in.goal = Eigen::Vector3d(3, 0, 1);
  BusyChildren busy(omp_get_num_procs());
  int serial = 0;
  for (int k = 0; k < 8; ++k) {
    in.time = 0.1 * k;
    const PlannerOutput& out = planner.step(in);
    if (out.threads == 1) ++serial;
    EXPECT_EQ(omp_get_max_threads(), 2) << "the caller's thread count is restored";
  }
  EXPECT_GE(serial, 5);  // after the trigger (2 samples), nearly every step

  PlannerParams fixed = p;
  fixed.adapt_threads_to_load = false;
  Planner fixed_planner(fixed, Eigen::Vector3d(0, 0, 1));
  in.time = 0.0;
  EXPECT_EQ(fixed_planner.step(in).threads, 2);
}
#endif

TEST(LoadGovernor, ParamsAreValidated) {
  PlannerParams p;
  p.load_window = 0;
  EXPECT_THROW(p.validate(), InvalidArgument);
  p.load_window = 4;
  p.load_trigger = 5;
  EXPECT_THROW(p.validate(), InvalidArgument);
  p.load_trigger = 4;
  EXPECT_NO_THROW(p.validate());
}

}  // namespace
}  // namespace spot::detail
