#pragma once
// Shared by the fuzz harnesses (fuzz/fuzz_<target>.cpp): a per-process scratch folder, files
// written from the input, inputs split into parts, and checksums fixed so a mutation reaches the
// parser body rather than stopping at the checksum test.
//
// A harness calls the parser and catches xg::Error only: a parser of ours must report a bad file
// as xg::Error (a message naming the file), so any other exception escaping, a crash, a sanitiser
// report, a hang (> 10 s) or more than 2 GB is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include <unistd.h>

#include "core/common/error.h"
#include "core/common/hash.h"

namespace xg::fuzz {

// The scratch folder of this process ($TMPDIR or /tmp, "xgrasp-fuzz-<pid>"), emptied by clean().
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::filesystem::path d = std::filesystem::path(tmp && *tmp ? tmp : "/tmp") /
                              ("xgrasp-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

// Removes everything in the scratch folder (done at the start of each run) and returns it.
inline const std::filesystem::path& clean() {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(scratch(), ec))
    std::filesystem::remove_all(e.path(), ec);
  return scratch();
}

// Writes `bytes` to `path` (parents created).
inline void write(const std::filesystem::path& path, std::string_view bytes) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

// The input split at each occurrence of `separator` (a line of its own in the seeds), so one
// input can hold several files: "part 0 <separator> part 1 ...". Always at least one part.
inline std::vector<std::string> split(std::string_view in, std::string_view separator) {
  std::vector<std::string> parts;
  for (size_t at = 0;;) {
    const size_t next = in.find(separator, at);
    if (next == std::string_view::npos) {
      parts.emplace_back(in.substr(at));
      return parts;
    }
    parts.emplace_back(in.substr(at, next - at));
    at = next + separator.size();
  }
}

// The binary formats (.xgl, .xga) start with an 8-byte magic and end with the FNV-1a 64 of every
// byte before the last 8. Returns the input with its magic set to `magic` and its checksum
// recomputed; an input too short to hold both is returned unchanged.
inline std::string with_magic_and_checksum(std::string bytes, const char (&magic)[9]) {
  if (bytes.size() < 16) return bytes;
  std::memcpy(bytes.data(), magic, 8);
  const uint64_t h = fnv1a64_bytes(bytes.data(), bytes.size() - 8);
  std::memcpy(bytes.data() + bytes.size() - 8, &h, 8);
  return bytes;
}

// Runs `parse`; an xg::Error is the expected answer to a bad file, anything else propagates.
// XGRASP_FUZZ_VERBOSE=1 prints each answer (to see how far a seed gets).
template <typename F>
void expect_error_or_value(F&& parse) {
  static const bool verbose = [] {
    const char* v = std::getenv("XGRASP_FUZZ_VERBOSE");
    return v && std::string(v) == "1";
  }();
  try {
    parse();
    if (verbose) std::fprintf(stderr, "fuzz: accepted\n");
  } catch (const xg::Error& e) {
    if (verbose) std::fprintf(stderr, "fuzz: xg::Error: %s\n", e.what());
  }
}

}  // namespace xg::fuzz
