// The REPL of a State (scripting/state.h, State::repl) and its Tab completion (completions).
#include <editline/readline.h>
#include <signal.h>
#include <unistd.h>
#include <lua.hpp>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "core/common/build_info.h"
#include "scripting/state_impl.h"

namespace xg::lua {

using detail::Impl;

// ---------------------------------------------------------------------------------------------
// Tab completion.

namespace {

bool is_name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
}

bool is_identifier(const char* s) {
  if (!*s || std::isdigit(static_cast<unsigned char>(*s))) return false;
  for (; *s; ++s)
    if (!is_name_char(*s)) return false;
  return true;
}

struct CompletionQuery {
  const std::vector<std::string>* path;  // names to follow from the globals
  bool methods;                          // "a:b": functions of the value and its __index
  const char* partial;                   // what the candidates start with
};

// Replaces the value at the top with its field `key`, read raw and through __index tables
// (never through __index functions or other metamethods). False (and the value popped) when
// there is none.
bool raw_field(lua_State* L, const char* key) {
  for (int depth = 0; depth < 8; ++depth) {
    int v = lua_gettop(L);
    if (lua_type(L, v) == LUA_TTABLE) {
      lua_pushstring(L, key);
      if (lua_rawget(L, v) != LUA_TNIL) {
        lua_remove(L, v);
        return true;
      }
      lua_pop(L, 1);
    } else if (lua_type(L, v) != LUA_TUSERDATA) {
      lua_pop(L, 1);
      return false;
    }
    if (!lua_getmetatable(L, v)) {
      lua_pop(L, 1);
      return false;
    }
    lua_pushliteral(L, "__index");
    lua_rawget(L, -2);
    lua_remove(L, -2);
    lua_remove(L, v);
  }
  lua_pop(L, 1);
  return false;
}

// Adds to the table at `out` the identifier keys of the table at `t` that start with `partial`:
// out[key] = whether the value is a table. Only function values when `functions_only`.
void add_keys(lua_State* L, int t, int out, const char* partial, bool functions_only) {
  size_t n = std::strlen(partial);
  lua_pushnil(L);
  while (lua_next(L, t)) {
    if (lua_type(L, -2) == LUA_TSTRING) {
      const char* key = lua_tostring(L, -2);
      bool wanted = std::strncmp(key, partial, n) == 0 && is_identifier(key) &&
                    (!functions_only || lua_type(L, -1) == LUA_TFUNCTION);
      if (wanted) {
        lua_pushvalue(L, -2);
        lua_rawget(L, out);
        bool known = !lua_isnil(L, -1);
        lua_pop(L, 1);
        if (!known) {
          bool table = lua_type(L, -1) == LUA_TTABLE;
          lua_pushvalue(L, -2);
          lua_pushboolean(L, table);
          lua_rawset(L, out);
        }
      }
    }
    lua_pop(L, 1);
  }
}

// Protected: pushes {[candidate key] = is_table} for the query (light userdata at 1).
int completion_keys(lua_State* L) {
  const auto* q = static_cast<const CompletionQuery*>(lua_touserdata(L, 1));
  luaL_checkstack(L, 40, "completion");
  lua_newtable(L);
  int out = lua_gettop(L);
  lua_pushglobaltable(L);
  for (const std::string& name : *q->path)
    if (!raw_field(L, name.c_str())) return 1;
  int v = lua_gettop(L);
  if (lua_type(L, v) == LUA_TTABLE) add_keys(L, v, out, q->partial, q->methods);
  // the __index chain of tables and userdata (an object's methods)
  lua_pushvalue(L, v);
  for (int depth = 0; depth < 8; ++depth) {
    int t = lua_gettop(L);
    if (!lua_istable(L, t) && lua_type(L, t) != LUA_TUSERDATA) break;
    if (!lua_getmetatable(L, t)) break;
    lua_pushliteral(L, "__index");
    lua_rawget(L, -2);
    if (!lua_istable(L, -1)) break;
    add_keys(L, lua_gettop(L), out, q->partial, q->methods);
  }
  lua_settop(L, out);
  return 1;
}

}  // namespace

std::vector<std::string> completions(lua_State* L, const std::string& prefix) {
  // the trailing chain of names and separators
  size_t start = prefix.size();
  while (start > 0 &&
         (is_name_char(prefix[start - 1]) || prefix[start - 1] == '.' || prefix[start - 1] == ':'))
    --start;
  const std::string head = prefix.substr(0, start), chain = prefix.substr(start);
  if (!head.empty() && (head.back() == '"' || head.back() == '\'')) return {};  // in a string
  size_t last = chain.find_last_of(".:");
  std::vector<std::string> path;
  bool methods = false;
  std::string partial = chain;
  if (last != std::string::npos) {
    methods = chain[last] == ':';
    partial = chain.substr(last + 1);
    std::string before = chain.substr(0, last);
    size_t pos = 0;
    for (;;) {
      size_t dot = before.find('.', pos);
      std::string name =
          before.substr(pos, dot == std::string::npos ? std::string::npos : dot - pos);
      if (!is_identifier(name.c_str())) return {};  // "a..b", "1.5", "a:b.c"
      path.push_back(name);
      if (dot == std::string::npos) break;
      pos = dot + 1;
    }
  }
  if (!partial.empty() && std::isdigit(static_cast<unsigned char>(partial[0]))) return {};
  CompletionQuery q{&path, methods, partial.c_str()};
  std::vector<std::string> out;
  int top = lua_gettop(L);
  if (!lua_checkstack(L, 8)) return out;
  lua_pushcfunction(L, completion_keys);
  lua_pushlightuserdata(L, &q);
  if (lua_pcall(L, 1, 1, 0) == LUA_OK && lua_istable(L, -1)) {
    const std::string base = head + chain.substr(0, chain.size() - partial.size());
    lua_pushnil(L);
    while (lua_next(L, -2)) {
      out.push_back(base + lua_tostring(L, -2) + (lua_toboolean(L, -1) ? "." : ""));
      lua_pop(L, 1);
    }
  }
  lua_settop(L, top);
  std::sort(out.begin(), out.end());
  return out;
}

namespace {

// libedit's completion hook: the word before the cursor (names, '.' and ':' are not word breaks)
// against the REPL's state.
lua_State* g_complete_L = nullptr;
std::vector<std::string> g_matches;
size_t g_next_match = 0;
char kWordBreaks[] = " \t\n\"\\'`@$><=;|&{(,)}[]+-*/%^~#";

char* next_match(const char* text, int state) {
  if (state == 0) {
    g_matches = g_complete_L ? completions(g_complete_L, text) : std::vector<std::string>();
    g_next_match = 0;
  }
  if (g_next_match >= g_matches.size()) return nullptr;
  return strdup(g_matches[g_next_match++].c_str());
}

char** complete_hook(const char* text, int, int) {
  rl_attempted_completion_over = 1;  // no file-name completion
  rl_completion_append_character = '\0';
  return rl_completion_matches(text, next_match);
}

}  // namespace

namespace {

bool read_line(bool tty, const char* prompt, std::string* out) {
  if (tty) {
    char* line = readline(prompt);
    if (!line) return false;
    *out = line;
    std::free(line);
    return true;
  }
  char* buf = nullptr;
  size_t cap = 0;
  ssize_t n = getline(&buf, &cap, stdin);
  if (n >= 0) {
    out->assign(buf, static_cast<size_t>(n));
    while (!out->empty() && (out->back() == '\n' || out->back() == '\r')) out->pop_back();
  }
  std::free(buf);
  return n >= 0;
}

}  // namespace

int State::repl(const std::string& history_path) {
  Impl& s = *impl_;
  bool tty = isatty(STDIN_FILENO) != 0;
  if (tty) {
    g_complete_L = s.L;
    rl_attempted_completion_function = complete_hook;
    rl_basic_word_break_characters = kWordBreaks;
    rl_completer_word_break_characters = kWordBreaks;
    using_history();
    stifle_history(1000);
    if (!history_path.empty()) read_history(history_path.c_str());
    std::printf(
        "xgrasp %s (%s) with the xg bindings; help() documents them, Tab completes, Ctrl-D exits\n",
        xg::build::kVersion, LUA_RELEASE);
  }
  int exit_code = 0;
  std::string chunk;
  s.in_repl = true;  // threads made from here on carry the Ctrl-C check
  for (;;) {
    std::string line;
    bool got = read_line(tty, chunk.empty() ? "> " : ">> ", &line);
    if (!got && chunk.empty()) {
      if (tty) std::fputc('\n', stdout);
      break;
    }
    if (got) {
      if (chunk.empty() && !line.empty() && line[0] == '=') line = "return " + line.substr(1);
      chunk = chunk.empty() ? line : chunk + "\n" + line;
    }
    Impl::Job job{Impl::kJobRepl, chunk.data(), chunk.size(), "=stdin", nullptr, got};
    struct sigaction action = {}, previous = {};
    action.sa_handler = detail::on_sigint;
    sigemptyset(&action.sa_mask);
    detail::g_sigint_L = s.L;
    sigaction(SIGINT, &action, &previous);
    Impl::Result r = s.execute(job, "stdin");
    sigaction(SIGINT, &previous, nullptr);
    detail::g_sigint_L = nullptr;
    std::fflush(stdout);
    if (r.incomplete) continue;
    if (tty && !chunk.empty()) add_history(chunk.c_str());
    chunk.clear();
    if (r.exited) {
      exit_code = r.code;
      break;
    }
    if (!got) break;
  }
  s.in_repl = false;
  g_complete_L = nullptr;
  if (tty && !history_path.empty()) write_history(history_path.c_str());
  return exit_code;
}

}  // namespace xg::lua
