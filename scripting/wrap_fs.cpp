// Module xg.fs: the few file-system calls scripts need, through the sandbox gate.
#include <algorithm>
#include <filesystem>

#include "core/common/path_gate.h"
#include "core/io/atomic_file.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"

namespace fs = std::filesystem;

namespace xg::lua {

namespace {

int w_fs_mkdir(lua_State* L) {
  std::string path = check_path_arg(L, 1, true);
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec || !fs::is_directory(path))
    return raise_error(L, "xg.fs.mkdir: cannot create '%s': %s", path.c_str(),
                       ec ? ec.message().c_str() : "a file is in the way");
  return 0;
}

int w_fs_exists(lua_State* L) {
  std::string path = check_path_arg(L, 1, false);
  std::error_code ec;
  lua_pushboolean(L, fs::exists(path, ec));
  return 1;
}

int w_fs_list(lua_State* L) {
  std::string dir = check_path_arg(L, 1, false);
  std::string ext = opt_string_arg(L, 2, "");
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
    return raise_error(L, "xg.fs.list: cannot list '%s': %s", dir.c_str(), ec.message().c_str());
  std::sort(names.begin(), names.end());
  lua_createtable(L, int(names.size()), 0);
  for (size_t k = 0; k < names.size(); ++k) {
    lua_pushstring(L, names[k].c_str());
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  return 1;
}

int w_fs_safe_name(lua_State* L) {
  size_t len = 0;
  const char* name = luaL_checklstring(L, 1, &len);
  lua_pushstring(L, xg::safe_file_name(std::string_view(name, len)).c_str());
  return 1;
}

int w_fs_defer_sync(lua_State* L) {
  luaL_checktype(L, 1, LUA_TBOOLEAN);
  xg::set_deferred_sync(lua_toboolean(L, 1));
  return 0;
}

int w_fs_sync(lua_State* L) {
  return catch_except(L, [&] {
    xg::sync_deferred_writes();
    return 0;
  });
}

const Function functions[] = {
    {"mkdir", w_fs_mkdir,
     "xg.fs.mkdir(path)\n"
     "Creates the folder and its parents (nothing when it exists); error naming the path when "
     "that fails."},
    {"exists", w_fs_exists, "xg.fs.exists(path) -> boolean\nWhether a file or folder is there."},
    {"list", w_fs_list,
     "xg.fs.list(dir [, ext]) -> {names}\n"
     "The sorted entry names of dir; with ext (e.g. \".lua\") only those files, without the "
     "extension. Error naming dir when it cannot be listed."},
    {"safe_name", w_fs_safe_name,
     "xg.fs.safe_name(name) -> string\n"
     "name as one safe file name: characters outside A-Z a-z 0-9 . _ + - become _, a leading . "
     "becomes _, at most 128 characters. Use it wherever a name read from a file (a gripper's, "
     "an object's) becomes part of a path."},
    {"defer_sync", w_fs_defer_sync,
     "xg.fs.defer_sync(on)\n"
     "While on, files written atomically (json.write, img:save, scene:save, ...) are renamed into "
     "place without flushing each to disk first: still whole and visible at once, flushed at the "
     "next xg.fs.sync() or by the system. For loops writing many small files; off by default."},
    {"sync", w_fs_sync,
     "xg.fs.sync()\n"
     "Flushes to disk what was written since xg.fs.defer_sync(true) (once per file system); error "
     "naming the folder when that fails."},
    {nullptr, nullptr, nullptr}};

}  // namespace

void open_fs(lua_State* L) {
  register_module(L, "fs", functions,
                  "The few file-system calls scripts need; paths go through the --sandbox gate.");
}

}  // namespace xg::lua
