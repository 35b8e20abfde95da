// Lua type Atlas (the 864 masks and paths of one gripper) and module xg.atlas.
#include "scripting/wrap_Atlas.h"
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
  lua_Integer i = luaL_checkinteger(L, idx), j = luaL_checkinteger(L, idx + 1);
  if (i < 0 || i >= kNumAngles || j < 0 || j >= kNumWidths)
    luaL_error(L, "Atlas:%s: action (%d, %d) is outside angles [0, 72) x widths [0, 12)", fn,
               int(i), int(j));
  return {int(i), int(j)};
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
  lua_Integer j = luaL_checkinteger(L, 2);
  if (j < 0 || j >= kNumWidths)
    return luaL_error(L, "Atlas:width_mm: width index %d outside [0, 12)", int(j));
  lua_pushnumber(L, a.width_m(int(j)) * 1000);
  return 1;
}
int w_Atlas_angle_deg(lua_State* L) {
  lua_Integer i = luaL_checkinteger(L, 2);
  if (i < 0 || i >= kNumAngles)
    return luaL_error(L, "Atlas:angle_deg: angle index %d outside [0, 72)", int(i));
  lua_pushnumber(L, Atlas::angle_deg(int(i)));
  return 1;
}
// atlas:mask(i, j) / atlas:path(i, j) -> Image (gray, 255 = set)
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
// atlas:count(i, j) -> mask pixels, path pixels
int w_Atlas_count(lua_State* L) {
  const Atlas& a = check(L, 1);
  auto [i, j] = check_action(L, 2, "count");
  lua_pushinteger(L, a.mask(i, j).count());
  lua_pushinteger(L, a.path(i, j).count());
  return 2;
}
// atlas:action_image(i, j) -> Image (mask red, path blue)
int w_Atlas_action_image(lua_State* L) {
  const Atlas& a = check(L, 1);
  auto [i, j] = check_action(L, 2, "action_image");
  push_image(L, viz::action_image(a, i, j));
  return 1;
}
// atlas:sheet{tile_px = 64, angle_stride = 1, labels = true} -> Image
int w_Atlas_sheet(lua_State* L) {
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
int w_Atlas_save(lua_State* L) {
  const Atlas& a = check(L, 1);
  std::string path = check_path_arg(L, 2, true);
  return catch_except(L, [&] {
    a.save(path);
    return 0;
  });
}

// xg.atlas.load(path) -> Atlas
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

const luaL_Reg methods[] = {{"size", w_Atlas_size},
                            {"mm_per_px", w_Atlas_mm_per_px},
                            {"gripper", w_Atlas_gripper},
                            {"width_mm", w_Atlas_width_mm},
                            {"angle_deg", w_Atlas_angle_deg},
                            {"mask", w_Atlas_mask},
                            {"path", w_Atlas_path},
                            {"count", w_Atlas_count},
                            {"action_image", w_Atlas_action_image},
                            {"sheet", w_Atlas_sheet},
                            {"save", w_Atlas_save},
                            {nullptr, nullptr}};
const luaL_Reg functions[] = {{"load", w_atlas_load}, {nullptr, nullptr}};

}  // namespace

void push_atlas(lua_State* L, std::shared_ptr<Atlas> atlas) {
  push_type(L, kAtlasType, std::move(atlas));
}

void open_atlas(lua_State* L) {
  register_type(L, kAtlasType, methods);
  register_module(L, "atlas", functions);
}

}  // namespace xg::lua
