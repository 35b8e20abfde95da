// The binding documentation registry, help() and the REPL's Tab completions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "scripting/runtime.h"
#include "scripting/state.h"
#include "tests/test_util.h"

namespace xg::lua {

namespace {

using test::contains;
using Names = std::vector<std::string>;

StateOptions options() {
  StateOptions o;
  o.home = test::source_root();
  o.script_roots = {test::source_root() + "/scripts"};
  return o;
}

// Runs `code` (a main chunk: it may define globals) and expects success.
void run_ok(State& state, const std::string& code) {
  ::testing::internal::CaptureStderr();
  int rc = state.run_string(code, "=setup");
  std::string err = ::testing::internal::GetCapturedStderr();
  ASSERT_EQ(rc, 0) << err;
}

// help_text for the value `expr` evaluates to.
std::string help_for(State& state, const std::string& expr) {
  lua_State* L = state.L();
  int top = lua_gettop(L);
  EXPECT_EQ(luaL_loadstring(L, ("return " + expr).c_str()), LUA_OK);
  EXPECT_EQ(lua_pcall(L, 0, 1, 0), LUA_OK) << lua_tostring(L, -1);
  std::string text = help_text(L, -1);
  EXPECT_EQ(lua_gettop(L), top + 1) << "help_text leaves the stack as it was";
  lua_settop(L, top);
  return text;
}

bool has(const Names& names, const std::string& n) {
  return std::find(names.begin(), names.end(), n) != names.end();
}

std::string joined(const Names& names) {
  std::string s;
  for (const auto& n : names) s += n + " ";
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Completions.

TEST(Completions, ModulesFunctionsAndGlobals) {
  State state(options());
  lua_State* L = state.L();
  Names xg_names = completions(L, "xg.");
  EXPECT_TRUE(has(xg_names, "xg.image.")) << joined(xg_names);
  EXPECT_TRUE(has(xg_names, "xg.cache_dir")) << joined(xg_names);
  EXPECT_TRUE(has(xg_names, "xg.version")) << joined(xg_names);
  EXPECT_TRUE(std::is_sorted(xg_names.begin(), xg_names.end()));
  for (const auto& n : xg_names) EXPECT_EQ(n.rfind("xg.", 0), 0u) << n;

  EXPECT_EQ(completions(L, "xg.ima"), Names{"xg.image."});
  EXPECT_EQ(completions(L, "xg.image"), Names{"xg.image."});
  EXPECT_EQ(completions(L, "xg.image.lo"), Names{"xg.image.load"});
  EXPECT_EQ(completions(L, "xg.fs."), (Names{"xg.fs.defer_sync", "xg.fs.exists", "xg.fs.list",
                                             "xg.fs.mkdir", "xg.fs.safe_name", "xg.fs.sync"}));
  Names vi = completions(L, "xg.vi");
  EXPECT_TRUE(has(vi, "xg.viz.")) << joined(vi);

  Names top = completions(L, "pri");
  EXPECT_EQ(top, Names{"print"});
  EXPECT_TRUE(has(completions(L, "he"), "help"));
  EXPECT_TRUE(has(completions(L, ""), "xg."));
  // the text before the name chain is kept
  EXPECT_EQ(completions(L, "print(xg.ti"), Names{"print(xg.time."});
  EXPECT_EQ(completions(L, "x = xg.json.de"), Names{"x = xg.json.decode"});
}

TEST(Completions, NoMatchesAndOddInputs) {
  State state(options());
  lua_State* L = state.L();
  int top = lua_gettop(L);
  for (const char* prefix :
       {"xg.nope", "xg.nope.x", "xg.image.load.", "xg.version.", "xg.version:up", "xg..", "..",
        "1.5", "a:b.c", "'xg.", "\"xg.im", "undefined_global.x", "zzz_nothing"}) {
    EXPECT_EQ(completions(L, prefix), Names{}) << prefix;
  }
  EXPECT_EQ(lua_gettop(L), top) << "completions leaves the stack as it was";
}

TEST(Completions, NestedTablesMetatablesAndMethods) {
  State state(options());
  lua_State* L = state.L();
  run_ok(state,
         "t = {a = {bb = 1, bc = {}, [1] = 'x', ['not a name'] = 2}}\n"
         "t2 = setmetatable({own = 1}, {__index = {inherited = 2}})\n"
         "calls = 0\n"
         "t3 = setmetatable({}, {__index = function() calls = calls + 1 return {} end})\n"
         "obj = xg.object.procedural('box', 0)\n"
         "plain = {go = function() end, value = 1}\n");
  EXPECT_EQ(completions(L, "t.a.b"), (Names{"t.a.bb", "t.a.bc."}));
  EXPECT_EQ(completions(L, "t.a."), (Names{"t.a.bb", "t.a.bc."}));
  EXPECT_EQ(completions(L, "t2."), (Names{"t2.inherited", "t2.own"}));
  EXPECT_EQ(completions(L, "t3.x"), Names{});
  EXPECT_EQ(completions(L, "t3.x.y"), Names{});
  EXPECT_EQ(completions(L, "obj:vol"), Names{"obj:volume_cm3"});
  Names methods = completions(L, "obj:");
  for (const char* m : {"obj:save", "obj:size_mm", "obj:type", "obj:release"})
    EXPECT_TRUE(has(methods, m)) << m << " in " << joined(methods);
  EXPECT_EQ(completions(L, "plain:"), Names{"plain:go"}) << "':' lists functions only";
  run_ok(state, "assert(calls == 0, 'an __index function was called')");
}

// ---------------------------------------------------------------------------------------------
// help().

TEST(Help, FunctionShowsSignatureAndDescription) {
  State state(options());
  std::string text = help_for(state, "xg.image.load");
  EXPECT_EQ(text.rfind("xg.image.load(path) -> Image\n", 0), 0u) << text;
  EXPECT_PRED2(contains, text, "\n  Reads an image file");
  text = help_for(state, "xg.exit");
  EXPECT_EQ(text.rfind("xg.exit([code])\n", 0), 0u) << text;
  // a method reached through an object, and by name
  run_ok(state, "obj = xg.object.procedural('box', 0)");
  EXPECT_EQ(help_for(state, "obj.volume_cm3").rfind("object:volume_cm3() -> number\n", 0), 0u);
  EXPECT_EQ(help_for(state, "'Object:volume_cm3'"), help_for(state, "obj.volume_cm3"));
  EXPECT_EQ(help_for(state, "obj.release").rfind("obj:release() -> boolean\n", 0), 0u);
}

TEST(Help, UserdataShowsTypeSummaryAndMethods) {
  State state(options());
  run_ok(state, "obj = xg.object.procedural('box', 0)");
  std::string text = help_for(state, "obj");
  EXPECT_EQ(text.rfind("Object: A graspable object", 0), 0u) << text;
  EXPECT_PRED2(contains, text, "\n  object:volume_cm3() -> number\n");
  EXPECT_PRED2(contains, text, "\n  object:save(path [, {parts = false}]) -> {paths}\n");
  EXPECT_PRED2(contains, text, "\n  obj:type() -> string\n");
  EXPECT_PRED2(contains, text, "\n  obj:release() -> boolean\n");
  EXPECT_EQ(help_for(state, "'Object'"), text);
}

TEST(Help, ModuleListsItsFunctions) {
  State state(options());
  std::string text = help_for(state, "xg.fs");
  EXPECT_EQ(text.rfind("xg.fs: The few file-system calls", 0), 0u) << text;
  EXPECT_PRED2(contains, text, "\n  xg.fs.mkdir(path)\n");
  EXPECT_PRED2(contains, text, "\n  xg.fs.list(dir [, ext]) -> {names}\n");
  EXPECT_EQ(help_for(state, "'xg.fs'"), text);
  // xg.scene gathers the functions wrap_Cloud.cpp adds to it
  text = help_for(state, "xg.scene");
  EXPECT_PRED2(contains, text, "\n  xg.scene.load(dir) -> Scene\n");
  EXPECT_PRED2(contains, text, "\n  xg.scene.cornell(");
  // the top level lists the modules
  text = help_for(state, "xg");
  EXPECT_PRED2(contains, text, "xg.cache_dir() -> path");
  EXPECT_PRED2(contains, text, "Modules:\n");
  EXPECT_PRED2(contains, text, "  xg.image\n");
}

TEST(Help, UnknownValuesGetAMessage) {
  State state(options());
  EXPECT_PRED2(contains, help_for(state, "42"), "help: no documentation for a number value");
  EXPECT_PRED2(contains, help_for(state, "nil"), "help: got nil");
  EXPECT_PRED2(contains, help_for(state, "'xg.nope'"), "help: nothing called 'xg.nope'");
  EXPECT_PRED2(contains, help_for(state, "{}"), "help: no documentation for a table value");
  EXPECT_PRED2(contains, help_for(state, "print"), "help: no documentation for this C function");
  EXPECT_PRED2(contains, help_for(state, "function() end"),
               "help: no documentation for a Lua function (defined at");
  EXPECT_PRED2(contains, help_for(state, "io.stdout"), "help: no documentation for type FILE*");
}

TEST(Help, GeneralHelpListsModulesAndTypes) {
  State state(options());
  std::string text = help_text(state.L(), 0);
  EXPECT_PRED2(contains, text, "help(xg.image.load)");
  EXPECT_PRED2(contains, text, "\nModules:\n");
  EXPECT_PRED2(contains, text, "\n  xg.image  ");
  EXPECT_PRED2(contains, text, "\nTypes:\n");
  EXPECT_PRED2(contains, text, "\n  Image  ");
  EXPECT_PRED2(contains, text, "Tab completes");
}

TEST(Help, WorksFromLuaInTheSandbox) {
  auto dir = test::temp_dir();
  StateOptions o = options();
  o.sandbox_out = (dir / "out").string();
  State state(o);
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  int rc = state.run_string(
      "help(xg.image.load) help() help(nil) help(42) help('nope') help(help)\n"
      "assert(select('#', help(xg.fs)) == 0, 'help returns nothing')",
      "=help");
  std::string out = ::testing::internal::GetCapturedStdout();
  std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(rc, 0) << err;
  EXPECT_PRED2(contains, out, "xg.image.load(path) -> Image\n");
  EXPECT_PRED2(contains, out, "Modules:\n");
  EXPECT_PRED2(contains, out, "help: got nil");
  EXPECT_PRED2(contains, out, "help([x])\n");
}

// ---------------------------------------------------------------------------------------------
// The registry.

TEST(Docs, RegistryAsDataFromLua) {
  State state(options());
  run_ok(
      state,
      "local e = xg.docs(xg.image.load)\n"
      "assert(e.name == 'xg.image.load' and e.documented, e.name)\n"
      "assert(e.signature == 'xg.image.load(path) -> Image', e.signature)\n"
      "assert(e.description:find('Reads an image file', 1, true), e.description)\n"
      "assert(xg.docs(print) == nil and xg.docs(42) == nil)\n"
      "local s = xg.docs('Image')\n"
      "assert(s.kind == 'type' and s.name == 'Image' and #s.functions == 7, #s.functions)\n"
      "local all = xg.docs()\n"
      "local kinds = {}\n"
      "for _, sec in ipairs(all.sections) do kinds[sec.kind] = (kinds[sec.kind] or 0) + 1 end\n"
      "assert(kinds.globals == 1 and kinds.common == 1 and kinds.module > 10 and kinds.type > 8)\n"
      "assert(type(all.undocumented) == 'table')\n");
}

TEST(Docs, UndocumentedBindingsAreListed) {
  State state(options());
  lua_State* L = state.L();
  // the converted files leave nothing undocumented
  for (const auto& name : undocumented_functions(L)) {
    for (const char* converted :
         {"xg.image.",   "xg.atlas.",  "xg.gripper.", "xg.object.", "xg.scene.", "xg.cloud.",
          "xg.dataset.", "xg.label.",  "xg.model.",   "xg.fs.",     "xg.json.",  "xg.time.",
          "Image:",      "Atlas:",     "Gripper:",    "Object:",    "Scene:",    "Cloud:",
          "Dataset:",    "RuleAtlas:", "Model:",      "Tensor:"})
      EXPECT_NE(name.rfind(converted, 0), 0u) << name << " is undocumented";
    EXPECT_NE(name, "xg.cache_dir");
    EXPECT_NE(name, "xg.exit");
    EXPECT_NE(name, "xg.docs");
  }
  // a module and a type registered the old way (luaL_Reg, no docs) are listed
  static const luaL_Reg module_regs[] = {{"f", [](lua_State*) { return 0; }}, {nullptr, nullptr}};
  static const luaL_Reg type_regs[] = {{"f", [](lua_State*) { return 1; }}, {nullptr, nullptr}};
  lua_getglobal(L, "xg");
  register_module(L, "undoc_test", module_regs);
  lua_pop(L, 1);
  register_type(L, "UndocType", type_regs);
  Names names = undocumented_functions(L);
  EXPECT_TRUE(has(names, "xg.undoc_test.f")) << joined(names);
  EXPECT_TRUE(has(names, "UndocType:f")) << joined(names);
  EXPECT_FALSE(has(names, "UndocType:type")) << "the common methods are documented";
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  std::string text = help_for(state, "xg.undoc_test.f");
  EXPECT_PRED2(contains, text, "xg.undoc_test.f: no documentation yet");
  EXPECT_PRED2(contains, help_for(state, "xg.undoc_test"), "xg.undoc_test.f  (undocumented)");
}

TEST(Docs, EveryDocNamesItsFunction) {
  // module functions' signatures start with their qualified name, methods' with "obj:name"
  State state(options());
  run_ok(state,
         "for _, s in ipairs(xg.docs().sections) do\n"
         "  for _, f in ipairs(s.functions) do\n"
         "    if f.documented then\n"
         "      local short = f.name:match('[%w_]+$')\n"
         "      local ok\n"
         "      if s.kind == 'type' or s.kind == 'common' then\n"
         "        ok = f.signature:match('^[%w_]+:' .. short .. '[%({]')\n"
         "      else\n"
         "        ok = f.signature:sub(1, #f.name + 1):match('^' .. f.name:gsub('%.', '%%.') .. "
         "'[%({]')\n"
         "      end\n"
         "      assert(ok, f.name .. ': the signature does not name it: ' .. f.signature)\n"
         "    end\n"
         "  end\n"
         "end\n");
}

}  // namespace xg::lua
