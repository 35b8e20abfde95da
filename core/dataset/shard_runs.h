#pragma once
// Launch records of a sharded dataset (docs/cluster.md). Scene k depends only on (split, seed, k),
// so shards merge by construction; what a shared folder cannot tell by itself is which shards
// never ran and which ran twice. Every sharded run (--shard K/N with N > 1, or a shard from the
// launching engine's environment) keeps one record:
//   DIR/shards/shard-K-of-N.<host>.<pid>.json
//     {"shard": K, "count": N, "engine", "source", "launch", "host", "pid",
//      "started_ms", "updated_ms" (Unix time), "owned", "made", "finished"}
// rewritten atomically as it makes scenes. The records are the only files of a sharded tree that
// an unsharded run lacks; dataset.json and scenes/ are byte for byte the same.
#include <cstdint>
#include <string>
#include <vector>

namespace xg {

struct ShardRun {
  int shard = 1, count = 1;  // K of N, 1-based
  std::string engine;        // "Slurm array", "Open MPI", "PMI", "torchrun" or "--shard"
  std::string source;        // the variables it came from, or "--shard K/N"
  std::string launch;        // "slurm job 81 task 0, pid 4242"
  std::string host;
  int64_t pid = 0;
  int64_t started_ms = 0, updated_ms = 0;
  int owned = 0;  // scenes of the dataset this shard owns
  int made = 0;   // scenes it made in this launch
  bool finished = false;
  std::string file;  // the record's path (read_shard_runs fills it)
};

// The record's path for `run` (host reduced to a safe file name).
std::string shard_run_path(const std::string& dir, const ShardRun& run);
// Writes the record atomically (creates DIR/shards).
void write_shard_run(const std::string& dir, const ShardRun& run);
// Every record under DIR/shards (none when the folder does not exist); throws xg::Error naming a
// record that is not valid JSON or has a value out of range.
std::vector<ShardRun> read_shard_runs(const std::string& dir);

// Unix time in milliseconds.
int64_t unix_ms();

struct ShardProblem {
  std::string kind;  // "missing", "incomplete" or "duplicate"
  int shard = 0, count = 0;
  int first = 0, last = 0, scenes = 0;  // the shard's scenes: first, first + N, ..., last
  std::string detail;                   // a sentence naming the launches and scenes
};

// Missing shards (K of an N seen in the records with no record and scenes that are not complete),
// incomplete ones (a record, but
// some of its scenes are not complete), and duplicates: two launches of the same K/N that ran at
// the same time (their [started, updated] intervals overlap; a resumed launch starts after the one
// it resumes stopped), or records of different shard counts whose scenes overlap (the same scenes
// claimed twice). `complete[s]` says whether scene s is complete; `scenes` is the dataset's count.
std::vector<ShardProblem> check_shard_runs(const std::vector<ShardRun>& runs,
                                           const std::vector<bool>& complete);

}  // namespace xg
