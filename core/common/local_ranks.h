#pragma once
// `xgrasp train --ranks N`: a data-parallel run on one machine, started the way torchrun starts
// one. N copies of an executable, each with torchrun's variables (RANK, WORLD_SIZE, LOCAL_RANK,
// MASTER_ADDR = 127.0.0.1, MASTER_PORT = a free port), are run to the end. When one fails the
// others fail by themselves within their collective timeout (they name the rank that stopped);
// any still running `grace_s` later are killed. Every child dies with this process.
#include <string>
#include <vector>

namespace xg {

struct LocalRanksReport {
  int exit_code = 0;             // 0 when every rank exited 0, else the first failure's code
  std::vector<int> rank_status;  // per rank: exit code, or 128 + signal
  int port = 0;                  // the MASTER_PORT used
  std::string summary;           // "rank 1 exited with 1; rank 0 was killed by signal 9"
};

// Runs `executable` with `args` (argv[1..]) as ranks 0..world-1. Throws xg::Error when world is
// outside [1, 256] or a process cannot be started.
LocalRanksReport run_local_ranks(const std::string& executable,
                                 const std::vector<std::string>& args, int world,
                                 double grace_s = 90);

// A TCP port on 127.0.0.1 that was free a moment ago (bound to port 0, then released).
int free_local_port();

}  // namespace xg
