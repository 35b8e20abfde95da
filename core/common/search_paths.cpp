#include "core/common/search_paths.h"

#include <cstdlib>
#include <filesystem>

#include "core/common/build_info.h"
#include "core/common/path_gate.h"

namespace xg {

std::string find_home(const std::string& binary_dir, std::string* how) {
  namespace fs = std::filesystem;
  auto said = [&](const char* what) {
    if (how) *how = what;
  };
  if (const char* env = std::getenv("XGRASP_HOME"); env && *env) {
    said("$XGRASP_HOME");
    return env;
  }
  std::error_code ec;
  if (!binary_dir.empty()) {
    const fs::path build_tree = fs::path(binary_dir) / ".." / "..";
    if (fs::is_directory(build_tree / "scripts" / "cli", ec)) {
      said("beside the build tree");
      return fs::weakly_canonical(build_tree, ec).string();
    }
    const fs::path install = fs::path(binary_dir) / ".." / "share" / "xgrasp";
    if (fs::is_directory(install / "scripts" / "cli", ec)) {
      said("the install's share/xgrasp");
      return fs::weakly_canonical(install, ec).string();
    }
  }
  said("the source tree it was built from");
  return xg::build::kSourceRoot;
}

std::string user_config_dir() {
  if (const char* x = std::getenv("XDG_CONFIG_HOME"); x && *x) return std::string(x) + "/xgrasp";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.config/xgrasp";
  return {};
}

std::vector<SearchRoot> search_roots(const std::string& home) {
  std::vector<SearchRoot> roots;
  if (const char* env = std::getenv("XGRASP_PATH"); env && *env) {
    std::string all = env;
    size_t start = 0;
    while (start <= all.size()) {
      size_t end = all.find(':', start);
      if (end == std::string::npos) end = all.size();
      if (end > start) roots.push_back({all.substr(start, end - start), "XGRASP_PATH"});
      start = end + 1;
    }
  }
  if (std::string user = user_config_dir(); !user.empty()) roots.push_back({user, "user"});
  roots.push_back({home + "/assets", "shipped"});
  return roots;
}

std::string find_in_search_roots(const std::string& home, const std::string& relative) {
  std::error_code ec;
  for (const SearchRoot& r : search_roots(home)) {
    std::filesystem::path p = std::filesystem::path(r.path) / relative;
    if (std::filesystem::exists(p, ec)) return p.string();
  }
  return {};
}

std::string cache_dir() {
  // A sandboxed script keeps its caches inside its --out folder.
  if (const PathPolicy* policy = path_policy())
    if (std::string dir = policy->cache_dir(); !dir.empty()) return dir;
  if (const char* c = std::getenv("XGRASP_CACHE"); c && *c) return c;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/xgrasp";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/xgrasp";
  return "/tmp/xgrasp-cache";
}

}  // namespace xg
