// Lua type Atlas (the 864 masks and paths of one gripper) and module xg.atlas.
#include "scripting/wrap_Atlas.h"

#include <cmath>

#include "core/common/search_paths.h"
#include "core/gripper/gripper.h"
#include "core/io/image_io.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"
#include "scripting/wrap_Image.h"
#include "viz/atlas_sheet.h"

namespace xg::lua {

namespace {

const Atlas& check(lua_State* L, int idx) {
  return check_type<const Atlas>(L, idx, kAtlasType);
}

// Reads (i, j) at stack positions idx, idx + 1 and checks the range.
std::pair<int, int> check_action(lua_State* L, int idx, const char* fn) {
  const std::string who = std::string("Atlas:") + fn;
  const int i = check_int_arg(L, idx, who.c_str(), "angle index", 0, kNumAngles - 1);
  const int j = check_int_arg(L, idx + 1, who.c_str(), "width index", 0, kNumWidths - 1);
  return {i, j};
}

int w_Atlas_size(lua_State* L) {
  lua_pushinteger(L, check(L, 1).size());
  return 1;
}
int w_Atlas_mm_per_px(lua_State* L) {
  lua_pushnumber(L, check(L, 1).m_per_px() * 1000);
  return 1;
}
int w_Atlas_gripper(lua_State* L) {
  lua_pushstring(L, check(L, 1).gripper_name().c_str());
  return 1;
}
int w_Atlas_width_mm(lua_State* L) {
  const Atlas& a = check(L, 1);
  const int j = check_int_arg(L, 2, "Atlas:width_mm", "width index", 0, kNumWidths - 1);
  lua_pushnumber(L, a.width_m(j) * 1000);
  return 1;
}
int w_Atlas_nearest_width_index(lua_State* L) {
  const Atlas& a = check(L, 1);
  const double width_mm = luaL_checknumber(L, 2);
  if (!std::isfinite(width_mm))
    return raise_error(L, "Atlas:nearest_width_index: width %f mm is not a finite number",
                       width_mm);
  lua_pushinteger(L, nearest_width_index(width_mm, a.w_min_m() * 1000, a.w_max_m() * 1000));
  return 1;
}
int w_Atlas_angle_deg(lua_State* L) {
  const int i = check_int_arg(L, 2, "Atlas:angle_deg", "angle index", 0, kNumAngles - 1);
  lua_pushnumber(L, Atlas::angle_deg(i));
  return 1;
}
int w_Atlas_mask(lua_State* L) {
  const Atlas& a = check(L, 1);
  auto [i, j] = check_action(L, 2, "mask");
  push_image(L, bitmap_to_mat(a.mask(i, j)));
  return 1;
}
int w_Atlas_path(lua_State* L) {
  const Atlas& a = check(L, 1);
  auto [i, j] = check_action(L, 2, "path");
  push_image(L, bitmap_to_mat(a.path(i, j)));
  return 1;
}
int w_Atlas_count(lua_State* L) {
  const Atlas& a = check(L, 1);
  auto [i, j] = check_action(L, 2, "count");
  lua_pushinteger(L, a.mask(i, j).count());
  lua_pushinteger(L, a.path(i, j).count());
  return 2;
}
int w_Atlas_action_image(lua_State* L) {
  const Atlas& a = check(L, 1);
  auto [i, j] = check_action(L, 2, "action_image");
  push_image(L, viz::action_image(a, i, j));
  return 1;
}
int w_Atlas_save(lua_State* L) {
  const Atlas& a = check(L, 1);
  std::string path = check_path_arg(L, 2, true);
  return catch_except(L, [&] {
    a.save(path);
    return 0;
  });
}

int w_atlas_load(lua_State* L) {
  std::string path = check_path_arg(L, 1, false);
  std::shared_ptr<Atlas> a;
  catch_except(L, [&] {
    a = std::make_shared<Atlas>(Atlas::load(path));
    return 0;
  });
  push_atlas(L, std::move(a));
  return 1;
}

const Function methods[] = {
    {"size", w_Atlas_size,
     "atlas:size() -> integer\n"
     "The side of every mask and path image in pixels (odd; the grasp point is the centre "
     "pixel)."},
    {"mm_per_px", w_Atlas_mm_per_px, "atlas:mm_per_px() -> number\nThe resolution, mm per pixel."},
    {"gripper", w_Atlas_gripper, "atlas:gripper() -> string\nThe gripper's name."},
    {"width_mm", w_Atlas_width_mm,
     "atlas:width_mm(j) -> number\n"
     "The opening W(j) in mm of width index j in [0, 12) (j = 0: w_min, 11: w_max)."},
    {"nearest_width_index", w_Atlas_nearest_width_index,
     "atlas:nearest_width_index(width_mm) -> integer\n"
     "The width index j in [0, 12) whose W(j) is nearest to width_mm: a tie goes to the wider "
     "index, a width outside [w_min, w_max] to the nearest end (as GR-ConvNet's predicted width "
     "is mapped). Error for NaN or infinity."},
    {"angle_deg", w_Atlas_angle_deg,
     "atlas:angle_deg(i) -> number\n"
     "The angle 5 * i in degrees of angle index i in [0, 72), counter-clockwise as seen in the "
     "image."},
    {"mask", w_Atlas_mask,
     "atlas:mask(i, j) -> Image\n"
     "The fingertip footprint M(i, j) (gray, 255 = set) for angle index i in [0, 72) and width "
     "index j in [0, 12); error outside those ranges."},
    {"path", w_Atlas_path,
     "atlas:path(i, j) -> Image\n"
     "The closing path P(i, j): the footprints while the width goes from W(j) to w_min (gray, "
     "255 = set)."},
    {"count", w_Atlas_count,
     "atlas:count(i, j) -> mask_px, path_px\nThe set pixels of M(i, j) and of P(i, j)."},
    {"action_image", w_Atlas_action_image,
     "atlas:action_image(i, j) -> Image\n"
     "One action as a BGR image at atlas size: mask red, path blue, the grasp point as a cross."},
    {"sheet", w_atlas_sheet,
     "atlas:sheet{tile_px = 64, angle_stride = 1, labels = true} -> Image\n"
     "A contact sheet of the atlas: one row per angle (every angle_stride-th), one column per "
     "width, tiles of tile_px pixels; labels adds the angle per row and the width index and mm "
     "per column."},
    {"save", w_Atlas_save,
     "atlas:save(path)\nWrites the atlas file (as the cache stores it) atomically."},
    {nullptr, nullptr, nullptr}};
const Function functions[] = {
    {"load", w_atlas_load,
     "xg.atlas.load(path) -> Atlas\n"
     "Reads an atlas file written by atlas:save (or the cache); error naming the file on a bad "
     "magic, version, size or checksum. Make one with gripper:atlas{...}."},
    {nullptr, nullptr, nullptr}};

}  // namespace

int w_atlas_sheet(lua_State* L) {
  const Atlas& a = check(L, 1);
  viz::AtlasSheetOptions o;
  o.tile_px = opt_field_int(L, 2, "tile_px", o.tile_px);
  o.angle_stride = opt_field_int(L, 2, "angle_stride", o.angle_stride);
  o.labels = opt_field_bool(L, 2, "labels", o.labels);
  cv::Mat sheet;
  catch_except(L, [&] {
    sheet = viz::atlas_sheet(a, o);
    return 0;
  });
  push_image(L, std::move(sheet));
  return 1;
}

void push_atlas(lua_State* L, std::shared_ptr<Atlas> atlas) {
  push_type(L, kAtlasType, std::move(atlas));
}

void open_atlas(lua_State* L) {
  register_type(L, kAtlasType, methods,
                "A gripper's images G(a) for all 864 actions: 72 angles x 12 widths, each a mask "
                "and a path, at one resolution.");
  register_module(L, "atlas", functions, "Atlas files (gripper:atlas{...} makes atlases).");
}

const Atlas& atlas_or_gripper_arg(lua_State* L, int idx, double m_per_px,
                                  std::shared_ptr<Atlas>& holder, const char* who) {
  if (auto* a = test_type<const Atlas>(L, idx, kAtlasType)) return *a;
  if (auto* g = test_type<const Gripper>(L, idx, "Gripper")) {
    catch_except(L, [&] {
      AtlasOptions o;
      o.m_per_px = m_per_px;
      holder = std::make_shared<Atlas>(Atlas::cached(*g, o, cache_dir() + "/atlas"));
      return 0;
    });
    return *holder;
  }
  raise_error(L, "%s: argument %d must be an Atlas or a Gripper, got %s", who, idx,
              luaL_typename(L, idx));
  return *holder;  // not reached
}

}  // namespace xg::lua
