// The Lua state: strict globals, the exec switch, the sandbox, the timeout and memory limits,
// error reports and exit codes. Scripts are written to a temp folder and run with run_file.
#include "scripting/state.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "scripting/runtime.h"
#include "tests/test_util.h"

namespace fs = std::filesystem;
using xg::lua::State;
using xg::lua::StateOptions;

namespace {

using xg::test::contains;
bool lacks(const std::string& text, const std::string& part) {
  return !contains(text, part);
}

struct Outcome {
  int code = 0;
  std::string out;
  std::string err;
};

std::string write_file(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

Outcome run_file(State& state, const std::string& path, const std::vector<std::string>& args = {}) {
  Outcome o;
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  o.code = state.run_file(path, args);
  std::fflush(stdout);
  o.out = ::testing::internal::GetCapturedStdout();
  o.err = ::testing::internal::GetCapturedStderr();
  return o;
}

// Writes `code` to <dir>/script.lua and runs it in a fresh state.
Outcome run_code_in(const fs::path& dir, const std::string& code, const StateOptions& options,
                    const std::vector<std::string>& args = {}) {
  std::string path = write_file(dir / "script.lua", code);
  Outcome o;
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  {
    State state(options);  // closing the state runs __gc: capture that too
    o.code = state.run_file(path, args);
  }
  std::fflush(stdout);
  o.out = ::testing::internal::GetCapturedStdout();
  o.err = ::testing::internal::GetCapturedStderr();
  return o;
}

// The same in a new temp folder.
Outcome run_code(const std::string& code, const StateOptions& options = {},
                 const std::vector<std::string>& args = {}) {
  return run_code_in(xg::test::temp_dir(), code, options, args);
}

// -------------------------------------------------------------------------------------------
// Exit codes and arg.

TEST(State, ArgTableAndVarargs) {
  Outcome o = run_code(
      "assert(arg[0]:match('script%.lua$'), arg[0])\n"
      "assert(#arg == 2 and arg[1] == 'a b' and arg[2] == '--out')\n"
      "local x, y = ...\n"
      "assert(x == 'a b' and y == '--out')\n"
      "print('ok')\n",
      {}, {"a b", "--out"});
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(o.out, "ok\n");
}

TEST(State, ReturnValueIsTheExitCode) {
  EXPECT_EQ(run_code("return 3").code, 3);
  EXPECT_EQ(run_code("return 0").code, 0);
  EXPECT_EQ(run_code("return 'not a code'").code, 0);
  EXPECT_EQ(run_code("return {}").code, 0);
  Outcome o = run_code("return 300");
  EXPECT_EQ(o.code, 1);
  EXPECT_PRED2(contains, o.err, "returned exit code 300 is not an integer in [0, 255]");
}

TEST(State, ExitUnwindsThroughPcallAndCoroutines) {
  Outcome o = run_code("print(pcall(xg.exit, 5))\nprint('after')\n");
  EXPECT_EQ(o.code, 5);
  EXPECT_EQ(o.out, "");
  EXPECT_EQ(o.err, "");
  EXPECT_EQ(run_code("os.exit(7)").code, 7);
  EXPECT_EQ(run_code("os.exit(false)").code, 1);
  EXPECT_EQ(run_code("os.exit(true)").code, 0);
  EXPECT_EQ(run_code("xg.exit()").code, 0);
  EXPECT_EQ(run_code("coroutine.wrap(function() xg.exit(9) end)()\nreturn 1").code, 9);
  EXPECT_EQ(run_code("local co = coroutine.create(function() xg.exit(4) end)\n"
                     "coroutine.resume(co)\nwhile true do end\n")
                .code,
            4);
  o = run_code("xpcall(function() xg.exit(6) end, function(m) print('handler') return m end)");
  EXPECT_EQ(o.code, 6);
  EXPECT_EQ(o.out, "");
}

TEST(State, ExitRejectsBadCodes) {
  Outcome o = run_code("xg.exit(256)");
  EXPECT_EQ(o.code, 1);
  EXPECT_PRED2(contains, o.err, "xg.exit: exit code 256 out of range [0, 255]");
  o = run_code("os.exit('x')");
  EXPECT_EQ(o.code, 1);
  EXPECT_PRED2(contains, o.err, "os.exit: exit code must be an integer in [0, 255] or a boolean");
}

TEST(State, RunStringUsesTheChunkName) {
  State state({});
  ::testing::internal::CaptureStderr();
  int code = state.run_string("local x = 1\nerror('bad')", "snippet");
  std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(code, 1);
  EXPECT_EQ(err.rfind("snippet:2: bad\nstack traceback:", 0), 0u) << err;
  EXPECT_EQ(state.run_string("return 2", "snippet"), 2);
}

TEST(State, XgHomeIsTheConfiguredHome) {
  StateOptions options;
  options.home = "/some/home";
  Outcome o = run_code("print(xg.home)", options);
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(o.out, "/some/home\n");
}

// -------------------------------------------------------------------------------------------
// Strict globals.

TEST(State, ReadingAnUndefinedGlobalRaises) {
  Outcome o = run_code("local a = 1\nprint(undefined_thing)\n");
  EXPECT_EQ(o.code, 1);
  EXPECT_PRED2(contains, o.err, "script.lua:2: undefined global 'undefined_thing'");
  EXPECT_EQ(run_code("assert(rawget(_G, 'nope') == nil)").code, 0);
}

TEST(State, GlobalsMayBeDefinedAtTopLevelOnly) {
  Outcome o = run_code(
      "counter = 0\n"
      "function bump() counter = counter + 1 end\n"  // existing global: fine in a function
      "bump() bump()\n"
      "assert(counter == 2)\n"
      "local function make() rawset(_G, 'made', true) end\n"
      "make() assert(made)\n");
  EXPECT_EQ(o.code, 0) << o.err;
  o = run_code("local function f()\n  fresh = 1\nend\nf()\n");
  EXPECT_EQ(o.code, 1);
  EXPECT_PRED2(contains, o.err,
               "script.lua:2: assignment to undeclared global 'fresh' inside a "
               "function");
}

// -------------------------------------------------------------------------------------------
// Errors.

TEST(State, ErrorsCarryFileLineAndTraceback) {
  fs::path dir = xg::test::temp_dir();
  std::string path = write_file(dir / "boom.lua",
                                "local function inner()\n"
                                "  error('boom')\n"
                                "end\n"
                                "inner()\n");
  State state({});
  Outcome o = run_file(state, path);
  EXPECT_EQ(o.code, 1);
  // the first line is "file:line: message" (Lua shortens long paths with "...")
  std::string first = o.err.substr(0, o.err.find('\n'));
  EXPECT_PRED2(contains, first, "boom.lua:2: boom");
  EXPECT_PRED2(contains, path + ":2: boom", first.substr(first.find_first_not_of('.')));
  EXPECT_PRED2(contains, o.err, "\nstack traceback:\n");
  EXPECT_PRED2(contains, o.err, "boom.lua:2: in local 'inner'");
  EXPECT_PRED2(contains, o.err, "boom.lua:4: in main chunk");
}

TEST(State, SyntaxErrorsAndMissingFiles) {
  Outcome o = run_code("local x = 1\nx = = 2\n");
  EXPECT_EQ(o.code, 1);
  EXPECT_PRED2(contains, o.err, "script.lua:2:");
  State state({});
  o = run_file(state, "/nonexistent/dir/none.lua");
  EXPECT_EQ(o.code, 1);
  EXPECT_PRED2(contains, o.err, "cannot open /nonexistent/dir/none.lua");
}

TEST(State, ErrorObjectsOfAnyTypeAreReported) {
  Outcome o = run_code("error({})");
  EXPECT_EQ(o.code, 1);
  EXPECT_PRED2(contains, o.err, "(error object is a table value)");
  o = run_code("error(nil)");
  EXPECT_EQ(o.code, 1);
  EXPECT_PRED2(contains, o.err, "(error object is a nil value)");
  o = run_code("error(setmetatable({}, {__tostring = function() return 'custom' end}))");
  EXPECT_EQ(o.code, 1);
  EXPECT_PRED2(contains, o.err, "custom");
  o = run_code("error(setmetatable({}, {__tostring = function() error('inner') end}))");
  EXPECT_EQ(o.code, 1);
  o = run_code("error(setmetatable({}, {__tostring = function() return 42 end}))");
  EXPECT_EQ(o.code, 1);
  o = run_code("coroutine.wrap(function() error(true) end)()");
  EXPECT_EQ(o.code, 1);
  EXPECT_PRED2(contains, o.err, "(error object is a boolean value)");
}

TEST(State, ErrorsInGcAreWarnings) {
  Outcome o = run_code(
      "setmetatable({}, {__gc = function() error('gc boom') end})\n"
      "collectgarbage()\n"
      "setmetatable({}, {__gc = function() error('at close') end})\n"
      "print('alive')\n");
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(o.out, "alive\n");
  EXPECT_PRED2(contains, o.err, "Lua warning: error in __gc");
}

TEST(State, StackOverflowIsAnError) {
  Outcome o = run_code("local function r() return 1 + r() end\nr()\n");
  EXPECT_EQ(o.code, 1);
  EXPECT_PRED2(contains, o.err, "stack overflow");
  o = run_code(
      "local t = setmetatable({}, {__index = function(t, k) return t[k] end})\n"
      "return t.x\n");
  EXPECT_EQ(o.code, 1);
  EXPECT_PRED2(contains, o.err, "stack overflow");
  // and under a memory cap, whichever limit comes first
  StateOptions capped;
  capped.max_mem_mb = 32;
  o = run_code("local function r() return 1 + r() end\nr()\n", capped);
  EXPECT_EQ(o.code, 1);
}

TEST(State, BinaryChunksAreRefused) {
  fs::path dir = xg::test::temp_dir();
  Outcome o = run_code_in(dir,
                          "local f, err = load(string.dump(function() return 1 end))\n"
                          "assert(f == nil and err:find('binary'), err)\n"
                          "assert(not pcall(load, 'return 1', 'x', 'b'))\n"
                          "local out = assert(io.open(arg[1], 'wb'))\n"
                          "out:write(string.dump(function() return 1 end)) out:close()\n"
                          "local g, err2 = loadfile(arg[1])\n"
                          "assert(g == nil and err2:find('binary'), err2)\n"
                          "assert(not pcall(dofile, arg[1]))\n",
                          {}, {(dir / "chunk.luac").string()});
  EXPECT_EQ(o.code, 0) << o.err;
}

// -------------------------------------------------------------------------------------------
// Exec.

TEST(State, ExecIsDisabledByDefault) {
  Outcome o = run_code(
      "local function denied(f, name, ...)\n"
      "  local ok, err = pcall(f, ...)\n"
      "  assert(not ok and err:find(name .. ' is disabled; pass --allow-exec', 1, true), err)\n"
      "end\n"
      "denied(os.execute, 'os.execute', 'true')\n"
      "denied(io.popen, 'io.popen', 'echo hi')\n"
      "denied(package.loadlib, 'package.loadlib', 'libm.so.6', 'cos')\n"
      "assert(#package.searchers == 2)\n");
  EXPECT_EQ(o.code, 0) << o.err;
  o = run_code("os.execute('true')");
  EXPECT_EQ(o.code, 1);
  EXPECT_PRED2(contains, o.err, "script.lua:1: os.execute is disabled; pass --allow-exec");
}

TEST(State, ExecWorksWhenAllowed) {
  StateOptions options;
  options.allow_exec = true;
  Outcome o = run_code(
      "assert(os.execute('true') == true)\n"
      "local p = assert(io.popen('echo hi'))\n"
      "assert(p:read('l') == 'hi') p:close()\n"
      "assert(type(package.loadlib) == 'function')\n",
      options);
  EXPECT_EQ(o.code, 0) << o.err;
}

// -------------------------------------------------------------------------------------------
// Sandbox.

struct SandboxFixture : ::testing::Test {
  fs::path dir;
  fs::path out;
  StateOptions options;
  void SetUp() override {
    dir = xg::test::temp_dir();
    out = dir / "out";
    write_file(dir / "outside.txt", "secret");
    write_file(dir / "home" / "scripts" / "data.txt", "script data");
    write_file(dir / "home" / "assets" / "asset.txt", "asset data");
    write_file(dir / "roots" / "lib" / "mymod.lua", "return {value = 41}");
    write_file(dir / "elsewhere" / "evil.lua", "return {value = 666}");
    options.sandbox_out = out.string();
    options.home = (dir / "home").string();
    options.script_roots = {(dir / "roots").string()};
  }
  Outcome run(const std::string& code) {
    return run_code_in(dir / "roots", code, options, {out.string(), dir.string()});
  }
};

constexpr const char* kDeniedHelper =
    "local out, dir = arg[1], arg[2]\n"
    "local function denied(f, ...)\n"
    "  local ok, err = pcall(f, ...)\n"
    "  assert(not ok, 'expected a sandbox error')\n"
    "  assert(err:find('sandbox: access to', 1, true) and err:find('denied (outside --out', 1, "
    "true), err)\n"
    "end\n";

TEST_F(SandboxFixture, DeniesAccessOutsideOut) {
  Outcome o = run(std::string(kDeniedHelper) +
                  "denied(io.open, dir .. '/outside.txt')\n"
                  "denied(io.open, dir .. '/new.txt', 'w')\n"
                  "denied(io.open, '/etc/passwd')\n"
                  "denied(io.lines, dir .. '/outside.txt')\n"
                  "denied(io.input, dir .. '/outside.txt')\n"
                  "denied(io.output, dir .. '/new.txt')\n"
                  "denied(dofile, dir .. '/outside.txt')\n"
                  "denied(loadfile, dir .. '/outside.txt')\n"
                  "denied(os.remove, dir .. '/outside.txt')\n"
                  "denied(os.rename, dir .. '/outside.txt', out .. '/stolen.txt')\n"
                  "denied(os.rename, out .. '/x', dir .. '/x')\n"
                  "denied(io.open, out .. '/../outside.txt')\n"
                  "denied(io.open, out .. '/x\\0/../../outside.txt')\n"
                  "denied(io.open, out .. '-sibling/x', 'w')\n");
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_TRUE(fs::exists(dir / "outside.txt"));
  EXPECT_FALSE(fs::exists(dir / "new.txt"));
  EXPECT_FALSE(fs::exists(dir / "out-sibling"));
}

TEST_F(SandboxFixture, DenialMessageNamesFunctionPathAndOut) {
  Outcome o = run("io.open(arg[2] .. '/outside.txt')");
  EXPECT_EQ(o.code, 1);
  EXPECT_PRED2(contains, o.err,
               "script.lua:1: io.open: sandbox: access to '" + dir.string() +
                   "/outside.txt' denied (outside --out " + out.string() + ")");
}

TEST_F(SandboxFixture, AllowsEverythingInsideOut) {
  Outcome o =
      run("local out = arg[1]\n"
          "local f = assert(io.open(out .. '/a.txt', 'w')) f:write('one\\ntwo\\n') f:close()\n"
          "assert(io.open(out .. '/a.txt'):read('a') == 'one\\ntwo\\n')\n"
          "local n = 0 for _ in io.lines(out .. '/a.txt') do n = n + 1 end assert(n == 2)\n"
          "assert(os.rename(out .. '/a.txt', out .. '/b.txt'))\n"
          "assert(io.open(out .. '/./b.txt'))\n"
          "local t = os.tmpname()\n"
          "assert(t:sub(1, #out) == out or t:find('/out/lua_', 1, true), t)\n"
          "assert(os.remove(t))\n"
          "local g = assert(io.open(out .. '/mod.lua', 'w')) g:write('return 5') g:close()\n"
          "assert(dofile(out .. '/mod.lua') == 5)\n"
          "assert(loadfile(out .. '/mod.lua')() == 5)\n"
          "io.output(out .. '/c.txt') io.write('x') io.close() io.output(io.stdout)\n"
          "print('ok')\n");
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(o.out, "ok\n");
  EXPECT_TRUE(fs::exists(out / "b.txt"));
  EXPECT_TRUE(fs::exists(out / "c.txt"));
}

TEST_F(SandboxFixture, ResolvesSymlinks) {
  fs::create_directories(out);
  fs::create_symlink(dir / "outside.txt", out / "link_out.txt");
  fs::create_symlink(dir, out / "link_dir");
  write_file(out / "inside.txt", "fine");
  fs::create_symlink(out / "inside.txt", out / "link_in.txt");
  Outcome o = run(std::string(kDeniedHelper) +
                  "denied(io.open, out .. '/link_out.txt')\n"
                  "denied(io.open, out .. '/link_dir/outside.txt')\n"
                  "denied(io.open, out .. '/link_dir/new.txt', 'w')\n"
                  "assert(io.open(out .. '/link_in.txt'):read('a') == 'fine')\n");
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_FALSE(fs::exists(dir / "new.txt"));
}

TEST_F(SandboxFixture, HomeScriptsAndAssetsAreReadOnly) {
  Outcome o = run(std::string(kDeniedHelper) +
                  "assert(io.open(xg.home .. '/scripts/data.txt'):read('a') == 'script data')\n"
                  "assert(io.open(xg.home .. '/assets/asset.txt'):read('a') == 'asset data')\n"
                  "denied(io.open, xg.home .. '/assets/asset.txt', 'w')\n"
                  "denied(io.open, xg.home .. '/assets/asset.txt', 'r+')\n"
                  "denied(io.open, xg.home .. '/assets/new.txt', 'a')\n"
                  "denied(os.remove, xg.home .. '/scripts/data.txt')\n");
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_TRUE(fs::exists(dir / "home" / "assets" / "asset.txt"));
}

TEST_F(SandboxFixture, RequireOnlyFromScriptRoots) {
  Outcome o =
      run("assert(require('mymod').value == 41)\n"
          "package.path = arg[2] .. '/elsewhere/?.lua'\n"
          "local ok, err = pcall(require, 'evil')\n"
          "assert(not ok and err:find(\"module 'evil' not found\", 1, true), err)\n"
          "local ok2, err2 = pcall(package.searchpath, 'evil', package.path)\n"
          "assert(not ok2 and err2:find('sandbox: access', 1, true), err2)\n");
  EXPECT_EQ(o.code, 0) << o.err;
}

TEST_F(SandboxFixture, DebugAndLocaleAreRestricted) {
  Outcome o = run(
      "assert(debug.getupvalue == nil and debug.getregistry == nil and debug.setupvalue == nil)\n"
      "assert(type(debug.traceback) == 'function')\n"
      "assert(not pcall(debug.sethook))\n"
      "assert(os.setlocale() ~= nil)\n"
      "assert(not pcall(os.setlocale, 'C'))\n");
  EXPECT_EQ(o.code, 0) << o.err;
}

TEST_F(SandboxFixture, CheckPathAllowedForBindings) {
  State state(options);
  lua_State* L = state.L();
  EXPECT_EQ(xg::lua::sandbox_denial(L, (out / "x.png").string(), true), "");
  EXPECT_EQ(xg::lua::sandbox_denial(L, (dir / "home/assets/a.png").string(), false), "");
  EXPECT_PRED2(contains, xg::lua::sandbox_denial(L, (dir / "home/assets/a.png").string(), true),
               "sandbox: access to '");
  EXPECT_PRED2(contains, xg::lua::sandbox_denial(L, "/etc/passwd", false),
               "sandbox: access to '/etc/passwd' denied (outside --out " + out.string() + ")");

  // check_path_allowed raises a Lua error
  lua_pushcfunction(L, [](lua_State* L) {
    xg::lua::check_path_allowed(L, lua_tostring(L, 1), lua_toboolean(L, 2));
    return 0;
  });
  lua_pushstring(L, "/etc/passwd");
  lua_pushboolean(L, 0);
  ASSERT_NE(lua_pcall(L, 2, 0, 0), LUA_OK);
  EXPECT_PRED2(contains, std::string(lua_tostring(L, -1)), "sandbox: access to '/etc/passwd'");
  lua_pop(L, 1);

  // outside sandbox mode, and for states no State made, everything is allowed
  State open_state({});
  EXPECT_EQ(xg::lua::sandbox_denial(open_state.L(), "/etc/passwd", true), "");
  lua_State* raw = luaL_newstate();
  EXPECT_EQ(xg::lua::sandbox_denial(raw, "/etc/passwd", true), "");
  lua_close(raw);
}

TEST(State, SandboxCreatesOut) {
  fs::path dir = xg::test::temp_dir();
  StateOptions options;
  options.sandbox_out = (dir / "a" / "b").string();
  State state(options);
  EXPECT_TRUE(fs::is_directory(dir / "a" / "b"));
}

TEST(State, NoSandboxMeansNoFileGate) {
  fs::path dir = xg::test::temp_dir();
  std::string secret = write_file(dir / "x.txt", "plain");
  Outcome o = run_code_in(dir, "assert(io.open(arg[1]):read('a') == 'plain')", {}, {secret});
  EXPECT_EQ(o.code, 0) << o.err;
}

// -------------------------------------------------------------------------------------------
// Timeout.

StateOptions with_timeout(double s) {
  StateOptions o;
  o.timeout_s = s;
  return o;
}

TEST(State, TimeoutCannotBeSwallowedByPcall) {
  Outcome o = run_code(
      "print('start')\n"
      "print(pcall(function() while true do end end))\n"
      "print('after')\n",
      with_timeout(0.2));
  EXPECT_EQ(o.code, xg::lua::kTimeoutExitCode);
  EXPECT_EQ(o.out, "start\n");
  EXPECT_PRED2(contains, o.err, "script.lua:2: timeout: script exceeded --timeout 0.2 s");
  EXPECT_PRED2(contains, o.err, "stack traceback:");
}

TEST(State, TimeoutInHandlersAndCoroutines) {
  auto opts = with_timeout(0.2);
  // a looping xpcall handler
  Outcome o = run_code(
      "xpcall(function() while true do end end, function(m) while true do end end)\n"
      "print('after')\n",
      opts);
  EXPECT_EQ(o.code, xg::lua::kTimeoutExitCode);
  EXPECT_EQ(o.out, "");
  // a coroutine that catches it, then its resumer
  o = run_code(
      "local co = coroutine.wrap(function() pcall(function() while true do end end) end)\n"
      "print(pcall(co))\n"
      "print('after')\n",
      opts);
  EXPECT_EQ(o.code, xg::lua::kTimeoutExitCode);
  EXPECT_PRED2(lacks, o.out, "after");
  // finishing through a tail call after catching it still counts as a timeout
  o = run_code("return pcall(function() while true do end end)", opts);
  EXPECT_EQ(o.code, xg::lua::kTimeoutExitCode);
  EXPECT_PRED2(contains, o.err, "timeout: script exceeded --timeout 0.2 s");
  // the hook cannot be removed
  o = run_code("debug.sethook()", opts);
  EXPECT_EQ(o.code, 1);
  EXPECT_PRED2(contains, o.err, "debug.sethook is disabled");
}

TEST(State, TimeoutIsPerRun) {
  State state(with_timeout(0.2));
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(state.run_string("while true do end", "loop"), xg::lua::kTimeoutExitCode);
  EXPECT_EQ(state.run_string("local n = 0 for i = 1, 1000 do n = n + i end return n % 256", "sum"),
            500500 % 256);
  ::testing::internal::GetCapturedStderr();
}

// -------------------------------------------------------------------------------------------
// Memory cap.

StateOptions with_memory(size_t mb) {
  StateOptions o;
  o.max_mem_mb = mb;
  return o;
}

TEST(State, MemoryCapStopsGrowingTables) {
  Outcome o = run_code("local t = {} for i = 1, 1e9 do t[i] = {i} end", with_memory(16));
  EXPECT_EQ(o.code, 1);
  EXPECT_PRED2(contains, o.err, "not enough memory");
  EXPECT_PRED2(contains, o.err, "--max-mem-mb 16");
}

TEST(State, MemoryCapStopsHugeStrings) {
  Outcome o = run_code("local s = string.rep('x', 1 << 30)", with_memory(16));
  EXPECT_EQ(o.code, 1);
  EXPECT_PRED2(contains, o.err, "--max-mem-mb 16");
  o = run_code("local s = 'x' while true do s = s .. s end", with_memory(16));
  EXPECT_EQ(o.code, 1);
  // caught, the script goes on
  o = run_code(
      "local ok, err = pcall(string.rep, 'x', 1 << 30)\n"
      "assert(not ok and err:find('not enough memory'), err)\n"
      "collectgarbage()\n"
      "print(#string.rep('y', 1000))\n",
      with_memory(16));
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(o.out, "1000\n");
}

TEST(State, StateUsableAfterMemoryError) {
  State state(with_memory(16));
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(state.run_string("big = {} for i = 1, 1e9 do big[i] = {i} end", "grow"), 1);
  EXPECT_EQ(state.run_string("big = nil collectgarbage() return 3", "free"), 3);
  ::testing::internal::GetCapturedStderr();
}

}  // namespace
