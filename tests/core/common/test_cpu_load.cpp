#include "core/common/cpu_load.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <thread>

namespace xg {

TEST(CpuLoad, ParsesTheCpuLineOfProcStat) {
  // user nice system idle iowait irq softirq steal guest guest_nice
  const auto t = parse_proc_stat("cpu  100 5 20 800 10 1 2 3 0 0\ncpu0 50 2 10 400 5 0 1 1 0 0\n");
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->total, 941u);
  EXPECT_EQ(t->busy, 941u - 800u - 10u);  // idle and iowait are not busy
  EXPECT_FALSE(parse_proc_stat("intr 1 2 3").has_value());
  EXPECT_FALSE(parse_proc_stat("cpu 1 2").has_value());
  EXPECT_FALSE(parse_proc_stat("").has_value());
}

TEST(CpuLoad, ThreadsAreTheCoresOthersLeaveFree) {
  EXPECT_EQ(threads_for_load(2, 0), 2);
  EXPECT_EQ(threads_for_load(2, 0.3), 2);
  EXPECT_EQ(threads_for_load(2, 0.9), 1);
  EXPECT_EQ(threads_for_load(2, 2), 1);  // never below one
  EXPECT_EQ(threads_for_load(8, 2.2), 6);
  EXPECT_EQ(threads_for_load(0, 0), 1);
}

TEST(CpuLoad, OwnTimeIsNotCountedAsOthers) {
  // 100 ticks per second; over 0.5 s all cores were busy for 80 ticks (0.8 s).
  const CpuTimes a{1000, 5000}, b{1080, 5100};
  EXPECT_NEAR(other_cores_between(a, b, 0.0, 0.5, 100, 2), 1.6, 1e-9);
  EXPECT_NEAR(other_cores_between(a, b, 0.5, 0.5, 100, 2), 0.6, 1e-9);  // 0.5 s were ours
  EXPECT_EQ(other_cores_between(a, b, 0.9, 0.5, 100, 2), 0);            // clamped at zero
  EXPECT_EQ(other_cores_between(a, b, 0.0, 0.1, 100, 2), 2);            // at most every core
  EXPECT_EQ(other_cores_between(b, a, 0.0, 0.5, 100, 2), 0);            // counters went back
  EXPECT_EQ(other_cores_between(a, b, 0.0, 0.0, 100, 2), 0);            // no time passed
}

TEST(CpuLoad, AnotherProcessSpinningIsSeen) {
  if (std::thread::hardware_concurrency() < 2) GTEST_SKIP() << "needs two cores";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    volatile double x = 0;
    for (;;) x = x + 1;
  }
  CoreMonitor m(0.3);
  m.other_cores();
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  const double others = m.other_cores();
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  EXPECT_GT(others, 0.6);  // at least most of the child's core
}

}  // namespace xg
