#include "scripting/modules.h"

#include <omp.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>

#include "core/common/build_info.h"
#include "core/common/path_gate.h"
#include "scripting/runtime.h"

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

std::string cache_dir() {
  // A sandboxed script keeps its caches inside its --out folder.
  if (const xg::PathPolicy* policy = xg::path_policy())
    if (std::string dir = policy->cache_dir(); !dir.empty()) return dir;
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

// A child process that keeps one core busy (benchmarks of a robot computer doing other work);
// it dies with this process (PR_SET_PDEATHSIG) or on time_stop_busy.
int live_busy_children = 0;
int time_busy_core(lua_State* L) {
  if (live_busy_children >= 4) return raise_error(L, "xg.time.busy_core: at most 4 at once");
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) return raise_error(L, "xg.time.busy_core: fork failed");
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(0);
    volatile uint64_t x = 0;
    for (;;) x = x + 1;
  }
  ++live_busy_children;
  lua_pushinteger(L, pid);
  return 1;
}

int time_stop_busy(lua_State* L) {
  const lua_Integer pid = luaL_checkinteger(L, 1);
  if (pid <= 1) return raise_error(L, "xg.time.stop_busy: bad pid %d", int(pid));
  // Only children this process started (waitpid refuses any other pid).
  if (waitpid(pid_t(pid), nullptr, WNOHANG) < 0)
    return raise_error(L, "xg.time.stop_busy: %d is not a busy_core child", int(pid));
  kill(pid_t(pid), SIGKILL);
  waitpid(pid_t(pid), nullptr, 0);
  --live_busy_children;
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
     "xg.time.stop_busy(pid) or when this process exits."},
    {"stop_busy", time_stop_busy, "xg.time.stop_busy(pid)\nEnds a xg.time.busy_core child."},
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
  open_predictor(L);
  open_json(L);
  open_window(L);
  open_sim(L);
  lua_setglobal(L, "xg");
}

}  // namespace xg::lua
