#include "scripting/modules.h"

#include <omp.h>

#include <chrono>
#include <cstdlib>

#include "core/common/build_info.h"
#include "scripting/runtime.h"

namespace xg::lua {

std::string home_dir(lua_State* L) {
  std::string home = xg::build::kSourceRoot;
  if (lua_getglobal(L, "xg") == LUA_TTABLE) {
    if (lua_getfield(L, -1, "home") == LUA_TSTRING) home = lua_tostring(L, -1);
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  return home;
}

std::string cache_dir() {
  if (const char* c = std::getenv("XGRASP_CACHE"); c && *c) return c;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/xgrasp";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/xgrasp";
  return "/tmp/xgrasp-cache";
}

namespace {

int time_now(lua_State* L) {
  using clock = std::chrono::steady_clock;
  static const auto start = clock::now();
  lua_pushnumber(L, std::chrono::duration<double>(clock::now() - start).count());
  return 1;
}

int time_threads(lua_State* L) {
  lua_pushinteger(L, omp_get_max_threads());
  return 1;
}

int xg_cache_dir(lua_State* L) {
  lua_pushstring(L, cache_dir().c_str());
  return 1;
}

const Function time_functions[] = {
    {"now", time_now,
     "xg.time.now() -> seconds\n"
     "Wall-clock seconds (monotonic) since the first call in this process, for timing."},
    {"threads", time_threads,
     "xg.time.threads() -> integer\n"
     "The number of OpenMP threads the C++ side uses (from the hardware or OMP_NUM_THREADS)."},
    {nullptr, nullptr, nullptr}};

const Function xg_functions[] = {
    {"cache_dir", xg_cache_dir,
     "xg.cache_dir() -> path\n"
     "The cache folder (atlases under <cache>/atlas): $XGRASP_CACHE, else "
     "$XDG_CACHE_HOME/xgrasp, else ~/.cache/xgrasp."},
    {"docs", docs_binding,
     "xg.docs([x]) -> table\n"
     "The binding documentation as data (what help() prints and `xgrasp api-docs` writes). "
     "Without x: {sections = {{kind, name, summary, functions = {{name, signature, description, "
     "documented}, ...}}, ...}, undocumented = {qualified names}}. With x (a function, module, "
     "object or name such as \"xg.image.load\"): its entry or section, or nil."},
    {nullptr, nullptr, nullptr}};

}  // namespace

void open_xg(lua_State* L) {
  lua_newtable(L);
  lua_pushstring(L, xg::build::kVersion);
  lua_setfield(L, -2, "version");
  lua_pushstring(L, xg::build::kSourceRoot);
  lua_setfield(L, -2, "home");
  register_functions(L, "xg", xg_functions,
                     "The bindings, one submodule per area; also xg.version and xg.home.");
  register_module(L, "time", time_functions, "Timing and thread count for benchmarks.");
  open_fs(L);
  open_image(L);
  open_atlas(L);
  open_gripper(L);
  open_object(L);
  open_scene(L);
  open_cloud(L);
  open_dataset(L);
  open_viz(L);
  open_model(L);
  open_grconvnet(L);
  open_json(L);
  open_window(L);
  open_sim(L);
  lua_setglobal(L, "xg");
}

}  // namespace xg::lua
