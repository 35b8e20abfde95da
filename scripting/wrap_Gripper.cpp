// Lua type Gripper and module xg.gripper: load(name|path), list(), plus gripper:atlas(opts).
#include <cstdio>
#include <set>

#include "core/common/search_paths.h"
#include "core/gripper/atlas.h"
#include "core/gripper/check.h"
#include "core/gripper/spec_gripper.h"
#include "loader/gripper_loader.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"
#include "scripting/wrap_Atlas.h"
#include "scripting/wrap_Image.h"
#include "viz/gripper_check.h"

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
  const int j = check_int_arg(L, 2, "Gripper:width_mm", "width index", 0, kNumWidths - 1);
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

constexpr const char* kStrictKey = "xg.gripper.strict";
constexpr const char* kWarnedKey = "xg.gripper.warned";

bool strict_loading(lua_State* L) {
  lua_getfield(L, LUA_REGISTRYINDEX, kStrictKey);
  bool strict = lua_toboolean(L, -1);
  lua_pop(L, 1);
  return strict;
}

// Prints each warning once per state (commands load the same gripper several times).
void print_warnings(lua_State* L, const std::vector<std::string>& warnings) {
  lua_getfield(L, LUA_REGISTRYINDEX, kWarnedKey);
  if (!lua_istable(L, -1)) {
    lua_pop(L, 1);
    lua_newtable(L);
    lua_pushvalue(L, -1);
    lua_setfield(L, LUA_REGISTRYINDEX, kWarnedKey);
  }
  for (const auto& w : warnings) {
    lua_getfield(L, -1, w.c_str());
    bool seen = lua_toboolean(L, -1);
    lua_pop(L, 1);
    if (seen) continue;
    std::fprintf(stderr, "warning: %s\n", w.c_str());
    lua_pushboolean(L, 1);
    lua_setfield(L, -2, w.c_str());
  }
  lua_pop(L, 1);
}

GripperPtr load_with(lua_State* L, const std::string& what, GripperLoadOptions options) {
  std::string home = home_dir(L);
  GripperPtr g;
  std::vector<std::string> warnings;
  catch_except(L, [&] {
    std::string file = resolve_gripper_file(what, home);
    g = load_gripper(file, home, options, &warnings);
    return 0;
  });
  print_warnings(L, warnings);
  return g;
}

int w_gripper_load(lua_State* L) {
  std::string what = check_string_arg(L, 1);
  GripperLoadOptions options;
  options.strict = opt_field_bool(L, 2, "strict", strict_loading(L));
  options.check = opt_field_bool(L, 2, "check", true);
  push_type(L, kType, std::const_pointer_cast<Gripper>(load_with(L, what, options)));
  return 1;
}

int w_gripper_file_table(lua_State* L) {
  std::string what = check_string_arg(L, 1);
  std::string home = home_dir(L);
  return catch_except(L, [&] {
    push_gripper_file_table(resolve_gripper_file(what, home), L);
    return 1;
  });
}

int w_gripper_set_strict(lua_State* L) {
  check_arg_type(L, 1, LUA_TBOOLEAN);
  lua_pushboolean(L, lua_toboolean(L, 1));
  lua_setfield(L, LUA_REGISTRYINDEX, kStrictKey);
  return 0;
}

GripperCheckOptions check_options(lua_State* L, const Gripper& g, int idx) {
  GripperCheckOptions o;
  if (auto* u = dynamic_cast<const UrdfGripper*>(&g))
    o.declared_fingers = u->sidecar().declared_fingers;
  o.declared_fingers = opt_field_int(L, idx, "fingers", o.declared_fingers);
  o.width_tolerance = opt_field_number(L, idx, "width_tolerance", o.width_tolerance);
  o.centre_tolerance_mm = opt_field_number(L, idx, "centre_tolerance_mm", o.centre_tolerance_mm);
  return o;
}

void push_vec2(lua_State* L, const Eigen::Vector2d& v) {
  lua_createtable(L, 2, 0);
  lua_pushnumber(L, v.x());
  lua_rawseti(L, -2, 1);
  lua_pushnumber(L, v.y());
  lua_rawseti(L, -2, 2);
}

int w_Gripper_check(lua_State* L) {
  auto g = check_shared<const Gripper>(L, 1, kType);
  GripperCheckOptions o = check_options(L, *g, 2);
  GripperCheck r;
  catch_except(L, [&] {
    r = check_gripper(*g, o);
    return 0;
  });
  lua_newtable(L);
  set_int(L, "fingers", r.finger_count);
  set_int(L, "separate_pieces", r.separate_pieces);
  set_int(L, "declared_fingers", r.declared_fingers);
  lua_pushstring(L, r.gap_mode.c_str());
  lua_setfield(L, -2, "gap_mode");
  lua_createtable(L, kNumWidths, 0);
  for (int j = 0; j < kNumWidths; ++j) {
    lua_pushnumber(L, r.width_mm[size_t(j)]);
    lua_rawseti(L, -2, j + 1);
  }
  lua_setfield(L, -2, "width_mm");
  lua_createtable(L, kNumWidths, 0);
  for (int j = 0; j < kNumWidths; ++j) {
    lua_pushnumber(L, r.gap_mm[size_t(j)]);
    lua_rawseti(L, -2, j + 1);
  }
  lua_setfield(L, -2, "gap_mm");
  set_number(L, "stroke_mm", r.stroke_mm);
  set_number(L, "max_width_error_mm", r.max_width_error_mm());
  push_vec2(L, r.centre_offset_mm);
  lua_setfield(L, -2, "centre_offset_mm");
  set_number(L, "mirror_iou_x", r.mirror_iou_x);
  set_number(L, "mirror_iou_y", r.mirror_iou_y);
  lua_createtable(L, int(r.fingers.size()), 0);
  for (size_t k = 0; k < r.fingers.size(); ++k) {
    const auto& f = r.fingers[k];
    lua_newtable(L);
    push_vec2(L, f.centroid_open_mm);
    lua_setfield(L, -2, "open_mm");
    push_vec2(L, f.centroid_closed_mm);
    lua_setfield(L, -2, "closed_mm");
    push_vec2(L, f.extent_open_mm);
    lua_setfield(L, -2, "pad_mm");
    set_number(L, "area_mm2", f.area_open_mm2);
    set_number(L, "inner_open_mm", f.inner_open_mm);
    set_number(L, "inner_closed_mm", f.inner_closed_mm);
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  lua_setfield(L, -2, "finger_measures");
  lua_createtable(L, int(r.findings.size()), 0);
  for (size_t k = 0; k < r.findings.size(); ++k) {
    const auto& f = r.findings[k];
    lua_newtable(L);
    lua_pushstring(L, f.severity == CheckSeverity::kError ? "error" : "warning");
    lua_setfield(L, -2, "severity");
    lua_pushstring(L, f.field.c_str());
    lua_setfield(L, -2, "field");
    lua_pushstring(L, f.message.c_str());
    lua_setfield(L, -2, "message");
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  lua_setfield(L, -2, "findings");
  set_int(L, "errors", r.errors());
  set_int(L, "warnings", r.warnings());
  lua_pushstring(L, format_check(r).c_str());
  lua_setfield(L, -2, "report");
  return 1;
}

int w_Gripper_check_picture(lua_State* L) {
  auto g = check_shared<const Gripper>(L, 1, kType);
  GripperCheckOptions o = check_options(L, *g, 2);
  viz::GripperCheckPictureOptions po;
  po.size_px = opt_field_int(L, 2, "size_px", po.size_px);
  cv::Mat image;
  catch_except(L, [&] {
    image = viz::gripper_check_picture(*g, check_gripper(*g, o), po);
    return 0;
  });
  push_image(L, std::move(image));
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
  std::string what = check_string_arg(L, 1);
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
    {"check", w_Gripper_check,
     "gripper:check{fingers = declared, width_tolerance = 0.05, centre_tolerance_mm = 3} -> "
     "table\n"
     "Measures the fingertips at angle 0 and compares them with the declaration: fields "
     "fingers, separate_pieces, gap_mode (\"opposed\" or \"radial\"), width_mm and gap_mm (12 "
     "each, W(j) and the measured inner gap), stroke_mm, max_width_error_mm, centre_offset_mm "
     "{x, y}, mirror_iou_x, mirror_iou_y, finger_measures (open_mm, closed_mm, pad_mm, area_mm2, "
     "inner_open_mm, inner_closed_mm per finger), findings ({severity, field, message}), errors, "
     "warnings and report (the text `xgrasp gripper check` prints). fingers defaults to a "
     "sidecar's `fingers`."},
    {"check_picture", w_Gripper_check_picture,
     "gripper:check_picture{size_px = 600, fingers = declared} -> Image\n"
     "The check drawn: fingertips at open, half and closed, an arrow per finger, the grasp "
     "centre, and the findings under it."},
    {nullptr, nullptr, nullptr}};
const Function functions[] = {
    {"load", w_gripper_load,
     "xg.gripper.load(name_or_path, {strict = false, check = true}) -> Gripper\n"
     "A shipped gripper by name (assets/grippers/NAME.lua, then assets/grippers/urdf/NAME.lua) "
     "or a spec or URDF sidecar file by path; error listing the shipped names for an unknown "
     "name. The gripper is checked (gripper:check()): an error refuses it with the field named, "
     "a warning is printed to stderr once, and strict (default: xg.gripper.set_strict) refuses "
     "warnings too."},
    {"file_table", w_gripper_file_table,
     "xg.gripper.file_table(name_or_path) -> table\n"
     "The table a gripper file returns (evaluated sandboxed, as xg.gripper.load does), copied as "
     "plain data: to edit a spec and write it back (xgrasp sweep does)."},
    {"set_strict", w_gripper_set_strict,
     "xg.gripper.set_strict(on)\n"
     "Makes every later gripper load refuse check warnings as errors (what --strict does)."},
    {"list", w_gripper_list,
     "xg.gripper.list{urdf = true} -> {names}\n"
     "The shipped grippers' names: the specs, then (with urdf) the URDF sidecars."},
    {"resolve", w_gripper_resolve,
     "xg.gripper.resolve(name_or_path) -> path\n"
     "The file xg.gripper.load would read for name_or_path; error for an unknown name."},
    {nullptr, nullptr, nullptr}};

}  // namespace

GripperPtr load_gripper_checked(lua_State* L, const std::string& name_or_path) {
  GripperLoadOptions options;
  options.strict = strict_loading(L);
  return load_with(L, name_or_path, options);
}

void open_gripper(lua_State* L) {
  register_type(L, kType, methods,
                "A gripper (from a spec or a URDF): fingers, opening range and footprints.");
  register_module(L, "gripper", functions, "Shipped and user grippers.");
}

}  // namespace xg::lua
