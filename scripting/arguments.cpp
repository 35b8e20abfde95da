// Argument checks and option readers of the bindings (scripting/runtime.h): they throw
// LuaErrorPending rather than longjmp, with luaL_argerror's messages; numbers are range-checked
// before any narrowing cast; option fields are read raw.
#include <lua.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "scripting/runtime.h"
#include "scripting/state.h"

namespace xg::lua {

void raise_arg_error(lua_State* L, int idx, const char* message) {
  // luaL_argerror's text, without its longjmp.
  lua_Debug ar;
  const char* fname = "?";
  if (lua_getstack(L, 0, &ar)) {
    lua_getinfo(L, "n", &ar);
    if (ar.namewhat && std::strcmp(ar.namewhat, "method") == 0) {
      --idx;  // self does not count
      if (idx == 0) raise_error(L, "calling '%s' on bad self (%s)", ar.name, message);
    }
    if (ar.name) fname = ar.name;
  }
  raise_error(L, "bad argument #%d to '%s' (%s)", idx, fname, message);
}

namespace {
[[noreturn]] void raise_type_error(lua_State* L, int idx, const char* expected) {
  const std::string got = luaL_typename(L, idx);
  const std::string message = std::string(expected) + " expected, got " + got;
  raise_arg_error(L, idx, message.c_str());
}
}  // namespace

std::string check_string_arg(lua_State* L, int idx) {
  size_t n = 0;
  const char* s = lua_type(L, idx) == LUA_TSTRING || lua_type(L, idx) == LUA_TNUMBER
                      ? lua_tolstring(L, idx, &n)
                      : nullptr;
  if (!s) raise_type_error(L, idx, "string");
  return std::string(s, n);
}

std::string opt_string_arg(lua_State* L, int idx, const char* fallback) {
  if (lua_isnoneornil(L, idx)) return fallback;
  return check_string_arg(L, idx);
}

void check_table_arg(lua_State* L, int idx) {
  if (!lua_istable(L, idx)) raise_type_error(L, idx, "table");
}

void check_arg_type(lua_State* L, int idx, int lua_type_wanted) {
  if (lua_type(L, idx) != lua_type_wanted)
    raise_type_error(L, idx, lua_typename(L, lua_type_wanted));
}

Proxy* check_proxy(lua_State* L, int idx, const char* type_name) {
  auto* p = static_cast<Proxy*>(luaL_testudata(L, idx, type_name));
  if (!p) raise_type_error(L, idx, type_name);
  if (!p->object) raise_error(L, "%s: object was released", type_name);
  return p;
}

namespace {
// Pushes t[key] of the table at idx without metamethods: an option table's __index could raise
// (a longjmp past the binding's C++ objects) or run for ever.
int raw_field(lua_State* L, int idx, const char* key) {
  idx = lua_absindex(L, idx);
  if (!lua_istable(L, idx)) {
    lua_pushnil(L);
    return LUA_TNIL;
  }
  lua_pushstring(L, key);
  return lua_rawget(L, idx);
}

// "X" for the value at idx as an error message shows it (numbers in full, other types by name).
std::string describe_value(lua_State* L, int idx) {
  if (lua_isinteger(L, idx)) return std::to_string(lua_tointeger(L, idx));
  if (lua_type(L, idx) == LUA_TNUMBER) {
    char text[64];
    std::snprintf(text, sizeof text, "%.17g", lua_tonumber(L, idx));
    return text;
  }
  return luaL_typename(L, idx);
}

// The value at idx as an integer in [lo, hi]; false when it is not one (without raising).
bool integer_in(lua_State* L, int idx, lua_Integer lo, lua_Integer hi, lua_Integer* out) {
  if (!lua_isnumber(L, idx)) return false;  // numbers, and strings that convert (as Lua does)
  int is_integer = 0;
  const lua_Integer v = lua_tointegerx(L, idx, &is_integer);  // floats only when integral
  if (!is_integer || v < lo || v > hi) return false;
  *out = v;
  return true;
}
}  // namespace

lua_Integer check_integer_in(lua_State* L, int idx, const char* who, const char* name,
                             lua_Integer lo, lua_Integer hi) {
  lua_Integer v = 0;
  if (!integer_in(L, idx, lo, hi, &v)) {
    const std::string got = describe_value(L, idx);
    // A negative index is a value the binding pushed (a table's field), not an argument.
    const std::string what =
        idx > 0 ? "argument #" + std::to_string(idx) + " (" + name + ")" : std::string(name);
    raise_error(L, "%s: %s must be an integer in [%s, %s], got %s", who, what.c_str(),
                std::to_string(lo).c_str(), std::to_string(hi).c_str(), got.c_str());
  }
  return v;
}

lua_Integer opt_integer_in(lua_State* L, int idx, lua_Integer fallback, const char* who,
                           const char* name, lua_Integer lo, lua_Integer hi) {
  if (lua_isnoneornil(L, idx)) return fallback;
  return check_integer_in(L, idx, who, name, lo, hi);
}

std::pair<int, int> check_pixel_args(lua_State* L, int idx, const char* who, int cols, int rows,
                                     const char* what) {
  const lua_Integer u = check_integer_in(L, idx, who, "u", LUA_MININTEGER, LUA_MAXINTEGER);
  const lua_Integer v = check_integer_in(L, idx + 1, who, "v", LUA_MININTEGER, LUA_MAXINTEGER);
  if (u < 0 || v < 0 || u >= cols || v >= rows)
    raise_error(L, "%s: point (%I, %I) is outside the %d x %d %s", who, u, v, cols, rows, what);
  return {int(u), int(v)};
}

double opt_field_number(lua_State* L, int idx, const char* key, double fallback) {
  if (lua_isnoneornil(L, idx)) return fallback;
  check_table_arg(L, idx);
  raw_field(L, idx, key);
  double v = fallback;
  if (!lua_isnil(L, -1)) {
    if (!lua_isnumber(L, -1)) raise_error(L, "option '%s' must be a number", key);
    v = lua_tonumber(L, -1);
    if (!std::isfinite(v)) raise_error(L, "option '%s' must be a finite number, got %f", key, v);
  }
  lua_pop(L, 1);
  return v;
}

namespace {
lua_Integer opt_field_integer_in(lua_State* L, int idx, const char* key, lua_Integer fallback,
                                 lua_Integer lo, lua_Integer hi) {
  if (lua_isnoneornil(L, idx)) return fallback;
  check_table_arg(L, idx);
  raw_field(L, idx, key);
  lua_Integer v = fallback;
  if (!lua_isnil(L, -1) && !integer_in(L, -1, lo, hi, &v)) {
    const std::string got = describe_value(L, -1);
    raise_error(L, "option '%s' must be an integer in [%s, %s], got %s", key,
                std::to_string(lo).c_str(), std::to_string(hi).c_str(), got.c_str());
  }
  lua_pop(L, 1);
  return v;
}
}  // namespace

int opt_field_int(lua_State* L, int idx, const char* key, int fallback, int lo, int hi) {
  return int(opt_field_integer_in(L, idx, key, fallback, lo, hi));
}

uint64_t opt_field_seed(lua_State* L, int idx, const char* key) {
  return uint64_t(opt_field_integer_in(L, idx, key, 0, 0, lua_Integer(1) << 53));
}

bool opt_field_bool(lua_State* L, int idx, const char* key, bool fallback) {
  if (lua_isnoneornil(L, idx)) return fallback;
  check_table_arg(L, idx);
  raw_field(L, idx, key);
  bool v = lua_isnil(L, -1) ? fallback : lua_toboolean(L, -1);
  lua_pop(L, 1);
  return v;
}

std::string opt_field_string(lua_State* L, int idx, const char* key, const std::string& fallback) {
  if (lua_isnoneornil(L, idx)) return fallback;
  check_table_arg(L, idx);
  raw_field(L, idx, key);
  std::string v = fallback;
  if (!lua_isnil(L, -1)) {
    if (!lua_isstring(L, -1)) raise_error(L, "option '%s' must be a string", key);
    v = lua_tostring(L, -1);
  }
  lua_pop(L, 1);
  return v;
}

std::string check_path_arg(lua_State* L, int idx, bool write) {
  std::string path = check_string_arg(L, idx);
  const std::string denial = sandbox_denial(L, path, write);
  if (!denial.empty()) {
    lua_pushstring(L, denial.c_str());
    throw LuaErrorPending{};  // the message as is (it names the function through the gate)
  }
  return path;
}

std::string opt_path_field(lua_State* L, int idx, const char* key, bool write) {
  if (lua_isnoneornil(L, idx)) return "";
  check_table_arg(L, idx);
  raw_field(L, idx, key);
  if (lua_isnil(L, -1)) {
    lua_pop(L, 1);
    return "";
  }
  std::string path = check_path_arg(L, lua_gettop(L), write);
  lua_pop(L, 1);
  return path;
}

int callback_ref(lua_State* L, int idx, const char* key, const char* what) {
  raw_field(L, idx, key);
  if (lua_isnil(L, -1)) {
    lua_pop(L, 1);
    return LUA_NOREF;
  }
  if (!lua_isfunction(L, -1)) raise_error(L, "%s: '%s' must be a function", what, key);
  return luaL_ref(L, LUA_REGISTRYINDEX);
}

}  // namespace xg::lua
