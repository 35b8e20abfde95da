#pragma once
// The one helper layer every binding goes through (after LÖVE's runtime.h): typed userdata that
// hold a std::shared_ptr, argument checks that raise Lua errors naming the function, module
// registration, and the exception bridge.
//
// Exceptions become Lua errors *outside* the catch block: luaL_error longjmps, and jumping out of
// a handler would skip the exception object's destructor.
#include <lua.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace xg::lua {

// Userdata payload: the type name (also the metatable name) and the owned object.
struct Proxy {
  const char* type_name;
  std::shared_ptr<void> object;
};

// Creates metatable `type_name` with __gc, __close, __tostring, __index = methods, plus the common
// methods `type()` and `release()`. `methods` ends with {nullptr, nullptr}.
void register_type(lua_State* L, const char* type_name, const luaL_Reg* methods);

// Pushes `object` as userdata of a registered type.
template <typename T>
void push_type(lua_State* L, const char* type_name, std::shared_ptr<T> object) {
  void* mem = lua_newuserdatauv(L, sizeof(Proxy), 0);
  new (mem) Proxy{type_name, std::static_pointer_cast<void>(std::move(object))};
  luaL_setmetatable(L, type_name);
}

// Raises "bad argument #idx (TypeName expected, got X)" or "object was released".
Proxy* check_proxy(lua_State* L, int idx, const char* type_name);

template <typename T>
T& check_type(lua_State* L, int idx, const char* type_name) {
  return *static_cast<T*>(check_proxy(L, idx, type_name)->object.get());
}
template <typename T>
std::shared_ptr<T> check_shared(lua_State* L, int idx, const char* type_name) {
  return std::static_pointer_cast<T>(check_proxy(L, idx, type_name)->object);
}
// Null when the value at idx is not a live userdata of that type.
template <typename T>
T* test_type(lua_State* L, int idx, const char* type_name) {
  auto* p = static_cast<Proxy*>(luaL_testudata(L, idx, type_name));
  return p && p->object ? static_cast<T*>(p->object.get()) : nullptr;
}

// Runs `body`; a std::exception it throws becomes a Lua error with the same message.
template <typename Body>
int catch_except(lua_State* L, Body&& body) {
  bool failed = false;
  std::string message;
  int results = 0;
  try {
    results = body();
  } catch (const std::exception& e) {
    failed = true;
    message = e.what();
  }
  if (failed) return luaL_error(L, "%s", message.c_str());
  return results;
}

// Field writers for the table on top of the stack: t[key] = v.
inline void set_number(lua_State* L, const char* key, double v) {
  lua_pushnumber(L, v);
  lua_setfield(L, -2, key);
}
inline void set_int(lua_State* L, const char* key, int64_t v) {
  lua_pushinteger(L, v);
  lua_setfield(L, -2, key);
}

// Optional field readers for option tables at stack index `idx` (absent or nil gives `fallback`).
double opt_field_number(lua_State* L, int idx, const char* key, double fallback);
int opt_field_int(lua_State* L, int idx, const char* key, int fallback);
bool opt_field_bool(lua_State* L, int idx, const char* key, bool fallback);
std::string opt_field_string(lua_State* L, int idx, const char* key, const std::string& fallback);

// Registers a submodule xg.<name> (a table of functions) into the `xg` table at stack top.
void register_module(lua_State* L, const char* name, const luaL_Reg* functions);

// Sandbox gate for files opened by bindings: raises a Lua error when the active sandbox forbids
// `path` (for writing when `write`). Implemented by the state (scripting/state.cpp).
void check_path_allowed(lua_State* L, const std::string& path, bool write);
// The string argument at `idx` as a path the sandbox allows (for writing when `write`); raises
// before any C++ object of the caller exists, so call it first.
std::string check_path_arg(lua_State* L, int idx, bool write);
// Field `key` of the option table at idx as a sandbox-checked path ("" when absent).
std::string opt_path_field(lua_State* L, int idx, const char* key, bool write);

}  // namespace xg::lua
