#pragma once
// Inside the Lua state (scripting/state.h), shared by the files that build it, one job each:
//   state.cpp     creating the state and running chunks (the exit code and the error report)
//   watchdog.cpp  the watchdog hook (timeout, Ctrl-C, exit request) and the wrappers that let a
//                 stop through pcall, xpcall and coroutines (xg.exit, os.exit included)
//   errors.cpp    the message handler, the panic and warning functions
//   sandbox.cpp   the sandbox: its folders, the path gate and the gated library functions
//   stdlib.cpp    the standard libraries as scripts see them, strict globals and the xg table
//   help.cpp      help()
//   repl.cpp      Tab completion and the REPL
// Not installed; nothing outside scripting/ includes it.
#include <signal.h>
#include <lua.hpp>

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/path_gate.h"
#include "loader/lua_limits.h"
#include "scripting/state.h"

namespace xg::lua {

struct State::Impl {
  StateOptions opt;
  lua_State* L = nullptr;
  std::string home;

  // the heap cap (--max-mem-mb, with headroom for error reporting; loader/lua_limits.h)
  MemoryCap memory;

  // the current run
  bool run_active = false;
  RunBudget budget;  // --timeout
  bool timed_out = false;
  bool exit_requested = false;
  int exit_code = 0;

  bool in_repl = false;

  // warnings
  bool warn_on = true;
  bool warn_cont = false;

  // sandbox
  bool sandboxed = false;
  std::filesystem::path out_root;                    // resolved sandbox_out
  std::vector<std::filesystem::path> read_roots;     // resolved <home>/scripts, <home>/assets
  std::vector<std::filesystem::path> require_roots;  // resolved script roots
  std::string sandbox_path;  // the only package.path `require` uses in the sandbox
  // The process-wide gate (core/common/path_gate.h) while this state is sandboxed: the files
  // the bindings and the core open themselves, derived ones included, pass the same test.
  struct Policy : xg::PathPolicy {
    const Impl* owner = nullptr;
    std::string denial(std::string_view path, xg::FileAccess access) const override;
    std::string cache_dir() const override;
  } policy;
  const xg::PathPolicy* previous_policy = nullptr;
  bool policy_installed = false;

  // original C functions that the wrappers call after their checks
  lua_CFunction io_open = nullptr, io_lines = nullptr, io_input = nullptr, io_output = nullptr;
  lua_CFunction base_load = nullptr, base_loadfile = nullptr, base_xpcall = nullptr;
  lua_CFunction os_remove = nullptr, os_rename = nullptr, os_setlocale = nullptr;
  lua_CFunction searchpath = nullptr;
  lua_CFunction co_resume = nullptr, co_wrap = nullptr;

  ~Impl();

  struct Result {
    int code = 0;
    bool exited = false;      // xg.exit / os.exit ended the run
    bool incomplete = false;  // REPL: the chunk needs more input
  };
  enum JobKind { kJobFile, kJobString, kJobRepl };
  struct Job {
    JobKind kind;
    const char* source;  // path (file) or code
    size_t source_len;
    const char* chunk_name;  // string and REPL jobs
    const std::vector<std::string>* args;
    bool allow_incomplete;  // REPL: report "<eof>" syntax errors as incomplete
  };
  Result execute(const Job& job, const char* display_name);
  void begin_run();
  void end_run();
  Result finish(int status, int vidx, const char* display_name);
};

namespace detail {

using Impl = State::Impl;

// state.cpp: the Impl of the State that owns `L` (null for a lua_State no State created).
Impl* impl_of(lua_State* L);

// watchdog.cpp
extern char kExitSentinel;                           // error object of xg.exit (light userdata)
extern volatile sig_atomic_t g_interrupted;          // Ctrl-C during a REPL input
extern lua_State* volatile g_sigint_L;               // the state on_sigint stops
void set_regular_hook(lua_State* L, const Impl* s);  // the check between instructions, if any
void on_sigint(int);                                 // SIGINT handler of the REPL
void on_stop_signal(int);         // SIGTERM / SIGINT of a script run (core/common/stop.h's on_stop)
int exit_function(lua_State* L);  // xg.exit / os.exit; upvalue 1: the name in messages
int w_xpcall(lua_State* L);
int w_co_resume(lua_State* L);
int w_co_wrap(lua_State* L);

// errors.cpp
void remember_base_errors(lua_State* L);  // the base library's error and assert, before scripts
int message_handler(lua_State* L);
int on_panic(lua_State* L);
void on_warning(void* ud, const char* msg, int tocont);  // ud: the Impl

// sandbox.cpp
// Resolves the sandbox folders of `s` (options already set), refuses an --out folder that would
// give the script too much, and installs the process-wide path policy. Throws xg::Error.
void init_sandbox(Impl& s);
int w_io_open(lua_State* L);
int w_io_lines(lua_State* L);
int w_io_input(lua_State* L);
int w_io_output(lua_State* L);
int w_os_remove(lua_State* L);
int w_os_rename(lua_State* L);
int w_os_tmpname(lua_State* L);
int w_os_setlocale(lua_State* L);
int w_searchpath(lua_State* L);
int w_load(lua_State* L);
int w_loadfile(lua_State* L);
int w_dofile(lua_State* L);
int lua_searcher(lua_State* L);  // package.searchers[2]; upvalue 1: the package table

// stdlib.cpp (run protected while the state is set up)
void setup_stdlib(lua_State* L, Impl* s);
void setup_xg(lua_State* L, Impl* s);
void set_strict_globals(lua_State* L);

// help.cpp: the global `help`.
void open_help(lua_State* L);

}  // namespace detail
}  // namespace xg::lua
