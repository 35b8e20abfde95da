#pragma once
// What the engine that started this process says about its place in a parallel job: the shard of
// a data-generation array job, or the rank of a data-parallel training run. xgrasp has no
// scheduler of its own; it reads the conventions of the engines labs already run
// (docs/cluster.md):
//   Slurm array jobs   SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_COUNT (with SLURM_ARRAY_TASK_MIN and
//                      SLURM_ARRAY_TASK_STEP when the array does not start at 0 or has a step)
//   Open MPI           OMPI_COMM_WORLD_RANK, OMPI_COMM_WORLD_SIZE
//   MPICH, Intel MPI   PMI_RANK, PMI_SIZE
//   torchrun style     RANK, WORLD_SIZE (LOCAL_RANK, MASTER_ADDR, MASTER_PORT for training)
// The first engine whose variables are set wins, in that order. Values that are set but wrong
// (not a whole number, rank outside [0, size), a Slurm id off the array's step) are errors that
// name the variable and its value, never silently a different shard.
#include <functional>
#include <optional>
#include <string>

namespace xg {

// This machine's host name ("host" when it has none): what tells launches on several hosts apart.
std::string host_name();

// Reads one environment variable: nullptr when unset. Tests pass their own.
using EnvReader = std::function<const char*(const char*)>;
EnvReader process_environment();

inline constexpr int kMaxLaunchSize = 999999;

struct LaunchShard {
  int index = 0;  // 0-based: this process is shard index + 1 of count
  int count = 1;
  std::string engine;  // "Slurm array", "Open MPI", "PMI", "torchrun"
  std::string source;  // the variables and values it came from, e.g. "SLURM_ARRAY_TASK_ID=0, ..."
  std::string launch;  // what tells this launch from another: "slurm job 81 task 0", "pid 4242"
};

// The shard from the first engine whose variables are set; nullopt when none is. Throws xg::Error
// naming the variable for a value that is set but wrong, or when only one of a pair is set.
std::optional<LaunchShard> shard_from_environment(const EnvReader& env = process_environment());

// torchrun's rendezvous for data-parallel training: RANK, WORLD_SIZE, LOCAL_RANK (default RANK),
// MASTER_ADDR (default 127.0.0.1), MASTER_PORT (default 29500). nullopt when WORLD_SIZE is unset;
// otherwise every value is checked (the port in [1, 65535]) and an error names the variable.
struct RankEnvironment {
  int rank = 0, world_size = 1, local_rank = 0;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
};
std::optional<RankEnvironment> ranks_from_environment(const EnvReader& env = process_environment());

}  // namespace xg
