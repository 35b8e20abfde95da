#include "core/common/launch_env.h"

#include <gtest/gtest.h>

#include <map>
#include <string>

#include "core/common/error.h"
#include "tests/test_util.h"

namespace xg {

namespace {

using Vars = std::map<std::string, std::string>;

EnvReader reader(const Vars& vars) {
  return [vars](const char* name) -> const char* {
    auto it = vars.find(name);
    return it == vars.end() ? nullptr : it->second.c_str();
  };
}

std::string error_of(const Vars& vars) {
  try {
    shard_from_environment(reader(vars));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(LaunchEnv, NoEngineMeansNoShard) {
  EXPECT_FALSE(shard_from_environment(reader({})).has_value());
  EXPECT_FALSE(ranks_from_environment(reader({})).has_value());
}

TEST(LaunchEnv, SlurmArrayTasksAreShardsInArrayOrder) {
  auto s = shard_from_environment(reader({{"SLURM_ARRAY_TASK_ID", "1"},
                                          {"SLURM_ARRAY_TASK_COUNT", "2"},
                                          {"SLURM_ARRAY_JOB_ID", "81"}}));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->index, 1);
  EXPECT_EQ(s->count, 2);
  EXPECT_EQ(s->engine, "Slurm array");
  EXPECT_EQ(s->source, "SLURM_ARRAY_TASK_ID=1, SLURM_ARRAY_TASK_COUNT=2");
  EXPECT_TRUE(test::contains(s->launch, "slurm job 81 task 1"));
  // --array=1-8: ids from 1; --array=10-24:2: from 10 in steps of 2.
  s = shard_from_environment(reader({{"SLURM_ARRAY_TASK_ID", "8"},
                                     {"SLURM_ARRAY_TASK_COUNT", "8"},
                                     {"SLURM_ARRAY_TASK_MIN", "1"}}));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->index, 7);
  s = shard_from_environment(reader({{"SLURM_ARRAY_TASK_ID", "14"},
                                     {"SLURM_ARRAY_TASK_COUNT", "8"},
                                     {"SLURM_ARRAY_TASK_MIN", "10"},
                                     {"SLURM_ARRAY_TASK_STEP", "2"}}));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->index, 2);
}

TEST(LaunchEnv, EnginesArePickedInOrder) {
  // An MPI job inside a Slurm allocation without an array: MPI's rank is the shard.
  auto s = shard_from_environment(reader({{"OMPI_COMM_WORLD_RANK", "3"},
                                          {"OMPI_COMM_WORLD_SIZE", "4"},
                                          {"PMI_RANK", "0"},
                                          {"PMI_SIZE", "1"}}));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->engine, "Open MPI");
  EXPECT_EQ(s->index, 3);
  EXPECT_EQ(s->count, 4);
  s = shard_from_environment(
      reader({{"PMI_RANK", "0"}, {"PMI_SIZE", "2"}, {"RANK", "1"}, {"WORLD_SIZE", "2"}}));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->engine, "PMI");
  s = shard_from_environment(reader({{"RANK", "1"}, {"WORLD_SIZE", "3"}}));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->engine, "torchrun");
  EXPECT_EQ(s->index, 1);
  EXPECT_EQ(s->count, 3);
  // An array job outranks the MPI launcher inside each task.
  s = shard_from_environment(reader({{"SLURM_ARRAY_TASK_ID", "0"},
                                     {"SLURM_ARRAY_TASK_COUNT", "5"},
                                     {"OMPI_COMM_WORLD_RANK", "1"},
                                     {"OMPI_COMM_WORLD_SIZE", "2"}}));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->engine, "Slurm array");
  EXPECT_EQ(s->count, 5);
}

TEST(LaunchEnv, BadValuesNameTheVariable) {
  EXPECT_TRUE(
      test::contains(error_of({{"SLURM_ARRAY_TASK_ID", "2"}, {"SLURM_ARRAY_TASK_COUNT", "2"}}),
                     "SLURM_ARRAY_TASK_ID=2 is not one of the 2 tasks"));
  EXPECT_TRUE(test::contains(error_of({{"SLURM_ARRAY_TASK_ID", "3"},
                                       {"SLURM_ARRAY_TASK_COUNT", "4"},
                                       {"SLURM_ARRAY_TASK_STEP", "2"}}),
                             "not one of the 4 tasks"));
  EXPECT_TRUE(test::contains(error_of({{"SLURM_ARRAY_TASK_ID", "0"}}),
                             "SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not"));
  EXPECT_TRUE(
      test::contains(error_of({{"OMPI_COMM_WORLD_RANK", "1x"}, {"OMPI_COMM_WORLD_SIZE", "2"}}),
                     "OMPI_COMM_WORLD_RANK='1x' is not a whole number"));
  EXPECT_TRUE(test::contains(error_of({{"PMI_RANK", "2"}, {"PMI_SIZE", "2"}}),
                             "PMI_RANK=2 must be below PMI_SIZE=2"));
  EXPECT_TRUE(test::contains(error_of({{"RANK", "0"}, {"WORLD_SIZE", "0"}}),
                             "WORLD_SIZE='0' is not a whole number in [1,"));
  EXPECT_TRUE(test::contains(error_of({{"WORLD_SIZE", "2"}}), "WORLD_SIZE is set but RANK is not"));
  EXPECT_TRUE(test::contains(error_of({{"RANK", "-1"}, {"WORLD_SIZE", "2"}}), "RANK='-1'"));
  EXPECT_TRUE(test::contains(error_of({{"RANK", "99999999999999999999"}, {"WORLD_SIZE", "2"}}),
                             "is not a whole number"));
}

TEST(LaunchEnv, TorchrunRendezvous) {
  auto r = ranks_from_environment(reader({{"RANK", "1"}, {"WORLD_SIZE", "2"}}));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->rank, 1);
  EXPECT_EQ(r->world_size, 2);
  EXPECT_EQ(r->local_rank, 1);
  EXPECT_EQ(r->master_addr, "127.0.0.1");
  EXPECT_EQ(r->master_port, 29500);
  r = ranks_from_environment(reader({{"RANK", "5"},
                                     {"WORLD_SIZE", "8"},
                                     {"LOCAL_RANK", "1"},
                                     {"MASTER_ADDR", "node07"},
                                     {"MASTER_PORT", "40123"}}));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->local_rank, 1);
  EXPECT_EQ(r->master_addr, "node07");
  EXPECT_EQ(r->master_port, 40123);
  auto bad = [](const Vars& v) {
    try {
      ranks_from_environment(reader(v));
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_TRUE(test::contains(bad({{"RANK", "0"}, {"WORLD_SIZE", "2"}, {"MASTER_PORT", "70000"}}),
                             "MASTER_PORT='70000'"));
  EXPECT_TRUE(test::contains(bad({{"RANK", "2"}, {"WORLD_SIZE", "2"}}),
                             "RANK=2 must be below WORLD_SIZE=2"));
  EXPECT_TRUE(test::contains(bad({{"RANK", "0"}}), "RANK is set but WORLD_SIZE is not"));
  EXPECT_TRUE(test::contains(bad({{"RANK", "0"}, {"WORLD_SIZE", "2"}, {"MASTER_ADDR", "a b"}}),
                             "MASTER_ADDR='a b'"));
}

}  // namespace xg
