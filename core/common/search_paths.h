#pragma once
// Where xgrasp looks for grippers and models given by name, first match wins:
//   1. each folder of $XGRASP_PATH (colon-separated), in order;
//   2. the user's folder, $XDG_CONFIG_HOME/xgrasp (default ~/.config/xgrasp);
//   3. the shipped assets, <home>/assets (<prefix>/share/xgrasp/assets when installed).
// Each root holds grippers/NAME.lua (and grippers/urdf/NAME.lua) and models/NAME/. `xgrasp
// --version --verbose` prints them. Folders that do not exist are kept in the list (so that
// the listing shows where one would go) but never match.
#include <string>
#include <vector>

namespace xg {

// The xgrasp home (the folder holding scripts/ and assets/) for a binary in `binary_dir` (the
// executable's bin/, or the library's lib/): $XGRASP_HOME, else <binary_dir>/../.. when it has
// scripts/cli (the build tree), else <binary_dir>/../share/xgrasp (an install), else the source
// tree xgrasp was built from. `how` (optional) says which.
std::string find_home(const std::string& binary_dir, std::string* how = nullptr);

struct SearchRoot {
  std::string path;
  std::string origin;  // "XGRASP_PATH", "user" or "shipped"
};

// The roots above for an xgrasp home folder (the one holding scripts/ and assets/).
std::vector<SearchRoot> search_roots(const std::string& home);
// $XDG_CONFIG_HOME/xgrasp, else $HOME/.config/xgrasp; empty when neither variable is set.
std::string user_config_dir();
// The first root/relative that exists, or "" when none does.
std::string find_in_search_roots(const std::string& home, const std::string& relative);

// The cache folder (atlases under <cache>/atlas): the installed path policy's cache folder when it
// has one (a sandboxed script's, inside its --out folder; core/common/path_gate.h), else
// $XGRASP_CACHE, else $XDG_CACHE_HOME/xgrasp, else ~/.cache/xgrasp.
std::string cache_dir();

}  // namespace xg
