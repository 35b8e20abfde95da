// Errors of a run (scripting/state_impl.h): the message handler that gives every error its
// "file:line: message" and, for a script's own errors, a traceback; the panic and warning
// functions of the state.
#include <lua.hpp>

#include <cstdio>
#include <cstring>
#include <string>

#include "scripting/state_impl.h"

namespace xg::lua::detail {

namespace {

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

}  // namespace

void remember_base_errors(lua_State* L) {
  lua_getglobal(L, "error");
  g_base_error = lua_tocfunction(L, -1);
  lua_getglobal(L, "assert");
  g_base_assert = lua_tocfunction(L, -1);
  lua_pop(L, 2);
}

// Message handler of every run: "file:line: message", plus a traceback unless a binding raised
// it (an input error, not a script bug: the message is what the user needs). The exit request
// passes through untouched. Non-string error objects use __tostring or their type name.
int message_handler(lua_State* L) {
  if (lua_touserdata(L, 1) == &kExitSentinel) return 1;
  if (Impl* s = impl_of(L)) s->memory.use_headroom = true;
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

}  // namespace xg::lua::detail
