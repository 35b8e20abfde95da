#pragma once
// The Lua state that runs every xgrasp script: the standard libraries plus the `xg` bindings,
// under a Redis-like sandbox, resource limits and uniform error reporting.
//
// Always on:
//  - Strict globals. Reading an undefined global raises "undefined global 'name'". A new global
//    may be created by a main chunk (the top level of a script, a module or a REPL line: where
//    scripts define their functions) or from C; creating one inside a Lua function raises
//    "assignment to undeclared global 'name' inside a function". Assigning to a global that
//    exists is always allowed. rawget/rawset bypass the checks; setmetatable(_G, nil) turns
//    strict mode off.
//  - Text chunks only: load, loadfile, dofile, require and run_file refuse precompiled bytecode
//    (malformed bytecode can crash Lua).
//  - xg.exit([code]) and os.exit([code]) end the script: code is an integer in [0, 255] or a
//    boolean (true = 0, false = 1), default 0. The script unwinds through an error that pcall,
//    xpcall and coroutines cannot stop (no further Lua code runs, not even xpcall handlers or
//    __close metamethods; __gc still runs when the state closes), and run_file returns the code;
//    the process is never exited from inside Lua.
//  - Unless StateOptions::allow_exec: os.execute, io.popen and package.loadlib raise
//    "os.execute is disabled; pass --allow-exec" (and so on), and require loads no C modules.
//  - Warnings (warn(), errors inside __gc metamethods) go to stderr as "Lua warning: ...".
//    warn("@off") / warn("@on") switch them.
//  - xg.home is the folder that holds scripts/ and assets/.
//
// Sandbox mode (StateOptions::sandbox_out non-empty; the folder is created if missing):
//  - Files may be read and written only under sandbox_out, and read (never written) under
//    <home>/scripts and <home>/assets. Paths are made absolute, lexically normalised and
//    resolved through symlinks for the part that exists, then compared component-wise; anything
//    else raises "sandbox: access to 'PATH' denied (outside --out DIR)". The gate covers io.open,
//    io.lines, io.input, io.output, dofile, loadfile, os.remove, os.rename, package.searchpath
//    and the bindings (through check_path_allowed). os.tmpname creates its file under
//    sandbox_out. Commands allowed by allow_exec are not confined.
//  - require loads Lua modules only from the script roots (package.path is informational).
//  - debug keeps only traceback, getinfo, getlocal, getmetatable and gethook; os.setlocale may
//    only query.
//
// Limits:
//  - timeout_s: wall-clock seconds per run_file / run_string call / REPL input, checked by an
//    instruction-count hook. When it expires every running coroutine raises
//    "timeout: script exceeded --timeout N s" at its next instruction, again and again, so pcall
//    cannot swallow it; run_file returns 124. C code (a long binding, a __gc metamethod, where
//    Lua disables hooks) is not interrupted: the app adds a hard watchdog for that.
//    debug.sethook is disabled while a timeout is set. With a count hook Lua 5.4 traces every
//    instruction, so pure-Lua loops run up to about 2x slower under a timeout (only then).
//  - max_mem_mb: the Lua heap (MiB) is capped by the allocator. An allocation beyond the cap
//    fails and Lua raises "not enough memory" (pcall may catch it); an uncaught one makes
//    run_file print a note naming --max-mem-mb and return 1.
//
// Errors: run_file/run_string print "file:line: message" and a stack traceback to stderr and
// return 1. No script input crashes the process: error objects of any type, stack overflow,
// errors in __gc and allocation failures are all reported.
#include <lua.hpp>

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace xg::lua {

struct StateOptions {
  bool allow_exec = false;  // os.execute, io.popen, package.loadlib, C modules only when true
  std::string sandbox_out;  // non-empty: sandbox mode, file access only under this folder
  double timeout_s = 0;     // seconds per run (wall clock); 0 = none
  size_t max_mem_mb = 0;    // Lua heap cap in MiB; 0 = none
  bool verbose = false;     // every error with its traceback (input errors too)
  // Where `require` finds modules: <root>/?.lua and <root>/lib/?.lua, in order. Outside the
  // sandbox these come before the default package.path.
  std::vector<std::string> script_roots;
  // Folder holding scripts/ and assets/ (xg.home; read-only in the sandbox). Empty: the source
  // tree (xg::build::kSourceRoot).
  std::string home;
};

// Exit code of a run that hit the timeout (the same as timeout(1)).
inline constexpr int kTimeoutExitCode = 124;

class State {
 public:
  // Opens the libraries, applies the sandbox and limits, then calls open_xg. Throws xg::Error
  // when the state cannot be created (out of memory, sandbox_out cannot be created).
  explicit State(const StateOptions& options);
  ~State();
  State(const State&) = delete;
  State& operator=(const State&) = delete;

  // The main thread. Run Lua code through run_file/run_string to get the limits and reports.
  lua_State* L();
  // The options the state was made with.
  const StateOptions& options() const;

  // Runs the script at `path` with the global `arg` = {[0] = path, args...}; the args are also
  // the chunk's `...`. Returns the exit code: the script's integer return value (0..255; other
  // return values count as 0), or its xg.exit code; 1 on an error (message and traceback on
  // stderr); kTimeoutExitCode on timeout.
  int run_file(const std::string& path, const std::vector<std::string>& args);
  // Runs `code` like run_file (no `arg`). `chunk_name` appears in messages as is ("name:1: ...");
  // a name starting with '@' or '=' follows Lua's convention.
  int run_string(const std::string& code, const std::string& chunk_name);
  // Interactive prompt on stdin (libedit when stdin is a terminal, plain lines otherwise, without
  // prompts): each input is first tried as an expression whose values are printed, like lua.c
  // ("=x" is short for "return x"); incomplete chunks continue on the next line; errors are
  // reported and the prompt goes on; the limits apply per input; Ctrl-C interrupts a running
  // input (twice: kills the process, for code stuck in C). On a terminal Tab completes names
  // (see completions) and help(x) documents any binding. History (terminals only) is read from
  // and written back to `history_path` (none when empty). Returns 0 at end of input, or the
  // xg.exit code.
  int repl(const std::string& history_path);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// The text help(value) prints for the value at stack index `idx` (0: help() without an argument):
// a function's signature and description, a module's or a type's (or a userdata's) summary and
// the first lines of its functions, or, for a string, whatever is called so ("xg.image.load",
// "Image:width", "xg.viz", "Image"). Anything undocumented gets a message saying so, never an
// error. The `help` global of every State prints it; the docs come from the registry filled by
// register_module / register_type (scripting/runtime.h).
std::string help_text(lua_State* L, int idx);

// Completions for the REPL's Tab key: `prefix` is the text before the cursor; its trailing name
// chain ("xg.vi", "xg.viz.he", "img:w", "pri") is looked up in the live globals without running
// any Lua code (raw reads; __index is followed only where it is a table). Returns the sorted
// candidates, each `prefix` with the chain's last part completed; a table gets a trailing "."
// ("xg.vi" -> "xg.viz."). "name:" lists the methods of a userdata or table. Empty when nothing
// matches or the chain does not lead to a table or userdata.
std::vector<std::string> completions(lua_State* L, const std::string& prefix);

// Why the sandbox of the State that owns `L` forbids `path` (for writing when `write`): the
// message "sandbox: access to 'PATH' denied (outside --out DIR)", or empty when allowed (always
// empty outside sandbox mode and for a lua_State that no State created). Does not raise, so
// bindings may call it while C++ objects are alive.
std::string sandbox_denial(lua_State* L, std::string_view path, bool write);

// Whether a script of the State that owns `L` may start processes (xg.time.busy_core,
// xg.predictor.train_ranks): not in sandbox mode unless StateOptions::allow_exec. A lua_State
// that no State created may.
bool may_start_processes(lua_State* L);

}  // namespace xg::lua
