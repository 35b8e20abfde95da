#include "scripting/modules.h"

#include <omp.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <utility>

#include "core/common/build_info.h"
#include "core/common/plugin.h"
#include "core/common/search_paths.h"
#include "scripting/runtime.h"
#include "scripting/state.h"

namespace xg::lua {

namespace {
std::vector<std::string>& global_flag_store() {
  static std::vector<std::string> flags;
  return flags;
}
}  // namespace

void set_global_flags(std::vector<std::string> flags) {
  global_flag_store() = std::move(flags);
}
const std::vector<std::string>& global_flags() {
  return global_flag_store();
}

std::string home_dir(lua_State* L) {
  std::string home = xg::build::kSourceRoot;
  if (lua_getglobal(L, "xg") == LUA_TTABLE) {
    if (lua_getfield(L, -1, "home") == LUA_TSTRING) home = lua_tostring(L, -1);
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  return home;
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

// A child process that keeps one core busy (benchmarks of a robot computer doing other work);
// it dies with this process (PR_SET_PDEATHSIG) or on time_stop_busy. The pids this state started
// are kept in its registry (a set of pid -> true): stop_busy signals only those, so no script
// value can make it signal another process, a process group or every process (kill(-1, ...)).
const char kBusyChildren = 0;

// Pushes the registry's set of busy_core pids of this state (created when missing).
void push_busy_children(lua_State* L) {
  if (lua_rawgetp(L, LUA_REGISTRYINDEX, &kBusyChildren) == LUA_TTABLE) return;
  lua_pop(L, 1);
  lua_newtable(L);
  lua_pushvalue(L, -1);
  lua_rawsetp(L, LUA_REGISTRYINDEX, &kBusyChildren);
}

int busy_child_count(lua_State* L) {
  push_busy_children(L);
  int n = 0;
  lua_pushnil(L);
  while (lua_next(L, -2)) {
    ++n;
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  return n;
}

int time_busy_core(lua_State* L) {
  if (!may_start_processes(L))
    return raise_error(L,
                       "xg.time.busy_core: a sandboxed script may not start processes; pass "
                       "--allow-exec");
  if (busy_child_count(L) >= 4) return raise_error(L, "xg.time.busy_core: at most 4 at once");
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) return raise_error(L, "xg.time.busy_core: fork failed");
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(0);
    volatile uint64_t x = 0;
    for (;;) x = x + 1;
  }
  push_busy_children(L);
  lua_pushboolean(L, 1);
  lua_rawseti(L, -2, lua_Integer(pid));
  lua_pop(L, 1);
  lua_pushinteger(L, pid);
  return 1;
}

int time_stop_busy(lua_State* L) {
  // pid_t's range first (a cast alone turns 2^63 - 1 into -1), then this state's own children.
  const lua_Integer pid = check_integer_in(L, 1, "xg.time.stop_busy", "pid", 2, INT32_MAX);
  push_busy_children(L);
  const bool ours = lua_rawgeti(L, -1, pid) == LUA_TBOOLEAN;
  lua_pop(L, 1);
  if (!ours) {
    lua_pop(L, 1);
    return raise_error(L, "xg.time.stop_busy: %I is not a pid that xg.time.busy_core returned",
                       pid);
  }
  lua_pushnil(L);
  lua_rawseti(L, -2, pid);
  lua_pop(L, 1);
  kill(pid_t(pid), SIGKILL);  // > 1 by the range check: never a process group or every process
  waitpid(pid_t(pid), nullptr, 0);
  return 0;
}

// xg.choose is written in Lua (scripts/lib/choose.lua, over xg.predictor): this forwards to it.
int xg_choose(lua_State* L) {
  lua_getglobal(L, "require");
  lua_pushliteral(L, "choose");
  lua_call(L, 1, 1);
  lua_getfield(L, -1, "choose");
  lua_insert(L, 1);
  lua_pop(L, 1);  // the module
  lua_call(L, lua_gettop(L) - 1, 1);
  return 1;
}

int xg_cache_dir(lua_State* L) {
  lua_pushstring(L, cache_dir().c_str());
  return 1;
}

int xg_search_paths(lua_State* L) {
  std::vector<xg::SearchRoot> roots = xg::search_roots(home_dir(L));
  lua_createtable(L, int(roots.size()), 0);
  for (size_t k = 0; k < roots.size(); ++k) {
    lua_createtable(L, 0, 2);
    lua_pushstring(L, roots[k].path.c_str());
    lua_setfield(L, -2, "path");
    lua_pushstring(L, roots[k].origin.c_str());
    lua_setfield(L, -2, "origin");
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  return 1;
}

const Function time_functions[] = {
    {"now", time_now,
     "xg.time.now() -> seconds\n"
     "Wall-clock seconds (monotonic) since the first call in this process, for timing."},
    {"threads", time_threads,
     "xg.time.threads() -> integer\n"
     "The number of OpenMP threads the C++ side uses (from the hardware or OMP_NUM_THREADS)."},
    {"busy_core", time_busy_core,
     "xg.time.busy_core() -> pid\n"
     "Starts a child process that keeps one core busy (for latency under load); it ends with "
     "xg.time.stop_busy(pid) or when this process exits. At most 4 at once; refused in the "
     "sandbox unless --allow-exec."},
    {"stop_busy", time_stop_busy,
     "xg.time.stop_busy(pid)\nEnds a xg.time.busy_core child of this script; any other pid is "
     "an error."},
    {nullptr, nullptr, nullptr}};

const Function xg_functions[] = {
    {"cache_dir", xg_cache_dir,
     "xg.cache_dir() -> path\n"
     "The cache folder (atlases under <cache>/atlas): $XGRASP_CACHE, else "
     "$XDG_CACHE_HOME/xgrasp, else ~/.cache/xgrasp."},
    {"choose", xg_choose,
     "xg.choose(scene, grippers [, {model = DIR}]) -> {ranking, chosen, why, calibrated, "
     "scene_ms}\n"
     "Which gripper should pick up this scene's object: every gripper (names, paths or Grippers) "
     "gets the default predictor's grasp (the scene network once, the rule search per gripper), "
     "ranked by confidence, the score through the model's calibration.json. ranking[k] = "
     "{gripper, fingers, grasp, confidence, score}; chosen is nil when no grasp is feasible "
     "(scripts/lib/choose.lua)."},
    {"search_paths", xg_search_paths,
     "xg.search_paths() -> {{path, origin}, ...}\n"
     "Where grippers (ROOT/grippers/NAME.lua, ROOT/grippers/urdf/NAME.lua) and models "
     "(ROOT/models/NAME) given by name are looked for, first match wins: each folder of "
     "$XGRASP_PATH (origin 'XGRASP_PATH'), the user's folder $XDG_CONFIG_HOME/xgrasp or "
     "~/.config/xgrasp ('user'), the shipped assets ('shipped')."},
    {"docs", docs_binding,
     "xg.docs([x]) -> table\n"
     "The binding documentation as data (what help() prints and `xgrasp api-docs` writes). "
     "Without x: {sections = {{kind, name, summary, functions = {{name, signature, description, "
     "documented}, ...}}, ...}, undocumented = {qualified names}}. With x (a function, module, "
     "object or name such as \"xg.image.load\"): its entry or section, or nil."},
    {nullptr, nullptr, nullptr}};

// ---- Modules in plugins, loaded on first use ----
//
// xg.predictor (without LibTorch), xg.model and xg.grconvnet (LibTorch), xg.sim (MuJoCo), xg.cloud
// (PCL) and xg.window (OpenCV's windows) live in plugin libraries (core/common/plugin.h), so that a
// command that never touches them does not load them. Until then each is a stub table whose
// metatable loads the plugin on the first read of a field; the plugin's register_module then fills
// that same table (register_module reuses a stub), so `local model = xg.model` taken before the
// load sees the real functions. Functions a plugin adds to a module of the base
// (xg.scene.from_rgbd,
// ...) are stub functions that load the plugin and call the real one.

struct LazyPlugin {
  const char* library;
  std::vector<const char*> modules;
  std::vector<std::pair<const char*, const char*>> extras;  // {module, function}
};

const std::vector<LazyPlugin>& lazy_plugins() {
  static const std::vector<LazyPlugin> plugins = {
      // xg.predictor first: the model plugin adds its LibTorch functions to that module.
      {"xgrasp_lua_predictor", {"predictor"}, {}},
      {"xgrasp_lua_model",
       {"model", "grconvnet"},
       {{"predictor", "meta"},
        {"predictor", "train"},
        {"predictor", "train_ranks"},
        {"predictor", "write_inference"}}},
      {"xgrasp_lua_sim", {"sim"}, {}},
      {"xgrasp_lua_cloud",
       {"cloud"},
       {{"scene", "from_rgbd"},
        {"scene", "from_views"},
        {"scene", "segment"},
        {"scene", "jacquard"},
        {"scene", "cornell"}}},
      {"xgrasp_lua_window", {"window"}, {}},
  };
  return plugins;
}

// Loads plugin k into the state once (the xg table is the global `xg`). False, with the reason in
// `why`, when the plugin cannot be loaded. Raises no Lua error: the callers below are plain C
// functions (their upvalues are theirs, so they do not go through binding_trampoline) and raise
// it themselves once no C++ object is alive.
bool load_lazy_plugin(lua_State* L, size_t k, char* why, size_t why_size) {
  const LazyPlugin& p = lazy_plugins().at(k);
  lua_pushfstring(L, "xgrasp.plugin.%s", p.library);
  const bool loaded = lua_rawget(L, LUA_REGISTRYINDEX) != LUA_TNIL;
  lua_pop(L, 1);
  if (loaded) return true;
  using Open = void (*)(lua_State*);
  Open open = nullptr;
  try {
    open = reinterpret_cast<Open>(xg::plugin_symbol(p.library, "xgrasp_lua_open"));
  } catch (const std::exception& e) {
    std::snprintf(why, why_size, "%s", e.what());
    return false;
  }
  lua_pushfstring(L, "xgrasp.plugin.%s", p.library);
  lua_pushboolean(L, 1);
  lua_rawset(L, LUA_REGISTRYINDEX);
  lua_getglobal(L, "xg");
  open(L);
  lua_pop(L, 1);
  return true;
}

void load_or_raise(lua_State* L, size_t k) {
  char why[1024];
  if (!load_lazy_plugin(L, k, why, sizeof why)) luaL_error(L, "xg: %s", why);
}

// __index of a stub module (upvalue 1: the plugin's index): loads it, then reads the field.
int lazy_index(lua_State* L) {
  load_or_raise(L, size_t(lua_tointeger(L, lua_upvalueindex(1))));
  lua_rawget(L, 1);
  return 1;
}

// __pairs of a stub module: loads it, then iterates the filled table.
int lazy_pairs(lua_State* L) {
  load_or_raise(L, size_t(lua_tointeger(L, lua_upvalueindex(1))));
  lua_getglobal(L, "next");
  lua_pushvalue(L, 1);
  lua_pushnil(L);
  return 3;
}

// A stub function (upvalues: plugin index, module, function): loads the plugin, then calls the
// real function with the same arguments.
int lazy_call(lua_State* L) {
  load_or_raise(L, size_t(lua_tointeger(L, lua_upvalueindex(1))));
  lua_getglobal(L, "xg");
  lua_getfield(L, -1, lua_tostring(L, lua_upvalueindex(2)));
  lua_getfield(L, -1, lua_tostring(L, lua_upvalueindex(3)));  // args..., xg, module, fn
  if (!lua_isfunction(L, -1) || lua_tocfunction(L, -1) == lazy_call)
    return luaL_error(L, "xg.%s.%s: its plugin does not define it",
                      lua_tostring(L, lua_upvalueindex(2)), lua_tostring(L, lua_upvalueindex(3)));
  lua_replace(L, -3);
  lua_pop(L, 1);
  lua_insert(L, 1);  // fn, args...
  lua_call(L, lua_gettop(L) - 1, LUA_MULTRET);
  return lua_gettop(L);
}

// Puts the stubs into the xg table at the top of the stack.
void add_lazy_stubs(lua_State* L) {
  const auto& plugins = lazy_plugins();
  for (size_t k = 0; k < plugins.size(); ++k) {
    for (const char* name : plugins[k].modules) {
      lua_newtable(L);
      lua_createtable(L, 0, 3);
      lua_pushinteger(L, lua_Integer(k));
      lua_pushcclosure(L, lazy_index, 1);
      lua_setfield(L, -2, "__index");
      lua_pushinteger(L, lua_Integer(k));
      lua_pushcclosure(L, lazy_pairs, 1);
      lua_setfield(L, -2, "__pairs");
      lua_pushstring(L, plugins[k].library);
      lua_setfield(L, -2, kLazyModuleField);
      lua_setmetatable(L, -2);
      lua_setfield(L, -2, name);
    }
    for (const auto& [module, fn] : plugins[k].extras) {
      lua_getfield(L, -1, module);
      lua_pushinteger(L, lua_Integer(k));
      lua_pushstring(L, module);
      lua_pushstring(L, fn);
      lua_pushcclosure(L, lazy_call, 3);
      lua_setfield(L, -2, fn);
      lua_pop(L, 1);
    }
  }
}

}  // namespace

void resolve_lazy_stub(lua_State* L, int idx) {
  idx = lua_absindex(L, idx);
  if (!lua_iscfunction(L, idx) || lua_tocfunction(L, idx) != lazy_call) return;
  lua_getupvalue(L, idx, 1);
  const size_t k = size_t(lua_tointeger(L, -1));
  lua_pop(L, 1);
  char why[1024];
  if (!load_lazy_plugin(L, k, why, sizeof why)) return;  // the stub stays, undocumented
  lua_getglobal(L, "xg");
  lua_getupvalue(L, idx, 2);
  lua_gettable(L, -2);  // xg, module
  lua_getupvalue(L, idx, 3);
  lua_gettable(L, -2);  // xg, module, fn
  if (lua_isfunction(L, -1) && lua_tocfunction(L, -1) != lazy_call)
    lua_replace(L, idx);
  else
    lua_pop(L, 1);
  lua_pop(L, 2);
}

void load_all_plugins(lua_State* L) {
  char why[1024];
  for (size_t k = 0; k < lazy_plugins().size(); ++k)
    if (!load_lazy_plugin(L, k, why, sizeof why)) throw xg::Error(why);
}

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
  open_tensor(L);
  open_dataset(L);
  open_viz(L);
  open_json(L);
  add_lazy_stubs(L);
  lua_setglobal(L, "xg");
}

}  // namespace xg::lua
