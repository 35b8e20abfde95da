// help(): the text of every binding's documentation (scripting/state.h, help_text), from the
// registry that register_module and register_type fill (scripting/runtime.h).
#include <lua.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "scripting/modules.h"
#include "scripting/runtime.h"
#include "scripting/state_impl.h"

namespace xg::lua {

namespace {

// Field `key` of the table at `t` as a string ("" when absent).
std::string field_string(lua_State* L, int t, const char* key) {
  lua_getfield(L, t, key);
  std::string v = lua_type(L, -1) == LUA_TSTRING ? lua_tostring(L, -1) : "";
  lua_pop(L, 1);
  return v;
}

// Each line of `text` after `indent`, words wrapped to lines of at most `width` characters.
std::string indented(const std::string& text, const std::string& indent, size_t width = 80) {
  std::string out;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = indent;
    size_t pos = start;
    while (pos < end) {
      size_t word_end = std::min(text.find(' ', pos), end);
      std::string word = text.substr(pos, word_end - pos);
      if (line.size() > indent.size() && line.size() + 1 + word.size() > width) {
        out += line + "\n";
        line = indent;
      }
      line += (line.size() > indent.size() ? " " : "") + word;
      pos = word_end + 1;
    }
    out += (line.size() > indent.size() ? line : std::string()) + "\n";
    start = end + 1;
  }
  return out;
}

std::string first_line(const std::string& doc) {
  return doc.substr(0, doc.find('\n'));
}

// A function entry (table at `e`): its signature, then the description indented.
std::string entry_help(lua_State* L, int e) {
  std::string name = field_string(L, e, "name"), doc = field_string(L, e, "doc");
  if (doc.empty()) return name + ": no documentation yet (registered without a doc string)\n";
  size_t nl = doc.find('\n');
  std::string out = doc.substr(0, nl) + "\n";
  if (nl != std::string::npos) out += indented(doc.substr(nl + 1), "  ");
  return out;
}

// One line per function of the section at `s`: its signature, or its name when undocumented.
std::string section_lines(lua_State* L, int s) {
  std::string out;
  lua_getfield(L, s, "functions");
  int fns = lua_gettop(L);
  for (lua_Integer k = 1; k <= lua_Integer(lua_rawlen(L, fns)); ++k) {
    lua_rawgeti(L, fns, k);
    std::string doc = field_string(L, -1, "doc");
    out += "  " +
           (doc.empty() ? field_string(L, -1, "name") + "  (undocumented)" : first_line(doc)) +
           "\n";
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  return out;
}

struct SectionInfo {
  std::string kind, name, summary;
};

std::vector<SectionInfo> section_infos(lua_State* L) {
  std::vector<SectionInfo> out;
  push_doc_sections(L);
  int list = lua_gettop(L);
  for (lua_Integer k = 1; k <= lua_Integer(lua_rawlen(L, list)); ++k) {
    lua_rawgeti(L, list, k);
    out.push_back(
        {field_string(L, -1, "kind"), field_string(L, -1, "name"), field_string(L, -1, "summary")});
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  std::sort(out.begin(), out.end(),
            [](const SectionInfo& a, const SectionInfo& b) { return a.name < b.name; });
  return out;
}

// A module, type or other section (table at `s`).
std::string section_help(lua_State* L, int s) {
  std::string kind = field_string(L, s, "kind"), name = field_string(L, s, "name");
  std::string summary = field_string(L, s, "summary");
  std::string out = name + (summary.empty() ? "" : ": " + summary) + "\n";
  if (kind == "type") {
    out += "\nMethods:\n" + section_lines(L, s);
    lua_pushliteral(L, "Common methods");
    push_doc_entry(L, -1);
    if (lua_istable(L, -1)) out += section_lines(L, lua_gettop(L));
    lua_pop(L, 2);
    out += "\nhelp(\"" + name + ":method\") shows one method.\n";
    return out;
  }
  out += "\n" + section_lines(L, s);
  if (name == "xg") {
    out += "\nModules:\n";
    for (const auto& i : section_infos(L))
      if (i.kind == "module" && i.name != "xg") out += "  " + i.name + "\n";
  }
  return out;
}

std::string general_help(lua_State* L) {
  std::string out =
      "help(x) documents the xg bindings:\n"
      "  help(xg.image.load)   a function: its signature and description\n"
      "  help(xg.viz)          a module: its functions (also help(\"xg.viz\"))\n"
      "  help(img)             an object: its type and methods (also help(\"Image\"))\n"
      "  help(\"Image:width\")   a method by name\n"
      "In the REPL, Tab completes names: xg.<Tab>, xg.image.<Tab>, img:<Tab>.\n"
      "The same text for every binding is in docs/lua-api.md (xgrasp api-docs).\n";
  auto infos = section_infos(L);
  for (const char* kind : {"module", "type"}) {
    out += std::string("\n") + (std::strcmp(kind, "module") == 0 ? "Modules" : "Types") + ":\n";
    size_t width = 0;
    for (const auto& i : infos)
      if (i.kind == kind) width = std::max(width, i.name.size());
    for (const auto& i : infos)
      if (i.kind == kind)
        out += "  " + i.name + std::string(width - i.name.size() + 2, ' ') +
               (i.summary.empty() ? "(undocumented)" : i.summary) + "\n";
  }
  return out;
}

// The message for a value without documentation.
std::string no_help(lua_State* L, int idx) {
  switch (lua_type(L, idx)) {
    case LUA_TNIL:
      return "help: got nil (an undefined field or a misspelt name?); help() lists the modules\n";
    case LUA_TSTRING:
      return std::string("help: nothing called '") + lua_tostring(L, idx) +
             "' is documented; help() lists the modules\n";
    case LUA_TFUNCTION: {
      lua_Debug ar;
      lua_pushvalue(L, idx);
      lua_getinfo(L, ">S", &ar);
      if (std::strcmp(ar.what, "C") == 0)
        return "help: no documentation for this C function (not an xg binding)\n";
      return std::string("help: no documentation for a Lua function (defined at ") + ar.short_src +
             ":" + std::to_string(ar.linedefined) + ")\n";
    }
    case LUA_TUSERDATA:
      if (luaL_getmetafield(L, idx, "__name") == LUA_TSTRING) {
        std::string name = lua_tostring(L, -1);
        lua_pop(L, 1);
        return "help: no documentation for type " + name + " (not an xg type)\n";
      }
      [[fallthrough]];
    default:
      return std::string("help: no documentation for a ") + luaL_typename(L, idx) +
             " value; help() lists the modules\n";
  }
}

std::string help_text_impl(lua_State* L, int idx) {
  load_all_plugins(L);  // the plugins' modules are documented once they are loaded
  int top = lua_gettop(L);
  std::string out;
  if (idx == 0) {
    out = general_help(L);
  } else {
    idx = lua_absindex(L, idx);
    push_doc_entry(L, idx);
    if (!lua_istable(L, -1))
      out = no_help(L, idx);
    else if (field_string(L, -1, "kind").empty())
      out = entry_help(L, lua_gettop(L));
    else
      out = section_help(L, lua_gettop(L));
  }
  lua_settop(L, top);
  return out;
}

int help_binding(lua_State* L) {
  std::string text = help_text_impl(L, lua_isnone(L, 1) ? 0 : 1);
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
  return 0;
}

const Function global_functions[] = {
    {"help", help_binding,
     "help([x])\n"
     "Prints the documentation of x: a function (xg.image.load), a module (xg.viz or \"xg.viz\"), "
     "an object or type (img or \"Image\"), a method by name (\"Image:width\"); without x, how to "
     "use help and the list of modules and types. Anything undocumented gets a message, not an "
     "error."},
    {nullptr, nullptr, nullptr}};

}  // namespace

std::string help_text(lua_State* L, int idx) {
  return help_text_impl(L, idx);
}

void detail::open_help(lua_State* L) {
  lua_pushglobaltable(L);
  register_functions(L, "", global_functions, "Functions available everywhere, besides Lua's own.");
  lua_pop(L, 1);
}

}  // namespace xg::lua
