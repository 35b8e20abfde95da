#include "scripting/state.h"

#include <cstdio>
#include <cstring>

#include "core/common/build_info.h"
#include "core/common/error.h"
#include "core/common/stop.h"
#include "scripting/state_impl.h"

// The state is built in several files, one job each (scripting/state_impl.h); this one creates
// it and runs chunks.
//
// A note on C++ and longjmp: Lua raises errors with longjmp, which skips C++ destructors. Every
// lua_CFunction of the state raises only while no object with a destructor is alive (strings are
// pushed onto the Lua stack first), or, at worst, leaks a string when an allocation fails.

namespace xg::lua {

using detail::Impl;
using detail::impl_of;

namespace {

char kStateKey;  // registry[&kStateKey] = State::Impl* (light userdata)

constexpr size_t kHeadroom = 1u << 20;  // extra bytes for error reporting past the memory cap
constexpr int kIncomplete = -1;         // REPL job status: the chunk needs more lines

}  // namespace

Impl* detail::impl_of(lua_State* L) {
  lua_rawgetp(L, LUA_REGISTRYINDEX, &kStateKey);
  auto* s = static_cast<Impl*>(lua_touserdata(L, -1));
  lua_pop(L, 1);
  return s;
}

State::Impl::~Impl() {
  if (policy_installed) xg::set_path_policy(previous_policy);
  if (L) {
    lua_sethook(L, nullptr, 0, 0);
    lua_close(L);
  }
}

namespace {

// Opens the libraries (stdlib.cpp) and the xg table; strict globals last, so that the libraries
// may define theirs. Runs protected, the Impl at index 1.
int setup(lua_State* L) {
  auto* s = static_cast<Impl*>(lua_touserdata(L, 1));
  lua_pushlightuserdata(L, s);
  lua_rawsetp(L, LUA_REGISTRYINDEX, &kStateKey);
  luaL_openlibs(L);
  detail::remember_base_errors(L);
  detail::setup_stdlib(L, s);
  detail::setup_xg(L, s);
  detail::set_strict_globals(L);
  detail::set_regular_hook(L, s);
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Running chunks.

// REPL: runs the chunk and prints its results, tab-separated.
int repl_body(lua_State* L) {
  lua_call(L, lua_gettop(L) - 1, LUA_MULTRET);
  int n = lua_gettop(L);
  if (n == 0) return 0;
  luaL_checkstack(L, LUA_MINSTACK, "too many results to print");
  for (int i = 1; i <= n; ++i) {
    size_t len = 0;
    const char* str = luaL_tolstring(L, i, &len);
    if (i > 1) std::fputc('\t', stdout);
    std::fwrite(str, 1, len, stdout);
    lua_pop(L, 1);
  }
  std::fputc('\n', stdout);
  std::fflush(stdout);
  return 0;
}

bool ends_with_eof(lua_State* L, int idx) {
  size_t len = 0;
  const char* msg = lua_tolstring(L, idx, &len);
  constexpr size_t kMarkLen = sizeof("<eof>") - 1;
  return msg && len >= kMarkLen && std::strcmp(msg + len - kMarkLen, "<eof>") == 0;
}

// Protected body of every run. Returns (status, value): the chunk's first result, the error
// object, or nil. Loads, sets `arg`, and calls the chunk under the message handler.
int run_job(lua_State* L) {
  const auto* job = static_cast<const Impl::Job*>(lua_touserdata(L, 1));
  lua_settop(L, 0);
  lua_pushcfunction(L, detail::message_handler);  // 1
  // compiling may use the headroom past the memory cap, so that a full state can still run
  // `big = nil`; the chunk itself runs under the cap
  Impl* s = impl_of(L);
  s->memory.use_headroom = true;
  int status;
  if (job->kind == Impl::kJobFile) {
    status = luaL_loadfilex(L, job->source, "t");
  } else if (job->kind == Impl::kJobString) {
    status = luaL_loadbufferx(L, job->source, job->source_len, job->chunk_name, "t");
  } else {
    // an expression first, like lua.c, then a statement
    lua_pushliteral(L, "return ");
    lua_pushlstring(L, job->source, job->source_len);
    lua_concat(L, 2);
    size_t n = 0;
    const char* code = lua_tolstring(L, -1, &n);
    status = luaL_loadbufferx(L, code, n, job->chunk_name, "t");
    lua_remove(L, -2);
    if (status != LUA_OK) {
      lua_pop(L, 1);
      status = luaL_loadbufferx(L, job->source, job->source_len, job->chunk_name, "t");
      if (status == LUA_ERRSYNTAX && job->allow_incomplete && ends_with_eof(L, -1)) {
        lua_pop(L, 1);
        lua_pushinteger(L, kIncomplete);
        lua_pushnil(L);
        return 2;
      }
    }
  }
  if (status != LUA_OK) {
    lua_pushinteger(L, status);
    lua_insert(L, -2);
    return 2;
  }
  s->memory.use_headroom = false;
  int nargs = 0;
  int nresults = 1;
  if (job->kind == Impl::kJobFile) {
    const auto& args = *job->args;
    luaL_checkstack(L, static_cast<int>(args.size()) + 4, "too many script arguments");
    lua_createtable(L, static_cast<int>(args.size()), 1);
    lua_pushstring(L, job->source);
    lua_rawseti(L, -2, 0);
    for (size_t i = 0; i < args.size(); ++i) {
      lua_pushlstring(L, args[i].data(), args[i].size());
      lua_rawseti(L, -2, static_cast<lua_Integer>(i + 1));
    }
    lua_pushglobaltable(L);
    lua_pushliteral(L, "arg");
    lua_pushvalue(L, -3);
    lua_rawset(L, -3);
    lua_pop(L, 2);
    for (const auto& a : args) lua_pushlstring(L, a.data(), a.size());
    nargs = static_cast<int>(args.size());
  } else if (job->kind == Impl::kJobRepl) {
    lua_pushcfunction(L, repl_body);
    lua_insert(L, -2);
    nargs = 1;
    nresults = 0;
  }
  status = lua_pcall(L, nargs, nresults, 1);
  if (status == LUA_OK && nresults == 0) lua_pushnil(L);
  lua_pushinteger(L, status);
  lua_insert(L, -2);
  return 2;
}

std::string format_seconds(double s) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.14g", s);
  return buf;
}

}  // namespace

void State::Impl::begin_run() {
  run_active = true;
  timed_out = false;
  exit_requested = false;
  exit_code = 0;
  memory.refused = 0;
  memory.use_headroom = false;
  detail::g_interrupted = 0;
  budget.start(opt.timeout_s);
  detail::set_regular_hook(L, this);
}

void State::Impl::end_run() {
  run_active = false;
  budget.stop();
  exit_requested = false;
  memory.use_headroom = false;
  detail::g_interrupted = 0;
  detail::set_regular_hook(L, this);
}

State::Impl::Result State::Impl::execute(const Job& job, const char* display_name) {
  int base = lua_gettop(L);
  begin_run();
  lua_pushcfunction(L, run_job);
  lua_pushlightuserdata(L, const_cast<Job*>(&job));
  int outer = lua_pcall(L, 1, 2, 0);
  int status = outer != LUA_OK ? outer : static_cast<int>(lua_tointeger(L, -2));
  Result r = finish(status, lua_gettop(L), display_name);
  lua_settop(L, base);
  end_run();
  return r;
}

// Turns the outcome of a run into an exit code and reports errors. Allocates nothing in Lua:
// the state may be at its memory cap.
State::Impl::Result State::Impl::finish(int status, int vidx, const char* name) {
  Result r;
  memory.use_headroom = true;
  if (status == kIncomplete) {
    r.incomplete = true;
    return r;
  }
  if (exit_requested) {
    r.exited = true;
    r.code = exit_code;
    return r;
  }
  const char* msg = lua_type(L, vidx) == LUA_TSTRING ? lua_tostring(L, vidx) : nullptr;
  if (timed_out) {
    std::fflush(stdout);
    if (status != LUA_OK && msg && std::strstr(msg, "timeout: script exceeded"))
      std::fprintf(stderr, "%s\n", msg);
    else
      std::fprintf(stderr, "%s: timeout: script exceeded --timeout %s s\n", name,
                   format_seconds(opt.timeout_s).c_str());
    r.code = kTimeoutExitCode;
    return r;
  }
  if (status == LUA_OK) {
    if (lua_type(L, vidx) != LUA_TNUMBER) return r;
    int is_int = 0;
    lua_Integer c = lua_tointegerx(L, vidx, &is_int);
    if (is_int && c >= 0 && c <= 255) {
      r.code = static_cast<int>(c);
    } else {
      std::fprintf(stderr, "%s: returned exit code %s is not an integer in [0, 255]\n", name,
                   format_seconds(lua_tonumber(L, vidx)).c_str());
      r.code = 1;
    }
    return r;
  }
  r.code = 1;
  std::fflush(stdout);                                        // the script's output first
  if (const int sig = xg::stop_signal()) r.code = 128 + sig;  // as the shell reports a signal
  if (status == LUA_ERRMEM && memory.limit) {
    std::fprintf(stderr, "%s: not enough memory (the script exceeded --max-mem-mb %zu)\n", name,
                 opt.max_mem_mb);
    return r;
  }
  bool out_of_memory = msg && std::strstr(msg, "not enough memory");
  if (status == LUA_ERRMEM || status == LUA_ERRERR)
    std::fprintf(stderr, "%s: %s\n", name, msg ? msg : "error");
  else if (msg)
    std::fprintf(stderr, "%s\n", msg);
  else
    std::fprintf(stderr, "%s: (error object is a %s value)\n", name, luaL_typename(L, vidx));
  if (out_of_memory && memory.limit)
    std::fprintf(stderr, "%s: the script exceeded --max-mem-mb %zu\n", name, opt.max_mem_mb);
  return r;
}

State::State(const StateOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.opt = options;
  s.home = options.home.empty() ? std::string(xg::build::kSourceRoot) : options.home;
  if (!options.sandbox_out.empty()) detail::init_sandbox(s);
  s.memory.headroom = kHeadroom;
  s.L = lua_newstate(capped_alloc, &s.memory);
  if (!s.L) fail("State: cannot create a Lua state (out of memory)");
  lua_atpanic(s.L, detail::on_panic);
  lua_setwarnf(s.L, detail::on_warning, &s);
  lua_pushcfunction(s.L, setup);
  lua_pushlightuserdata(s.L, &s);
  if (lua_pcall(s.L, 1, 0, 0) != LUA_OK) {
    const char* m = lua_tostring(s.L, -1);
    std::string message = m ? m : "(error object is not a string)";
    lua_close(s.L);
    s.L = nullptr;
    fail("State: setup failed: ", message);
  }
  lua_settop(s.L, 0);
  s.memory.limit = mib_to_bytes(options.max_mem_mb);
}

State::~State() = default;

lua_State* State::L() {
  return impl_->L;
}

const StateOptions& State::options() const {
  return impl_->opt;
}

int State::run_file(const std::string& path, const std::vector<std::string>& args) {
  Impl::Job job{Impl::kJobFile, path.c_str(), path.size(), nullptr, &args, false};
  // SIGTERM and SIGINT stop the script at its next instruction (the C++ call running finishes,
  // or stops itself at its own safe point) instead of ending the process mid-write.
  const bool stops = xg::install_stop_signals(detail::on_stop_signal);
  if (stops) detail::g_sigint_L = impl_->L;
  const int code = impl_->execute(job, path.c_str()).code;
  if (stops) {
    detail::g_sigint_L = nullptr;
    xg::remove_stop_signals();
  }
  return code;
}

int State::run_string(const std::string& code, const std::string& chunk_name) {
  bool lua_style = !chunk_name.empty() && (chunk_name[0] == '@' || chunk_name[0] == '=');
  std::string name = lua_style ? chunk_name : "=" + chunk_name;
  Impl::Job job{Impl::kJobString, code.data(), code.size(), name.c_str(), nullptr, false};
  return impl_->execute(job, name.c_str() + 1).code;
}

}  // namespace xg::lua
