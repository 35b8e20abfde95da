#pragma once
// The one gate every file access of xgrasp goes through, reads and writes, derived files
// included (caches, sheets, checkpoints, temporary files, the URDF and meshes a sidecar names).
// By default nothing is installed and every path is allowed; a sandboxed Lua state installs its
// policy for the whole process (scripting/state.h, docs/sandbox.md).
//
// Paths are judged by their real location: real_path() resolves every symbolic link on the way,
// dangling ones included, so a link inside an allowed folder cannot lead out of it.
#include <filesystem>
#include <string>
#include <string_view>

namespace xg {

enum class FileAccess { kRead, kWrite };

// A policy: why `path` may not be accessed (a message), or empty when it may.
class PathPolicy {
 public:
  virtual ~PathPolicy() = default;
  virtual std::string denial(std::string_view path, FileAccess access) const = 0;
  // Where caches (atlases) live under this policy; empty: the usual place.
  virtual std::string cache_dir() const { return {}; }
};

// Installs `policy` for the whole process (nullptr: every path allowed) and returns the one it
// replaces. The caller keeps `policy` alive until it is replaced.
const PathPolicy* set_path_policy(const PathPolicy* policy);
const PathPolicy* path_policy();

// Throw xg::Error "`fn`: <the policy's message>" when the installed policy forbids the access.
void gate_read(const std::string& path, const char* fn);
void gate_write(const std::string& path, const char* fn);

// The absolute, real location of `path`: "." and ".." folded and every symbolic link resolved,
// also a dangling last one and links below folders that do not exist yet (the part that does
// not exist is kept as written). False for an empty path, a NUL byte or more than 40 links.
bool real_path(std::string_view path, std::filesystem::path* out);

// True when `path` is `root` or lies below it (both as real_path gives them).
bool path_is_under(const std::filesystem::path& path, const std::filesystem::path& root);

// `name` reduced to one safe path component: every character outside [A-Za-z0-9._+-] becomes
// '_', a leading '.' becomes '_' (so never "." or ".." or hidden), at most 128 characters, and
// "_" when nothing is left. Used wherever a name read from a user file becomes part of a path.
std::string safe_file_name(std::string_view name);

}  // namespace xg
