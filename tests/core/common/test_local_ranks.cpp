#include "core/common/local_ranks.h"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <sstream>

#include "core/common/error.h"
#include "tests/test_util.h"

namespace xg {

namespace {

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(LocalRanks, EveryRankGetsTorchrunsVariables) {
  const auto dir = test::temp_dir();
  const std::string script = "echo \"$RANK $LOCAL_RANK $WORLD_SIZE $MASTER_ADDR $MASTER_PORT\" > " +
                             dir.string() + "/rank-$RANK";
  auto report = run_local_ranks("/bin/sh", {"-c", script}, 3);
  EXPECT_EQ(report.exit_code, 0);
  EXPECT_TRUE(report.summary.empty()) << report.summary;
  ASSERT_EQ(report.rank_status.size(), 3u);
  EXPECT_GT(report.port, 0);
  for (int r = 0; r < 3; ++r) {
    const std::string want = std::to_string(r) + " " + std::to_string(r) + " 3 127.0.0.1 " +
                             std::to_string(report.port) + "\n";
    EXPECT_EQ(read_text(dir / ("rank-" + std::to_string(r))), want);
  }
}

TEST(LocalRanks, AFailedRankIsNamedAndStragglersAreKilled) {
  // Rank 1 fails at once; rank 0 would sleep a minute and is killed after the grace period.
  const auto t0 = std::chrono::steady_clock::now();
  auto report =
      run_local_ranks("/bin/sh", {"-c", "if [ \"$RANK\" = 1 ]; then exit 3; fi; sleep 60"}, 2, 0.5);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(report.exit_code, 3);
  EXPECT_EQ(report.rank_status[1], 3);
  EXPECT_EQ(report.rank_status[0], 128 + 9);
  EXPECT_TRUE(test::contains(report.summary, "rank 0 was ended by signal 9")) << report.summary;
  EXPECT_TRUE(test::contains(report.summary, "rank 1 exited with 3")) << report.summary;
  EXPECT_LT(seconds, 30);
}

TEST(LocalRanks, BadCountsAreRefused) {
  EXPECT_THROW(run_local_ranks("/bin/true", {}, 0), Error);
  EXPECT_THROW(run_local_ranks("/bin/true", {}, 257), Error);
  // A program that cannot be started is a failed rank, not a hang.
  auto report = run_local_ranks("/nonexistent/xgrasp", {}, 2);
  EXPECT_EQ(report.exit_code, 127);
}

}  // namespace xg
