#include "loader/gripper_loader.h"

#include <lua.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <set>

#include "core/common/error.h"
#include "core/common/search_paths.h"
#include "core/gripper/check.h"
#include "core/gripper/spec_gripper.h"
#include "core/io/atomic_file.h"
#include "loader/lua_limits.h"

namespace fs = std::filesystem;

namespace xg::lua {

namespace {

constexpr size_t kMaxBytes = 16 << 20;      // memory budget of a gripper file
constexpr int kMaxInstructions = 10000000;  // instruction budget (count hook)
constexpr double kMaxSeconds = 2.0;         // time budget, C functions' time included
constexpr int kMaxRepeat = 1000000;         // string.rep's count

// Every kBudgetHookEvery instructions: the instruction and the time budget (the RunBudget in the
// state's extra space). Time catches what the count misses, such as slow C calls (sort with a
// comparator, long concatenations) in a loop.
void budget_hook(lua_State* L, lua_Debug*) {
  RunBudget* budget = *static_cast<RunBudget**>(lua_getextraspace(L));
  if (budget->spend(kBudgetHookEvery)) luaL_error(L, "instruction budget exceeded");
  if (budget->out_of_time())
    luaL_error(L, "time budget exceeded (%d s for evaluating a gripper file)", int(kMaxSeconds));
}

// Owns a sandboxed state holding the file's table at index 1.
struct FileTable {
  MemoryCap memory{kMaxBytes};
  RunBudget budget;
  lua_State* L = nullptr;
  ~FileTable() {
    if (L) lua_close(L);
  }
};

// string.rep with the count bounded: rep('', 2^50, '') loops 2^50 times in C, where the
// instruction budget never looks.
int bounded_rep(lua_State* L) {
  const lua_Integer n = luaL_checkinteger(L, 2);
  if (n > kMaxRepeat) return luaL_error(L, "string.rep: count %I is over %d", n, kMaxRepeat);
  lua_pushvalue(L, lua_upvalueindex(1));
  lua_insert(L, 1);
  lua_call(L, lua_gettop(L) - 1, 1);
  return 1;
}

// The string functions a spec file gets, as string.* and as methods of strings: no patterns
// (find, match, gmatch, gsub backtrack in C, out of the budget's reach), rep bounded.
void restrict_strings(lua_State* L) {
  lua_getglobal(L, "string");
  const int full = lua_gettop(L);
  lua_newtable(L);
  for (const char* fn : {"byte", "char", "format", "len", "lower", "reverse", "sub", "upper"}) {
    lua_getfield(L, full, fn);
    lua_setfield(L, -2, fn);
  }
  lua_getfield(L, full, "rep");
  lua_pushcclosure(L, bounded_rep, 1);
  lua_setfield(L, -2, "rep");
  lua_pushliteral(L, "");
  lua_getmetatable(L, -1);
  lua_pushvalue(L, -3);
  lua_setfield(L, -2, "__index");
  lua_pop(L, 2);  // the metatable and ""
  lua_setglobal(L, "string");
  lua_pop(L, 1);  // the full library
}

std::unique_ptr<FileTable> evaluate(const std::string& path, const std::string& what) {
  std::string code = read_file(path, what);
  auto ft = std::make_unique<FileTable>();
  ft->L = lua_newstate(capped_alloc, &ft->memory);
  if (!ft->L) fail(what, " '", path, "': cannot create a Lua state");
  lua_State* L = ft->L;
  *static_cast<RunBudget**>(lua_getextraspace(L)) = &ft->budget;
  luaL_requiref(L, "_G", luaopen_base, 1);
  luaL_requiref(L, "math", luaopen_math, 1);
  luaL_requiref(L, "string", luaopen_string, 1);
  luaL_requiref(L, "table", luaopen_table, 1);
  lua_settop(L, 0);
  restrict_strings(L);
  // An empty environment: only the pure libraries and a few safe base functions.
  lua_newtable(L);
  for (const char* lib : {"math", "string", "table"}) {
    lua_getglobal(L, lib);
    lua_setfield(L, -2, lib);
  }
  for (const char* fn : {"ipairs", "pairs", "tonumber", "tostring", "type", "select", "error",
                         "assert", "next", "unpack"}) {
    lua_getglobal(L, fn);
    lua_setfield(L, -2, fn);
  }
  int env = lua_gettop(L);
  std::string chunk = "@" + path;
  if (luaL_loadbufferx(L, code.data(), code.size(), chunk.c_str(), "t") != LUA_OK)
    fail(what, " '", path, "': ", lua_tostring(L, -1));
  lua_pushvalue(L, env);
  lua_setupvalue(L, -2, 1);
  ft->budget.start(kMaxSeconds, kMaxInstructions);
  lua_sethook(L, budget_hook, LUA_MASKCOUNT, kBudgetHookEvery);
  if (lua_pcall(L, 0, 1, 0) != LUA_OK) {
    const char* msg = lua_tostring(L, -1);
    fail(what, " '", path, "': ", msg ? msg : "error object is not a string");
  }
  if (!lua_istable(L, -1))
    fail(what, " '", path, "': the file must return a table, got ", luaL_typename(L, -1));
  lua_replace(L, 1);
  lua_settop(L, 1);
  return ft;
}

// Reads fields of the table at the top of the stack, remembering which keys were used so unknown
// keys can be reported. `prefix` names the table in messages ("fingers[2].").
class Reader {
 public:
  Reader(lua_State* L, std::string where, std::string prefix)
      : L_(L), where_(std::move(where)), prefix_(std::move(prefix)) {}

  [[noreturn]] void bad(const std::string& key, const std::string& problem) const {
    fail(where_, prefix_, key, " ", problem);
  }
  bool has(const char* key) {
    lua_getfield(L_, -1, key);
    bool present = !lua_isnil(L_, -1);
    lua_pop(L_, 1);
    return present;
  }
  std::string string(const char* key, bool required, const std::string& fallback = "") {
    seen_.insert(key);
    lua_getfield(L_, -1, key);
    std::string v = fallback;
    if (lua_isnil(L_, -1)) {
      if (required) bad(key, "is missing");
    } else if (lua_type(L_, -1) != LUA_TSTRING) {
      bad(key, std::string("must be a string, got ") + luaL_typename(L_, -1));
    } else {
      v = lua_tostring(L_, -1);
    }
    lua_pop(L_, 1);
    return v;
  }
  double number(const char* key, bool required, double fallback = 0) {
    seen_.insert(key);
    lua_getfield(L_, -1, key);
    double v = fallback;
    if (lua_isnil(L_, -1)) {
      if (required) bad(key, "is missing");
    } else if (lua_type(L_, -1) != LUA_TNUMBER) {
      bad(key, std::string("must be a number, got ") + luaL_typename(L_, -1));
    } else {
      v = lua_tonumber(L_, -1);
      if (!std::isfinite(v)) bad(key, "must be a finite number, got " + std::to_string(v));
    }
    lua_pop(L_, 1);
    return v;
  }
  bool boolean(const char* key, bool fallback) {
    seen_.insert(key);
    lua_getfield(L_, -1, key);
    bool v = fallback;
    if (!lua_isnil(L_, -1)) {
      if (!lua_isboolean(L_, -1)) bad(key, "must be true or false");
      v = lua_toboolean(L_, -1);
    }
    lua_pop(L_, 1);
    return v;
  }
  // Numeric array {a, b, ...} of exactly n numbers.
  std::vector<double> vec(const char* key, int n, bool required, std::vector<double> fallback) {
    seen_.insert(key);
    lua_getfield(L_, -1, key);
    if (lua_isnil(L_, -1)) {
      lua_pop(L_, 1);
      if (required) bad(key, "is missing");
      return fallback;
    }
    std::vector<double> v = read_vec(key, n);
    lua_pop(L_, 1);
    return v;
  }
  // Reads the value on top of the stack as n numbers.
  std::vector<double> read_vec(const std::string& key, int n) {
    if (!lua_istable(L_, -1))
      bad(key,
          "must be a table of " + std::to_string(n) + " numbers, got " + luaL_typename(L_, -1));
    if (lua_rawlen(L_, -1) != size_t(n))
      bad(key,
          "must have " + std::to_string(n) + " numbers, got " + std::to_string(lua_rawlen(L_, -1)));
    std::vector<double> v;
    for (int k = 1; k <= n; ++k) {
      lua_rawgeti(L_, -1, k);
      if (lua_type(L_, -1) != LUA_TNUMBER) bad(key, "must contain only numbers");
      double x = lua_tonumber(L_, -1);
      if (!std::isfinite(x)) bad(key, "must contain finite numbers (found NaN or inf)");
      v.push_back(x);
      lua_pop(L_, 1);
    }
    return v;
  }
  // Pushes table field `key` (must be a table); returns false when absent.
  bool push_table(const char* key, bool required) {
    seen_.insert(key);
    lua_getfield(L_, -1, key);
    if (lua_isnil(L_, -1)) {
      lua_pop(L_, 1);
      if (required) bad(key, "is missing");
      return false;
    }
    if (!lua_istable(L_, -1))
      bad(key, std::string("must be a table, got ") + luaL_typename(L_, -1));
    return true;
  }
  void reject_unknown() {
    lua_pushnil(L_);
    while (lua_next(L_, -2) != 0) {
      lua_pop(L_, 1);
      std::string key = lua_type(L_, -1) == LUA_TSTRING
                            ? lua_tostring(L_, -1)
                            : std::string("[") + luaL_typename(L_, -1) + " key]";
      if (!seen_.count(key)) {
        lua_pop(L_, 1);
        std::string known;
        for (const auto& k : seen_) known += (known.empty() ? "" : ", ") + k;
        bad(key, "is not a known field (known: " + known + ")");
      }
    }
  }

 private:
  lua_State* L_;
  std::string where_;
  std::string prefix_;
  std::set<std::string> seen_;
};

Eigen::Vector2d v2(const std::vector<double>& v) {
  return {v[0], v[1]};
}
Eigen::Vector3d v3(const std::vector<double>& v) {
  return {v[0], v[1], v[2]};
}

}  // namespace

GripperSpec read_gripper_spec(const std::string& path) {
  const std::string where = "gripper spec '" + path + "': ";
  auto ft = evaluate(path, "gripper spec");
  lua_State* L = ft->L;
  Reader top(L, where, "");
  GripperSpec spec;
  spec.origin = path;
  spec.name = top.string("name", true);
  spec.source = top.string("source", true);
  spec.description = top.string("description", false);
  spec.w_min_mm = top.number("w_min_mm", true);
  spec.w_max_mm = top.number("w_max_mm", true);
  spec.band_mm = top.number("band_mm", true);
  if (spec.w_min_mm < 0) top.bad("w_min_mm", "must be >= 0, got " + std::to_string(spec.w_min_mm));
  if (spec.w_max_mm <= spec.w_min_mm)
    top.bad("w_max_mm", "(" + std::to_string(spec.w_max_mm) + ") must be greater than w_min_mm (" +
                            std::to_string(spec.w_min_mm) + ")");
  top.push_table("fingers", true);
  size_t n = lua_rawlen(L, -1);
  if (n == 0) top.bad("fingers", "is empty (a gripper needs at least one finger)");
  for (size_t k = 1; k <= n; ++k) {
    std::string at = "fingers[" + std::to_string(k) + "]";
    lua_rawgeti(L, -1, lua_Integer(k));
    if (!lua_istable(L, -1))
      top.bad(at, std::string("must be a table, got ") + luaL_typename(L, -1));
    Reader f(L, where, at + ".");
    FingerSpec finger;
    finger.name = f.string("name", false, "f" + std::to_string(k));
    finger.root_mm = v2(f.vec("root_mm", 2, true, {}));
    std::string law = f.string("law", false, "linear");
    if (law == "linear") {
      finger.law = ClosingLaw::kLinear;
    } else if (law == "rotary") {
      finger.law = ClosingLaw::kRotary;
      finger.pivot_mm = v2(f.vec("pivot_mm", 2, true, {}));
      finger.sweep_deg = f.number("sweep_deg", true);
    } else {
      f.bad("law", "must be \"linear\" or \"rotary\", got \"" + law + "\"");
    }
    if (finger.law == ClosingLaw::kLinear) {
      finger.close_dir = v2(f.vec("close_dir", 2, false, {0, 0}));
      if (f.has("close_dir") && finger.close_dir.norm() < 1e-9)
        f.bad("close_dir", "must be non-zero");
      finger.travel_mm = f.number("travel_mm", false, -1);
      if (f.has("travel_mm") && !(finger.travel_mm > 0))
        f.bad("travel_mm", "must be > 0, got " + std::to_string(finger.travel_mm));
    }
    bool has_pad = f.has("pad"), has_poly = f.has("pad_polygon_mm");
    if (has_pad == has_poly) f.bad("pad", "or pad_polygon_mm: give exactly one of the two");
    if (has_pad) {
      f.push_table("pad", true);
      Reader pad(L, where, at + ".pad.");
      double across = pad.number("across_mm", true), thick = pad.number("thick_mm", true);
      if (!(across > 0)) pad.bad("across_mm", "must be > 0, got " + std::to_string(across));
      if (!(thick > 0)) pad.bad("thick_mm", "must be > 0, got " + std::to_string(thick));
      pad.reject_unknown();
      lua_pop(L, 1);
      finger.pad_polygon_mm = rectangle_pad(across, thick);
    } else {
      f.push_table("pad_polygon_mm", true);
      size_t nv = lua_rawlen(L, -1);
      if (nv < 3) f.bad("pad_polygon_mm", "needs at least 3 vertices, got " + std::to_string(nv));
      for (size_t v = 1; v <= nv; ++v) {
        lua_rawgeti(L, -1, lua_Integer(v));
        finger.pad_polygon_mm.push_back(
            v2(f.read_vec("pad_polygon_mm[" + std::to_string(v) + "]", 2)));
        lua_pop(L, 1);
      }
      lua_pop(L, 1);
      if (std::abs(polygon_area(finger.pad_polygon_mm)) < 1e-3)
        f.bad("pad_polygon_mm", "has zero area (not a polygon)");
    }
    if (f.has("facing_deg")) {
      finger.facing_deg = f.number("facing_deg", true);
      finger.has_facing = true;
    } else {
      f.number("facing_deg", false);
    }
    finger.band_mm = f.number("band_mm", false, -1);
    if (f.has("band_mm") && !(finger.band_mm > 0))
      f.bad("band_mm", "must be > 0, got " + std::to_string(finger.band_mm));
    f.reject_unknown();
    lua_pop(L, 1);
    spec.fingers.push_back(std::move(finger));
  }
  // Non-array keys in fingers are mistakes too.
  lua_pushnil(L);
  while (lua_next(L, -2) != 0) {
    lua_pop(L, 1);
    if (!lua_isinteger(L, -1) || lua_tointeger(L, -1) < 1 || size_t(lua_tointeger(L, -1)) > n)
      top.bad("fingers", "must be an array of finger tables (found a non-index key)");
  }
  lua_pop(L, 1);
  top.reject_unknown();
  validate(spec);
  return spec;
}

UrdfSidecar read_urdf_sidecar(const std::string& path) {
  const std::string where = "urdf gripper '" + path + "': ";
  auto ft = evaluate(path, "urdf gripper");
  lua_State* L = ft->L;
  Reader top(L, where, "");
  UrdfSidecar sc;
  sc.origin = path;
  sc.name = top.string("name", true);
  sc.source = top.string("source", true);
  top.string("description", false);
  std::string urdf = top.string("urdf", true);
  fs::path up(urdf);
  sc.urdf_path =
      (up.is_absolute() ? up : fs::path(path).parent_path() / up).lexically_normal().string();
  if (!fs::exists(sc.urdf_path)) top.bad("urdf", "file '" + sc.urdf_path + "' does not exist");
  sc.w_min_mm = top.number("w_min_mm", true);
  sc.w_max_mm = top.number("w_max_mm", true);
  sc.band_mm = top.number("band_mm", false, 10);
  sc.approach = v3(top.vec("approach", 3, true, {}));
  sc.closing_axis = v3(top.vec("closing_axis", 3, true, {}));
  sc.centre_mm = v3(top.vec("centre_mm", 3, false, {0, 0, 0}));
  sc.use_visual = top.boolean("use_visual", false);
  const double fingers = top.number("fingers", false, 0);
  if (top.has("fingers") && !(fingers >= 2 && fingers <= 8 && fingers == std::floor(fingers)))
    top.bad("fingers", "must be a whole number from 2 to 8, got " + std::to_string(fingers));
  sc.declared_fingers = int(fingers);
  const std::string widths = top.string("widths", false, "measured");
  if (widths != "measured" && widths != "joints")
    top.bad("widths", "must be \"measured\" or \"joints\", got \"" + widths + "\"");
  sc.measured_widths = widths == "measured";
  top.push_table("joints", true);
  lua_pushnil(L);
  while (lua_next(L, -2) != 0) {
    if (lua_type(L, -2) != LUA_TSTRING) top.bad("joints", "keys must be joint names");
    std::string joint = lua_tostring(L, -2);
    if (!lua_istable(L, -1)) top.bad("joints." + joint, "must be {open = ..., closed = ...}");
    Reader r(L, where, "joints." + joint + ".");
    UrdfSidecar::Range range{r.number("open", true), r.number("closed", true)};
    r.reject_unknown();
    sc.closing_joints[joint] = range;
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  if (top.push_table("hold", false)) {
    lua_pushnil(L);
    while (lua_next(L, -2) != 0) {
      if (lua_type(L, -2) != LUA_TSTRING || lua_type(L, -1) != LUA_TNUMBER)
        top.bad("hold", "must map joint names to numbers");
      sc.held_joints[lua_tostring(L, -2)] = lua_tonumber(L, -1);
      lua_pop(L, 1);
    }
    lua_pop(L, 1);
  }
  if (top.push_table("finger_links", false)) {
    size_t n = lua_rawlen(L, -1);
    for (size_t k = 1; k <= n; ++k) {
      lua_rawgeti(L, -1, lua_Integer(k));
      if (lua_type(L, -1) != LUA_TSTRING) top.bad("finger_links", "must be a list of link names");
      sc.finger_links.push_back(lua_tostring(L, -1));
      lua_pop(L, 1);
    }
    lua_pop(L, 1);
  }
  top.reject_unknown();
  return sc;
}

std::vector<std::string> shipped_grippers(const std::string& home, bool include_urdf) {
  std::vector<std::string> names;
  for (const char* sub : {"assets/grippers", "assets/grippers/urdf"}) {
    if (!include_urdf && std::string(sub).ends_with("urdf")) continue;
    std::vector<std::string> here;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(fs::path(home) / sub, ec))
      if (e.is_regular_file() && e.path().extension() == ".lua")
        here.push_back(e.path().stem().string());
    std::sort(here.begin(), here.end());
    names.insert(names.end(), here.begin(), here.end());
  }
  return names;
}

std::string resolve_gripper_file(const std::string& name_or_path, const std::string& home) {
  if (name_or_path.empty()) fail("load_gripper: empty gripper name");
  bool looks_like_path =
      name_or_path.find('/') != std::string::npos || name_or_path.ends_with(".lua");
  if (looks_like_path) {
    if (!fs::exists(name_or_path))
      fail("load_gripper: gripper file '", name_or_path, "' does not exist");
    return name_or_path;
  }
  // $XGRASP_PATH, the user's folder, then the shipped ones (core/common/search_paths.h).
  for (const char* sub : {"grippers/", "grippers/urdf/"})
    if (std::string found = find_in_search_roots(home, sub + name_or_path + ".lua"); !found.empty())
      return found;
  std::string known, searched;
  for (const auto& n : shipped_grippers(home)) known += (known.empty() ? "" : ", ") + n;
  for (const auto& r : search_roots(home))
    searched += (searched.empty() ? "" : ", ") + r.path + "/grippers";
  fail("load_gripper: unknown gripper '", name_or_path, "' (shipped: ", known, "; searched ",
       searched, "; or pass a path to a .lua spec)");
}

GripperPtr load_gripper(const std::string& name_or_path, const std::string& home,
                        const GripperLoadOptions& options, std::vector<std::string>* warnings) {
  std::string file = resolve_gripper_file(name_or_path, home);
  // Peek: a sidecar has a `urdf` field. Evaluating twice is cheap for these small files.
  auto ft = evaluate(file, "gripper file");
  lua_getfield(ft->L, 1, "urdf");
  bool is_urdf = !lua_isnil(ft->L, -1);
  ft.reset();
  GripperPtr gripper;
  GripperCheckOptions check;
  std::string where;
  if (is_urdf) {
    UrdfSidecar sc = read_urdf_sidecar(file);
    check.declared_fingers = sc.declared_fingers;
    gripper = UrdfGripper::load(sc);
    where = "urdf gripper '" + file + "': ";
  } else {
    gripper = std::make_shared<SpecGripper>(read_gripper_spec(file));
    where = "gripper spec '" + file + "': ";
  }
  if (options.check) {
    auto found = enforce_check(check_gripper(*gripper, check), where, options.strict);
    if (warnings) warnings->insert(warnings->end(), found.begin(), found.end());
  }
  return gripper;
}

namespace {

// Copies the value at the top of `from` onto `to`: numbers, strings, booleans and tables of them
// (depth-bounded); anything else (a function) is refused naming its place.
void copy_value(lua_State* from, lua_State* to, const std::string& path, const std::string& at,
                int depth) {
  switch (lua_type(from, -1)) {
    case LUA_TNUMBER:
      if (lua_isinteger(from, -1))
        lua_pushinteger(to, lua_tointeger(from, -1));
      else
        lua_pushnumber(to, lua_tonumber(from, -1));
      return;
    case LUA_TSTRING: {
      size_t n = 0;
      const char* text = lua_tolstring(from, -1, &n);
      lua_pushlstring(to, text, n);
      return;
    }
    case LUA_TBOOLEAN:
      lua_pushboolean(to, lua_toboolean(from, -1));
      return;
    case LUA_TTABLE:
      break;
    default:
      fail("gripper file '", path, "': ", at.empty() ? "the table" : at, " is a ",
           luaL_typename(from, -1), "; only numbers, strings, booleans and tables can be copied");
  }
  if (depth > 16) fail("gripper file '", path, "': tables nested deeper than 16 at ", at);
  luaL_checkstack(to, 4, "copying a gripper file");
  lua_newtable(to);
  lua_pushnil(from);
  while (lua_next(from, -2) != 0) {
    std::string key;
    lua_pushvalue(from, -2);
    copy_value(from, to, path, at, depth + 1);  // the key
    if (lua_type(from, -1) == LUA_TSTRING)
      key = lua_tostring(from, -1);
    else
      key = "[" + std::to_string(lua_tointeger(from, -1)) + "]";
    lua_pop(from, 1);
    copy_value(from, to, path, at.empty() ? key : at + "." + key, depth + 1);  // the value
    lua_settable(to, -3);
    lua_pop(from, 1);
  }
}

}  // namespace

void push_gripper_file_table(const std::string& file, lua_State* to) {
  auto ft = evaluate(file, "gripper file");
  lua_settop(ft->L, 1);
  copy_value(ft->L, to, file, "", 0);
}

}  // namespace xg::lua
