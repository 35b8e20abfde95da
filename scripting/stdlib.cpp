// The standard libraries as a State's scripts see them (scripting/state.h): each function that
// the sandbox gates, the watchdog needs to see through or --allow-exec switches replaced, strict
// globals, and the xg table (open_xg, xg.exit, xg.home, help). Runs protected while the state is
// set up.
#include <lua.hpp>

#include <cstring>
#include <exception>
#include <string>

#include "scripting/modules.h"
#include "scripting/runtime.h"
#include "scripting/state_impl.h"

namespace xg::lua::detail {

namespace {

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

// Raises its upvalue (a message).
int disabled_function(lua_State* L) {
  return luaL_error(L, "%s", lua_tostring(L, lua_upvalueindex(1)));
}

void push_disabled(lua_State* L, const char* message) {
  lua_pushstring(L, message);
  lua_pushcclosure(L, disabled_function, 1);
}

const char* const kExitDoc =
    "xg.exit([code])\n"
    "Ends the script (or the REPL) with exit code `code`: an integer in [0, 255] or a boolean "
    "(true = 0, false = 1); default 0. pcall cannot stop it. os.exit does the same.";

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

}  // namespace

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

  open_help(L);
}

void set_strict_globals(lua_State* L) {
  lua_pushglobaltable(L);
  lua_newtable(L);
  lua_pushcfunction(L, strict_index);
  lua_setfield(L, -2, "__index");
  lua_pushcfunction(L, strict_newindex);
  lua_setfield(L, -2, "__newindex");
  lua_setmetatable(L, -2);
  lua_pop(L, 1);
}

}  // namespace xg::lua::detail
