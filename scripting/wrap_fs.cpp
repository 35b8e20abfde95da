// Module xg.fs: the few file-system calls scripts need, through the sandbox gate.
#include <algorithm>
#include <filesystem>

#include "scripting/modules.h"
#include "scripting/runtime.h"

namespace fs = std::filesystem;

namespace xg::lua {

namespace {

// xg.fs.mkdir(path): creates the folder and its parents; error when that fails.
int w_fs_mkdir(lua_State* L) {
  std::string path = check_path_arg(L, 1, true);
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec || !fs::is_directory(path))
    return luaL_error(L, "xg.fs.mkdir: cannot create '%s': %s", path.c_str(),
                      ec ? ec.message().c_str() : "a file is in the way");
  return 0;
}

// xg.fs.exists(path) -> boolean
int w_fs_exists(lua_State* L) {
  std::string path = check_path_arg(L, 1, false);
  std::error_code ec;
  lua_pushboolean(L, fs::exists(path, ec));
  return 1;
}

// xg.fs.list(dir [, ext]) -> sorted file names (without `ext` when given, e.g. ".lua")
int w_fs_list(lua_State* L) {
  std::string dir = check_path_arg(L, 1, false);
  std::string ext = luaL_optstring(L, 2, "");
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    std::string n = e.path().filename().string();
    if (!ext.empty()) {
      if (e.path().extension() != ext) continue;
      n = e.path().stem().string();
    }
    names.push_back(n);
  }
  if (ec)
    return luaL_error(L, "xg.fs.list: cannot list '%s': %s", dir.c_str(), ec.message().c_str());
  std::sort(names.begin(), names.end());
  lua_createtable(L, int(names.size()), 0);
  for (size_t k = 0; k < names.size(); ++k) {
    lua_pushstring(L, names[k].c_str());
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  return 1;
}

const luaL_Reg functions[] = {
    {"mkdir", w_fs_mkdir}, {"exists", w_fs_exists}, {"list", w_fs_list}, {nullptr, nullptr}};

}  // namespace

void open_fs(lua_State* L) {
  register_module(L, "fs", functions);
}

}  // namespace xg::lua
