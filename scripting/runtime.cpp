#include "scripting/runtime.h"

#include "scripting/state.h"

namespace xg::lua {

static int proxy_gc(lua_State* L) {
  auto* p = static_cast<Proxy*>(lua_touserdata(L, 1));
  if (p) p->~Proxy();
  return 0;
}

static int proxy_release(lua_State* L) {
  auto* p = static_cast<Proxy*>(lua_touserdata(L, 1));
  bool had = p && p->object;
  if (p) p->object.reset();
  lua_pushboolean(L, had);
  return 1;
}

static int proxy_tostring(lua_State* L) {
  auto* p = static_cast<Proxy*>(lua_touserdata(L, 1));
  lua_pushfstring(L, "%s: %p%s", p->type_name, p->object.get(), p->object ? "" : " (released)");
  return 1;
}

static int proxy_type(lua_State* L) {
  auto* p = static_cast<Proxy*>(lua_touserdata(L, 1));
  lua_pushstring(L, p->type_name);
  return 1;
}

void register_type(lua_State* L, const char* type_name, const luaL_Reg* methods) {
  luaL_newmetatable(L, type_name);
  lua_pushstring(L, type_name);
  lua_setfield(L, -2, "__name");
  lua_pushcfunction(L, proxy_gc);
  lua_setfield(L, -2, "__gc");
  lua_pushcfunction(L, proxy_release);
  lua_setfield(L, -2, "__close");
  lua_pushcfunction(L, proxy_tostring);
  lua_setfield(L, -2, "__tostring");
  lua_newtable(L);
  luaL_setfuncs(L, methods, 0);
  lua_pushcfunction(L, proxy_type);
  lua_setfield(L, -2, "type");
  lua_pushcfunction(L, proxy_release);
  lua_setfield(L, -2, "release");
  lua_setfield(L, -2, "__index");
  lua_pop(L, 1);
}

Proxy* check_proxy(lua_State* L, int idx, const char* type_name) {
  auto* p = static_cast<Proxy*>(luaL_testudata(L, idx, type_name));
  if (!p) {
    luaL_typeerror(L, idx, type_name);
    return nullptr;
  }
  if (!p->object) luaL_error(L, "%s: object was released", type_name);
  return p;
}

double opt_field_number(lua_State* L, int idx, const char* key, double fallback) {
  if (lua_isnoneornil(L, idx)) return fallback;
  luaL_checktype(L, idx, LUA_TTABLE);
  lua_getfield(L, idx, key);
  double v = fallback;
  if (!lua_isnil(L, -1)) {
    if (!lua_isnumber(L, -1)) luaL_error(L, "option '%s' must be a number", key);
    v = lua_tonumber(L, -1);
  }
  lua_pop(L, 1);
  return v;
}

int opt_field_int(lua_State* L, int idx, const char* key, int fallback) {
  double v = opt_field_number(L, idx, key, fallback);
  if (v != static_cast<double>(static_cast<int>(v)))
    luaL_error(L, "option '%s' must be an integer, got %f", key, v);
  return static_cast<int>(v);
}

bool opt_field_bool(lua_State* L, int idx, const char* key, bool fallback) {
  if (lua_isnoneornil(L, idx)) return fallback;
  luaL_checktype(L, idx, LUA_TTABLE);
  lua_getfield(L, idx, key);
  bool v = lua_isnil(L, -1) ? fallback : lua_toboolean(L, -1);
  lua_pop(L, 1);
  return v;
}

std::string opt_field_string(lua_State* L, int idx, const char* key, const std::string& fallback) {
  if (lua_isnoneornil(L, idx)) return fallback;
  luaL_checktype(L, idx, LUA_TTABLE);
  lua_getfield(L, idx, key);
  std::string v = fallback;
  if (!lua_isnil(L, -1)) {
    if (!lua_isstring(L, -1)) luaL_error(L, "option '%s' must be a string", key);
    v = lua_tostring(L, -1);
  }
  lua_pop(L, 1);
  return v;
}

std::string check_path_arg(lua_State* L, int idx, bool write) {
  const char* path = luaL_checkstring(L, idx);
  bool denied = false;
  {
    std::string denial = sandbox_denial(L, path, write);
    denied = !denial.empty();
    if (denied) lua_pushstring(L, denial.c_str());
  }
  if (denied) lua_error(L);
  return path;
}

std::string opt_path_field(lua_State* L, int idx, const char* key, bool write) {
  if (lua_isnoneornil(L, idx)) return "";
  luaL_checktype(L, idx, LUA_TTABLE);
  lua_getfield(L, idx, key);
  if (lua_isnil(L, -1)) {
    lua_pop(L, 1);
    return "";
  }
  std::string path = check_path_arg(L, lua_gettop(L), write);
  lua_pop(L, 1);
  return path;
}

void register_module(lua_State* L, const char* name, const luaL_Reg* functions) {
  lua_newtable(L);
  luaL_setfuncs(L, functions, 0);
  lua_setfield(L, -2, name);
}

}  // namespace xg::lua
