#include "scripting/state.h"

#include <editline/readline.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>

#include "core/common/build_info.h"
#include "core/common/error.h"
#include "core/common/path_gate.h"
#include "core/common/search_paths.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"

// A note on C++ and longjmp: Lua raises errors with longjmp, which skips C++ destructors. Every
// lua_CFunction here raises only while no object with a destructor is alive (strings are pushed
// onto the Lua stack first), or, at worst, leaks a string when an allocation fails.

namespace xg::lua {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

char kStateKey;      // registry[&kStateKey] = State::Impl* (light userdata)
char kExitSentinel;  // error object of xg.exit (light userdata)

constexpr int kHookCount = 10000;       // instructions between watchdog checks
constexpr size_t kHeadroom = 1u << 20;  // extra bytes for error reporting past the memory cap
constexpr int kIncomplete = -1;         // REPL job status: the chunk needs more lines

// SIGINT during a REPL input: stops the running code at its next instruction.
volatile sig_atomic_t g_interrupted = 0;
lua_State* volatile g_sigint_L = nullptr;

}  // namespace

struct State::Impl {
  StateOptions opt;
  lua_State* L = nullptr;
  std::string home;

  // allocator
  size_t mem_used = 0;
  size_t mem_limit = 0;  // bytes; 0 = none
  size_t mem_refused = 0;
  bool mem_headroom = false;

  // the current run
  bool run_active = false;
  bool deadline_active = false;
  Clock::time_point deadline;
  bool timed_out = false;
  bool exit_requested = false;
  int exit_code = 0;

  bool in_repl = false;

  // warnings
  bool warn_on = true;
  bool warn_cont = false;

  // sandbox
  bool sandboxed = false;
  fs::path out_root;                    // resolved sandbox_out
  std::vector<fs::path> read_roots;     // resolved <home>/scripts, <home>/assets
  std::vector<fs::path> require_roots;  // resolved script roots
  std::string sandbox_path;             // the only package.path `require` uses in the sandbox
  // The process-wide gate (core/common/path_gate.h) while this state is sandboxed: the files
  // the bindings and the core open themselves, derived ones included, pass the same test.
  struct Policy : xg::PathPolicy {
    const Impl* owner = nullptr;
    std::string denial(std::string_view path, xg::FileAccess access) const override;
    std::string cache_dir() const override;
  } policy;
  const xg::PathPolicy* previous_policy = nullptr;
  bool policy_installed = false;

  // original C functions that the wrappers call after their checks
  lua_CFunction io_open = nullptr, io_lines = nullptr, io_input = nullptr, io_output = nullptr;
  lua_CFunction base_load = nullptr, base_loadfile = nullptr, base_xpcall = nullptr;
  lua_CFunction os_remove = nullptr, os_rename = nullptr, os_setlocale = nullptr;
  lua_CFunction searchpath = nullptr;
  lua_CFunction co_resume = nullptr, co_wrap = nullptr;

  ~Impl() {
    if (policy_installed) xg::set_path_policy(previous_policy);
    if (L) {
      lua_sethook(L, nullptr, 0, 0);
      lua_close(L);
    }
  }

  struct Result {
    int code = 0;
    bool exited = false;      // xg.exit / os.exit ended the run
    bool incomplete = false;  // REPL: the chunk needs more input
  };
  struct Job;
  Result execute(const Job& job, const char* display_name);
  void begin_run();
  void end_run();
  Result finish(int status, int vidx, const char* display_name);
};

namespace {

using Impl = State::Impl;

Impl* impl_of(lua_State* L) {
  lua_rawgetp(L, LUA_REGISTRYINDEX, &kStateKey);
  auto* s = static_cast<Impl*>(lua_touserdata(L, -1));
  lua_pop(L, 1);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Allocator with a cap. Lua retries a failed allocation after an emergency collection, then
// raises "not enough memory".
void* capped_alloc(void* ud, void* ptr, size_t osize, size_t nsize) {
  auto* s = static_cast<Impl*>(ud);
  size_t old = ptr ? osize : 0;
  if (nsize == 0) {
    std::free(ptr);
    s->mem_used -= old;
    return nullptr;
  }
  if (s->mem_limit && nsize > old) {
    size_t cap = s->mem_limit + (s->mem_headroom ? kHeadroom : 0);
    size_t grow = nsize - old;
    if (grow > cap || s->mem_used > cap - grow) {
      ++s->mem_refused;
      return nullptr;
    }
  }
  void* p = std::realloc(ptr, nsize);
  if (!p) {
    ++s->mem_refused;
    return nullptr;
  }
  s->mem_used = s->mem_used - old + nsize;
  return p;
}

int on_panic(lua_State* L) {
  const char* msg = lua_tostring(L, -1);
  std::fprintf(stderr, "xgrasp: unprotected Lua error: %s\n", msg ? msg : "(not a string)");
  return 0;  // Lua aborts
}

void on_warning(void* ud, const char* msg, int tocont) {
  auto* s = static_cast<Impl*>(ud);
  if (!s->warn_cont && !tocont && msg[0] == '@') {  // control message
    if (std::strcmp(msg, "@off") == 0) s->warn_on = false;
    if (std::strcmp(msg, "@on") == 0) s->warn_on = true;
    return;
  }
  if (s->warn_on) {
    if (!s->warn_cont) std::fputs("Lua warning: ", stderr);
    std::fputs(msg, stderr);
    if (!tocont) std::fputc('\n', stderr);
  }
  s->warn_cont = tocont != 0;
}

// ---------------------------------------------------------------------------------------------
// Watchdog hook: the exit request, Ctrl-C and the timeout. Once one of them fires, the hook runs
// at every instruction of the thread and raises again, so pcall cannot swallow it; other threads
// (a coroutine's resumer) raise at their next regular check.

[[noreturn]] void raise_here(lua_State* L, const char* msg) {
  lua_Debug ar;
  if (lua_getstack(L, 0, &ar) && lua_getinfo(L, "Sl", &ar) && ar.currentline > 0)
    lua_pushfstring(L, "%s:%d: %s", ar.short_src, ar.currentline, msg);
  else
    lua_pushstring(L, msg);
  lua_error(L);
  std::abort();  // not reached
}

void watchdog_hook(lua_State* L, lua_Debug* ar);

// Makes this thread and the main thread stop at their next instruction.
void arm_now(lua_State* L, Impl* s) {
  lua_sethook(L, watchdog_hook, LUA_MASKCOUNT, 1);
  if (L != s->L) lua_sethook(s->L, watchdog_hook, LUA_MASKCOUNT, 1);
}

bool stopping(const Impl* s) {
  return s->run_active && (s->exit_requested || s->timed_out || g_interrupted);
}

// A count hook makes Lua 5.4 trace every instruction (about half the speed), so threads carry the
// regular check only under a timeout and in the REPL (for Ctrl-C); an exit arms it on demand.
bool regular_hook(const Impl* s) {
  return s->opt.timeout_s > 0 || s->in_repl;
}

void set_regular_hook(lua_State* L, const Impl* s) {
  if (regular_hook(s))
    lua_sethook(L, watchdog_hook, LUA_MASKCOUNT, kHookCount);
  else
    lua_sethook(L, nullptr, 0, 0);
}

void watchdog_hook(lua_State* L, lua_Debug* ar) {
  Impl* s = impl_of(L);
  if (!s || !s->run_active) return;
  if (s->exit_requested) {
    arm_now(L, s);
    lua_pushlightuserdata(L, &kExitSentinel);
    lua_error(L);
  }
  if (g_interrupted) {
    arm_now(L, s);
    raise_here(L, "interrupted!");
  }
  if (s->deadline_active && (s->timed_out || Clock::now() >= s->deadline)) {
    s->timed_out = true;
    arm_now(L, s);
    lua_pushfstring(L, "timeout: script exceeded --timeout %f s",
                    static_cast<lua_Number>(s->opt.timeout_s));
    raise_here(L, lua_tostring(L, -1));
  }
  // nothing pending: back to the regular check (after Ctrl-C or an earlier run)
  if (!regular_hook(s) || lua_gethookmask(L) != LUA_MASKCOUNT || lua_gethookcount(L) != kHookCount)
    set_regular_hook(L, s);
}

void on_sigint(int) {
  g_interrupted = 1;
  signal(SIGINT, SIG_DFL);  // a second Ctrl-C kills (code stuck in C)
  if (g_sigint_L)
    lua_sethook(g_sigint_L, watchdog_hook, LUA_MASKCALL | LUA_MASKRET | LUA_MASKCOUNT, 1);
}

// The base library's error and assert, taken when a state is set up (before any script could
// replace the globals): errors they raise are a script's own and get a traceback.
lua_CFunction g_base_error = nullptr, g_base_assert = nullptr;

// Whether the error being handled was raised by a C function other than error and assert: a
// binding or a library refusing its input ("xg.gripper.load: unknown gripper 'x'", a sandbox
// denial). Its message names the caller's file:line and says what is wrong.
bool raised_by_a_binding(lua_State* L) {
  lua_Debug ar;
  if (!lua_getstack(L, 1, &ar) || !lua_getinfo(L, "Sf", &ar)) return false;
  const lua_CFunction f = lua_tocfunction(L, -1);
  lua_pop(L, 1);
  return std::strcmp(ar.what, "C") == 0 && f && f != g_base_error && f != g_base_assert;
}

// Message handler of every run: "file:line: message", plus a traceback unless a binding raised
// it (an input error, not a script bug: the message is what the user needs). The exit request
// passes through untouched. Non-string error objects use __tostring or their type name.
int message_handler(lua_State* L) {
  if (lua_touserdata(L, 1) == &kExitSentinel) return 1;
  if (Impl* s = impl_of(L)) s->mem_headroom = true;
  const char* msg = lua_tostring(L, 1);
  if (!msg) {
    if (luaL_callmeta(L, 1, "__tostring") && lua_type(L, -1) == LUA_TSTRING)
      msg = lua_tostring(L, -1);
    else
      msg = lua_pushfstring(L, "(error object is a %s value)", luaL_typename(L, 1));
  }
  const Impl* self = impl_of(L);
  if (!(self && self->opt.verbose) && raised_by_a_binding(L)) {
    // Raised for one of xgrasp's own commands (a script under HOME/scripts): where in that
    // script means nothing to its user, so the message starts with what went wrong.
    lua_Debug caller;
    const Impl* s = impl_of(L);
    if (s && lua_getstack(L, 2, &caller) && lua_getinfo(L, "Sl", &caller) &&
        caller.source[0] == '@' &&
        std::string(caller.source + 1).rfind(s->home + "/scripts/", 0) == 0) {
      luaL_where(L, 2);
      const std::string where = lua_tostring(L, -1);
      lua_pop(L, 1);
      if (!where.empty() && std::string(msg).rfind(where, 0) == 0) msg += where.size();
    }
    lua_pushstring(L, msg);
    return 1;
  }
  luaL_traceback(L, L, msg, 1);
  return 1;
}

// ---------------------------------------------------------------------------------------------
// Strict globals.

int strict_index(lua_State* L) {
  if (lua_type(L, 2) == LUA_TSTRING)
    return luaL_error(L, "undefined global '%s'", lua_tostring(L, 2));
  return luaL_error(L, "undefined global [%s key]", luaL_typename(L, 2));
}

int strict_newindex(lua_State* L) {
  lua_Debug ar;
  if (lua_getstack(L, 1, &ar) && lua_getinfo(L, "S", &ar) && std::strcmp(ar.what, "Lua") == 0) {
    const char* name = lua_type(L, 2) == LUA_TSTRING ? lua_tostring(L, 2) : luaL_typename(L, 2);
    return luaL_error(L,
                      "assignment to undeclared global '%s' inside a function (define it at "
                      "top level, or use local or rawset)",
                      name);
  }
  lua_rawset(L, 1);
  return 0;
}

// ---------------------------------------------------------------------------------------------
// xg.exit / os.exit, disabled functions.

int exit_function(lua_State* L) {
  const char* fname = lua_tostring(L, lua_upvalueindex(1));
  int code = 0;
  if (lua_isboolean(L, 1)) {
    code = lua_toboolean(L, 1) ? 0 : 1;
  } else if (!lua_isnoneornil(L, 1)) {
    int is_int = 0;
    lua_Integer c = lua_tointegerx(L, 1, &is_int);
    if (lua_type(L, 1) != LUA_TNUMBER || !is_int)
      return luaL_error(L, "%s: exit code must be an integer in [0, 255] or a boolean, got %s",
                        fname, luaL_tolstring(L, 1, nullptr));
    if (c < 0 || c > 255)
      return luaL_error(L, "%s: exit code %I out of range [0, 255]", fname,
                        static_cast<LUAI_UACINT>(c));
    code = static_cast<int>(c);
  }
  Impl* s = impl_of(L);
  if (!s || !s->run_active) return luaL_error(L, "%s: called outside a script run", fname);
  s->exit_requested = true;
  s->exit_code = code;
  arm_now(L, s);
  lua_pushlightuserdata(L, &kExitSentinel);
  return lua_error(L);
}

// xpcall's message handler runs where the error was raised; for an error raised by the watchdog
// hook that is with hooks disabled, so a Lua handler could loop forever. While the run is stopping
// the user's handler is skipped and the error passes through.
int xpcall_handler(lua_State* L) {
  Impl* s = impl_of(L);
  if (s && stopping(s)) return 1;
  lua_pushvalue(L, lua_upvalueindex(1));
  lua_insert(L, 1);
  lua_call(L, lua_gettop(L) - 1, 1);
  return 1;
}

int w_xpcall(lua_State* L) {
  Impl* s = impl_of(L);
  luaL_checktype(L, 2, LUA_TFUNCTION);
  if (!lua_iscfunction(L, 2)) {
    lua_pushvalue(L, 2);
    lua_pushcclosure(L, xpcall_handler, 1);
    lua_replace(L, 2);
  }
  return s->base_xpcall(L);
}

// When a coroutine gives control back while the run is stopping, its resumer stops too (without
// a timeout it carries no hook of its own).
int w_co_resume(lua_State* L) {
  Impl* s = impl_of(L);
  int n = s->co_resume(L);
  if (stopping(s)) arm_now(L, s);
  return n;
}

// The function coroutine.wrap returns: upvalue 1 is Lua's own wrapper.
int wrap_call(lua_State* L) {
  Impl* s = impl_of(L);
  lua_pushvalue(L, lua_upvalueindex(1));
  lua_insert(L, 1);
  int status = lua_pcall(L, lua_gettop(L) - 1, LUA_MULTRET, 0);
  if (stopping(s)) arm_now(L, s);
  if (status == LUA_OK) return lua_gettop(L);
  if (status != LUA_ERRMEM && lua_type(L, -1) == LUA_TSTRING) {  // position, as Lua's own
    luaL_where(L, 1);
    lua_insert(L, -2);
    lua_concat(L, 2);
  }
  return lua_error(L);
}

int w_co_wrap(lua_State* L) {
  Impl* s = impl_of(L);
  s->co_wrap(L);
  lua_pushcclosure(L, wrap_call, 1);
  return 1;
}

// Raises its upvalue (a message).
int disabled_function(lua_State* L) {
  return luaL_error(L, "%s", lua_tostring(L, lua_upvalueindex(1)));
}

void push_disabled(lua_State* L, const char* message) {
  lua_pushstring(L, message);
  lua_pushcclosure(L, disabled_function, 1);
}

// ---------------------------------------------------------------------------------------------
// Sandbox path checks.

std::string denial_message(const Impl& s, std::string_view path) {
  std::string shown;
  for (char c : path) shown += c == '\0' ? std::string("\\0") : std::string(1, c);
  return "sandbox: access to '" + shown + "' denied (outside --out " + s.opt.sandbox_out + ")";
}

enum class Access { kRead, kWrite, kRequire };

std::string denial(const Impl& s, std::string_view path, Access access) {
  if (!s.sandboxed) return {};
  // a NUL byte would make the checked path differ from the opened one
  if (path.find('\0') != std::string_view::npos) return denial_message(s, path);
  fs::path resolved;
  if (xg::real_path(path, &resolved)) {
    if (xg::path_is_under(resolved, s.out_root)) return {};
    if (access != Access::kWrite)
      for (const auto& root : s.read_roots)
        if (xg::path_is_under(resolved, root)) return {};
    if (access == Access::kRequire)
      for (const auto& root : s.require_roots)
        if (xg::path_is_under(resolved, root)) return {};
  }
  return denial_message(s, path);
}

}  // namespace

std::string State::Impl::Policy::denial(std::string_view path, xg::FileAccess access) const {
  return ::xg::lua::denial(*owner, path,
                           access == xg::FileAccess::kWrite ? Access::kWrite : Access::kRead);
}

std::string State::Impl::Policy::cache_dir() const {
  return (owner->out_root / ".xgrasp-cache").string();
}

namespace {

// Pushes "where: fname: sandbox: ..." and returns true when the string at `idx` is a denied
// path. Leaves the stack unchanged otherwise.
bool push_denial(lua_State* L, Impl* s, int idx, Access access, const char* fname) {
  size_t len = 0;
  const char* p = lua_tolstring(L, idx, &len);
  if (!p) return false;
  std::string why = denial(*s, std::string_view(p, len), access);
  if (why.empty()) return false;
  luaL_where(L, 1);
  lua_pushfstring(L, "%s: ", fname);
  lua_pushlstring(L, why.data(), why.size());
  lua_concat(L, 3);
  return true;
}

// Raises when the string at `idx` is a denied path.
void gate(lua_State* L, Impl* s, int idx, Access access, const char* fname) {
  if (push_denial(L, s, idx, access, fname)) lua_error(L);
}

void gate(lua_State* L, Impl* s, int idx, bool write, const char* fname) {
  gate(L, s, idx, write ? Access::kWrite : Access::kRead, fname);
}

bool is_path_arg(lua_State* L, int idx) {
  int t = lua_type(L, idx);
  return t == LUA_TSTRING || t == LUA_TNUMBER;
}

int w_io_open(lua_State* L) {
  Impl* s = impl_of(L);
  luaL_checkstring(L, 1);
  const char* mode = luaL_optstring(L, 2, "r");
  gate(L, s, 1, std::strpbrk(mode, "wa+") != nullptr, "io.open");
  return s->io_open(L);
}

int w_io_lines(lua_State* L) {
  Impl* s = impl_of(L);
  if (is_path_arg(L, 1)) gate(L, s, 1, false, "io.lines");
  return s->io_lines(L);
}

int w_io_input(lua_State* L) {
  Impl* s = impl_of(L);
  if (is_path_arg(L, 1)) gate(L, s, 1, false, "io.input");
  return s->io_input(L);
}

int w_io_output(lua_State* L) {
  Impl* s = impl_of(L);
  if (is_path_arg(L, 1)) gate(L, s, 1, true, "io.output");
  return s->io_output(L);
}

int w_os_remove(lua_State* L) {
  Impl* s = impl_of(L);
  luaL_checkstring(L, 1);
  gate(L, s, 1, true, "os.remove");
  return s->os_remove(L);
}

int w_os_rename(lua_State* L) {
  Impl* s = impl_of(L);
  luaL_checkstring(L, 1);
  luaL_checkstring(L, 2);
  gate(L, s, 1, true, "os.rename");
  gate(L, s, 2, true, "os.rename");
  return s->os_rename(L);
}

// Sandbox os.tmpname: creates the file under the out folder.
int w_os_tmpname(lua_State* L) {
  Impl* s = impl_of(L);
  char buf[4096];
  int n = std::snprintf(buf, sizeof buf, "%s/lua_XXXXXX", s->out_root.c_str());
  int fd = n > 0 && static_cast<size_t>(n) < sizeof buf ? mkstemp(buf) : -1;
  if (fd == -1)
    return luaL_error(L, "os.tmpname: cannot create a temporary file under '%s'",
                      s->out_root.c_str());
  close(fd);
  lua_pushstring(L, buf);
  return 1;
}

int w_os_setlocale(lua_State* L) {
  Impl* s = impl_of(L);
  if (!lua_isnoneornil(L, 1))
    return luaL_error(L, "os.setlocale: changing the locale to '%s' is disabled in --sandbox mode",
                      luaL_tolstring(L, 1, nullptr));
  return s->os_setlocale(L);
}

int w_searchpath(lua_State* L) {
  Impl* s = impl_of(L);
  int n = s->searchpath(L);
  int first = lua_gettop(L) - n + 1;
  if (n >= 1 && lua_type(L, first) == LUA_TSTRING) gate(L, s, first, false, "package.searchpath");
  return n;
}

// Forces text mode: argument `idx` is the mode of load/loadfile.
void force_text_mode(lua_State* L, int idx, const char* fname) {
  const char* mode = luaL_optstring(L, idx, "bt");
  if (!std::strchr(mode, 't'))
    luaL_error(L, "%s: binary chunks are disabled (mode '%s')", fname, mode);
  if (lua_gettop(L) < idx) lua_settop(L, idx);
  lua_pushliteral(L, "t");
  lua_replace(L, idx);
}

int w_load(lua_State* L) {
  Impl* s = impl_of(L);
  force_text_mode(L, 3, "load");
  return s->base_load(L);
}

int w_loadfile(lua_State* L) {
  Impl* s = impl_of(L);
  if (is_path_arg(L, 1)) gate(L, s, 1, false, "loadfile");
  force_text_mode(L, 2, "loadfile");
  return s->base_loadfile(L);
}

int dofile_cont(lua_State* L, int, lua_KContext) {
  return lua_gettop(L) - 1;
}

int w_dofile(lua_State* L) {
  Impl* s = impl_of(L);
  const char* fname = luaL_optstring(L, 1, nullptr);
  lua_settop(L, 1);
  if (fname) gate(L, s, 1, false, "dofile");
  if (luaL_loadfilex(L, fname, "t") != LUA_OK) return lua_error(L);
  lua_callk(L, 0, LUA_MULTRET, 0, dofile_cont);
  return dofile_cont(L, 0, 0);
}

// package.searchers[2]: Lua modules, text only; in the sandbox only under the script roots.
int lua_searcher(lua_State* L) {
  Impl* s = impl_of(L);
  luaL_checkstring(L, 1);
  lua_settop(L, 1);
  lua_pushcfunction(L, s->searchpath);
  lua_pushvalue(L, 1);
  if (s->sandboxed) {
    lua_pushstring(L, s->sandbox_path.c_str());
  } else {
    lua_getfield(L, lua_upvalueindex(1), "path");
    if (lua_type(L, -1) != LUA_TSTRING) return luaL_error(L, "'package.path' must be a string");
  }
  lua_call(L, 2, 2);
  if (lua_isnil(L, -2)) return 1;  // the "no file ..." list
  lua_pop(L, 1);
  gate(L, s, 2, Access::kRequire, "require");
  const char* filename = lua_tostring(L, 2);
  if (luaL_loadfilex(L, filename, "t") != LUA_OK)
    return luaL_error(L, "error loading module '%s' from file '%s':\n\t%s", lua_tostring(L, 1),
                      filename, lua_tostring(L, -1));
  lua_pushvalue(L, 2);
  return 2;
}

// ---------------------------------------------------------------------------------------------
// help(): the text comes from the documentation registry (scripting/runtime.h).

// Field `key` of the table at `t` as a string ("" when absent).
std::string field_string(lua_State* L, int t, const char* key) {
  lua_getfield(L, t, key);
  std::string v = lua_type(L, -1) == LUA_TSTRING ? lua_tostring(L, -1) : "";
  lua_pop(L, 1);
  return v;
}

// Each line of `text` after `indent`, words wrapped to lines of at most `width` characters.
std::string indented(const std::string& text, const std::string& indent, size_t width = 80) {
  std::string out;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = indent;
    size_t pos = start;
    while (pos < end) {
      size_t word_end = std::min(text.find(' ', pos), end);
      std::string word = text.substr(pos, word_end - pos);
      if (line.size() > indent.size() && line.size() + 1 + word.size() > width) {
        out += line + "\n";
        line = indent;
      }
      line += (line.size() > indent.size() ? " " : "") + word;
      pos = word_end + 1;
    }
    out += (line.size() > indent.size() ? line : std::string()) + "\n";
    start = end + 1;
  }
  return out;
}

std::string first_line(const std::string& doc) {
  return doc.substr(0, doc.find('\n'));
}

// A function entry (table at `e`): its signature, then the description indented.
std::string entry_help(lua_State* L, int e) {
  std::string name = field_string(L, e, "name"), doc = field_string(L, e, "doc");
  if (doc.empty()) return name + ": no documentation yet (registered without a doc string)\n";
  size_t nl = doc.find('\n');
  std::string out = doc.substr(0, nl) + "\n";
  if (nl != std::string::npos) out += indented(doc.substr(nl + 1), "  ");
  return out;
}

// One line per function of the section at `s`: its signature, or its name when undocumented.
std::string section_lines(lua_State* L, int s) {
  std::string out;
  lua_getfield(L, s, "functions");
  int fns = lua_gettop(L);
  for (lua_Integer k = 1; k <= lua_Integer(lua_rawlen(L, fns)); ++k) {
    lua_rawgeti(L, fns, k);
    std::string doc = field_string(L, -1, "doc");
    out += "  " +
           (doc.empty() ? field_string(L, -1, "name") + "  (undocumented)" : first_line(doc)) +
           "\n";
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  return out;
}

struct SectionInfo {
  std::string kind, name, summary;
};

std::vector<SectionInfo> section_infos(lua_State* L) {
  std::vector<SectionInfo> out;
  push_doc_sections(L);
  int list = lua_gettop(L);
  for (lua_Integer k = 1; k <= lua_Integer(lua_rawlen(L, list)); ++k) {
    lua_rawgeti(L, list, k);
    out.push_back(
        {field_string(L, -1, "kind"), field_string(L, -1, "name"), field_string(L, -1, "summary")});
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  std::sort(out.begin(), out.end(),
            [](const SectionInfo& a, const SectionInfo& b) { return a.name < b.name; });
  return out;
}

// A module, type or other section (table at `s`).
std::string section_help(lua_State* L, int s) {
  std::string kind = field_string(L, s, "kind"), name = field_string(L, s, "name");
  std::string summary = field_string(L, s, "summary");
  std::string out = name + (summary.empty() ? "" : ": " + summary) + "\n";
  if (kind == "type") {
    out += "\nMethods:\n" + section_lines(L, s);
    lua_pushliteral(L, "Common methods");
    push_doc_entry(L, -1);
    if (lua_istable(L, -1)) out += section_lines(L, lua_gettop(L));
    lua_pop(L, 2);
    out += "\nhelp(\"" + name + ":method\") shows one method.\n";
    return out;
  }
  out += "\n" + section_lines(L, s);
  if (name == "xg") {
    out += "\nModules:\n";
    for (const auto& i : section_infos(L))
      if (i.kind == "module" && i.name != "xg") out += "  " + i.name + "\n";
  }
  return out;
}

std::string general_help(lua_State* L) {
  std::string out =
      "help(x) documents the xg bindings:\n"
      "  help(xg.image.load)   a function: its signature and description\n"
      "  help(xg.viz)          a module: its functions (also help(\"xg.viz\"))\n"
      "  help(img)             an object: its type and methods (also help(\"Image\"))\n"
      "  help(\"Image:width\")   a method by name\n"
      "In the REPL, Tab completes names: xg.<Tab>, xg.image.<Tab>, img:<Tab>.\n"
      "The same text for every binding is in docs/lua-api.md (xgrasp api-docs).\n";
  auto infos = section_infos(L);
  for (const char* kind : {"module", "type"}) {
    out += std::string("\n") + (std::strcmp(kind, "module") == 0 ? "Modules" : "Types") + ":\n";
    size_t width = 0;
    for (const auto& i : infos)
      if (i.kind == kind) width = std::max(width, i.name.size());
    for (const auto& i : infos)
      if (i.kind == kind)
        out += "  " + i.name + std::string(width - i.name.size() + 2, ' ') +
               (i.summary.empty() ? "(undocumented)" : i.summary) + "\n";
  }
  return out;
}

// The message for a value without documentation.
std::string no_help(lua_State* L, int idx) {
  switch (lua_type(L, idx)) {
    case LUA_TNIL:
      return "help: got nil (an undefined field or a misspelt name?); help() lists the modules\n";
    case LUA_TSTRING:
      return std::string("help: nothing called '") + lua_tostring(L, idx) +
             "' is documented; help() lists the modules\n";
    case LUA_TFUNCTION: {
      lua_Debug ar;
      lua_pushvalue(L, idx);
      lua_getinfo(L, ">S", &ar);
      if (std::strcmp(ar.what, "C") == 0)
        return "help: no documentation for this C function (not an xg binding)\n";
      return std::string("help: no documentation for a Lua function (defined at ") + ar.short_src +
             ":" + std::to_string(ar.linedefined) + ")\n";
    }
    case LUA_TUSERDATA:
      if (luaL_getmetafield(L, idx, "__name") == LUA_TSTRING) {
        std::string name = lua_tostring(L, -1);
        lua_pop(L, 1);
        return "help: no documentation for type " + name + " (not an xg type)\n";
      }
      [[fallthrough]];
    default:
      return std::string("help: no documentation for a ") + luaL_typename(L, idx) +
             " value; help() lists the modules\n";
  }
}

std::string help_text_impl(lua_State* L, int idx) {
  load_all_plugins(L);  // the plugins' modules are documented once they are loaded
  int top = lua_gettop(L);
  std::string out;
  if (idx == 0) {
    out = general_help(L);
  } else {
    idx = lua_absindex(L, idx);
    push_doc_entry(L, idx);
    if (!lua_istable(L, -1))
      out = no_help(L, idx);
    else if (field_string(L, -1, "kind").empty())
      out = entry_help(L, lua_gettop(L));
    else
      out = section_help(L, lua_gettop(L));
  }
  lua_settop(L, top);
  return out;
}

int help_binding(lua_State* L) {
  std::string text = help_text_impl(L, lua_isnone(L, 1) ? 0 : 1);
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
  return 0;
}

const Function global_functions[] = {
    {"help", help_binding,
     "help([x])\n"
     "Prints the documentation of x: a function (xg.image.load), a module (xg.viz or \"xg.viz\"), "
     "an object or type (img or \"Image\"), a method by name (\"Image:width\"); without x, how to "
     "use help and the list of modules and types. Anything undocumented gets a message, not an "
     "error."},
    {nullptr, nullptr, nullptr}};

const char* const kExitDoc =
    "xg.exit([code])\n"
    "Ends the script (or the REPL) with exit code `code`: an integer in [0, 255] or a boolean "
    "(true = 0, false = 1); default 0. pcall cannot stop it. os.exit does the same.";

// ---------------------------------------------------------------------------------------------
// Setup (runs protected).

lua_CFunction field_cfunction(lua_State* L, int table, const char* name) {
  lua_getfield(L, table, name);
  lua_CFunction f = lua_tocfunction(L, -1);
  lua_pop(L, 1);
  if (!f) luaL_error(L, "State: standard function '%s' is missing", name);
  return f;
}

void set_cfunction(lua_State* L, int table, const char* name, lua_CFunction f) {
  lua_pushcfunction(L, f);
  lua_setfield(L, table, name);
}

void setup_package(lua_State* L, Impl* s) {
  lua_getglobal(L, "package");
  int pkg = lua_gettop(L);
  s->searchpath = field_cfunction(L, pkg, "searchpath");

  // package.path: the script roots first; alone in the sandbox
  std::string roots;
  for (const auto& r : s->opt.script_roots) {
    if (!roots.empty()) roots += ';';
    roots += r + "/?.lua;" + r + "/lib/?.lua";
  }
  s->sandbox_path = roots;
  lua_getfield(L, pkg, "path");
  std::string path = s->sandboxed    ? roots
                     : roots.empty() ? std::string(lua_tostring(L, -1))
                                     : roots + ";" + lua_tostring(L, -1);
  lua_pop(L, 1);
  lua_pushlstring(L, path.data(), path.size());
  lua_setfield(L, pkg, "path");

  // searchers: preload, our Lua searcher, and the C searchers only with --allow-exec
  lua_getfield(L, pkg, "searchers");
  int searchers = lua_gettop(L);
  lua_pushvalue(L, pkg);
  lua_pushcclosure(L, lua_searcher, 1);
  lua_rawseti(L, searchers, 2);
  if (!s->opt.allow_exec) {
    for (lua_Integer i = static_cast<lua_Integer>(lua_rawlen(L, searchers)); i > 2; --i) {
      lua_pushnil(L);
      lua_rawseti(L, searchers, i);
    }
    push_disabled(L, "package.loadlib is disabled; pass --allow-exec");
    lua_setfield(L, pkg, "loadlib");
  }
  lua_pop(L, 1);
  if (s->sandboxed) set_cfunction(L, pkg, "searchpath", w_searchpath);
  lua_pop(L, 1);
}

void setup_debug(lua_State* L, Impl* s) {
  lua_getglobal(L, "debug");
  int dbg = lua_gettop(L);
  if (s->sandboxed) {
    static const char* const keep[] = {"traceback", "getinfo", "getlocal", "getmetatable",
                                       "gethook"};
    lua_newtable(L);
    for (const char* name : keep) {
      lua_getfield(L, dbg, name);
      lua_setfield(L, -2, name);
    }
    lua_replace(L, dbg);
    lua_pushvalue(L, dbg);
    lua_setglobal(L, "debug");
    lua_getfield(L, LUA_REGISTRYINDEX, LUA_LOADED_TABLE);
    lua_pushvalue(L, dbg);
    lua_setfield(L, -2, "debug");
    lua_pop(L, 1);
  }
  if (s->opt.timeout_s > 0)
    push_disabled(L, "debug.sethook is disabled (it would remove the --timeout watchdog)");
  else if (s->sandboxed)
    push_disabled(L, "debug.sethook is disabled in --sandbox mode");
  else
    lua_getfield(L, dbg, "sethook");
  lua_setfield(L, dbg, "sethook");
  lua_pop(L, 1);
}

void setup_stdlib(lua_State* L, Impl* s) {
  // base: text-only loading, gated files
  lua_pushglobaltable(L);
  int g = lua_gettop(L);
  s->base_load = field_cfunction(L, g, "load");
  s->base_loadfile = field_cfunction(L, g, "loadfile");
  s->base_xpcall = field_cfunction(L, g, "xpcall");
  set_cfunction(L, g, "xpcall", w_xpcall);
  set_cfunction(L, g, "load", w_load);
  set_cfunction(L, g, "loadfile", w_loadfile);
  set_cfunction(L, g, "dofile", w_dofile);
  lua_pop(L, 1);

  // io
  lua_getglobal(L, "io");
  int io = lua_gettop(L);
  s->io_open = field_cfunction(L, io, "open");
  s->io_lines = field_cfunction(L, io, "lines");
  s->io_input = field_cfunction(L, io, "input");
  s->io_output = field_cfunction(L, io, "output");
  if (s->sandboxed) {
    set_cfunction(L, io, "open", w_io_open);
    set_cfunction(L, io, "lines", w_io_lines);
    set_cfunction(L, io, "input", w_io_input);
    set_cfunction(L, io, "output", w_io_output);
  }
  if (!s->opt.allow_exec) {
    push_disabled(L, "io.popen is disabled; pass --allow-exec");
    lua_setfield(L, io, "popen");
  }
  lua_pop(L, 1);

  // os
  lua_getglobal(L, "os");
  int os = lua_gettop(L);
  s->os_remove = field_cfunction(L, os, "remove");
  s->os_rename = field_cfunction(L, os, "rename");
  s->os_setlocale = field_cfunction(L, os, "setlocale");
  if (s->sandboxed) {
    set_cfunction(L, os, "remove", w_os_remove);
    set_cfunction(L, os, "rename", w_os_rename);
    set_cfunction(L, os, "tmpname", w_os_tmpname);
    set_cfunction(L, os, "setlocale", w_os_setlocale);
  }
  if (!s->opt.allow_exec) {
    push_disabled(L, "os.execute is disabled; pass --allow-exec");
    lua_setfield(L, os, "execute");
  }
  lua_pushliteral(L, "os.exit");
  lua_pushcclosure(L, exit_function, 1);
  lua_setfield(L, os, "exit");
  lua_pop(L, 1);

  // coroutine: a stop reaches every resumer
  lua_getglobal(L, "coroutine");
  int co = lua_gettop(L);
  s->co_resume = field_cfunction(L, co, "resume");
  s->co_wrap = field_cfunction(L, co, "wrap");
  set_cfunction(L, co, "resume", w_co_resume);
  set_cfunction(L, co, "wrap", w_co_wrap);
  lua_pop(L, 1);

  setup_package(L, s);
  setup_debug(L, s);
}

void setup_xg(lua_State* L, Impl* s) {
  int failed = 0;
  {
    std::string message;
    try {
      open_xg(L);
    } catch (const std::exception& e) {
      message = e.what();
      failed = 1;
    } catch (...) {
      message = "unknown exception";
      failed = 1;
    }
    if (failed) lua_pushfstring(L, "open_xg: %s", message.c_str());
  }
  if (failed) lua_error(L);

  lua_getglobal(L, "xg");
  if (!lua_istable(L, -1)) {
    lua_pop(L, 1);
    lua_newtable(L);
    lua_pushvalue(L, -1);
    lua_setglobal(L, "xg");
  }
  lua_pushliteral(L, "exit");
  lua_pushliteral(L, "xg.exit");
  lua_pushcclosure(L, exit_function, 1);
  document(L, -1, "xg", "exit", kExitDoc);
  lua_rawset(L, -3);
  lua_pushliteral(L, "home");
  lua_pushstring(L, s->home.c_str());
  lua_rawset(L, -3);
  lua_pop(L, 1);

  lua_pushglobaltable(L);
  register_functions(L, "", global_functions, "Functions available everywhere, besides Lua's own.");
  lua_pop(L, 1);
}

int setup(lua_State* L) {
  auto* s = static_cast<Impl*>(lua_touserdata(L, 1));
  lua_pushlightuserdata(L, s);
  lua_rawsetp(L, LUA_REGISTRYINDEX, &kStateKey);
  luaL_openlibs(L);
  lua_getglobal(L, "error");
  g_base_error = lua_tocfunction(L, -1);
  lua_getglobal(L, "assert");
  g_base_assert = lua_tocfunction(L, -1);
  lua_pop(L, 2);
  setup_stdlib(L, s);
  setup_xg(L, s);

  // strict globals last, so that the libraries may define theirs
  lua_pushglobaltable(L);
  lua_newtable(L);
  lua_pushcfunction(L, strict_index);
  lua_setfield(L, -2, "__index");
  lua_pushcfunction(L, strict_newindex);
  lua_setfield(L, -2, "__newindex");
  lua_setmetatable(L, -2);
  lua_pop(L, 1);

  set_regular_hook(L, s);
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Running chunks.

enum JobKind { kJobFile, kJobString, kJobRepl };

// REPL: runs the chunk and prints its results, tab-separated.
int repl_body(lua_State* L) {
  lua_call(L, lua_gettop(L) - 1, LUA_MULTRET);
  int n = lua_gettop(L);
  if (n == 0) return 0;
  luaL_checkstack(L, LUA_MINSTACK, "too many results to print");
  for (int i = 1; i <= n; ++i) {
    size_t len = 0;
    const char* str = luaL_tolstring(L, i, &len);
    if (i > 1) std::fputc('\t', stdout);
    std::fwrite(str, 1, len, stdout);
    lua_pop(L, 1);
  }
  std::fputc('\n', stdout);
  std::fflush(stdout);
  return 0;
}

bool ends_with_eof(lua_State* L, int idx) {
  size_t len = 0;
  const char* msg = lua_tolstring(L, idx, &len);
  constexpr size_t kMarkLen = sizeof("<eof>") - 1;
  return msg && len >= kMarkLen && std::strcmp(msg + len - kMarkLen, "<eof>") == 0;
}

}  // namespace

struct State::Impl::Job {
  JobKind kind;
  const char* source;  // path (file) or code
  size_t source_len;
  const char* chunk_name;  // string and REPL jobs
  const std::vector<std::string>* args;
  bool allow_incomplete;  // REPL: report "<eof>" syntax errors as kIncomplete
};

namespace {

// Protected body of every run. Returns (status, value): the chunk's first result, the error
// object, or nil. Loads, sets `arg`, and calls the chunk under the message handler.
int run_job(lua_State* L) {
  const auto* job = static_cast<const Impl::Job*>(lua_touserdata(L, 1));
  lua_settop(L, 0);
  lua_pushcfunction(L, message_handler);  // 1
  // compiling may use the headroom past the memory cap, so that a full state can still run
  // `big = nil`; the chunk itself runs under the cap
  Impl* s = impl_of(L);
  s->mem_headroom = true;
  int status;
  if (job->kind == kJobFile) {
    status = luaL_loadfilex(L, job->source, "t");
  } else if (job->kind == kJobString) {
    status = luaL_loadbufferx(L, job->source, job->source_len, job->chunk_name, "t");
  } else {
    // an expression first, like lua.c, then a statement
    lua_pushliteral(L, "return ");
    lua_pushlstring(L, job->source, job->source_len);
    lua_concat(L, 2);
    size_t n = 0;
    const char* code = lua_tolstring(L, -1, &n);
    status = luaL_loadbufferx(L, code, n, job->chunk_name, "t");
    lua_remove(L, -2);
    if (status != LUA_OK) {
      lua_pop(L, 1);
      status = luaL_loadbufferx(L, job->source, job->source_len, job->chunk_name, "t");
      if (status == LUA_ERRSYNTAX && job->allow_incomplete && ends_with_eof(L, -1)) {
        lua_pop(L, 1);
        lua_pushinteger(L, kIncomplete);
        lua_pushnil(L);
        return 2;
      }
    }
  }
  if (status != LUA_OK) {
    lua_pushinteger(L, status);
    lua_insert(L, -2);
    return 2;
  }
  s->mem_headroom = false;
  int nargs = 0;
  int nresults = 1;
  if (job->kind == kJobFile) {
    const auto& args = *job->args;
    luaL_checkstack(L, static_cast<int>(args.size()) + 4, "too many script arguments");
    lua_createtable(L, static_cast<int>(args.size()), 1);
    lua_pushstring(L, job->source);
    lua_rawseti(L, -2, 0);
    for (size_t i = 0; i < args.size(); ++i) {
      lua_pushlstring(L, args[i].data(), args[i].size());
      lua_rawseti(L, -2, static_cast<lua_Integer>(i + 1));
    }
    lua_pushglobaltable(L);
    lua_pushliteral(L, "arg");
    lua_pushvalue(L, -3);
    lua_rawset(L, -3);
    lua_pop(L, 2);
    for (const auto& a : args) lua_pushlstring(L, a.data(), a.size());
    nargs = static_cast<int>(args.size());
  } else if (job->kind == kJobRepl) {
    lua_pushcfunction(L, repl_body);
    lua_insert(L, -2);
    nargs = 1;
    nresults = 0;
  }
  status = lua_pcall(L, nargs, nresults, 1);
  if (status == LUA_OK && nresults == 0) lua_pushnil(L);
  lua_pushinteger(L, status);
  lua_insert(L, -2);
  return 2;
}

std::string format_seconds(double s) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.14g", s);
  return buf;
}

}  // namespace

void State::Impl::begin_run() {
  run_active = true;
  timed_out = false;
  exit_requested = false;
  exit_code = 0;
  mem_refused = 0;
  mem_headroom = false;
  g_interrupted = 0;
  deadline_active = opt.timeout_s > 0;
  if (deadline_active) {
    double secs = std::min(opt.timeout_s, 1e9);  // ~30 years: no overflow
    deadline = Clock::now() +
               std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(secs));
  }
  set_regular_hook(L, this);
}

void State::Impl::end_run() {
  run_active = false;
  deadline_active = false;
  exit_requested = false;
  mem_headroom = false;
  g_interrupted = 0;
  set_regular_hook(L, this);
}

State::Impl::Result State::Impl::execute(const Job& job, const char* display_name) {
  int base = lua_gettop(L);
  begin_run();
  lua_pushcfunction(L, run_job);
  lua_pushlightuserdata(L, const_cast<Job*>(&job));
  int outer = lua_pcall(L, 1, 2, 0);
  int status = outer != LUA_OK ? outer : static_cast<int>(lua_tointeger(L, -2));
  Result r = finish(status, lua_gettop(L), display_name);
  lua_settop(L, base);
  end_run();
  return r;
}

// Turns the outcome of a run into an exit code and reports errors. Allocates nothing in Lua:
// the state may be at its memory cap.
State::Impl::Result State::Impl::finish(int status, int vidx, const char* name) {
  Result r;
  mem_headroom = true;
  if (status == kIncomplete) {
    r.incomplete = true;
    return r;
  }
  if (exit_requested) {
    r.exited = true;
    r.code = exit_code;
    return r;
  }
  const char* msg = lua_type(L, vidx) == LUA_TSTRING ? lua_tostring(L, vidx) : nullptr;
  if (timed_out) {
    std::fflush(stdout);
    if (status != LUA_OK && msg && std::strstr(msg, "timeout: script exceeded"))
      std::fprintf(stderr, "%s\n", msg);
    else
      std::fprintf(stderr, "%s: timeout: script exceeded --timeout %s s\n", name,
                   format_seconds(opt.timeout_s).c_str());
    r.code = kTimeoutExitCode;
    return r;
  }
  if (status == LUA_OK) {
    if (lua_type(L, vidx) != LUA_TNUMBER) return r;
    int is_int = 0;
    lua_Integer c = lua_tointegerx(L, vidx, &is_int);
    if (is_int && c >= 0 && c <= 255) {
      r.code = static_cast<int>(c);
    } else {
      std::fprintf(stderr, "%s: returned exit code %s is not an integer in [0, 255]\n", name,
                   format_seconds(lua_tonumber(L, vidx)).c_str());
      r.code = 1;
    }
    return r;
  }
  r.code = 1;
  std::fflush(stdout);  // the script's output first
  if (status == LUA_ERRMEM && mem_limit) {
    std::fprintf(stderr, "%s: not enough memory (the script exceeded --max-mem-mb %zu)\n", name,
                 opt.max_mem_mb);
    return r;
  }
  bool memory = msg && std::strstr(msg, "not enough memory");
  if (status == LUA_ERRMEM || status == LUA_ERRERR)
    std::fprintf(stderr, "%s: %s\n", name, msg ? msg : "error");
  else if (msg)
    std::fprintf(stderr, "%s\n", msg);
  else
    std::fprintf(stderr, "%s: (error object is a %s value)\n", name, luaL_typename(L, vidx));
  if (memory && mem_limit)
    std::fprintf(stderr, "%s: the script exceeded --max-mem-mb %zu\n", name, opt.max_mem_mb);
  return r;
}

namespace {

// Refuses a sandbox folder that would give the script too much: a filesystem root or a folder
// right below one (/, /tmp, /home), the user's home folder, or a folder holding or inside the
// read-only trees (the script could then rewrite xgrasp's own scripts).
void check_sandbox_root(const Impl& s, const std::string& given) {
  const fs::path& out = s.out_root;
  size_t depth = 0;
  for (const auto& part : out)
    if (!part.empty() && part != "/") ++depth;
  if (depth < 2)
    fail("State: --out '", given,
         "' with --sandbox is a filesystem root or a folder right below "
         "one (",
         out.string(), "); give the script a folder of its own");
  if (const char* home = std::getenv("HOME"); home && *home) {
    fs::path h;
    if (xg::real_path(home, &h) && h == out)
      fail("State: --out '", given,
           "' with --sandbox is your home folder; give the script a "
           "folder of its own");
  }
  for (const auto& root : s.read_roots)
    if (xg::path_is_under(root, out) || xg::path_is_under(out, root))
      fail("State: --out '", given, "' with --sandbox overlaps xgrasp's read-only folder '",
           root.string(), "'; give the script a folder of its own");
}

}  // namespace

State::State(const StateOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.opt = options;
  s.home = options.home.empty() ? std::string(xg::build::kSourceRoot) : options.home;
  if (!options.sandbox_out.empty()) {
    s.sandboxed = true;
    std::error_code ec;
    fs::create_directories(options.sandbox_out, ec);
    if (ec)
      fail("State: cannot create --out directory '", options.sandbox_out, "': ", ec.message());
    if (!xg::real_path(options.sandbox_out, &s.out_root))
      fail("State: cannot resolve --out directory '", options.sandbox_out, "'");
    // The URDF models that the shipped sidecars name lie beside the source tree, in shared/, or
    // in the install's share/xgrasp/grippers-urdf; grippers and models by name also come from
    // $XGRASP_PATH and the user's folder (core/common/search_paths.h): all read-only.
    std::vector<std::string> readable = {s.home + "/scripts", s.home + "/assets",
                                         s.home + "/../shared/grippers-urdf",
                                         s.home + "/grippers-urdf"};
    for (const auto& root : xg::search_roots(s.home)) readable.push_back(root.path);
    for (const auto& r : readable) {
      fs::path p;
      if (fs::is_directory(r, ec) && xg::real_path(r, &p)) s.read_roots.push_back(p);
    }
    check_sandbox_root(s, options.sandbox_out);
    for (const auto& r : options.script_roots) {
      fs::path p;
      if (xg::real_path(r, &p)) s.require_roots.push_back(p);
    }
    s.policy.owner = &s;
    s.previous_policy = xg::set_path_policy(&s.policy);
    s.policy_installed = true;
  }
  s.L = lua_newstate(capped_alloc, &s);
  if (!s.L) fail("State: cannot create a Lua state (out of memory)");
  lua_atpanic(s.L, on_panic);
  lua_setwarnf(s.L, on_warning, &s);
  lua_pushcfunction(s.L, setup);
  lua_pushlightuserdata(s.L, &s);
  if (lua_pcall(s.L, 1, 0, 0) != LUA_OK) {
    const char* m = lua_tostring(s.L, -1);
    std::string message = m ? m : "(error object is not a string)";
    lua_close(s.L);
    s.L = nullptr;
    fail("State: setup failed: ", message);
  }
  lua_settop(s.L, 0);
  constexpr size_t kMaxMb = std::numeric_limits<size_t>::max() / 2 / (1u << 20);
  s.mem_limit = std::min(options.max_mem_mb, kMaxMb) << 20;
}

State::~State() = default;

lua_State* State::L() {
  return impl_->L;
}

const StateOptions& State::options() const {
  return impl_->opt;
}

int State::run_file(const std::string& path, const std::vector<std::string>& args) {
  Impl::Job job{kJobFile, path.c_str(), path.size(), nullptr, &args, false};
  return impl_->execute(job, path.c_str()).code;
}

int State::run_string(const std::string& code, const std::string& chunk_name) {
  bool lua_style = !chunk_name.empty() && (chunk_name[0] == '@' || chunk_name[0] == '=');
  std::string name = lua_style ? chunk_name : "=" + chunk_name;
  Impl::Job job{kJobString, code.data(), code.size(), name.c_str(), nullptr, false};
  return impl_->execute(job, name.c_str() + 1).code;
}

std::string help_text(lua_State* L, int idx) {
  return help_text_impl(L, idx);
}

// ---------------------------------------------------------------------------------------------
// Tab completion.

namespace {

bool is_name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
}

bool is_identifier(const char* s) {
  if (!*s || std::isdigit(static_cast<unsigned char>(*s))) return false;
  for (; *s; ++s)
    if (!is_name_char(*s)) return false;
  return true;
}

struct CompletionQuery {
  const std::vector<std::string>* path;  // names to follow from the globals
  bool methods;                          // "a:b": functions of the value and its __index
  const char* partial;                   // what the candidates start with
};

// Replaces the value at the top with its field `key`, read raw and through __index tables
// (never through __index functions or other metamethods). False (and the value popped) when
// there is none.
bool raw_field(lua_State* L, const char* key) {
  for (int depth = 0; depth < 8; ++depth) {
    int v = lua_gettop(L);
    if (lua_type(L, v) == LUA_TTABLE) {
      lua_pushstring(L, key);
      if (lua_rawget(L, v) != LUA_TNIL) {
        lua_remove(L, v);
        return true;
      }
      lua_pop(L, 1);
    } else if (lua_type(L, v) != LUA_TUSERDATA) {
      lua_pop(L, 1);
      return false;
    }
    if (!lua_getmetatable(L, v)) {
      lua_pop(L, 1);
      return false;
    }
    lua_pushliteral(L, "__index");
    lua_rawget(L, -2);
    lua_remove(L, -2);
    lua_remove(L, v);
  }
  lua_pop(L, 1);
  return false;
}

// Adds to the table at `out` the identifier keys of the table at `t` that start with `partial`:
// out[key] = whether the value is a table. Only function values when `functions_only`.
void add_keys(lua_State* L, int t, int out, const char* partial, bool functions_only) {
  size_t n = std::strlen(partial);
  lua_pushnil(L);
  while (lua_next(L, t)) {
    if (lua_type(L, -2) == LUA_TSTRING) {
      const char* key = lua_tostring(L, -2);
      bool wanted = std::strncmp(key, partial, n) == 0 && is_identifier(key) &&
                    (!functions_only || lua_type(L, -1) == LUA_TFUNCTION);
      if (wanted) {
        lua_pushvalue(L, -2);
        lua_rawget(L, out);
        bool known = !lua_isnil(L, -1);
        lua_pop(L, 1);
        if (!known) {
          bool table = lua_type(L, -1) == LUA_TTABLE;
          lua_pushvalue(L, -2);
          lua_pushboolean(L, table);
          lua_rawset(L, out);
        }
      }
    }
    lua_pop(L, 1);
  }
}

// Protected: pushes {[candidate key] = is_table} for the query (light userdata at 1).
int completion_keys(lua_State* L) {
  const auto* q = static_cast<const CompletionQuery*>(lua_touserdata(L, 1));
  luaL_checkstack(L, 40, "completion");
  lua_newtable(L);
  int out = lua_gettop(L);
  lua_pushglobaltable(L);
  for (const std::string& name : *q->path)
    if (!raw_field(L, name.c_str())) return 1;
  int v = lua_gettop(L);
  if (lua_type(L, v) == LUA_TTABLE) add_keys(L, v, out, q->partial, q->methods);
  // the __index chain of tables and userdata (an object's methods)
  lua_pushvalue(L, v);
  for (int depth = 0; depth < 8; ++depth) {
    int t = lua_gettop(L);
    if (!lua_istable(L, t) && lua_type(L, t) != LUA_TUSERDATA) break;
    if (!lua_getmetatable(L, t)) break;
    lua_pushliteral(L, "__index");
    lua_rawget(L, -2);
    if (!lua_istable(L, -1)) break;
    add_keys(L, lua_gettop(L), out, q->partial, q->methods);
  }
  lua_settop(L, out);
  return 1;
}

}  // namespace

std::vector<std::string> completions(lua_State* L, const std::string& prefix) {
  // the trailing chain of names and separators
  size_t start = prefix.size();
  while (start > 0 &&
         (is_name_char(prefix[start - 1]) || prefix[start - 1] == '.' || prefix[start - 1] == ':'))
    --start;
  const std::string head = prefix.substr(0, start), chain = prefix.substr(start);
  if (!head.empty() && (head.back() == '"' || head.back() == '\'')) return {};  // in a string
  size_t last = chain.find_last_of(".:");
  std::vector<std::string> path;
  bool methods = false;
  std::string partial = chain;
  if (last != std::string::npos) {
    methods = chain[last] == ':';
    partial = chain.substr(last + 1);
    std::string before = chain.substr(0, last);
    size_t pos = 0;
    for (;;) {
      size_t dot = before.find('.', pos);
      std::string name =
          before.substr(pos, dot == std::string::npos ? std::string::npos : dot - pos);
      if (!is_identifier(name.c_str())) return {};  // "a..b", "1.5", "a:b.c"
      path.push_back(name);
      if (dot == std::string::npos) break;
      pos = dot + 1;
    }
  }
  if (!partial.empty() && std::isdigit(static_cast<unsigned char>(partial[0]))) return {};
  CompletionQuery q{&path, methods, partial.c_str()};
  std::vector<std::string> out;
  int top = lua_gettop(L);
  if (!lua_checkstack(L, 8)) return out;
  lua_pushcfunction(L, completion_keys);
  lua_pushlightuserdata(L, &q);
  if (lua_pcall(L, 1, 1, 0) == LUA_OK && lua_istable(L, -1)) {
    const std::string base = head + chain.substr(0, chain.size() - partial.size());
    lua_pushnil(L);
    while (lua_next(L, -2)) {
      out.push_back(base + lua_tostring(L, -2) + (lua_toboolean(L, -1) ? "." : ""));
      lua_pop(L, 1);
    }
  }
  lua_settop(L, top);
  std::sort(out.begin(), out.end());
  return out;
}

namespace {

// libedit's completion hook: the word before the cursor (names, '.' and ':' are not word breaks)
// against the REPL's state.
lua_State* g_complete_L = nullptr;
std::vector<std::string> g_matches;
size_t g_next_match = 0;
char kWordBreaks[] = " \t\n\"\\'`@$><=;|&{(,)}[]+-*/%^~#";

char* next_match(const char* text, int state) {
  if (state == 0) {
    g_matches = g_complete_L ? completions(g_complete_L, text) : std::vector<std::string>();
    g_next_match = 0;
  }
  if (g_next_match >= g_matches.size()) return nullptr;
  return strdup(g_matches[g_next_match++].c_str());
}

char** complete_hook(const char* text, int, int) {
  rl_attempted_completion_over = 1;  // no file-name completion
  rl_completion_append_character = '\0';
  return rl_completion_matches(text, next_match);
}

}  // namespace

namespace {

bool read_line(bool tty, const char* prompt, std::string* out) {
  if (tty) {
    char* line = readline(prompt);
    if (!line) return false;
    *out = line;
    std::free(line);
    return true;
  }
  char* buf = nullptr;
  size_t cap = 0;
  ssize_t n = getline(&buf, &cap, stdin);
  if (n >= 0) {
    out->assign(buf, static_cast<size_t>(n));
    while (!out->empty() && (out->back() == '\n' || out->back() == '\r')) out->pop_back();
  }
  std::free(buf);
  return n >= 0;
}

}  // namespace

int State::repl(const std::string& history_path) {
  Impl& s = *impl_;
  bool tty = isatty(STDIN_FILENO) != 0;
  if (tty) {
    g_complete_L = s.L;
    rl_attempted_completion_function = complete_hook;
    rl_basic_word_break_characters = kWordBreaks;
    rl_completer_word_break_characters = kWordBreaks;
    using_history();
    stifle_history(1000);
    if (!history_path.empty()) read_history(history_path.c_str());
    std::printf(
        "xgrasp %s (%s) with the xg bindings; help() documents them, Tab completes, Ctrl-D exits\n",
        xg::build::kVersion, LUA_RELEASE);
  }
  int exit_code = 0;
  std::string chunk;
  s.in_repl = true;  // threads made from here on carry the Ctrl-C check
  for (;;) {
    std::string line;
    bool got = read_line(tty, chunk.empty() ? "> " : ">> ", &line);
    if (!got && chunk.empty()) {
      if (tty) std::fputc('\n', stdout);
      break;
    }
    if (got) {
      if (chunk.empty() && !line.empty() && line[0] == '=') line = "return " + line.substr(1);
      chunk = chunk.empty() ? line : chunk + "\n" + line;
    }
    Impl::Job job{kJobRepl, chunk.data(), chunk.size(), "=stdin", nullptr, got};
    struct sigaction action = {}, previous = {};
    action.sa_handler = on_sigint;
    sigemptyset(&action.sa_mask);
    g_sigint_L = s.L;
    sigaction(SIGINT, &action, &previous);
    Impl::Result r = s.execute(job, "stdin");
    sigaction(SIGINT, &previous, nullptr);
    g_sigint_L = nullptr;
    std::fflush(stdout);
    if (r.incomplete) continue;
    if (tty && !chunk.empty()) add_history(chunk.c_str());
    chunk.clear();
    if (r.exited) {
      exit_code = r.code;
      break;
    }
    if (!got) break;
  }
  s.in_repl = false;
  g_complete_L = nullptr;
  if (tty && !history_path.empty()) write_history(history_path.c_str());
  return exit_code;
}

std::string sandbox_denial(lua_State* L, std::string_view path, bool write) {
  Impl* s = impl_of(L);
  return s ? denial(*s, path, write ? Access::kWrite : Access::kRead) : std::string();
}

void check_path_allowed(lua_State* L, const std::string& path, bool write) {
  bool denied = false;
  {
    std::string why = sandbox_denial(L, path, write);
    if (!why.empty()) {
      denied = true;
      luaL_where(L, 1);
      lua_pushlstring(L, why.data(), why.size());
      lua_concat(L, 2);
    }
  }
  if (denied) lua_error(L);
}

bool may_start_processes(lua_State* L) {
  const Impl* s = impl_of(L);
  return !s || s->opt.sandbox_out.empty() || s->opt.allow_exec;
}

}  // namespace xg::lua
