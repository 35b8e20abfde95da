// Module xg.json: Lua tables to JSON files and back (nlohmann/json), for grasp.json, reports and
// configuration. A table with keys 1..n (or empty) is an array, any other table an object (keys
// as strings, written sorted); numbers that are integers stay integers; NaN and inf are written
// as null (JSON has no such numbers).
#include <nlohmann/json.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

#include "core/common/error.h"
#include "core/io/atomic_file.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"

namespace xg::lua {

namespace {

using nlohmann::json;

// Deepest nesting read or written: deeper input is refused before it is built, and a table that
// contains itself is caught here. Errors inside are C++ exceptions (xg::Error), turned into Lua
// errors by catch_except once the C++ frames are unwound (a Lua error raised here would jump over
// their destructors), and every level makes room on the Lua stack first.
constexpr int kMaxDepth = 64;

void need_stack(lua_State* L, const char* fn) {
  if (!lua_checkstack(L, 4)) fail(fn, ": out of Lua stack space");
}

json to_json(lua_State* L, int idx, int depth) {
  if (depth > kMaxDepth)
    fail("xg.json: tables nested more than ", kMaxDepth, " deep (a table that contains itself?)");
  need_stack(L, "xg.json");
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
          fail("xg.json: object keys must be strings or integers, got ", luaL_typename(L, -2));
        }
        out[key] = to_json(L, -1, depth + 1);
        lua_pop(L, 1);
      }
      return out;
    }
    default:
      fail("xg.json: cannot encode a ", luaL_typename(L, idx));
  }
}

void push_json(lua_State* L, const json& j) {
  need_stack(L, "xg.json");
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

// JSON text parsed with its nesting bounded (nlohmann's parser calls back with the depth).
json parse_bounded(const std::string& text, const std::string& what) {
  try {
    return json::parse(text, [](int depth, json::parse_event_t, json&) {
      if (depth > kMaxDepth) throw std::length_error("nesting");
      return true;
    });
  } catch (const std::length_error&) {
    fail(what, " is nested more than ", kMaxDepth, " deep");
  } catch (const json::exception& e) {
    fail(what, " is not valid JSON: ", e.what());
  }
}

int w_json_encode(lua_State* L) {
  const int indent = opt_int_arg(L, 2, 2, "xg.json.encode", "indent", -1, 16);
  std::string text;
  catch_except(L, [&] {
    text = to_json(L, 1, 0).dump(indent);
    return 0;
  });
  lua_pushlstring(L, text.data(), text.size());
  return 1;
}

int w_json_decode(lua_State* L) {
  size_t n = 0;
  const char* text = luaL_checklstring(L, 1, &n);
  json j;
  catch_except(L, [&] {
    j = parse_bounded(std::string(text, n), "xg.json.decode: the text");
    push_json(L, j);
    return 0;
  });
  return 1;
}

int w_json_write(lua_State* L) {
  std::string path = check_path_arg(L, 1, true);
  return catch_except(L, [&] {
    const json j = to_json(L, 2, 0);
    write_file_atomic(path, j.dump(2) + "\n");
    return 0;
  });
}

int w_json_read(lua_State* L) {
  std::string path = check_path_arg(L, 1, false);
  catch_except(L, [&] {
    const json j = parse_bounded(read_file(path, "xg.json.read"), "xg.json.read: '" + path + "'");
    push_json(L, j);
    return 0;
  });
  return 1;
}

const Function functions[] = {
    {"encode", w_json_encode,
     "xg.json.encode(value [, indent]) -> string\n"
     "JSON text of a Lua value, indented by `indent` spaces (default 2; -1: one line). Tables "
     "with keys 1..n are arrays, others objects with sorted keys; NaN and inf become null. Error "
     "for functions, userdata or tables nested over 64 deep (a table that contains itself)."},
    {"decode", w_json_decode,
     "xg.json.decode(text) -> value\n"
     "The Lua value of JSON text (null becomes nil); error naming the position for bad JSON, and "
     "for JSON nested over 64 deep."},
    {"write", w_json_write,
     "xg.json.write(path, value)\n"
     "Writes value as pretty JSON (2 spaces, newline at the end) atomically."},
    {"read", w_json_read,
     "xg.json.read(path) -> value\n"
     "Reads a JSON file; error naming the file when it is missing, not valid JSON or nested over "
     "64 deep."},
    {nullptr, nullptr, nullptr}};

}  // namespace

void open_json(lua_State* L) {
  register_module(L, "json", functions,
                  "Lua values to JSON text and files and back (grasp.json, reports, settings).");
}

}  // namespace xg::lua
