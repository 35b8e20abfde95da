#pragma once
// Running a third-party parser where its crash cannot take the process down. assimp and PCL are
// not hardened against hostile files (a flipped byte in a binary PLY segfaults, a header that
// claims 200 M vertices allocates for minutes), so xgrasp parses untrusted files in a forked
// child with a memory cap and a deadline, and only the result comes back through a pipe.
#include <functional>
#include <string>

namespace xg {

struct JailOptions {
  double timeout_s = 60;          // wall clock; the child is killed after it
  size_t extra_memory_mb = 2048;  // address space the child may add to what it inherits
};

// Runs `work` in a child process and returns the bytes it returned. Throws xg::Error starting with
// `what` when the child crashed ("the parser crashed (signal 11, Segmentation fault)"), ran out
// of memory, passed the deadline, or threw (its message is passed on). Without fork (or with
// XGRASP_NO_JAIL=1, for debugging) `work` runs in this process.
std::string run_jailed(const std::string& what, const std::function<std::string()>& work,
                       const JailOptions& options = {});

}  // namespace xg
