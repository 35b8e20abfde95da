// How a run stops (scripting/state_impl.h): the watchdog hook (the exit request, Ctrl-C and the
// timeout), the SIGINT handler of the REPL, xg.exit / os.exit, and the wrappers of xpcall and the
// coroutine functions that let a stop through.
#include <signal.h>
#include <lua.hpp>

#include <cstdlib>

#include "core/common/stop.h"
#include "scripting/state_impl.h"

namespace xg::lua::detail {

char kExitSentinel;

// SIGINT during a REPL input: stops the running code at its next instruction.
volatile sig_atomic_t g_interrupted = 0;
lua_State* volatile g_sigint_L = nullptr;

namespace {

// Watchdog hook: the exit request, Ctrl-C and the timeout. Once one of them fires, the hook runs
// at every instruction of the thread and raises again, so pcall cannot swallow it; other threads
// (a coroutine's resumer) raise at their next regular check.
void watchdog_hook(lua_State* L, lua_Debug* ar);

[[noreturn]] void raise_here(lua_State* L, const char* msg) {
  lua_Debug ar;
  if (lua_getstack(L, 0, &ar) && lua_getinfo(L, "Sl", &ar) && ar.currentline > 0)
    lua_pushfstring(L, "%s:%d: %s", ar.short_src, ar.currentline, msg);
  else
    lua_pushstring(L, msg);
  lua_error(L);
  std::abort();  // not reached
}

// Makes this thread and the main thread stop at their next instruction.
void arm_now(lua_State* L, Impl* s) {
  lua_sethook(L, watchdog_hook, LUA_MASKCOUNT, 1);
  if (L != s->L) lua_sethook(s->L, watchdog_hook, LUA_MASKCOUNT, 1);
}

bool stopping(const Impl* s) {
  return s->run_active &&
         (s->exit_requested || s->timed_out || g_interrupted || xg::stop_requested());
}

// A count hook makes Lua 5.4 trace every instruction (about half the speed), so threads carry the
// regular check only under a timeout and in the REPL (for Ctrl-C); an exit arms it on demand.
bool regular_hook(const Impl* s) {
  return s->opt.timeout_s > 0 || s->in_repl;
}

}  // namespace

void set_regular_hook(lua_State* L, const Impl* s) {
  if (regular_hook(s))
    lua_sethook(L, watchdog_hook, LUA_MASKCOUNT, kBudgetHookEvery);
  else
    lua_sethook(L, nullptr, 0, 0);
}

namespace {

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
  if (const int sig = xg::stop_signal()) {
    arm_now(L, s);
    // On the Lua stack, not in a C++ string: lua_error does not return to destroy one.
    lua_pushfstring(L, "stopped by %s: what was complete is kept; the same command again resumes",
                    sig == SIGINT ? "SIGINT" : "SIGTERM");
    raise_here(L, lua_tostring(L, -1));
  }
  if (s->budget.timed() && (s->timed_out || s->budget.out_of_time())) {
    s->timed_out = true;
    arm_now(L, s);
    lua_pushfstring(L, "timeout: script exceeded --timeout %f s",
                    static_cast<lua_Number>(s->opt.timeout_s));
    raise_here(L, lua_tostring(L, -1));
  }
  // nothing pending: back to the regular check (after Ctrl-C or an earlier run)
  if (!regular_hook(s) || lua_gethookmask(L) != LUA_MASKCOUNT ||
      lua_gethookcount(L) != kBudgetHookEvery)
    set_regular_hook(L, s);
}

}  // namespace

void on_stop_signal(int) {
  if (g_sigint_L)
    lua_sethook(g_sigint_L, watchdog_hook, LUA_MASKCALL | LUA_MASKRET | LUA_MASKCOUNT, 1);
}

void on_sigint(int) {
  g_interrupted = 1;
  signal(SIGINT, SIG_DFL);  // a second Ctrl-C kills (code stuck in C)
  if (g_sigint_L)
    lua_sethook(g_sigint_L, watchdog_hook, LUA_MASKCALL | LUA_MASKRET | LUA_MASKCOUNT, 1);
}

// ---------------------------------------------------------------------------------------------
// xg.exit / os.exit, and the wrappers that keep a stop from being swallowed.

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

namespace {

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

}  // namespace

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

namespace {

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

}  // namespace

int w_co_wrap(lua_State* L) {
  Impl* s = impl_of(L);
  s->co_wrap(L);
  lua_pushcclosure(L, wrap_call, 1);
  return 1;
}

}  // namespace xg::lua::detail
