// Module xg.viz: diagnostic images that are not a method of one type.
#include <cmath>

#include "core/dataset/dataset.h"
#include "scripting/gripper_loader.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"
#include "scripting/wrap_Atlas.h"
#include "scripting/wrap_Image.h"
#include "scripting/wrap_Scene.h"
#include "viz/dataset_sheet.h"
#include "viz/grasp_overlay.h"
#include "viz/plot.h"

namespace xg::lua {

namespace {

// xg.viz.dataset_sheet(dir, {scenes = 4, tile_px = 224}) -> Image
int w_viz_dataset_sheet(lua_State* L) {
  std::string dir = check_path_arg(L, 1, false);
  viz::DatasetSheetOptions o;
  o.scenes = opt_field_int(L, 2, "scenes", o.scenes);
  o.tile_px = opt_field_int(L, 2, "tile_px", o.tile_px);
  std::string home = home_dir(L);
  cv::Mat sheet;
  catch_except(L, [&] {
    DatasetParams p = read_dataset_params(dir);
    std::vector<Atlas> atlases;
    atlases.reserve(p.grippers.size());
    for (const auto& g : p.grippers) {
      GripperPtr gripper = load_gripper(g.name, home);
      AtlasOptions ao;
      ao.m_per_px = p.m_per_px;
      atlases.push_back(Atlas::cached(*gripper, ao, cache_dir() + "/atlas"));
    }
    std::vector<const Atlas*> ptrs;
    for (const auto& a : atlases) ptrs.push_back(&a);
    sheet = viz::dataset_sheet(dir, ptrs, o);
    return 0;
  });
  push_image(L, std::move(sheet));
  return 1;
}

// Numbers of field `key` of the table at idx.
std::vector<double> number_list(lua_State* L, int idx, const char* key, const char* fn) {
  std::vector<double> out;
  lua_getfield(L, idx, key);
  if (!lua_istable(L, -1)) luaL_error(L, "%s: '%s' must be a list of numbers", fn, key);
  for (lua_Integer k = 1; k <= lua_Integer(lua_rawlen(L, -1)); ++k) {
    lua_rawgeti(L, -1, k);
    out.push_back(lua_isnumber(L, -1) ? lua_tonumber(L, -1) : std::nan(""));
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  return out;
}

// xg.viz.plot{series = {{name =, x = {...}, y = {...}}, ...}, title, x_label, y_label,
//   width = 640, height = 400, log_y = false} -> Image
int w_viz_plot(lua_State* L) {
  luaL_checktype(L, 1, LUA_TTABLE);
  viz::PlotOptions o;
  o.title = opt_field_string(L, 1, "title", "");
  o.x_label = opt_field_string(L, 1, "x_label", "");
  o.y_label = opt_field_string(L, 1, "y_label", "");
  o.width = opt_field_int(L, 1, "width", o.width);
  o.height = opt_field_int(L, 1, "height", o.height);
  o.log_y = opt_field_bool(L, 1, "log_y", false);
  std::vector<viz::PlotSeries> series;
  lua_getfield(L, 1, "series");
  if (!lua_istable(L, -1)) return luaL_error(L, "xg.viz.plot: 'series' must be a list of tables");
  const int list = lua_gettop(L);
  for (lua_Integer k = 1; k <= lua_Integer(lua_rawlen(L, list)); ++k) {
    lua_rawgeti(L, list, k);
    if (!lua_istable(L, -1))
      return luaL_error(L, "xg.viz.plot: series[%d] must be a table", int(k));
    const int t = lua_gettop(L);
    viz::PlotSeries s;
    s.name = opt_field_string(L, t, "name", "series " + std::to_string(k));
    s.x = number_list(L, t, "x", "xg.viz.plot");
    s.y = number_list(L, t, "y", "xg.viz.plot");
    series.push_back(std::move(s));
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  cv::Mat img;
  catch_except(L, [&] {
    img = viz::line_plot(series, o);
    return 0;
  });
  push_image(L, std::move(img));
  return 1;
}

// xg.viz.grasp_overlay(scene, atlas, grasp{, heatmap Image{, {scale = 2, caption = "",
//   others = {grasp, ...}}}}) -> Image. A grasp is a table with point_px = {u, v}, angle_index
//   and width_index (what Model:predict returns).
viz::OverlayGrasp grasp_arg(lua_State* L, int idx) {
  if (!lua_istable(L, idx)) luaL_error(L, "xg.viz.grasp_overlay: a grasp must be a table");
  viz::OverlayGrasp g;
  lua_getfield(L, idx, "point_px");
  if (!lua_istable(L, -1))
    luaL_error(L, "xg.viz.grasp_overlay: grasp.point_px = {u, v} is missing");
  lua_rawgeti(L, -1, 1);
  lua_rawgeti(L, -2, 2);
  g.u = int(luaL_checkinteger(L, -2));
  g.v = int(luaL_checkinteger(L, -1));
  lua_pop(L, 3);
  g.angle_index = opt_field_int(L, idx, "angle_index", 0);
  g.width_index = opt_field_int(L, idx, "width_index", 0);
  return g;
}

int w_viz_grasp_overlay(lua_State* L) {
  const Scene& scene = check_scene(L, 1);
  const Atlas& atlas = check_type<const Atlas>(L, 2, kAtlasType);
  viz::OverlayGrasp g = grasp_arg(L, 3);
  cv::Mat heat;
  if (!lua_isnoneornil(L, 4)) heat = check_type<cv::Mat>(L, 4, kImageType);
  viz::OverlayOptions o;
  o.scale = opt_field_int(L, 5, "scale", o.scale);
  o.caption = opt_field_string(L, 5, "caption", "");
  if (lua_istable(L, 5)) {
    lua_getfield(L, 5, "others");
    if (lua_istable(L, -1)) {
      const int list = lua_gettop(L);
      for (lua_Integer k = 1; k <= lua_Integer(lua_rawlen(L, list)); ++k) {
        lua_rawgeti(L, list, k);
        o.others.push_back(grasp_arg(L, lua_gettop(L)));
        lua_pop(L, 1);
      }
    }
    lua_pop(L, 1);
  }
  cv::Mat img;
  catch_except(L, [&] {
    img = viz::grasp_overlay(scene, atlas, g, heat, o);
    return 0;
  });
  push_image(L, std::move(img));
  return 1;
}

const luaL_Reg functions[] = {{"dataset_sheet", w_viz_dataset_sheet},
                              {"plot", w_viz_plot},
                              {"grasp_overlay", w_viz_grasp_overlay},
                              {nullptr, nullptr}};

}  // namespace

void open_viz(lua_State* L) {
  register_module(L, "viz", functions);
  add_viz_tsne(L);
}

}  // namespace xg::lua
