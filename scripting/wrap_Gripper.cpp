// Lua type Gripper and module xg.gripper: load(name|path), list(), plus gripper:atlas(opts).
#include "core/gripper/atlas.h"
#include "core/gripper/spec_gripper.h"
#include "scripting/gripper_loader.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"
#include "scripting/wrap_Atlas.h"

namespace xg::lua {

namespace {

constexpr const char* kType = "Gripper";

const Gripper& check(lua_State* L, int idx) {
  return check_type<const Gripper>(L, idx, kType);
}

int w_Gripper_name(lua_State* L) {
  lua_pushstring(L, check(L, 1).name().c_str());
  return 1;
}
int w_Gripper_kind(lua_State* L) {
  lua_pushstring(L, check(L, 1).kind().c_str());
  return 1;
}
int w_Gripper_source(lua_State* L) {
  lua_pushstring(L, check(L, 1).source().c_str());
  return 1;
}
int w_Gripper_fingers(lua_State* L) {
  lua_pushinteger(L, check(L, 1).finger_count());
  return 1;
}
int w_Gripper_w_min_mm(lua_State* L) {
  lua_pushnumber(L, check(L, 1).w_min_m() * 1000);
  return 1;
}
int w_Gripper_w_max_mm(lua_State* L) {
  lua_pushnumber(L, check(L, 1).w_max_m() * 1000);
  return 1;
}
int w_Gripper_width_mm(lua_State* L) {
  const Gripper& g = check(L, 1);
  int j = int(luaL_checkinteger(L, 2));
  return catch_except(L, [&] {
    lua_pushnumber(L, g.width_m(j) * 1000);
    return 1;
  });
}
int w_Gripper_reach_mm(lua_State* L) {
  lua_pushnumber(L, check(L, 1).reach_m() * 1000);
  return 1;
}
int w_Gripper_hash(lua_State* L) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)check(L, 1).content_hash());
  lua_pushstring(L, buf);
  return 1;
}
int w_Gripper_atlas(lua_State* L) {
  auto g = check_shared<const Gripper>(L, 1, kType);
  AtlasOptions o;
  o.m_per_px = opt_field_number(L, 2, "res_mm", o.m_per_px * 1000) / 1000.0;
  o.supersample = opt_field_int(L, 2, "supersample", o.supersample);
  bool use_cache = opt_field_bool(L, 2, "cache", true);
  std::string dir = opt_field_string(L, 2, "cache_dir", cache_dir() + "/atlas");
  bool hit = false;
  std::shared_ptr<Atlas> atlas;
  catch_except(L, [&] {
    atlas = std::make_shared<Atlas>(use_cache ? Atlas::cached(*g, o, dir, &hit)
                                              : Atlas::compute(*g, o));
    return 0;
  });
  push_atlas(L, std::move(atlas));
  lua_pushboolean(L, hit);
  return 2;
}

int w_gripper_load(lua_State* L) {
  std::string what = luaL_checkstring(L, 1);
  std::string home = home_dir(L);
  GripperPtr g;
  catch_except(L, [&] {
    std::string file = resolve_gripper_file(what, home);
    g = load_gripper(file, home);
    return 0;
  });
  push_type(L, kType, std::const_pointer_cast<Gripper>(g));
  return 1;
}

int w_gripper_list(lua_State* L) {
  bool urdf = opt_field_bool(L, 1, "urdf", true);
  auto names = shipped_grippers(home_dir(L), urdf);
  lua_createtable(L, int(names.size()), 0);
  for (size_t k = 0; k < names.size(); ++k) {
    lua_pushstring(L, names[k].c_str());
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  return 1;
}

int w_gripper_resolve(lua_State* L) {
  std::string what = luaL_checkstring(L, 1);
  std::string home = home_dir(L);
  std::string file;
  catch_except(L, [&] {
    file = resolve_gripper_file(what, home);
    return 0;
  });
  lua_pushstring(L, file.c_str());
  return 1;
}

const Function methods[] = {
    {"name", w_Gripper_name, "gripper:name() -> string\nThe gripper's name, e.g. \"2f-v1\"."},
    {"kind", w_Gripper_kind,
     "gripper:kind() -> string\n\"spec\" (a Lua spec file) or \"urdf\" (a URDF with a sidecar)."},
    {"source", w_Gripper_source,
     "gripper:source() -> string\nWhere the gripper's numbers came from."},
    {"fingers", w_Gripper_fingers, "gripper:fingers() -> integer\nThe number of fingers."},
    {"w_min_mm", w_Gripper_w_min_mm,
     "gripper:w_min_mm() -> number\nThe smallest opening in mm (width index 0)."},
    {"w_max_mm", w_Gripper_w_max_mm,
     "gripper:w_max_mm() -> number\nThe largest opening in mm (width index 11)."},
    {"width_mm", w_Gripper_width_mm,
     "gripper:width_mm(j) -> number\n"
     "W(j) = w_min + j/11 (w_max - w_min) in mm for width index j in [0, 12); error outside."},
    {"reach_mm", w_Gripper_reach_mm,
     "gripper:reach_mm() -> number\n"
     "The radius in mm around the grasp point that holds every footprint at every opening."},
    {"hash", w_Gripper_hash,
     "gripper:hash() -> string\n"
     "16 hex digits of everything that shapes the footprints (the atlas cache key)."},
    {"atlas", w_Gripper_atlas,
     "gripper:atlas{res_mm = 1.5, supersample = 3, cache = true, cache_dir = <cache>/atlas} "
     "-> Atlas, hit\n"
     "The gripper's 864 masks and paths at res_mm mm/px; supersample (odd) is the footprint "
     "grid's refinement. With cache, read from or stored in cache_dir (default "
     "xg.cache_dir() .. \"/atlas\"); hit tells whether it came from the cache."},
    {nullptr, nullptr, nullptr}};
const Function functions[] = {
    {"load", w_gripper_load,
     "xg.gripper.load(name_or_path) -> Gripper\n"
     "A shipped gripper by name (assets/grippers/NAME.lua, then assets/grippers/urdf/NAME.lua) "
     "or a spec or URDF sidecar file by path; error listing the shipped names for an unknown "
     "name."},
    {"list", w_gripper_list,
     "xg.gripper.list{urdf = true} -> {names}\n"
     "The shipped grippers' names: the specs, then (with urdf) the URDF sidecars."},
    {"resolve", w_gripper_resolve,
     "xg.gripper.resolve(name_or_path) -> path\n"
     "The file xg.gripper.load would read for name_or_path; error for an unknown name."},
    {nullptr, nullptr, nullptr}};

}  // namespace

void open_gripper(lua_State* L) {
  register_type(L, kType, methods,
                "A gripper (from a spec or a URDF): fingers, opening range and footprints.");
  register_module(L, "gripper", functions, "Shipped and user grippers.");
}

}  // namespace xg::lua
