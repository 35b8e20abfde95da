#include "core/common/path_gate.h"

#include <algorithm>
#include <atomic>
#include <vector>

#include "core/common/error.h"

namespace xg {
namespace fs = std::filesystem;

namespace {
std::atomic<const PathPolicy*> g_policy{nullptr};

void gate(const std::string& path, FileAccess access, const char* fn) {
  const PathPolicy* policy = g_policy.load();
  if (!policy) return;
  std::string why = policy->denial(path, access);
  if (!why.empty()) fail(fn, ": ", why);
}
}  // namespace

const PathPolicy* set_path_policy(const PathPolicy* policy) {
  return g_policy.exchange(policy);
}
const PathPolicy* path_policy() {
  return g_policy.load();
}

void gate_read(const std::string& path, const char* fn) {
  gate(path, FileAccess::kRead, fn);
}
void gate_write(const std::string& path, const char* fn) {
  gate(path, FileAccess::kWrite, fn);
}

bool real_path(std::string_view path, fs::path* out) {
  if (path.empty() || path.find('\0') != std::string_view::npos) return false;
  std::error_code ec;
  fs::path abs = fs::absolute(fs::path(path), ec);
  if (ec) return false;
  // Components still to walk, the next one last.
  std::vector<fs::path> todo;
  for (const auto& part : abs) todo.push_back(part);
  std::reverse(todo.begin(), todo.end());
  fs::path current = "/";
  int links = 0;
  while (!todo.empty()) {
    fs::path part = std::move(todo.back());
    todo.pop_back();
    if (part.empty() || part == "." || part == "/") continue;
    if (part == "..") {
      current = current.parent_path();
      continue;
    }
    fs::path next = current / part;
    fs::file_status status = fs::symlink_status(next, ec);
    if (!ec && fs::is_symlink(status)) {
      if (++links > 40) return false;
      fs::path target = fs::read_symlink(next, ec);
      if (ec) return false;
      if (target.is_absolute()) current = "/";
      std::vector<fs::path> parts(target.begin(), target.end());
      for (auto it = parts.rbegin(); it != parts.rend(); ++it) todo.push_back(*it);
      continue;
    }
    current = std::move(next);
  }
  *out = current;
  return true;
}

bool path_is_under(const fs::path& path, const fs::path& root) {
  auto pi = path.begin();
  for (const auto& part : root) {
    if (part.empty()) continue;  // a trailing separator
    if (pi == path.end() || *pi != part) return false;
    ++pi;
  }
  return true;
}

std::string safe_file_name(std::string_view name) {
  std::string out;
  for (char c : name.substr(0, 128)) {
    bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '.' || c == '_' || c == '+' || c == '-';
    out += ok ? c : '_';
  }
  if (out.empty()) return "_";
  if (out[0] == '.') out[0] = '_';
  return out;
}

}  // namespace xg
