// Lua type Scene (the canonical top-down view) and module xg.scene.
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "core/cloud/reproject.h"
#include "core/objects/families.h"
#include "core/scene/synthetic.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"
#include "scripting/wrap_Image.h"
#include "scripting/wrap_Scene.h"

namespace xg::lua {

Scene& check_scene(lua_State* L, int idx) {
  return check_type<Scene>(L, idx, kSceneType);
}

void push_scene(lua_State* L, std::shared_ptr<Scene> scene) {
  size_t bytes = 0;
  for (const cv::Mat* m : {&scene->rgb, &scene->height, &scene->valid, &scene->objects})
    bytes += m->total() * m->elemSize();
  push_type(L, kSceneType, std::move(scene));
  pace_gc(L, bytes);
}

namespace {

int w_Scene_width(lua_State* L) {
  lua_pushinteger(L, check_scene(L, 1).cols());
  return 1;
}
int w_Scene_height_px(lua_State* L) {
  lua_pushinteger(L, check_scene(L, 1).rows());
  return 1;
}
int w_Scene_mm_per_px(lua_State* L) {
  lua_pushnumber(L, check_scene(L, 1).m_per_px * 1000);
  return 1;
}
int w_Scene_name(lua_State* L) {
  lua_pushstring(L, check_scene(L, 1).name.c_str());
  return 1;
}
int w_Scene_source(lua_State* L) {
  lua_pushstring(L, check_scene(L, 1).source.c_str());
  return 1;
}
void push_levelling(lua_State* L, const SceneLevelling& l) {
  lua_createtable(L, 0, 5);
  lua_pushstring(L, l.method.c_str());
  lua_setfield(L, -2, "method");
  lua_pushboolean(L, l.floor_found);
  lua_setfield(L, -2, "floor_found");
  set_number(L, "floor_offset_mm", l.floor_offset_m * 1000);
  set_number(L, "floor_tilt_deg", l.floor_tilt_rad * 180 / M_PI);
  if (!l.warning.empty()) {
    lua_pushstring(L, l.warning.c_str());
    lua_setfield(L, -2, "warning");
  }
}
int w_Scene_workspace(lua_State* L) {
  const Scene& s = check_scene(L, 1);
  const SceneWorkspace& w = s.workspace;
  if (w.method.empty()) {
    lua_pushnil(L);
    return 1;
  }
  lua_createtable(L, 0, 9);
  lua_pushstring(L, w.method.c_str());
  lua_setfield(L, -2, "method");
  set_number(L, "width_mm", w.size_m.x() * 1000);
  set_number(L, "height_mm", w.size_m.y() * 1000);
  set_int(L, "width_px", s.cols());
  set_int(L, "height_px", s.rows());
  lua_createtable(L, 2, 0);
  lua_pushnumber(L, w.centre_xy.x() * 1000);
  lua_rawseti(L, -2, 1);
  lua_pushnumber(L, w.centre_xy.y() * 1000);
  lua_rawseti(L, -2, 2);
  lua_setfield(L, -2, "centre_mm");
  if (w.method == "auto") set_int(L, "support_px", w.support_px);
  set_int(L, "views", w.views);
  if (!w.view_levelling.empty()) {
    lua_createtable(L, int(w.view_levelling.size()), 0);
    for (size_t k = 0; k < w.view_levelling.size(); ++k) {
      push_levelling(L, w.view_levelling[k]);
      lua_rawseti(L, -2, lua_Integer(k + 1));
    }
    lua_setfield(L, -2, "view_levelling");
  }
  return 1;
}
int w_Scene_rgb(lua_State* L) {
  push_image(L, check_scene(L, 1).rgb.clone());
  return 1;
}
int w_Scene_height_image(lua_State* L) {
  Scene& s = check_scene(L, 1);
  double max_mm = opt_field_number(L, 2, "max_mm", 100);
  if (!(max_mm > 0))
    return raise_error(L, "Scene:height_image: max_mm must be > 0, got %f", max_mm);
  cv::Mat scaled;
  s.height.convertTo(scaled, CV_8U, 255.0 / (max_mm / 1000.0));
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_VIRIDIS);
  colour.setTo(cv::Scalar(0, 0, 0), s.valid == 0);
  push_image(L, std::move(colour));
  return 1;
}
int w_Scene_height_mm(lua_State* L) {
  Scene& s = check_scene(L, 1);
  const std::pair<int, int> pixel = check_pixel_args(L, 2, "Scene:height_mm", s.cols(), s.rows());
  const int u = pixel.first, v = pixel.second;
  if (!s.valid.at<uint8_t>(v, u)) return 0;
  lua_pushnumber(L, s.height.at<float>(v, u) * 1000.0);
  return 1;
}
int w_Scene_max_height_mm(lua_State* L) {
  Scene& s = check_scene(L, 1);
  bool any = false;
  float top = 0;
  for (int v = 0; v < s.rows(); ++v) {
    const float* h = s.height.ptr<float>(v);
    const uint8_t* ok = s.valid.ptr<uint8_t>(v);
    for (int u = 0; u < s.cols(); ++u)
      if (ok[u] && std::isfinite(h[u]) && (!any || h[u] > top)) top = h[u], any = true;
  }
  if (!any) return 0;
  lua_pushnumber(L, top * 1000.0);
  return 1;
}
int w_Scene_objects(lua_State* L) {
  Scene& s = check_scene(L, 1);
  lua_createtable(L, int(s.object_info.size()), 0);
  for (size_t k = 0; k < s.object_info.size(); ++k) {
    const auto& o = s.object_info[k];
    lua_createtable(L, 0, 4);
    lua_pushinteger(L, o.label);
    lua_setfield(L, -2, "label");
    lua_pushstring(L, o.family.c_str());
    lua_setfield(L, -2, "family");
    lua_pushboolean(L, o.complex);
    lua_setfield(L, -2, "complex");
    lua_pushinteger(L, s.has_ground_truth() ? cv::countNonZero(s.objects == o.label) : 0);
    lua_setfield(L, -2, "pixels");
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  return 1;
}
int w_Scene_mask(lua_State* L) {
  Scene& s = check_scene(L, 1);
  const int label = opt_int_arg(L, 2, 0, "Scene:mask", "label", 0, 65535);
  if (!s.has_ground_truth())
    return raise_error(L, "Scene:mask: scene '%s' has no object masks", s.name.c_str());
  cv::Mat m = label == 0 ? (s.objects != 0) : (s.objects == int(label));
  push_image(L, m);
  return 1;
}
int w_Scene_save(lua_State* L) {
  std::string dir = check_path_arg(L, 2, true);
  Scene& s = check_scene(L, 1);
  return catch_except(L, [&] {
    save_scene(s, dir);
    return 0;
  });
}

int w_scene_load(lua_State* L) {
  std::string dir = check_path_arg(L, 1, false);
  std::shared_ptr<Scene> s;
  catch_except(L, [&] {
    s = std::make_shared<Scene>(load_scene(dir));
    return 0;
  });
  push_scene(L, std::move(s));
  return 1;
}

}  // namespace

SyntheticSceneOptions synthetic_options(lua_State* L, int idx, const char* who) {
  SyntheticSceneOptions o;
  const std::string split = opt_field_string(L, idx, "split", "train");
  if (split != "train" && split != "test")
    raise_error(L, "%s: split must be \"train\" or \"test\", got \"%s\"", who, split.c_str());
  o.split = split == "test" ? Split::Test : Split::Train;
  o.seed = opt_field_seed(L, idx, "seed");
  o.max_objects = opt_field_int(L, idx, "max_objects", o.max_objects);
  o.multi_fraction = opt_field_number(L, idx, "multi_fraction", o.multi_fraction);
  o.view.rows = o.view.cols = opt_field_int(L, idx, "size_px", o.view.rows, 32, 4096);
  // A scene other than square (a whole tote): width_px x height_px.
  o.view.cols = opt_field_int(L, idx, "width_px", o.view.cols, 32, 4096);
  o.view.rows = opt_field_int(L, idx, "height_px", o.view.rows, 32, 4096);
  o.view.m_per_px = opt_field_number(L, idx, "res_mm", o.view.m_per_px * 1000) / 1000;
  o.render_camera = opt_field_bool(L, idx, "camera", true);
  o.each_user_object_once = opt_field_bool(L, idx, "each_object_once", false);
  o.rest_pose_rank = opt_field_int(L, idx, "rest_pose", -1);
  o.realism.enabled = opt_field_bool(L, idx, "realism", false);
  if (lua_istable(L, idx) && lua_getfield(L, idx, "objects") == LUA_TTABLE) {
    for (lua_Integer k = 1; k <= lua_Integer(lua_rawlen(L, -1)); ++k) {
      lua_rawgeti(L, -1, k);
      if (!test_object(L, -1)) raise_error(L, "%s: objects[%d] is not an Object", who, int(k));
      lua_pop(L, 1);
    }
    for (lua_Integer k = 1; k <= lua_Integer(lua_rawlen(L, -1)); ++k) {
      lua_rawgeti(L, -1, k);
      o.user_objects.push_back(*test_object(L, -1));
      lua_pop(L, 1);
    }
  }
  if (lua_istable(L, idx)) lua_pop(L, 1);
  return o;
}

namespace {

int w_scene_synthetic(lua_State* L) {
  const bool reprojected = opt_field_bool(L, 1, "reprojected", false);
  if (reprojected && !opt_field_bool(L, 1, "camera", true))
    return raise_error(L, "xg.scene.synthetic: reprojected = true needs camera = true");
  SyntheticSceneOptions o = synthetic_options(L, 1, "xg.scene.synthetic");
  std::shared_ptr<Scene> s, view;
  catch_except(L, [&] {
    SyntheticScene made = generate_scene(o);
    if (reprojected) {
      // What a robot's camera gives, on the canonical pixel grid: the noisy perspective frame
      // through the cloud pipeline. The ground-truth masks are the canonical scene's, so a grasp
      // found on the view is judged against the true objects.
      SceneFromCloudOptions ro;
      ro.rows = o.view.rows;
      ro.cols = o.view.cols;
      ro.m_per_px = o.view.m_per_px;
      ro.centre_xy = o.view.centre_xy;
      view = std::make_shared<Scene>(scene_from_rgbd(made.camera, ro));
      view->objects = made.scene.objects.clone();
      view->object_info = made.scene.object_info;
      view->name = made.scene.name + " (camera view)";
    }
    s = std::make_shared<Scene>(std::move(made.scene));
    return 0;
  });
  push_scene(L, std::move(s));
  if (!view) return 1;
  push_scene(L, std::move(view));
  return 2;
}

const Function methods[] = {
    {"width", w_Scene_width, "scene:width() -> integer\nColumns in pixels."},
    {"height", w_Scene_height_px,
     "scene:height() -> integer\nRows in pixels (the height map is scene:height_mm)."},
    {"mm_per_px", w_Scene_mm_per_px, "scene:mm_per_px() -> number\nThe resolution, mm per pixel."},
    {"name", w_Scene_name, "scene:name() -> string\nThe scene's name."},
    {"source", w_Scene_source,
     "scene:source() -> string\nWhere it came from (synthetic, RGB-D, cloud, Jacquard, ...)."},
    {"workspace", w_Scene_workspace,
     "scene:workspace() -> {method =, width_mm =, height_mm =, width_px =, height_px =, "
     "centre_mm = {x, y}, support_px =, views =, view_levelling =} | nil\n"
     "What a camera scene covers and how that was chosen (scene.json's workspace): method "
     "\"grid\" (size_px asked), \"size\" (workspace_mm asked) or \"auto\" (fitted to the "
     "support region, support_px the scene pixels it occupied); the centre in the input's world "
     "frame (the scene's origin); views the cameras fused and, for several, how each was "
     "levelled. nil when not recorded (synthetic scenes, older folders)."},
    {"rgb", w_Scene_rgb, "scene:rgb() -> Image\nA copy of the top-down colour image (BGR)."},
    {"height_image", w_Scene_height_image,
     "scene:height_image{max_mm = 100} -> Image\n"
     "The height above the support plane as a viridis colour map from 0 to max_mm (black where "
     "unknown); error unless max_mm > 0."},
    {"height_mm", w_Scene_height_mm,
     "scene:height_mm(u, v) -> number | nil\n"
     "The height above the support plane in mm at 0-based pixel (u, v); nil where unknown, error "
     "outside the scene."},
    {"max_height_mm", w_Scene_max_height_mm,
     "scene:max_height_mm() -> number | nil\n"
     "The highest measured height above the support plane in mm; nil when no pixel is measured."},
    {"objects", w_Scene_objects,
     "scene:objects() -> {{label =, family =, complex =, pixels =}, ...}\n"
     "The ground-truth objects: label in the masks, family name, complex (boolean) and mask "
     "pixels (0 without masks)."},
    {"mask", w_Scene_mask,
     "scene:mask([label]) -> Image\n"
     "255 on the object with that label, or on any object when label is omitted or 0; error "
     "when the scene has no object masks."},
    {"save", w_Scene_save,
     "scene:save(dir)\n"
     "Writes a scene folder (rgb.png, height.tiff, valid.png, objects.png, scene.json) "
     "atomically: it is complete or absent."},
    {nullptr, nullptr, nullptr}};
const Function functions[] = {
    {"load", w_scene_load,
     "xg.scene.load(dir) -> Scene\n"
     "Reads a scene folder written by scene:save or `xgrasp scene`; error naming the file and "
     "the problem."},
    {"synthetic", w_scene_synthetic,
     "xg.scene.synthetic{split = \"train\", seed = 0, max_objects = 3, multi_fraction = 0.4, "
     "size_px = 224, width_px = size_px, height_px = size_px, res_mm = 1.5, camera = true, "
     "reprojected = false, objects = {Object, ...}, "
     "each_object_once = false, rest_pose = -1, realism = false} -> Scene [, Scene]\n"
     "A rendered table-top scene with 1..max_objects objects (more than one with probability "
     "multi_fraction) from the split's families (\"train\" or \"test\"), deterministic for "
     "the seed; size_px square (or width_px x height_px) at res_mm mm/px. camera also renders the "
     "perspective RGB-D view "
     "(the scene gets its camera pose); objects draws from these Objects instead of the "
     "families. reprojected = true (needs camera) also returns, second, the scene rebuilt from "
     "that noisy perspective RGB-D frame through the cloud pipeline (as xg.scene.from_rgbd) on "
     "the same pixel grid, carrying the first scene's ground-truth object masks. "
     "each_object_once places every one of `objects` once, in order (error when one does not "
     "fit); rest_pose >= 0 rests each object on its stable face of that rank (0 = the most "
     "probable) instead of a random one. realism draws the table, bin, object and light "
     "appearance, the sensor model (noise, holes, flying pixels, quantisation) and the camera "
     "pose (0.4-1.2 m, up to 45 degrees) per scene, as `xgrasp dataset --realism` does."},
    {nullptr, nullptr, nullptr}};

}  // namespace

void open_scene(lua_State* L) {
  register_type(L, kSceneType, methods,
                "The canonical top-down scene: RGB, height, validity, resolution, object masks.");
  register_module(L, "scene", functions,
                  "Scenes: synthetic, from folders, RGB-D files, Jacquard and Cornell.");
}

namespace {
void push_vec3(lua_State* L, const Eigen::Vector3d& v) {
  lua_createtable(L, 3, 0);
  for (int k = 0; k < 3; ++k) {
    lua_pushnumber(L, v[k]);
    lua_rawseti(L, -2, k + 1);
  }
}
}  // namespace

void push_pose(lua_State* L, const GraspPose& p) {
  lua_newtable(L);
  push_vec3(L, p.position);
  lua_setfield(L, -2, "position_m");
  push_vec3(L, p.approach);
  lua_setfield(L, -2, "approach");
  push_vec3(L, p.closing);
  lua_setfield(L, -2, "closing");
  const Eigen::Quaterniond q = p.orientation();
  lua_createtable(L, 4, 0);
  const double xyzw[4] = {q.x(), q.y(), q.z(), q.w()};
  for (int k = 0; k < 4; ++k) {
    lua_pushnumber(L, xyzw[k]);
    lua_rawseti(L, -2, k + 1);
  }
  lua_setfield(L, -2, "orientation_xyzw");
}

}  // namespace xg::lua
