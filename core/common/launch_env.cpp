#include "core/common/launch_env.h"

#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <string>

#include "core/common/error.h"

namespace xg {

std::string host_name() {
  char host[256] = {0};
  if (gethostname(host, sizeof host - 1) != 0 || !*host) return "host";
  return host;
}

EnvReader process_environment() {
  return [](const char* name) -> const char* { return std::getenv(name); };
}

namespace {

// A whole number in [lo, hi] from variable `name`, or an error naming it.
long whole(const EnvReader& env, const char* name, long lo, long hi, const char* fn) {
  const char* text = env(name);
  if (!text) fail(fn, ": ", name, " is not set");
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (errno || end == text || *end != '\0' || v < lo || v > hi)
    fail(fn, ": ", name, "='", std::string(text).substr(0, 40), "' is not a whole number in [", lo,
         ", ", hi, "]");
  return v;
}

bool set(const EnvReader& env, const char* name) {
  const char* v = env(name);
  return v && *v;
}

// A rank/size pair: both set or neither; rank in [0, size).
std::optional<LaunchShard> pair(const EnvReader& env, const char* rank_name, const char* size_name,
                                const char* engine) {
  const bool has_rank = set(env, rank_name), has_size = set(env, size_name);
  if (!has_rank && !has_size) return std::nullopt;
  if (has_rank != has_size)
    fail("shard_from_environment: ", has_rank ? rank_name : size_name, " is set but ",
         has_rank ? size_name : rank_name, " is not");
  LaunchShard s;
  s.count = int(whole(env, size_name, 1, kMaxLaunchSize, "shard_from_environment"));
  s.index = int(whole(env, rank_name, 0, kMaxLaunchSize, "shard_from_environment"));
  if (s.index >= s.count)
    fail("shard_from_environment: ", rank_name, "=", s.index, " must be below ", size_name, "=",
         s.count);
  s.engine = engine;
  s.source =
      std::string(rank_name) + "=" + env(rank_name) + ", " + size_name + "=" + env(size_name);
  s.launch = std::string(engine) + " rank " + std::to_string(s.index) + ", pid " +
             std::to_string(getpid());
  return s;
}

}  // namespace

std::optional<LaunchShard> shard_from_environment(const EnvReader& env) {
  const char* fn = "shard_from_environment";
  if (set(env, "SLURM_ARRAY_TASK_ID") || set(env, "SLURM_ARRAY_TASK_COUNT")) {
    if (!set(env, "SLURM_ARRAY_TASK_ID") || !set(env, "SLURM_ARRAY_TASK_COUNT"))
      fail(fn, ": ",
           set(env, "SLURM_ARRAY_TASK_ID") ? "SLURM_ARRAY_TASK_ID" : "SLURM_ARRAY_TASK_COUNT",
           " is set but ",
           set(env, "SLURM_ARRAY_TASK_ID") ? "SLURM_ARRAY_TASK_COUNT" : "SLURM_ARRAY_TASK_ID",
           " is not");
    const long id = whole(env, "SLURM_ARRAY_TASK_ID", 0, 100000000, fn);
    const long count = whole(env, "SLURM_ARRAY_TASK_COUNT", 1, kMaxLaunchSize, fn);
    // `--array=1-8` numbers its tasks from 1 and `--array=0-14:2` in steps of 2: the shard is the
    // task's position in the array.
    const long min =
        set(env, "SLURM_ARRAY_TASK_MIN") ? whole(env, "SLURM_ARRAY_TASK_MIN", 0, 100000000, fn) : 0;
    const long step = set(env, "SLURM_ARRAY_TASK_STEP")
                          ? whole(env, "SLURM_ARRAY_TASK_STEP", 1, 100000000, fn)
                          : 1;
    if (id < min || (id - min) % step != 0 || (id - min) / step >= count)
      fail(fn, ": SLURM_ARRAY_TASK_ID=", id, " is not one of the ", count,
           " tasks of an array from SLURM_ARRAY_TASK_MIN=", min, " in steps of ", step,
           " (an array with gaps, such as --array=0,3,7, cannot be a shard list)");
    LaunchShard s;
    s.index = int((id - min) / step);
    s.count = int(count);
    s.engine = "Slurm array";
    s.source = "SLURM_ARRAY_TASK_ID=" + std::to_string(id) +
               ", SLURM_ARRAY_TASK_COUNT=" + std::to_string(count);
    if (min != 0) s.source += ", SLURM_ARRAY_TASK_MIN=" + std::to_string(min);
    if (step != 1) s.source += ", SLURM_ARRAY_TASK_STEP=" + std::to_string(step);
    const char* job = env("SLURM_ARRAY_JOB_ID");
    s.launch = "slurm job " + std::string(job && *job ? job : "?") + " task " + std::to_string(id) +
               ", pid " + std::to_string(getpid());
    return s;
  }
  if (auto s = pair(env, "OMPI_COMM_WORLD_RANK", "OMPI_COMM_WORLD_SIZE", "Open MPI")) return s;
  if (auto s = pair(env, "PMI_RANK", "PMI_SIZE", "PMI")) return s;
  if (auto s = pair(env, "RANK", "WORLD_SIZE", "torchrun")) return s;
  return std::nullopt;
}

std::optional<RankEnvironment> ranks_from_environment(const EnvReader& env) {
  const char* fn = "ranks_from_environment";
  if (!set(env, "WORLD_SIZE")) {
    if (set(env, "RANK")) fail(fn, ": RANK is set but WORLD_SIZE is not");
    return std::nullopt;
  }
  RankEnvironment r;
  r.world_size = int(whole(env, "WORLD_SIZE", 1, 4096, fn));
  if (!set(env, "RANK")) fail(fn, ": WORLD_SIZE is set but RANK is not");
  r.rank = int(whole(env, "RANK", 0, 4095, fn));
  if (r.rank >= r.world_size)
    fail(fn, ": RANK=", r.rank, " must be below WORLD_SIZE=", r.world_size);
  r.local_rank = set(env, "LOCAL_RANK") ? int(whole(env, "LOCAL_RANK", 0, 4095, fn)) : r.rank;
  if (set(env, "MASTER_ADDR")) r.master_addr = env("MASTER_ADDR");
  if (r.master_addr.size() > 253 || r.master_addr.find_first_of(" \t\n/") != std::string::npos)
    fail(fn, ": MASTER_ADDR='", r.master_addr.substr(0, 60), "' is not a host name or address");
  if (set(env, "MASTER_PORT")) r.master_port = int(whole(env, "MASTER_PORT", 1, 65535, fn));
  return r;
}

}  // namespace xg
