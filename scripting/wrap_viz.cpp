// Module xg.viz: diagnostic images that are not a method of one type.
#include <cmath>

#include "core/common/search_paths.h"
#include "core/dataset/dataset.h"
#include "loader/gripper_loader.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"
#include "scripting/wrap_Atlas.h"
#include "scripting/wrap_Image.h"
#include "scripting/wrap_Scene.h"
#include "viz/atlas_sheet.h"
#include "viz/dataset_sheet.h"
#include "viz/footprint.h"
#include "viz/grasp_overlay.h"
#include "viz/heatmap.h"
#include "viz/plot.h"
#include "viz/score_map.h"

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
  if (!lua_istable(L, -1)) raise_error(L, "%s: '%s' must be a list of numbers", fn, key);
  for (lua_Integer k = 1; k <= lua_Integer(lua_rawlen(L, -1)); ++k) {
    lua_rawgeti(L, -1, k);
    out.push_back(lua_isnumber(L, -1) ? lua_tonumber(L, -1) : std::nan(""));
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  return out;
}

// The series list of field "series" of the table at 1 as PlotSeries (name, x, y).
std::vector<viz::PlotSeries> series_arg(lua_State* L, const char* fn) {
  std::vector<viz::PlotSeries> series;
  lua_getfield(L, 1, "series");
  if (!lua_istable(L, -1)) raise_error(L, "%s: 'series' must be a list of tables", fn);
  const int list = lua_gettop(L);
  for (lua_Integer k = 1; k <= lua_Integer(lua_rawlen(L, list)); ++k) {
    lua_rawgeti(L, list, k);
    if (!lua_istable(L, -1)) raise_error(L, "%s: series[%d] must be a table", fn, int(k));
    const int t = lua_gettop(L);
    viz::PlotSeries s;
    s.name = opt_field_string(L, t, "name", "series " + std::to_string(k));
    s.x = number_list(L, t, "x", fn);
    s.y = number_list(L, t, "y", fn);
    series.push_back(std::move(s));
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  return series;
}

viz::PlotOptions plot_options(lua_State* L) {
  viz::PlotOptions o;
  o.title = opt_field_string(L, 1, "title", "");
  o.x_label = opt_field_string(L, 1, "x_label", "");
  o.y_label = opt_field_string(L, 1, "y_label", "");
  o.width = opt_field_int(L, 1, "width", o.width);
  o.height = opt_field_int(L, 1, "height", o.height);
  o.log_y = opt_field_bool(L, 1, "log_y", false);
  o.log_x = opt_field_bool(L, 1, "log_x", false);
  return o;
}

// xg.viz.plot{series = {{name =, x = {...}, y = {...}}, ...}, title, x_label, y_label,
//   width = 640, height = 400, log_y = false} -> Image
int w_viz_plot(lua_State* L) {
  check_table_arg(L, 1);
  viz::PlotOptions o = plot_options(L);
  std::vector<viz::PlotSeries> series = series_arg(L, "xg.viz.plot");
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
  if (!lua_istable(L, idx)) raise_error(L, "xg.viz.grasp_overlay: a grasp must be a table");
  viz::OverlayGrasp g;
  lua_getfield(L, idx, "point_px");
  if (!lua_istable(L, -1))
    raise_error(L, "xg.viz.grasp_overlay: grasp.point_px = {u, v} is missing");
  lua_rawgeti(L, -1, 1);
  lua_rawgeti(L, -2, 2);
  g.u = check_int_arg(L, -2, "xg.viz.grasp_overlay", "point_px[1]", -100000, 100000);
  g.v = check_int_arg(L, -1, "xg.viz.grasp_overlay", "point_px[2]", -100000, 100000);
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

// xg.viz.scatter_plot{series = {{name =, x = {...}, y = {...}}, ...}, title, x_label, y_label,
//   width, height, log_x, log_y} -> Image: markers labelled with their series' name (Fig. 7).
int w_viz_scatter_plot(lua_State* L) {
  check_table_arg(L, 1);
  viz::PlotOptions o = plot_options(L);
  std::vector<viz::PlotSeries> series = series_arg(L, "xg.viz.scatter_plot");
  cv::Mat img;
  catch_except(L, [&] {
    img = viz::scatter_plot(series, o);
    return 0;
  });
  push_image(L, std::move(img));
  return 1;
}

// xg.viz.bar_chart{groups = {"a", ...}, series = {{name =, values = {...}}, ...}, title,
//   y_label, y_max, width = 720, height = 400, value_labels = true} -> Image
int w_viz_bar_chart(lua_State* L) {
  check_table_arg(L, 1);
  viz::BarChartOptions o;
  o.title = opt_field_string(L, 1, "title", "");
  o.y_label = opt_field_string(L, 1, "y_label", "");
  o.width = opt_field_int(L, 1, "width", o.width);
  o.height = opt_field_int(L, 1, "height", o.height);
  o.y_max = opt_field_number(L, 1, "y_max", NAN);
  o.value_labels = opt_field_bool(L, 1, "value_labels", true);
  lua_getfield(L, 1, "groups");
  if (!lua_istable(L, -1))
    return raise_error(L, "xg.viz.bar_chart: 'groups' must be a list of names");
  for (lua_Integer k = 1; k <= lua_Integer(lua_rawlen(L, -1)); ++k) {
    lua_rawgeti(L, -1, k);
    const char* name = lua_tostring(L, -1);
    if (!name) return raise_error(L, "xg.viz.bar_chart: groups[%d] must be a string", int(k));
    o.groups.emplace_back(name);
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  std::vector<viz::BarSeries> series;
  lua_getfield(L, 1, "series");
  if (!lua_istable(L, -1))
    return raise_error(L, "xg.viz.bar_chart: 'series' must be a list of tables");
  const int list = lua_gettop(L);
  for (lua_Integer k = 1; k <= lua_Integer(lua_rawlen(L, list)); ++k) {
    lua_rawgeti(L, list, k);
    if (!lua_istable(L, -1))
      return raise_error(L, "xg.viz.bar_chart: series[%d] must be a table", int(k));
    const int t = lua_gettop(L);
    viz::BarSeries s;
    s.name = opt_field_string(L, t, "name", "series " + std::to_string(k));
    s.values = number_list(L, t, "values", "xg.viz.bar_chart");
    series.push_back(std::move(s));
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  cv::Mat img;
  catch_except(L, [&] {
    img = viz::bar_chart(series, o);
    return 0;
  });
  push_image(L, std::move(img));
  return 1;
}

// xg.viz.heatmap(heat{, under{, opts}}) -> Image. `heat` is a float Image (e.g. model:heatmap);
//   `under` a Scene (its RGB), a BGR Image of the same size, or nil; opts = {alpha = 0.6,
//   scale = 2, lo = 0, hi = 1, auto_range = false, grey = true, title = "", label = "",
//   colour_bar = true}.
int w_viz_heatmap(lua_State* L) {
  cv::Mat heat = check_type<cv::Mat>(L, 1, kImageType);
  // A mask or a label image (8- or 16-bit, one channel) is drawn by its values.
  if (heat.channels() == 1 && (heat.depth() == CV_8U || heat.depth() == CV_16U))
    heat.convertTo(heat, CV_32F);
  cv::Mat under;
  if (const Scene* s = test_type<Scene>(L, 2, kSceneType))
    under = s->rgb;
  else if (!lua_isnoneornil(L, 2))
    under = check_type<cv::Mat>(L, 2, kImageType);
  viz::HeatmapOptions o;
  o.alpha = opt_field_number(L, 3, "alpha", o.alpha);
  o.scale = opt_field_int(L, 3, "scale", o.scale);
  o.lo = opt_field_number(L, 3, "lo", o.lo);
  o.hi = opt_field_number(L, 3, "hi", o.hi);
  o.auto_range = opt_field_bool(L, 3, "auto_range", o.auto_range);
  o.grey_under = opt_field_bool(L, 3, "grey", o.grey_under);
  o.title = opt_field_string(L, 3, "title", "");
  o.label = opt_field_string(L, 3, "label", "");
  o.colour_bar = opt_field_bool(L, 3, "colour_bar", true);
  cv::Mat img;
  catch_except(L, [&] {
    img = viz::heatmap_overlay(heat, under, o);
    return 0;
  });
  push_image(L, std::move(img));
  return 1;
}

// xg.viz.footprints(scene, atlas, grasp{, {scale = 3, crop_px = 0, sweep = true, caption = ""}})
//   -> Image: each fingertip in its own colour, the closing sweep, closing arrows.
int w_viz_footprints(lua_State* L) {
  const Scene& scene = check_scene(L, 1);
  const Atlas& atlas = check_type<const Atlas>(L, 2, kAtlasType);
  viz::OverlayGrasp g = grasp_arg(L, 3);
  viz::FootprintOptions o;
  o.scale = opt_field_int(L, 4, "scale", o.scale);
  o.crop_px = opt_field_int(L, 4, "crop_px", o.crop_px);
  o.sweep = opt_field_bool(L, 4, "sweep", o.sweep);
  o.caption = opt_field_string(L, 4, "caption", "");
  cv::Mat img;
  catch_except(L, [&] {
    img = viz::grasp_footprints(scene, atlas, g, o);
    return 0;
  });
  push_image(L, std::move(img));
  return 1;
}

// 864 numbers (row a = i * 12 + j) from the list at idx as a 72 x 12 CV_32F map.
cv::Mat action_map(lua_State* L, int idx, const char* what) {
  if (!lua_istable(L, idx))
    raise_error(L, "xg.viz.score_map: %s must be a list of 864 numbers (one per action)", what);
  const lua_Integer n = lua_Integer(lua_rawlen(L, idx));
  if (n != kNumActions)
    raise_error(L, "xg.viz.score_map: %s has %d values, expected 864 (72 angles x 12 widths)", what,
                int(n));
  cv::Mat m(kNumAngles, kNumWidths, CV_32F);
  for (int a = 0; a < kNumActions; ++a) {
    lua_rawgeti(L, idx, a + 1);
    float v = lua_isboolean(L, -1) ? float(lua_toboolean(L, -1))
                                   : (lua_isnumber(L, -1) ? float(lua_tonumber(L, -1)) : NAN);
    m.at<float>(a / kNumWidths, a % kNumWidths) = v;
    lua_pop(L, 1);
  }
  return m;
}

// xg.viz.score_map(scores{, {title, label = "score", low_is_good = false, chosen = {i, j},
//   feasible = {864 booleans}, widths_mm = {12 numbers}, cell_w = 8, cell_h = 16}}) -> Image.
//   `scores` lists the 864 actions' scores, row a = i * 12 + j (for example the AWP distances).
int w_viz_score_map(lua_State* L) {
  cv::Mat scores = action_map(L, 1, "scores");
  viz::ScoreMapOptions o;
  o.title = opt_field_string(L, 2, "title", "");
  o.label = opt_field_string(L, 2, "label", o.label);
  o.low_is_good = opt_field_bool(L, 2, "low_is_good", false);
  o.cell_w = opt_field_int(L, 2, "cell_w", o.cell_w);
  o.cell_h = opt_field_int(L, 2, "cell_h", o.cell_h);
  if (lua_istable(L, 2)) {
    lua_getfield(L, 2, "chosen");
    if (lua_istable(L, -1)) {
      lua_rawgeti(L, -1, 1);
      lua_rawgeti(L, -2, 2);
      o.chosen_angle = check_int_arg(L, -2, "xg.viz.scoremap", "chosen[1]", 0, kNumAngles - 1);
      o.chosen_width = check_int_arg(L, -1, "xg.viz.scoremap", "chosen[2]", 0, kNumWidths - 1);
      lua_pop(L, 2);
    }
    lua_pop(L, 1);
    lua_getfield(L, 2, "feasible");
    if (!lua_isnil(L, -1)) {
      cv::Mat f = action_map(L, lua_gettop(L), "feasible");
      f.convertTo(o.feasible, CV_8U);
    }
    lua_pop(L, 1);
    lua_getfield(L, 2, "widths_mm");
    if (lua_istable(L, -1)) o.widths_mm = number_list(L, 2, "widths_mm", "xg.viz.score_map");
    lua_pop(L, 1);
  }
  cv::Mat img;
  catch_except(L, [&] {
    img = viz::score_map(scores, o);
    return 0;
  });
  push_image(L, std::move(img));
  return 1;
}

// xg.viz.caption(image, text_or_lines) -> Image: the image with the text in a white band under it
int w_viz_caption(lua_State* L) {
  const cv::Mat& image = check_type<cv::Mat>(L, 1, kImageType);
  std::vector<std::string> lines;
  if (lua_istable(L, 2)) {
    for (lua_Integer k = 1; k <= lua_Integer(lua_rawlen(L, 2)); ++k) {
      lua_rawgeti(L, 2, k);
      const char* text = lua_tostring(L, -1);
      if (!text) return raise_error(L, "xg.viz.caption: lines[%d] must be a string", int(k));
      lines.emplace_back(text);
      lua_pop(L, 1);
    }
  } else {
    lines.emplace_back(check_string_arg(L, 2));
  }
  cv::Mat img;
  catch_except(L, [&] {
    img = viz::add_caption(image, lines);
    return 0;
  });
  push_image(L, std::move(img));
  return 1;
}

// xg.viz.text_panel(lines, {width = 360, height = 240}) -> Image: the lines as text on white
int w_viz_text_panel(lua_State* L) {
  check_table_arg(L, 1);
  std::vector<std::string> lines;
  for (lua_Integer k = 1; k <= lua_Integer(lua_rawlen(L, 1)); ++k) {
    lua_rawgeti(L, 1, k);
    const char* text = lua_tostring(L, -1);
    if (!text) return raise_error(L, "xg.viz.text_panel: lines[%d] must be a string", int(k));
    lines.emplace_back(text);
    lua_pop(L, 1);
  }
  const int width = opt_field_int(L, 2, "width", 360), height = opt_field_int(L, 2, "height", 240);
  cv::Mat img;
  catch_except(L, [&] {
    img = viz::text_panel(lines, width, height);
    return 0;
  });
  push_image(L, std::move(img));
  return 1;
}

const Function functions[] = {
    {"dataset_sheet", w_viz_dataset_sheet,
     "xg.viz.dataset_sheet(dir [, {scenes = 4, tile_px = 224}]) -> Image\n"
     "A sample sheet of a dataset folder: per scene the RGB with outlines, the height map and per "
     "gripper the grasp points coloured by their feasible-action count with the best action "
     "drawn. Error naming the folder when it holds no complete scene."},
    {"plot", w_viz_plot,
     "xg.viz.plot{series = {{name =, x = {...}, y = {...}}, ...}, title =, x_label =, y_label =, "
     "width = 640, height = 400, log_x = false, log_y = false} -> Image\n"
     "Line plot (loss curves, rates): round-valued ticks, one colour per series, a legend. "
     "Non-finite values are skipped; error when a series has x and y of different lengths."},
    {"scatter_plot", w_viz_scatter_plot,
     "xg.viz.scatter_plot{series = ..., title =, x_label =, y_label =, log_x =, log_y =, width, "
     "height} -> Image\n"
     "The same axes with markers, each labelled with its series' name: success rate against "
     "time, one point per method (the paper's Fig. 7)."},
    {"bar_chart", w_viz_bar_chart,
     "xg.viz.bar_chart{groups = {\"wsg50\", ...}, series = {{name =, values = {...}}, ...}, "
     "title =, y_label =, y_max = auto, width = 720, height = 400, value_labels = true} -> Image\n"
     "Grouped bars: per group one bar per series (NaN leaves a bar out), a legend. Error when a "
     "series has not one value per group or a value is infinite."},
    {"grasp_overlay", w_viz_grasp_overlay,
     "xg.viz.grasp_overlay(scene, atlas, grasp [, heatmap [, {scale = 2, caption = \"\", others = "
     "{grasp, ...}}]]) -> Image\n"
     "The action's fingertip mask (red) and closing path (blue) at the grasp point, next to the "
     "heatmap (when given) with the point and the other candidates marked. A grasp is a table "
     "{point_px = {u, v}, angle_index =, width_index =} (what model:predict returns)."},
    {"heatmap", w_viz_heatmap,
     "xg.viz.heatmap(heat [, under [, {alpha = 0.6, scale = 2, lo = 0, hi = 1, auto_range = "
     "false, grey = true, title = \"\", label = \"\", colour_bar = true}]]) -> Image\n"
     "A float map (e.g. model:heatmap) in the inferno colour map over `under` (a Scene, a BGR "
     "Image of the map's size, or nil), with a colour bar from lo to hi (auto_range: the map's "
     "own extremes). NaN pixels are transparent. An 8- or 16-bit one-channel Image (a mask, "
     "instance labels) is drawn by its values. Error on an empty or multi-channel map or a size "
     "mismatch."},
    {"footprints", w_viz_footprints,
     "xg.viz.footprints(scene, atlas, grasp [, {scale = 3, crop_px = 0, sweep = true, caption = "
     "\"\"}]) -> Image\n"
     "The grasp as its fingers: each fingertip at the grasp width in its own colour, the closing "
     "sweep in light blue, an arrow per finger to where it stops fully closed; crop_px > 0 cuts "
     "a square around the point. Error for an action outside 72 x 12 or a point off the scene."},
    {"score_map", w_viz_score_map,
     "xg.viz.score_map(scores [, {title =, label = \"score\", low_is_good = false, chosen = {i, "
     "j}, feasible = {864 booleans}, widths_mm = {12 numbers}, cell_w = 8, cell_h = 16}]) -> "
     "Image\n"
     "The 864 scores (list, entry a + 1 for action a = i * 12 + j, e.g. the AWP distances) on "
     "the 72 angles x 12 widths grid with a colour bar; low_is_good draws low values bright; the "
     "chosen action outlined, feasible ones dotted. Error on NaN (naming the action) or not 864 "
     "values."},
    {"text_panel", w_viz_text_panel,
     "xg.viz.text_panel(lines [, {width = 360, height = 240}]) -> Image\n"
     "The lines as text on white (cut where they do not fit), for help screens next to images."},
    {"caption", w_viz_caption,
     "xg.viz.caption(image, text | lines) -> Image\n"
     "The image with the text in a white band under it, one line each."},
    {"atlas_sheet", w_atlas_sheet,
     "xg.viz.atlas_sheet(atlas [, {tile_px = 64, angle_stride = 1, labels = true}]) -> Image\n"
     "The atlas contact sheet, rows = angles, columns = widths (the same as atlas:sheet)."},
    {nullptr, nullptr, nullptr}};

}  // namespace

void open_viz(lua_State* L) {
  register_module(L, "viz", functions,
                  "Diagnostic images: heatmaps, overlays, footprints, score maps, plots, t-SNE.");
  add_viz_tsne(L);
}

}  // namespace xg::lua
