// The C++ API's soak loop (api/xgrasp/soak.h): process usage that sees a file opened, reports that
// count on, a verdict that follows from its figures, bad options refused. No timed assertion: the
// figures are measured, not judged, here (docs/results/robot-loop/).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "xgrasp/soak.h"

TEST(Soak, ProcessUsageSeesAnOpenFile) {
  const xgrasp::ProcessUsage before = xgrasp::process_usage();
  EXPECT_GT(before.resident_mb, 1);
  EXPECT_GE(before.open_files, 3);  // stdin, stdout, stderr at least
  const int fd = ::open("/proc/self/statm", O_RDONLY | O_CLOEXEC);
  ASSERT_GE(fd, 0);
  EXPECT_EQ(xgrasp::process_usage().open_files, before.open_files + 1);
  ::close(fd);
  EXPECT_EQ(xgrasp::process_usage().open_files, before.open_files);
}

TEST(Soak, ReportsAndVerdict) {
  xgrasp::SoakOptions o;
  o.minutes = 0.03;  // 1.8 s
  o.warmup_minutes = 0.005;
  o.report_s = 0.5;
  o.grippers = {"wsg50", "robotiq_3f"};
  o.scenes = 2;
  int called = 0;
  o.on_report = [&](const xgrasp::SoakReport&) { ++called; };
  const xgrasp::SoakResult r = xgrasp::soak(o);
  ASSERT_GE(r.reports.size(), 2u);
  EXPECT_EQ(called, int(r.reports.size()));
  long long last = 0;
  for (const auto& rep : r.reports) {
    EXPECT_GT(rep.predictions, last);
    last = rep.predictions;
    EXPECT_GT(rep.resident_mb, 1);
    EXPECT_GE(rep.open_files, 3);
    EXPECT_LE(rep.p50_ms, rep.p90_ms);
    EXPECT_LE(rep.p90_ms, rep.p99_ms);
    EXPECT_LE(rep.p99_ms, rep.p999_ms);
    EXPECT_LE(rep.p999_ms, rep.max_ms);
    EXPECT_GT(rep.p50_ms, 0);
  }
  EXPECT_GE(r.reports.back().elapsed_s, 60 * o.minutes);
  EXPECT_TRUE(r.reports.back().warm);
  EXPECT_GT(r.predictions_after_warmup, 0);
  EXPECT_LT(r.predictions_after_warmup, r.reports.back().predictions);
  // The verdict is what the figures say.
  EXPECT_EQ(r.memory_ok, r.resident_growth_mb_per_10k <= 2);
  EXPECT_EQ(r.files_ok, r.open_files_end <= r.open_files_start);
  EXPECT_EQ(r.tail_ok, r.p999_ms <= 3 * r.median_ms);
  EXPECT_EQ(r.ok(), r.memory_ok && r.files_ok && r.tail_ok);
  EXPECT_GT(r.median_ms, 0);
}

TEST(Soak, RefusesBadOptions) {
  xgrasp::SoakOptions o;
  o.minutes = 0;
  EXPECT_THROW(xgrasp::soak(o), xgrasp::Error);
  o.minutes = 0.01;
  o.warmup_minutes = 0.01;
  try {
    xgrasp::soak(o);
    FAIL() << "a warm-up as long as the run was accepted";
  } catch (const xgrasp::Error& e) {
    EXPECT_NE(std::string(e.what()).find("shorter than the run"), std::string::npos) << e.what();
  }
  o.warmup_minutes = -1;
  o.grippers = {};
  EXPECT_THROW(xgrasp::soak(o), xgrasp::Error);
  o.grippers = {"no-such-gripper"};
  EXPECT_THROW(xgrasp::soak(o), xgrasp::Error);
}
