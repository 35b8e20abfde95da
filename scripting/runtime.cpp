#include "scripting/runtime.h"

#include "scripting/modules.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstring>

namespace xg::lua {

// The common methods and metamethods can be reached through any xg type's metatable
// (getmetatable(img).__index.type), so they check that argument 1 is an xg object (a userdata
// whose metatable carries the __xg mark) before they read it.
static Proxy* proxy_arg(lua_State* L, const char* fn) {
  auto* p = static_cast<Proxy*>(lua_touserdata(L, 1));
  if (p && lua_type(L, 1) == LUA_TUSERDATA && lua_getmetatable(L, 1)) {
    lua_getfield(L, -1, "__xg");
    const bool ours = lua_toboolean(L, -1);
    lua_pop(L, 2);
    if (ours) return p;
  }
  raise_error(L, "%s: expected an xg object, got %s", fn, luaL_typename(L, 1));
  return nullptr;
}

// Releases the object rather than running ~Proxy: a __gc called by hand before the collector's
// must not free the same shared_ptr twice (a reset one owns nothing, so nothing leaks).
static int proxy_gc(lua_State* L) {
  proxy_arg(L, "__gc")->object.reset();
  return 0;
}

static int proxy_release(lua_State* L) {
  auto* p = proxy_arg(L, "release");
  bool had = bool(p->object);
  p->object.reset();
  lua_pushboolean(L, had);
  return 1;
}

static int proxy_tostring(lua_State* L) {
  auto* p = proxy_arg(L, "__tostring");
  lua_pushfstring(L, "%s: %p%s", p->type_name, p->object.get(), p->object ? "" : " (released)");
  return 1;
}

static int proxy_type(lua_State* L) {
  lua_pushstring(L, proxy_arg(L, "type")->type_name);
  return 1;
}

// ---------------------------------------------------------------------------------------------
// The documentation registry: registry[&kDocsKey] = D, a Lua table per state:
//   D.sections  list of sections in registration order:
//               {kind = "module"|"type"|"common"|"globals", name =, summary =, prefix =,
//                functions = {entries}}
//   D.funcs     [function value] = entry {name = qualified name, doc = string or nil, section =}
//   D.names     [qualified name or section name] = entry or section
//   D.tables    [module table] = its section
// A function registered without a doc has an entry whose doc is nil (listed as undocumented).

namespace {

char kDocsKey;

const char* const kTypeDoc =
    "obj:type() -> string\n"
    "The object's type name, e.g. \"Image\". Every xg type has it.";
const char* const kReleaseDoc =
    "obj:release() -> boolean\n"
    "Frees the C++ object now instead of at garbage collection; true when it was still held. "
    "Any later method call raises \"TypeName: object was released\". A `local x <close> = ...` "
    "variable releases it at the end of its scope.";

// Pushes D, creating it on first use.
void push_docs(lua_State* L) {
  if (lua_rawgetp(L, LUA_REGISTRYINDEX, &kDocsKey) == LUA_TTABLE) return;
  lua_pop(L, 1);
  lua_createtable(L, 0, 4);
  for (const char* key : {"sections", "funcs", "names", "tables"}) {
    lua_newtable(L);
    lua_setfield(L, -2, key);
  }
  lua_pushvalue(L, -1);
  lua_rawsetp(L, LUA_REGISTRYINDEX, &kDocsKey);
}

// Pushes field `key` of D.
void push_docs_field(lua_State* L, const char* key) {
  push_docs(L);
  lua_getfield(L, -1, key);
  lua_remove(L, -2);
}

// Pushes the section called `name`, creating it (kind, summary, prefix for qualified names,
// e.g. "xg.image." or "Image:") when new. A later non-null summary fills a missing one.
void push_section(lua_State* L, const char* kind, const char* name, const char* prefix,
                  const char* summary) {
  push_docs_field(L, "names");
  if (lua_getfield(L, -1, name) == LUA_TTABLE) {
    lua_remove(L, -2);
    if (summary) {
      if (lua_getfield(L, -1, "summary") == LUA_TNIL) {
        lua_pushstring(L, summary);
        lua_setfield(L, -3, "summary");
      }
      lua_pop(L, 1);
    }
    return;
  }
  lua_pop(L, 1);
  lua_createtable(L, 0, 5);
  lua_pushstring(L, kind);
  lua_setfield(L, -2, "kind");
  lua_pushstring(L, name);
  lua_setfield(L, -2, "name");
  lua_pushstring(L, prefix);
  lua_setfield(L, -2, "prefix");
  if (summary) {
    lua_pushstring(L, summary);
    lua_setfield(L, -2, "summary");
  }
  lua_newtable(L);
  lua_setfield(L, -2, "functions");
  lua_pushvalue(L, -1);
  lua_setfield(L, -3, name);  // D.names[name] = section
  lua_remove(L, -2);
  push_docs_field(L, "sections");
  lua_pushvalue(L, -2);
  lua_rawseti(L, -2, lua_Integer(lua_rawlen(L, -2) + 1));
  lua_pop(L, 1);
}

// Records the function at `fn` as `short_name` of the section at `section` (absolute indices).
void add_entry(lua_State* L, int section, int fn, const char* short_name, const char* doc) {
  lua_getfield(L, section, "prefix");
  lua_pushstring(L, short_name);
  lua_concat(L, 2);
  int qualified = lua_gettop(L);
  lua_createtable(L, 0, 3);
  lua_pushvalue(L, qualified);
  lua_setfield(L, -2, "name");
  if (doc) {
    lua_pushstring(L, doc);
    lua_setfield(L, -2, "doc");
  }
  lua_getfield(L, section, "name");
  lua_setfield(L, -2, "section");
  int entry = lua_gettop(L);
  // D.funcs[fn] = entry, unless the function already has a documented entry (one C function
  // bound under two names keeps its first doc)
  push_docs_field(L, "funcs");
  bool keep = false;
  lua_pushvalue(L, fn);
  if (lua_rawget(L, -2) == LUA_TTABLE) {
    keep = lua_getfield(L, -1, "doc") == LUA_TSTRING;
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  if (!keep) {
    lua_pushvalue(L, fn);
    lua_pushvalue(L, entry);
    lua_rawset(L, -3);
  }
  lua_pop(L, 1);
  push_docs_field(L, "names");
  lua_pushvalue(L, entry);
  lua_setfield(L, -2, lua_tostring(L, qualified));
  lua_pop(L, 1);
  lua_getfield(L, section, "functions");
  lua_pushvalue(L, entry);
  lua_rawseti(L, -2, lua_Integer(lua_rawlen(L, -2) + 1));
  lua_pop(L, 3);  // functions, entry, qualified
}

const char* doc_of(const Function& f) {
  return f.doc;
}
const char* doc_of(const luaL_Reg&) {
  return nullptr;
}
}  // namespace

int raise_error(lua_State* L, const char* format, ...) {
  va_list args;
  va_start(args, format);
  luaL_where(L, 1);
  lua_pushvfstring(L, format, args);
  va_end(args);
  lua_concat(L, 2);
  throw LuaErrorPending{};
}

int binding_trampoline(lua_State* L) {
  auto fn = reinterpret_cast<lua_CFunction>(lua_touserdata(L, lua_upvalueindex(1)));
  char message[4096];
  bool pushed = false;
  try {
    return fn(L);
  } catch (const LuaErrorPending&) {
    pushed = true;  // the message is on the stack
  } catch (const std::exception& e) {
    std::snprintf(message, sizeof message, "%s", e.what());
  }
  // No C++ object of the binding is alive any more: longjmp is safe from here.
  if (!pushed) {
    luaL_where(L, 1);
    lua_pushstring(L, message);
    lua_concat(L, 2);
  }
  return lua_error(L);
}

void push_binding(lua_State* L, lua_CFunction fn) {
  // One closure per function, as a plain C function is one value: the docs registry and the
  // common methods (obj:type(), obj:release()) of every type find it by identity.
  static const char kClosures = 0;
  if (lua_rawgetp(L, LUA_REGISTRYINDEX, &kClosures) != LUA_TTABLE) {
    lua_pop(L, 1);
    lua_newtable(L);
    lua_pushvalue(L, -1);
    lua_rawsetp(L, LUA_REGISTRYINDEX, &kClosures);
  }
  if (lua_rawgetp(L, -1, reinterpret_cast<void*>(fn)) == LUA_TFUNCTION) {
    lua_remove(L, -2);
    return;
  }
  lua_pop(L, 1);
  lua_pushlightuserdata(L, reinterpret_cast<void*>(fn));
  lua_pushcclosure(L, binding_trampoline, 1);
  lua_pushvalue(L, -1);
  lua_rawsetp(L, -3, reinterpret_cast<void*>(fn));
  lua_remove(L, -2);
}

namespace {

lua_CFunction fn_of(const Function& f) {
  return f.fn;
}
lua_CFunction fn_of(const luaL_Reg& r) {
  return r.func;
}

// Sets each function on the table at `table` and records it in the section at stack top.
template <typename Reg>
void set_documented(lua_State* L, int table, const Reg* regs) {
  int section = lua_gettop(L);
  for (const Reg* r = regs; r->name; ++r) {
    push_binding(L, fn_of(*r));
    add_entry(L, section, lua_gettop(L), r->name, doc_of(*r));
    lua_setfield(L, table, r->name);
  }
}

template <typename Reg>
void register_type_impl(lua_State* L, const char* type_name, const Reg* methods,
                        const char* summary) {
  luaL_newmetatable(L, type_name);
  lua_pushstring(L, type_name);
  lua_setfield(L, -2, "__name");
  lua_pushboolean(L, 1);
  lua_setfield(L, -2, "__xg");  // what proxy_arg checks
  push_binding(L, proxy_gc);
  lua_setfield(L, -2, "__gc");
  push_binding(L, proxy_release);
  lua_setfield(L, -2, "__close");
  push_binding(L, proxy_tostring);
  lua_setfield(L, -2, "__tostring");
  lua_newtable(L);
  int index = lua_gettop(L);
  push_section(L, "type", type_name, (std::string(type_name) + ":").c_str(), summary);
  set_documented(L, index, methods);
  lua_pop(L, 1);
  // the common methods, documented once for every type
  push_section(L, "common", "Common methods",
               "obj:", "Every xg type (Image, Atlas, Gripper, ...) also has these methods.");
  int common = lua_gettop(L);
  lua_getfield(L, common, "functions");
  bool first = lua_rawlen(L, -1) == 0;
  lua_pop(L, 1);
  push_binding(L, proxy_type);
  if (first) add_entry(L, common, lua_gettop(L), "type", kTypeDoc);
  lua_setfield(L, index, "type");
  push_binding(L, proxy_release);
  if (first) add_entry(L, common, lua_gettop(L), "release", kReleaseDoc);
  lua_setfield(L, index, "release");
  lua_pop(L, 1);  // common
  lua_setfield(L, -2, "__index");
  lua_pop(L, 1);
}

}  // namespace

void register_type(lua_State* L, const char* type_name, const Function* methods,
                   const char* summary) {
  register_type_impl(L, type_name, methods, summary);
}

void register_type(lua_State* L, const char* type_name, const luaL_Reg* methods) {
  register_type_impl(L, type_name, methods, nullptr);
}

namespace {

template <typename Reg>
void register_module_impl(lua_State* L, const char* name, const Reg* functions,
                          const char* summary) {
  // A stub left by add_lazy_stubs (modules.cpp) becomes the module: whoever holds it sees the
  // functions.
  bool stub = false;
  if (lua_getfield(L, -1, name) == LUA_TTABLE && lua_getmetatable(L, -1)) {
    stub = lua_getfield(L, -1, kLazyModuleField) != LUA_TNIL;
    lua_pop(L, 2);
  }
  if (stub) {
    lua_pushnil(L);
    lua_setmetatable(L, -2);
  } else {
    lua_pop(L, 1);
    lua_newtable(L);
  }
  int table = lua_gettop(L);
  push_section(L, "module", (std::string("xg.") + name).c_str(),
               (std::string("xg.") + name + ".").c_str(), summary);
  push_docs_field(L, "tables");
  lua_pushvalue(L, table);
  lua_pushvalue(L, -3);
  lua_rawset(L, -3);  // D.tables[module] = section
  lua_pop(L, 1);
  set_documented(L, table, functions);
  lua_pop(L, 1);
  lua_setfield(L, -2, name);
}

}  // namespace

void register_module(lua_State* L, const char* name, const Function* functions,
                     const char* summary) {
  register_module_impl(L, name, functions, summary);
}

void register_module(lua_State* L, const char* name, const luaL_Reg* functions) {
  register_module_impl(L, name, functions, nullptr);
}

void extend_module(lua_State* L, const char* name, const Function* functions) {
  if (lua_getfield(L, -1, name) != LUA_TTABLE)
    luaL_error(L, "extend_module: xg.%s is not registered yet", name);
  int table = lua_gettop(L);
  push_section(L, "module", (std::string("xg.") + name).c_str(),
               (std::string("xg.") + name + ".").c_str(), nullptr);
  set_documented(L, table, functions);
  lua_pop(L, 2);
}

void register_functions(lua_State* L, const char* section, const Function* functions,
                        const char* summary) {
  int table = lua_gettop(L);
  bool globals = *section == '\0';
  push_section(L, globals ? "globals" : "module", globals ? "Globals" : section,
               globals ? "" : (std::string(section) + ".").c_str(), summary);
  if (!globals) {
    push_docs_field(L, "tables");
    lua_pushvalue(L, table);
    lua_pushvalue(L, -3);
    lua_rawset(L, -3);
    lua_pop(L, 1);
  }
  set_documented(L, table, functions);
  lua_pop(L, 1);
}

void document(lua_State* L, int idx, const char* section, const char* name, const char* doc) {
  int fn = lua_absindex(L, idx);
  bool globals = *section == '\0';
  push_section(L, globals ? "globals" : "module", globals ? "Globals" : section,
               globals ? "" : (std::string(section) + ".").c_str(), nullptr);
  add_entry(L, lua_gettop(L), fn, name, doc);
  lua_pop(L, 1);
}

void push_doc_entry(lua_State* L, int idx) {
  idx = lua_absindex(L, idx);
  switch (lua_type(L, idx)) {
    case LUA_TFUNCTION:
      resolve_lazy_stub(L, idx);  // a plugin's function taken before its plugin loaded
      push_docs_field(L, "funcs");
      break;
    case LUA_TTABLE:
      push_docs_field(L, "tables");
      break;
    case LUA_TSTRING:
      push_docs_field(L, "names");
      break;
    case LUA_TUSERDATA:
      if (luaL_getmetafield(L, idx, "__name") != LUA_TSTRING) {
        lua_pushnil(L);
        return;
      }
      push_docs_field(L, "names");
      lua_insert(L, -2);
      lua_rawget(L, -2);
      lua_remove(L, -2);
      return;
    default:
      lua_pushnil(L);
      return;
  }
  lua_pushvalue(L, idx);
  lua_rawget(L, -2);
  lua_remove(L, -2);
}

void push_doc_sections(lua_State* L) {
  push_docs_field(L, "sections");
}

namespace {

// Adds to the set at `out` the qualified names of undocumented functions in the table at `t`
// (fields with string keys; nested tables up to `depth` levels, each visited once).
void collect_undocumented(lua_State* L, int t, const std::string& prefix, char sep, int out,
                          int funcs, int seen, int depth) {
  lua_pushvalue(L, t);
  bool visited = lua_rawget(L, seen) != LUA_TNIL;
  lua_pop(L, 1);
  if (visited) return;
  lua_pushvalue(L, t);
  lua_pushboolean(L, 1);
  lua_rawset(L, seen);
  lua_pushnil(L);
  while (lua_next(L, t)) {
    if (lua_type(L, -2) == LUA_TSTRING) {
      std::string name = prefix + sep + lua_tostring(L, -2);
      if (lua_type(L, -1) == LUA_TFUNCTION) {
        bool documented = false;
        lua_pushvalue(L, -1);
        if (lua_rawget(L, funcs) == LUA_TTABLE) {
          documented = lua_getfield(L, -1, "doc") == LUA_TSTRING;
          lua_pop(L, 1);
        }
        lua_pop(L, 1);
        if (!documented) {
          lua_pushstring(L, name.c_str());
          lua_pushboolean(L, 1);
          lua_rawset(L, out);
        }
      } else if (lua_type(L, -1) == LUA_TTABLE && depth > 0) {
        collect_undocumented(L, lua_gettop(L), name, '.', out, funcs, seen, depth - 1);
      }
    }
    lua_pop(L, 1);
  }
}

// Pushes the set {[qualified name] = true} of undocumented functions: those reachable from the
// global `xg` and the methods of every xg type (metatables marked __xg).
int push_undocumented(lua_State* L) {
  lua_newtable(L);
  int out = lua_gettop(L);
  push_docs_field(L, "funcs");
  int funcs = lua_gettop(L);
  lua_newtable(L);
  int seen = lua_gettop(L);
  lua_pushglobaltable(L);
  if (lua_getfield(L, -1, "xg") == LUA_TTABLE)
    collect_undocumented(L, lua_gettop(L), "xg", '.', out, funcs, seen, 3);
  lua_pop(L, 2);
  lua_pushnil(L);
  while (lua_next(L, LUA_REGISTRYINDEX)) {
    if (lua_type(L, -2) == LUA_TSTRING && lua_type(L, -1) == LUA_TTABLE) {
      lua_getfield(L, -1, "__xg");  // set on every xg type's metatable
      bool ours = lua_toboolean(L, -1);
      lua_pop(L, 1);
      if (ours && lua_getfield(L, -1, "__index") == LUA_TTABLE)
        collect_undocumented(L, lua_gettop(L), lua_tostring(L, -3), ':', out, funcs, seen, 0);
      if (ours) lua_pop(L, 1);
    }
    lua_pop(L, 1);
  }
  lua_settop(L, out);
  return 1;
}

// The set at `idx` as a sorted list of names (raises nothing).
std::vector<std::string> sorted_keys(lua_State* L, int idx) {
  std::vector<std::string> names;
  lua_pushnil(L);
  while (lua_next(L, idx)) {
    lua_pop(L, 1);
    if (lua_type(L, -1) == LUA_TSTRING) names.emplace_back(lua_tostring(L, -1));
  }
  std::sort(names.begin(), names.end());
  return names;
}

// t.signature / t.description from the doc string at `doc` (first line / the rest).
void set_doc_fields(lua_State* L, int doc) {
  const char* text = lua_tostring(L, doc);
  const char* nl = std::strchr(text, '\n');
  if (nl) {
    lua_pushlstring(L, text, size_t(nl - text));
    lua_setfield(L, -2, "signature");
    lua_pushstring(L, nl + 1);
    lua_setfield(L, -2, "description");
  } else {
    lua_pushvalue(L, doc);
    lua_setfield(L, -2, "signature");
    lua_pushliteral(L, "");
    lua_setfield(L, -2, "description");
  }
}

// Pushes a copy of the entry at `e`: {name =, section =, documented =, signature =, description =}.
void push_entry_copy(lua_State* L, int e) {
  lua_createtable(L, 0, 5);
  lua_getfield(L, e, "name");
  lua_setfield(L, -2, "name");
  lua_getfield(L, e, "section");
  lua_setfield(L, -2, "section");
  lua_getfield(L, e, "doc");
  int doc = lua_gettop(L);
  bool documented = lua_type(L, doc) == LUA_TSTRING;
  if (documented) {
    lua_pushvalue(L, doc - 1);
    set_doc_fields(L, doc);
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  lua_pushboolean(L, documented);
  lua_setfield(L, -2, "documented");
}

// Pushes a copy of the section at `s` with copies of its entries.
void push_section_copy(lua_State* L, int s) {
  lua_createtable(L, 0, 4);
  for (const char* key : {"kind", "name", "summary"}) {
    lua_getfield(L, s, key);
    lua_setfield(L, -2, key);
  }
  lua_getfield(L, s, "functions");
  int fns = lua_gettop(L);
  lua_Integer n = lua_Integer(lua_rawlen(L, fns));
  lua_createtable(L, int(n), 0);
  for (lua_Integer k = 1; k <= n; ++k) {
    lua_rawgeti(L, fns, k);
    push_entry_copy(L, lua_gettop(L));
    lua_rawseti(L, -3, k);
    lua_pop(L, 1);
  }
  lua_setfield(L, -3, "functions");
  lua_pop(L, 1);
}

}  // namespace

std::vector<std::string> undocumented_functions(lua_State* L) {
  load_all_plugins(L);  // stubs stand in for the plugins' functions until then
  std::vector<std::string> names;
  int top = lua_gettop(L);
  lua_pushcfunction(L, push_undocumented);
  if (lua_pcall(L, 0, 1, 0) == LUA_OK) names = sorted_keys(L, lua_gettop(L));
  lua_settop(L, top);
  return names;
}

int docs_binding(lua_State* L) {
  load_all_plugins(L);
  if (!lua_isnone(L, 1)) {
    push_doc_entry(L, 1);
    if (lua_isnil(L, -1)) return 1;
    int found = lua_gettop(L);
    lua_getfield(L, found, "kind");
    bool section = !lua_isnil(L, -1);
    lua_pop(L, 1);
    if (section)
      push_section_copy(L, found);
    else
      push_entry_copy(L, found);
    return 1;
  }
  lua_createtable(L, 0, 2);
  int result = lua_gettop(L);
  push_doc_sections(L);
  int sections = lua_gettop(L);
  lua_Integer n = lua_Integer(lua_rawlen(L, sections));
  lua_createtable(L, int(n), 0);
  for (lua_Integer k = 1; k <= n; ++k) {
    lua_rawgeti(L, sections, k);
    push_section_copy(L, lua_gettop(L));
    lua_rawseti(L, -3, k);
    lua_pop(L, 1);
  }
  lua_setfield(L, result, "sections");
  lua_pop(L, 1);
  lua_pushcfunction(L, push_undocumented);
  lua_call(L, 0, 1);
  int set = lua_gettop(L);
  lua_newtable(L);
  lua_Integer k = 0;
  for (const std::string& name : sorted_keys(L, set)) {
    lua_pushstring(L, name.c_str());
    lua_rawseti(L, -2, ++k);
  }
  lua_setfield(L, result, "undocumented");
  lua_settop(L, result);
  return 1;
}

}  // namespace xg::lua
