#include "core/dataset/shard_runs.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/common/error.h"
#include "tests/test_util.h"

namespace xg {

namespace {

ShardRun run(int k, int n, int64_t start, int64_t end, const std::string& host = "node1",
             int64_t pid = 100) {
  ShardRun r;
  r.shard = k;
  r.count = n;
  r.engine = "Slurm array";
  r.launch = "slurm job 5 task " + std::to_string(k - 1);
  r.host = host;
  r.pid = pid;
  r.started_ms = start;
  r.updated_ms = end;
  return r;
}

std::vector<ShardProblem> of_kind(const std::vector<ShardProblem>& all, const std::string& kind) {
  std::vector<ShardProblem> out;
  for (const auto& p : all)
    if (p.kind == kind) out.push_back(p);
  return out;
}

}  // namespace

TEST(ShardRuns, RecordsRoundTrip) {
  const auto dir = test::temp_dir();
  ShardRun r = run(2, 3, 1000, 5000, "node/../x", 4242);
  r.owned = 4;
  r.made = 3;
  r.source = "SLURM_ARRAY_TASK_ID=1, SLURM_ARRAY_TASK_COUNT=3";
  write_shard_run(dir.string(), r);
  // The host becomes a safe file-name part: the record stays in DIR/shards.
  EXPECT_EQ(std::filesystem::path(shard_run_path(dir.string(), r)).parent_path(), dir / "shards");
  r.made = 4;
  r.finished = true;
  r.updated_ms = 6000;
  write_shard_run(dir.string(), r);  // rewritten in place
  auto back = read_shard_runs(dir.string());
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].shard, 2);
  EXPECT_EQ(back[0].count, 3);
  EXPECT_EQ(back[0].host, "node/../x");
  EXPECT_EQ(back[0].pid, 4242);
  EXPECT_EQ(back[0].made, 4);
  EXPECT_TRUE(back[0].finished);
  EXPECT_EQ(back[0].updated_ms, 6000);
  EXPECT_EQ(back[0].source, r.source);
  EXPECT_TRUE(read_shard_runs((dir / "none").string()).empty());
}

TEST(ShardRuns, BadRecordsNameTheFile) {
  const auto dir = test::temp_dir();
  std::filesystem::create_directories(dir / "shards");
  const auto bad = dir / "shards" / "shard-1-of-2.h.1.json";
  auto error = [&] {
    try {
      read_shard_runs(dir.string());
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  test::write_text(bad, "{\"shard\": 3, \"count\": 2}");
  EXPECT_TRUE(test::contains(error(), "shard-1-of-2.h.1.json': shard is 3, expected 1 to 2"));
  test::write_text(bad,
                   "{\"shard\": 1, \"count\": 2, \"pid\": 1, \"started_ms\": 5, "
                   "\"updated_ms\": 4, \"owned\": 0, \"made\": 0}");
  EXPECT_TRUE(test::contains(error(), "updated_ms is 4, expected 5"));
  test::write_text(bad, "[1, 2");
  EXPECT_TRUE(test::contains(error(), "is not valid JSON"));
}

TEST(ShardRuns, MissingShardsAreNamedWithTheirScenes) {
  // 10 scenes in 4 shards; shards 1 and 3 ran.
  std::vector<bool> complete(10, false);
  for (int s : {0, 4, 8, 2, 6}) complete[size_t(s)] = true;
  auto problems = check_shard_runs({run(1, 4, 0, 10), run(3, 4, 0, 10)}, complete);
  auto missing = of_kind(problems, "missing");
  ASSERT_EQ(missing.size(), 2u);
  EXPECT_EQ(missing[0].shard, 2);
  EXPECT_EQ(missing[0].first, 1);
  EXPECT_EQ(missing[0].last, 9);
  EXPECT_EQ(missing[0].scenes, 3);
  EXPECT_TRUE(test::contains(missing[0].detail, "shard 2/4 never ran: 3 scenes 1, 5, ..., 9"));
  EXPECT_EQ(missing[1].shard, 4);
  EXPECT_EQ(missing[1].scenes, 2);
  EXPECT_TRUE(test::contains(missing[1].detail, "2 scenes 3, 7"));
  EXPECT_TRUE(of_kind(problems, "duplicate").empty());
  EXPECT_TRUE(of_kind(problems, "incomplete").empty());
  // A shard that ran but was cut short.
  complete[6] = false;
  auto incomplete =
      of_kind(check_shard_runs({run(1, 4, 0, 10), run(3, 4, 0, 10)}, complete), "incomplete");
  ASSERT_EQ(incomplete.size(), 1u);
  EXPECT_EQ(incomplete[0].shard, 3);
  EXPECT_TRUE(test::contains(incomplete[0].detail,
                             "1 of its 2 scenes are not complete (the "
                             "first is scene 6)"));
}

TEST(ShardRuns, DuplicatesAreLaunchesAtOnceOrOverlappingCounts) {
  std::vector<bool> complete(6, true);
  // Shard 1/2 interrupted and resumed later: one shard, not a duplicate.
  auto problems = check_shard_runs(
      {run(1, 2, 0, 100), run(1, 2, 200, 300, "node1", 101), run(2, 2, 0, 50)}, complete);
  EXPECT_TRUE(problems.empty());
  // Two processes given shard 1/2 at the same time (two array tasks read the same id).
  problems = check_shard_runs(
      {run(1, 2, 0, 100), run(1, 2, 50, 150, "node2", 100), run(2, 2, 0, 50)}, complete);
  auto dup = of_kind(problems, "duplicate");
  ASSERT_EQ(dup.size(), 1u);
  EXPECT_EQ(dup[0].shard, 1);
  EXPECT_TRUE(test::contains(dup[0].detail, "ran twice at the same time"));
  EXPECT_TRUE(test::contains(dup[0].detail, "node2"));
  // The folder filled with 2 and with 3 shards: 2/2 (1, 3, 5) and 2/3 (1, 4) overlap, 2/2 and
  // 1/3 (0, 3) too (scene 3), since gcd(2, 3) = 1.
  problems = check_shard_runs(
      {run(1, 2, 0, 1), run(2, 2, 0, 1), run(1, 3, 5, 6), run(2, 3, 5, 6), run(3, 3, 5, 6)},
      complete);
  EXPECT_EQ(of_kind(problems, "duplicate").size(), 6u);
  // 2 and 4 shards: 1/2 (0, 2, 4) overlaps 1/4 and 3/4, not 2/4 or 4/4.
  problems = check_shard_runs({run(1, 2, 0, 1), run(2, 4, 5, 6), run(4, 4, 5, 6)}, complete);
  dup = of_kind(problems, "duplicate");
  EXPECT_TRUE(dup.empty());
  problems = check_shard_runs({run(1, 2, 0, 1), run(3, 4, 5, 6)}, complete);
  dup = of_kind(problems, "duplicate");
  ASSERT_EQ(dup.size(), 1u);
  EXPECT_TRUE(test::contains(dup[0].detail, "shard 3/4 claims scenes that shard 1/2 also claims"));
}

}  // namespace xg
