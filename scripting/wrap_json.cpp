// Module xg.json: Lua tables to JSON files and back (nlohmann/json), for grasp.json, reports and
// configuration. A table with keys 1..n (or empty) is an array, any other table an object (keys
// as strings, written sorted); numbers that are integers stay integers; NaN and inf are written
// as null (JSON has no such numbers).
#include <nlohmann/json.hpp>

#include <cmath>

#include "core/common/error.h"
#include "core/io/atomic_file.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"

namespace xg::lua {

namespace {

using nlohmann::json;

json to_json(lua_State* L, int idx, int depth) {
  if (depth > 64) luaL_error(L, "xg.json: tables nested more than 64 deep (a cycle?)");
  idx = lua_absindex(L, idx);
  switch (lua_type(L, idx)) {
    case LUA_TNIL:
      return nullptr;
    case LUA_TBOOLEAN:
      return bool(lua_toboolean(L, idx));
    case LUA_TNUMBER:
      if (lua_isinteger(L, idx)) return int64_t(lua_tointeger(L, idx));
      if (!std::isfinite(lua_tonumber(L, idx))) return nullptr;
      return lua_tonumber(L, idx);
    case LUA_TSTRING:
      return std::string(lua_tostring(L, idx));
    case LUA_TTABLE: {
      const lua_Integer n = lua_Integer(lua_rawlen(L, idx));
      bool array = true;
      lua_Integer count = 0;
      lua_pushnil(L);
      while (lua_next(L, idx)) {
        ++count;
        if (!lua_isinteger(L, -2) || lua_tointeger(L, -2) < 1 || lua_tointeger(L, -2) > n)
          array = false;
        lua_pop(L, 1);
      }
      if (array && count == n) {
        json out = json::array();
        for (lua_Integer k = 1; k <= n; ++k) {
          lua_rawgeti(L, idx, k);
          out.push_back(to_json(L, -1, depth + 1));
          lua_pop(L, 1);
        }
        return out;
      }
      json out = json::object();
      lua_pushnil(L);
      while (lua_next(L, idx)) {
        std::string key;
        if (lua_type(L, -2) == LUA_TSTRING) {
          key = lua_tostring(L, -2);
        } else if (lua_isinteger(L, -2)) {
          key = std::to_string(lua_tointeger(L, -2));
        } else {
          luaL_error(L, "xg.json: object keys must be strings or integers, got %s",
                     luaL_typename(L, -2));
        }
        out[key] = to_json(L, -1, depth + 1);
        lua_pop(L, 1);
      }
      return out;
    }
    default:
      luaL_error(L, "xg.json: cannot encode a %s", luaL_typename(L, idx));
      return nullptr;
  }
}

void push_json(lua_State* L, const json& j) {
  switch (j.type()) {
    case json::value_t::null:
      lua_pushnil(L);
      break;
    case json::value_t::boolean:
      lua_pushboolean(L, j.get<bool>());
      break;
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      lua_pushinteger(L, j.get<int64_t>());
      break;
    case json::value_t::number_float:
      lua_pushnumber(L, j.get<double>());
      break;
    case json::value_t::string:
      lua_pushstring(L, j.get<std::string>().c_str());
      break;
    case json::value_t::array: {
      lua_createtable(L, int(j.size()), 0);
      lua_Integer k = 1;
      for (const auto& v : j) {
        push_json(L, v);
        lua_rawseti(L, -2, k++);
      }
      break;
    }
    default: {
      lua_createtable(L, 0, int(j.size()));
      for (const auto& [key, v] : j.items()) {
        push_json(L, v);
        lua_setfield(L, -2, key.c_str());
      }
    }
  }
}

int w_json_encode(lua_State* L) {
  const int indent = int(luaL_optinteger(L, 2, 2));
  json j = to_json(L, 1, 0);
  lua_pushstring(L, j.dump(indent).c_str());
  return 1;
}

int w_json_decode(lua_State* L) {
  const char* text = luaL_checkstring(L, 1);
  json j;
  catch_except(L, [&] {
    try {
      j = json::parse(text);
    } catch (const json::exception& e) {
      fail("xg.json.decode: ", e.what());
    }
    return 0;
  });
  push_json(L, j);
  return 1;
}

int w_json_write(lua_State* L) {
  std::string path = check_path_arg(L, 1, true);
  json j = to_json(L, 2, 0);
  return catch_except(L, [&] {
    write_file_atomic(path, j.dump(2) + "\n");
    return 0;
  });
}

int w_json_read(lua_State* L) {
  std::string path = check_path_arg(L, 1, false);
  json j;
  catch_except(L, [&] {
    const std::string text = read_file(path, "xg.json.read");
    try {
      j = json::parse(text);
    } catch (const json::exception& e) {
      fail("xg.json.read: '", path, "' is not valid JSON: ", e.what());
    }
    return 0;
  });
  push_json(L, j);
  return 1;
}

const Function functions[] = {
    {"encode", w_json_encode,
     "xg.json.encode(value [, indent]) -> string\n"
     "JSON text of a Lua value, indented by `indent` spaces (default 2; -1: one line). Tables "
     "with keys 1..n are arrays, others objects with sorted keys; NaN and inf become null. Error "
     "for functions, userdata or tables nested over 64 deep."},
    {"decode", w_json_decode,
     "xg.json.decode(text) -> value\n"
     "The Lua value of JSON text (null becomes nil); error naming the position for bad JSON."},
    {"write", w_json_write,
     "xg.json.write(path, value)\n"
     "Writes value as pretty JSON (2 spaces, newline at the end) atomically."},
    {"read", w_json_read,
     "xg.json.read(path) -> value\n"
     "Reads a JSON file; error naming the file when it is missing or not valid JSON."},
    {nullptr, nullptr, nullptr}};

}  // namespace

void open_json(lua_State* L) {
  register_module(L, "json", functions,
                  "Lua values to JSON text and files and back (grasp.json, reports, settings).");
}

}  // namespace xg::lua
