// The sandbox of a State (scripting/state.h, docs/sandbox.md): its folders, the path gate, the
// library functions that pass through it (io, os, package, load, loadfile, dofile, require) and
// the checks the bindings call.
#include <unistd.h>
#include <lua.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "core/common/error.h"
#include "core/common/path_gate.h"
#include "core/common/search_paths.h"
#include "scripting/runtime.h"
#include "scripting/state_impl.h"

namespace xg::lua {

namespace fs = std::filesystem;

namespace detail {
namespace {

std::string denial_message(const Impl& s, std::string_view path) {
  std::string shown;
  for (char c : path) shown += c == '\0' ? std::string("\\0") : std::string(1, c);
  return "sandbox: access to '" + shown + "' denied (outside --out " + s.opt.sandbox_out + ")";
}

enum class Access { kRead, kWrite, kRequire };

std::string denial(const Impl& s, std::string_view path, Access access) {
  if (!s.sandboxed) return {};
  // a NUL byte would make the checked path differ from the opened one
  if (path.find('\0') != std::string_view::npos) return denial_message(s, path);
  fs::path resolved;
  if (xg::real_path(path, &resolved)) {
    if (xg::path_is_under(resolved, s.out_root)) return {};
    if (access != Access::kWrite)
      for (const auto& root : s.read_roots)
        if (xg::path_is_under(resolved, root)) return {};
    if (access == Access::kRequire)
      for (const auto& root : s.require_roots)
        if (xg::path_is_under(resolved, root)) return {};
  }
  return denial_message(s, path);
}

}  // namespace
}  // namespace detail

std::string State::Impl::Policy::denial(std::string_view path, xg::FileAccess access) const {
  return detail::denial(
      *owner, path,
      access == xg::FileAccess::kWrite ? detail::Access::kWrite : detail::Access::kRead);
}

std::string State::Impl::Policy::cache_dir() const {
  return (owner->out_root / ".xgrasp-cache").string();
}

namespace detail {
namespace {

// Pushes "where: fname: sandbox: ..." and returns true when the string at `idx` is a denied
// path. Leaves the stack unchanged otherwise.
bool push_denial(lua_State* L, Impl* s, int idx, Access access, const char* fname) {
  size_t len = 0;
  const char* p = lua_tolstring(L, idx, &len);
  if (!p) return false;
  std::string why = denial(*s, std::string_view(p, len), access);
  if (why.empty()) return false;
  luaL_where(L, 1);
  lua_pushfstring(L, "%s: ", fname);
  lua_pushlstring(L, why.data(), why.size());
  lua_concat(L, 3);
  return true;
}

// Raises when the string at `idx` is a denied path.
void gate(lua_State* L, Impl* s, int idx, Access access, const char* fname) {
  if (push_denial(L, s, idx, access, fname)) lua_error(L);
}

void gate(lua_State* L, Impl* s, int idx, bool write, const char* fname) {
  gate(L, s, idx, write ? Access::kWrite : Access::kRead, fname);
}

bool is_path_arg(lua_State* L, int idx) {
  int t = lua_type(L, idx);
  return t == LUA_TSTRING || t == LUA_TNUMBER;
}

}  // namespace

int w_io_open(lua_State* L) {
  Impl* s = impl_of(L);
  luaL_checkstring(L, 1);
  const char* mode = luaL_optstring(L, 2, "r");
  gate(L, s, 1, std::strpbrk(mode, "wa+") != nullptr, "io.open");
  return s->io_open(L);
}

int w_io_lines(lua_State* L) {
  Impl* s = impl_of(L);
  if (is_path_arg(L, 1)) gate(L, s, 1, false, "io.lines");
  return s->io_lines(L);
}

int w_io_input(lua_State* L) {
  Impl* s = impl_of(L);
  if (is_path_arg(L, 1)) gate(L, s, 1, false, "io.input");
  return s->io_input(L);
}

int w_io_output(lua_State* L) {
  Impl* s = impl_of(L);
  if (is_path_arg(L, 1)) gate(L, s, 1, true, "io.output");
  return s->io_output(L);
}

int w_os_remove(lua_State* L) {
  Impl* s = impl_of(L);
  luaL_checkstring(L, 1);
  gate(L, s, 1, true, "os.remove");
  return s->os_remove(L);
}

int w_os_rename(lua_State* L) {
  Impl* s = impl_of(L);
  luaL_checkstring(L, 1);
  luaL_checkstring(L, 2);
  gate(L, s, 1, true, "os.rename");
  gate(L, s, 2, true, "os.rename");
  return s->os_rename(L);
}

// Sandbox os.tmpname: creates the file under the out folder.
int w_os_tmpname(lua_State* L) {
  Impl* s = impl_of(L);
  char buf[4096];
  int n = std::snprintf(buf, sizeof buf, "%s/lua_XXXXXX", s->out_root.c_str());
  int fd = n > 0 && static_cast<size_t>(n) < sizeof buf ? mkstemp(buf) : -1;
  if (fd == -1)
    return luaL_error(L, "os.tmpname: cannot create a temporary file under '%s'",
                      s->out_root.c_str());
  close(fd);
  lua_pushstring(L, buf);
  return 1;
}

int w_os_setlocale(lua_State* L) {
  Impl* s = impl_of(L);
  if (!lua_isnoneornil(L, 1))
    return luaL_error(L, "os.setlocale: changing the locale to '%s' is disabled in --sandbox mode",
                      luaL_tolstring(L, 1, nullptr));
  return s->os_setlocale(L);
}

int w_searchpath(lua_State* L) {
  Impl* s = impl_of(L);
  int n = s->searchpath(L);
  int first = lua_gettop(L) - n + 1;
  if (n >= 1 && lua_type(L, first) == LUA_TSTRING) gate(L, s, first, false, "package.searchpath");
  return n;
}

namespace {

// Forces text mode: argument `idx` is the mode of load/loadfile.
void force_text_mode(lua_State* L, int idx, const char* fname) {
  const char* mode = luaL_optstring(L, idx, "bt");
  if (!std::strchr(mode, 't'))
    luaL_error(L, "%s: binary chunks are disabled (mode '%s')", fname, mode);
  if (lua_gettop(L) < idx) lua_settop(L, idx);
  lua_pushliteral(L, "t");
  lua_replace(L, idx);
}

}  // namespace

int w_load(lua_State* L) {
  Impl* s = impl_of(L);
  force_text_mode(L, 3, "load");
  return s->base_load(L);
}

int w_loadfile(lua_State* L) {
  Impl* s = impl_of(L);
  if (is_path_arg(L, 1)) gate(L, s, 1, false, "loadfile");
  force_text_mode(L, 2, "loadfile");
  return s->base_loadfile(L);
}

namespace {

int dofile_cont(lua_State* L, int, lua_KContext) {
  return lua_gettop(L) - 1;
}

}  // namespace

int w_dofile(lua_State* L) {
  Impl* s = impl_of(L);
  const char* fname = luaL_optstring(L, 1, nullptr);
  lua_settop(L, 1);
  if (fname) gate(L, s, 1, false, "dofile");
  if (luaL_loadfilex(L, fname, "t") != LUA_OK) return lua_error(L);
  lua_callk(L, 0, LUA_MULTRET, 0, dofile_cont);
  return dofile_cont(L, 0, 0);
}

// package.searchers[2]: Lua modules, text only; in the sandbox only under the script roots.
int lua_searcher(lua_State* L) {
  Impl* s = impl_of(L);
  luaL_checkstring(L, 1);
  lua_settop(L, 1);
  lua_pushcfunction(L, s->searchpath);
  lua_pushvalue(L, 1);
  if (s->sandboxed) {
    lua_pushstring(L, s->sandbox_path.c_str());
  } else {
    lua_getfield(L, lua_upvalueindex(1), "path");
    if (lua_type(L, -1) != LUA_TSTRING) return luaL_error(L, "'package.path' must be a string");
  }
  lua_call(L, 2, 2);
  if (lua_isnil(L, -2)) return 1;  // the "no file ..." list
  lua_pop(L, 1);
  gate(L, s, 2, Access::kRequire, "require");
  const char* filename = lua_tostring(L, 2);
  if (luaL_loadfilex(L, filename, "t") != LUA_OK)
    return luaL_error(L, "error loading module '%s' from file '%s':\n\t%s", lua_tostring(L, 1),
                      filename, lua_tostring(L, -1));
  lua_pushvalue(L, 2);
  return 2;
}

namespace {

// Refuses a sandbox folder that would give the script too much: a filesystem root or a folder
// right below one (/, /tmp, /home), the user's home folder, or a folder holding or inside the
// read-only trees (the script could then rewrite xgrasp's own scripts).
void check_sandbox_root(const Impl& s, const std::string& given) {
  const fs::path& out = s.out_root;
  size_t depth = 0;
  for (const auto& part : out)
    if (!part.empty() && part != "/") ++depth;
  if (depth < 2)
    fail("State: --out '", given,
         "' with --sandbox is a filesystem root or a folder right below "
         "one (",
         out.string(), "); give the script a folder of its own");
  if (const char* home = std::getenv("HOME"); home && *home) {
    fs::path h;
    if (xg::real_path(home, &h) && h == out)
      fail("State: --out '", given,
           "' with --sandbox is your home folder; give the script a "
           "folder of its own");
  }
  for (const auto& root : s.read_roots)
    if (xg::path_is_under(root, out) || xg::path_is_under(out, root))
      fail("State: --out '", given, "' with --sandbox overlaps xgrasp's read-only folder '",
           root.string(), "'; give the script a folder of its own");
}

}  // namespace

void init_sandbox(Impl& s) {
  s.sandboxed = true;
  std::error_code ec;
  fs::create_directories(s.opt.sandbox_out, ec);
  if (ec) fail("State: cannot create --out directory '", s.opt.sandbox_out, "': ", ec.message());
  if (!xg::real_path(s.opt.sandbox_out, &s.out_root))
    fail("State: cannot resolve --out directory '", s.opt.sandbox_out, "'");
  // The URDF models that the shipped sidecars name lie beside the source tree, in shared/, or
  // in the install's share/xgrasp/grippers-urdf; grippers and models by name also come from
  // $XGRASP_PATH and the user's folder (core/common/search_paths.h): all read-only.
  std::vector<std::string> readable = {s.home + "/scripts", s.home + "/assets",
                                       s.home + "/../shared/grippers-urdf",
                                       s.home + "/grippers-urdf"};
  for (const auto& root : xg::search_roots(s.home)) readable.push_back(root.path);
  for (const auto& r : readable) {
    fs::path p;
    if (fs::is_directory(r, ec) && xg::real_path(r, &p)) s.read_roots.push_back(p);
  }
  check_sandbox_root(s, s.opt.sandbox_out);
  for (const auto& r : s.opt.script_roots) {
    fs::path p;
    if (xg::real_path(r, &p)) s.require_roots.push_back(p);
  }
  s.policy.owner = &s;
  s.previous_policy = xg::set_path_policy(&s.policy);
  s.policy_installed = true;
}

}  // namespace detail

std::string sandbox_denial(lua_State* L, std::string_view path, bool write) {
  using detail::Access;
  const detail::Impl* s = detail::impl_of(L);
  return s ? detail::denial(*s, path, write ? Access::kWrite : Access::kRead) : std::string();
}

void check_path_allowed(lua_State* L, const std::string& path, bool write) {
  bool denied = false;
  {
    std::string why = sandbox_denial(L, path, write);
    if (!why.empty()) {
      denied = true;
      luaL_where(L, 1);
      lua_pushlstring(L, why.data(), why.size());
      lua_concat(L, 2);
    }
  }
  if (denied) lua_error(L);
}

bool may_start_processes(lua_State* L) {
  const detail::Impl* s = detail::impl_of(L);
  return !s || s->opt.sandbox_out.empty() || s->opt.allow_exec;
}

}  // namespace xg::lua
