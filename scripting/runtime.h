#pragma once
// The one helper layer every binding goes through (after LÖVE's runtime.h): typed userdata that
// hold a std::shared_ptr, argument checks that raise Lua errors naming the function, module
// registration, and the exception bridge.
//
// Exceptions become Lua errors only in binding_trampoline, once the binding's C++ frames are gone:
// Lua's errors longjmp, which would skip their destructors (see LuaErrorPending below).
#include <lua.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/common/error.h"

namespace xg::lua {

// Userdata payload: the type name (also the metatable name) and the owned object.
struct Proxy {
  const char* type_name;
  std::shared_ptr<void> object;
};

// Metatable field of a module that lives in a plugin and is not loaded yet (modules.cpp): its value
// is the plugin's name. register_module fills such a stub table rather than creating a new one.
inline constexpr const char* kLazyModuleField = "__xg_plugin";

// A documented binding: what register_module / register_type take, one line per function.
// `doc` is the one place a binding is documented (help() in the REPL and docs/lua-api.md both
// read it): its first line is the Lua signature, e.g.
//   "xg.image.load(path) -> Image\nReads a PNG, JPEG or TIFF file; error naming the file."
// and the lines after it a short description (arguments, units, errors). Arrays of Function end
// with {nullptr, nullptr, nullptr}; name, fn and doc must outlive the state (string literals).
struct Function {
  const char* name;
  lua_CFunction fn;
  const char* doc;
};

// Creates metatable `type_name` with __gc, __close, __tostring, __index = methods, plus the common
// methods `type()` and `release()` (documented once for every type), and records the methods'
// docs under "TypeName:method" with the type's one-line `summary`.
void register_type(lua_State* L, const char* type_name, const Function* methods,
                   const char* summary);
// The same without docs (kept for files not converted yet): the methods are listed as
// undocumented by help(), `xgrasp api-docs` and the docs test. `methods` ends with {nullptr,
// nullptr}.
void register_type(lua_State* L, const char* type_name, const luaL_Reg* methods);

// Pushes `object` as userdata of a registered type.
template <typename T>
void push_type(lua_State* L, const char* type_name, std::shared_ptr<T> object) {
  void* mem = lua_newuserdatauv(L, sizeof(Proxy), 0);
  new (mem) Proxy{type_name, std::static_pointer_cast<void>(std::move(object))};
  luaL_setmetatable(L, type_name);
}

// Paces the garbage collector for memory a userdata holds outside Lua (an image's pixels, a
// scene's maps): Lua counts only the small proxy, so a loop that gets a 200 KB heat map per call
// kept some 60 MB of garbage alive between collections (bench soak). One collector step as if
// `bytes` had been allocated in Lua; call it with the new userdata on the stack.
inline void pace_gc(lua_State* L, size_t bytes) {
  if (bytes >= 1024) lua_gc(L, LUA_GCSTEP, int(std::min<size_t>(bytes >> 10, size_t(1) << 20)));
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

// Lua errors from C++. Lua is built as C and unwinds with longjmp, which skips C++ destructors:
// a binding that called lua_error with a std::string alive would leak it (and skip any other
// destructor). So a binding never calls lua_error itself. It throws LuaErrorPending with the
// message already on the Lua stack (raise_error, catch_except); every binding is called through
// a trampoline (runtime.cpp) that catches it once the C++ frames are gone and only then calls
// lua_error. Any other exception that reaches the trampoline becomes a Lua error too.
struct LuaErrorPending {};

// Pushes "where: message" (luaL_error's form, printf-like format of lua_pushfstring) and throws
// LuaErrorPending. Only from code that a binding runs.
[[noreturn]] int raise_error(lua_State* L, const char* format, ...);

// Argument checks that throw (LuaErrorPending) instead of longjmp-ing as luaL_check* do, so the
// C++ objects of the binding that already exist (a path string, a shared_ptr) are destroyed:
// every binding uses these, never luaL_check*. The messages are luaL_argerror's:
// "bad argument #2 to 'show' (Image expected, got string)".
[[noreturn]] void raise_arg_error(lua_State* L, int idx, const char* message);
std::string check_string_arg(lua_State* L, int idx);  // a string (or a number, as Lua converts)
std::string opt_string_arg(lua_State* L, int idx, const char* fallback);
void check_table_arg(lua_State* L, int idx);
void check_arg_type(lua_State* L, int idx, int lua_type);  // LUA_TTABLE, LUA_TBOOLEAN, ...

// Runs `body`; a std::exception it throws becomes a Lua error with the same message.
template <typename Body>
int catch_except(lua_State* L, Body&& body) {
  char message[4096];
  try {
    return body();
  } catch (const std::exception& e) {
    std::snprintf(message, sizeof message, "%s", e.what());
  }
  raise_error(L, "%s", message);
}

// Calls the binding in upvalue 1 and turns LuaErrorPending or a std::exception into a Lua error
// after its frames are gone. register_module and register_type wrap every function in it.
int binding_trampoline(lua_State* L);
// Pushes `fn` wrapped in binding_trampoline.
void push_binding(lua_State* L, lua_CFunction fn);

// Registry reference of the function in field `key` of the option table at idx (LUA_NOREF when
// absent); a Lua error "`what`: 'key' must be a function" for any other value.
int callback_ref(lua_State* L, int idx, const char* key, const char* what);

// Calls the function in registry slot `ref` (nothing for LUA_NOREF) with the one value `push`
// leaves on the stack. A Lua error (or an interrupt) in it becomes an xg::Error "`what`: message",
// so it unwinds safely through C++ (a trainer's loop) before reaching Lua again.
template <typename Push>
void call_back(lua_State* L, int ref, const char* what, Push&& push) {
  if (ref == LUA_NOREF) return;
  lua_rawgeti(L, LUA_REGISTRYINDEX, ref);
  push();
  if (lua_pcall(L, 1, 0, 0) != LUA_OK) {
    std::string msg = lua_isstring(L, -1) ? lua_tostring(L, -1) : "error in a callback";
    lua_pop(L, 1);
    throw Error(std::string(what) + ": " + msg);
  }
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
inline void set_bool(lua_State* L, const char* key, bool v) {
  lua_pushboolean(L, v);
  lua_setfield(L, -2, key);
}

// A trainer's progress as a new table with the fields every trainer reports: {epoch, epochs,
// step, steps, validation}; the caller adds its losses.
template <typename Progress>
void push_progress(lua_State* L, const Progress& pr) {
  lua_newtable(L);
  set_int(L, "epoch", pr.epoch);
  set_int(L, "epochs", pr.epochs);
  set_int(L, "step", pr.step);
  set_int(L, "steps", pr.steps);
  lua_pushboolean(L, pr.validation);
  lua_setfield(L, -2, "validation");
}

// The common frame of the trainer bindings (xg.model.train, xg.grconvnet.train,
// xg.predictor.train): takes the option table's `progress` and `epoch` callbacks (stack index
// 1), runs `train(progress_ref, on_epoch)` (on_epoch(stats) calls `epoch` with
// push_epoch(L, stats)), releases the callbacks, turns an exception into a Lua error once the
// C++ frames are gone, and returns the history as a list of push_epoch tables.
template <typename Train, typename PushEpoch>
int run_trainer(lua_State* L, const char* who, Train&& train, PushEpoch&& push_epoch) {
  const int progress_ref = callback_ref(L, 1, "progress", who);
  const int epoch_ref = callback_ref(L, 1, "epoch", who);
  auto on_epoch = [&](const auto& e) { call_back(L, epoch_ref, who, [&] { push_epoch(L, e); }); };
  decltype(train(progress_ref, on_epoch)) history;
  std::string error;
  try {
    history = train(progress_ref, on_epoch);
  } catch (const std::exception& e) {
    error = e.what();
  }
  luaL_unref(L, LUA_REGISTRYINDEX, progress_ref);
  luaL_unref(L, LUA_REGISTRYINDEX, epoch_ref);
  if (!error.empty()) raise_error(L, "%s", error.c_str());
  lua_createtable(L, int(history.size()), 0);
  for (size_t k = 0; k < history.size(); ++k) {
    push_epoch(L, history[k]);
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  return 1;
}

// Narrowing a Lua number into C++ (to pid_t, int, size_t, an index, a size, a count) goes through
// these, range-checked before any cast: a Lua integer is 64-bit, so a cast alone turns 2^63 - 1
// into -1 for a pid_t and 2^32 into 0 for an int. The argument at `idx` must be an integer (a
// float with an integral value counts) within [lo, hi]; anything else (nil, NaN, inf, 1.5, a value
// out of range, another type) is a Lua error naming the function, the argument and the range:
//   "xg.time.stop_busy: argument #1 (pid) must be an integer in [2, 2147483647], got -1"
lua_Integer check_integer_in(lua_State* L, int idx, const char* who, const char* name,
                             lua_Integer lo, lua_Integer hi);
// The same, `fallback` when the argument is absent or nil.
lua_Integer opt_integer_in(lua_State* L, int idx, lua_Integer fallback, const char* who,
                           const char* name, lua_Integer lo, lua_Integer hi);
// check_integer_in narrowed to int (the range defaults to all of int).
inline int check_int_arg(lua_State* L, int idx, const char* who, const char* name,
                         int lo = INT32_MIN, int hi = INT32_MAX) {
  return int(check_integer_in(L, idx, who, name, lo, hi));
}
inline int opt_int_arg(lua_State* L, int idx, int fallback, const char* who, const char* name,
                       int lo = INT32_MIN, int hi = INT32_MAX) {
  return int(opt_integer_in(L, idx, fallback, who, name, lo, hi));
}

// The integer pixel (u, v) at idx, idx + 1 of a cols x rows image, each checked as an integer
// before any cast; one outside is an error with both values in full and the size:
//   "Model:embeddings: point (300, 5) is outside the 224 x 224 scene"
// (`what` names the image: "scene", "image").
std::pair<int, int> check_pixel_args(lua_State* L, int idx, const char* who, int cols, int rows,
                                     const char* what = "scene");

// Optional field readers for option tables at stack index `idx` (absent or nil gives `fallback`).
// Numbers must be finite (NaN and inf are errors naming the option); integers must lie in
// [lo, hi] (all of int by default), checked before the cast.
double opt_field_number(lua_State* L, int idx, const char* key, double fallback);
int opt_field_int(lua_State* L, int idx, const char* key, int fallback, int lo = INT32_MIN,
                  int hi = INT32_MAX);
// A seed option: an integer in [0, 2^53] (every such seed is exact as a Lua float too).
uint64_t opt_field_seed(lua_State* L, int idx, const char* key);
bool opt_field_bool(lua_State* L, int idx, const char* key, bool fallback);
std::string opt_field_string(lua_State* L, int idx, const char* key, const std::string& fallback);

// Registers a submodule xg.<name> (a table of functions) into the `xg` table at stack top and
// records each function's doc under "xg.<name>.<function>", with the module's one-line `summary`.
void register_module(lua_State* L, const char* name, const Function* functions,
                     const char* summary);
// The same without docs (kept for files not converted yet; listed as undocumented).
void register_module(lua_State* L, const char* name, const luaL_Reg* functions);
// Adds documented functions to xg.<name>, made earlier by register_module, in the `xg` table at
// stack top (e.g. the real-input constructors of xg.scene that live in wrap_Cloud.cpp).
void extend_module(lua_State* L, const char* name, const Function* functions);
// Sets documented functions on the table at stack top, documented as section `section` ("xg" for
// the top-level xg.cache_dir, "" for globals such as help); `summary` describes the section.
void register_functions(lua_State* L, const char* section, const Function* functions,
                        const char* summary);
// Documents the function value at `idx` (a closure made by hand) as `section`.`name`; it is not
// set anywhere, the caller does that.
void document(lua_State* L, int idx, const char* section, const char* name, const char* doc);

// The binding behind xg.docs([value]) (listed in modules.cpp): without an argument, the whole
// documentation registry as a table {sections = {...}, undocumented = {...}}; with a function,
// its entry {name =, signature =, description =} or nil. See runtime.cpp for the layout.
int docs_binding(lua_State* L);
// Pushes the registry entry of the value at `idx`: the function's entry table, the section table
// of a module table, type name or userdata, or the entry or section called so when it is a
// string ("xg.image.load", "Image:width", "xg.viz", "Image"); pushes nil when there is none.
// Entries: {name = qualified, doc = string or nil}; sections: {kind = "module"|"type"|"common"|
// "globals", name =, summary =, functions = {entries}}.
void push_doc_entry(lua_State* L, int idx);
// Pushes the list of sections (in registration order) / the common-methods section.
void push_doc_sections(lua_State* L);
// Qualified names of the functions reachable from the global `xg` (nested tables too) and from
// every registered type's methods that have no doc, sorted.
std::vector<std::string> undocumented_functions(lua_State* L);

// Sandbox gate for files opened by bindings: raises a Lua error when the active sandbox forbids
// `path` (for writing when `write`). Implemented by the state (scripting/state.cpp).
void check_path_allowed(lua_State* L, const std::string& path, bool write);
// The string argument at `idx` as a path the sandbox allows (for writing when `write`); raises
// before any C++ object of the caller exists, so call it first.
std::string check_path_arg(lua_State* L, int idx, bool write);
// Field `key` of the option table at idx as a sandbox-checked path ("" when absent).
std::string opt_path_field(lua_State* L, int idx, const char* key, bool write);

}  // namespace xg::lua
