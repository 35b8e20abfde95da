// Lua type Cloud (a point cloud, PCL underneath) and module xg.cloud; the real-input constructors
// of xg.scene (RGB-D files, point clouds, Jacquard, Cornell) live here too since they share the
// camera-to-scene options.
#include "core/cloud/cloud_io.h"
#include "core/cloud/plane.h"
#include "core/cloud/point_cloud.h"
#include "core/cloud/reproject.h"
#include "core/cloud/segment.h"
#include "core/common/error.h"
#include "core/formats/cornell.h"
#include "core/formats/jacquard.h"
#include "core/formats/rgbd_files.h"
#include "core/io/image_io.h"
#include "core/scene/from_camera.h"
#include "scripting/modules.h"
#include "scripting/runtime.h"
#include "scripting/wrap_Image.h"
#include "scripting/wrap_Scene.h"

namespace xg::lua {

namespace {

constexpr const char* kCloudType = "Cloud";

PointCloud& check_cloud(lua_State* L, int idx) {
  return check_type<PointCloud>(L, idx, kCloudType);
}

void push_cloud(lua_State* L, PointCloud cloud) {
  push_type(L, kCloudType, std::make_shared<PointCloud>(std::move(cloud)));
}

// Field `key` of the table at idx as two numbers {a, b} (nullopt when absent or nil); an error
// naming `who` and the field when it is something else.
std::optional<Eigen::Vector2d> opt_field_pair(lua_State* L, int idx, const char* key,
                                              const char* who) {
  if (lua_type(L, idx) != LUA_TTABLE) return std::nullopt;
  std::optional<Eigen::Vector2d> out;
  if (lua_getfield(L, idx, key) != LUA_TNIL) {
    const bool table = lua_type(L, -1) == LUA_TTABLE && luaL_len(L, -1) == 2;
    Eigen::Vector2d v(NAN, NAN);
    for (int k = 0; table && k < 2; ++k) {
      lua_rawgeti(L, -1, k + 1);
      if (lua_type(L, -1) == LUA_TNUMBER) v[k] = lua_tonumber(L, -1);
      lua_pop(L, 1);
    }
    if (!v.allFinite()) raise_error(L, "%s: %s must be two numbers {a, b}", who, key);
    out = v;
  }
  lua_pop(L, 1);
  return out;
}

// Scene options from fields size_px, res_mm, centre_x_mm, centre_y_mm (or centre_mm = {x, y}),
// workspace ("auto"), workspace_mm = {w, h}, fill_holes and refine_pose_with_plane of the table
// at idx; errors name `who`.
SceneFromCloudOptions scene_options(lua_State* L, int idx, const char* who) {
  SceneFromCloudOptions o;
  o.rows = o.cols = opt_field_int(L, idx, "size_px", o.rows);
  o.m_per_px = opt_field_number(L, idx, "res_mm", o.m_per_px * 1000) / 1000;
  o.centre_xy.x() = opt_field_number(L, idx, "centre_x_mm", 0) / 1000;
  o.centre_xy.y() = opt_field_number(L, idx, "centre_y_mm", 0) / 1000;
  if (const auto c = opt_field_pair(L, idx, "centre_mm", who)) o.centre_xy = *c / 1000;
  o.fill_holes = opt_field_bool(L, idx, "fill_holes", o.fill_holes);
  o.fill_surfaces = opt_field_bool(L, idx, "fill_surfaces", o.fill_surfaces);
  o.refine_pose_with_plane =
      opt_field_bool(L, idx, "refine_pose_with_plane", o.refine_pose_with_plane);
  const std::string workspace = opt_field_string(L, idx, "workspace", "");
  const std::optional<Eigen::Vector2d> size = opt_field_pair(L, idx, "workspace_mm", who);
  if (!workspace.empty() && workspace != "auto")
    raise_error(L, "%s: workspace must be \"auto\" (or give workspace_mm = {w, h}), got \"%s\"",
                who, workspace.c_str());
  if (!workspace.empty() && size)
    raise_error(L, "%s: give workspace = \"auto\" or workspace_mm, not both", who);
  if (workspace == "auto") o.workspace.mode = WorkspaceMode::kAuto;
  if (size) {
    o.workspace.mode = WorkspaceMode::kSize;
    o.workspace.size_m = *size / 1000;
  }
  return o;
}

// Pushes a list of dataset grasps: {u, v, angle_deg, opening_mm, jaw_mm}.
void push_grasps(lua_State* L, const std::vector<DatasetGrasp>& grasps) {
  lua_createtable(L, int(grasps.size()), 0);
  for (size_t k = 0; k < grasps.size(); ++k) {
    lua_createtable(L, 0, 5);
    set_number(L, "u", grasps[k].centre_px.x());
    set_number(L, "v", grasps[k].centre_px.y());
    set_number(L, "angle_deg", grasps[k].angle_rad * 180 / M_PI);
    set_number(L, "opening_mm", grasps[k].opening_m * 1000);
    set_number(L, "jaw_mm", grasps[k].jaw_m * 1000);
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
}

int w_Cloud_size(lua_State* L) {
  lua_pushinteger(L, lua_Integer(check_cloud(L, 1).size()));
  return 1;
}
int w_Cloud_finite(lua_State* L) {
  lua_pushinteger(L, lua_Integer(check_cloud(L, 1).count_finite()));
  return 1;
}
int w_Cloud_organised(lua_State* L) {
  PointCloud& c = check_cloud(L, 1);
  lua_pushboolean(L, c.organised());
  lua_pushinteger(L, c.width);
  lua_pushinteger(L, c.height);
  return 3;
}
int w_Cloud_save(lua_State* L) {
  std::string path = check_path_arg(L, 2, true);
  PointCloud& c = check_cloud(L, 1);
  CloudFileOptions o;
  o.binary = opt_field_bool(L, 3, "binary", true);
  return catch_except(L, [&] {
    save_cloud(c, path, o);
    return 0;
  });
}
int w_Cloud_fit_plane(lua_State* L) {
  PointCloud& c = check_cloud(L, 1);
  PlaneFitOptions o;
  o.distance_threshold_m =
      opt_field_number(L, 2, "threshold_mm", o.distance_threshold_m * 1000) / 1000;
  Plane p;
  catch_except(L, [&] {
    p = fit_support_plane(c, o);
    return 0;
  });
  lua_newtable(L);
  set_number(L, "a", p.coefficients()[0]);
  set_number(L, "b", p.coefficients()[1]);
  set_number(L, "c", p.coefficients()[2]);
  set_number(L, "d", p.coefficients()[3]);
  set_number(L, "inliers", double(p.inliers));
  return 1;
}
int w_Cloud_to_scene(lua_State* L) {
  PointCloud& c = check_cloud(L, 1);
  SceneFromCloudOptions o = scene_options(L, 2, "cloud:to_scene");
  bool world = opt_field_bool(L, 2, "world", false);
  std::shared_ptr<Scene> s;
  cv::Mat labels;
  catch_except(L, [&] {
    // A world-frame cloud is a posed one (identity pose): its floor may re-level it.
    CameraCloudInfo info;
    if (world) info.world_from_camera = Eigen::Isometry3d::Identity();
    info.segment = true;
    FrameScene made = scene_from_camera(c, o, info);
    s = std::make_shared<Scene>(std::move(made.scene));
    labels = std::move(made.segments);
    return 0;
  });
  push_scene(L, std::move(s));
  push_image(L, std::move(labels));
  return 2;
}

int w_cloud_load(lua_State* L) {
  std::string path = check_path_arg(L, 1, false);
  PointCloud c;
  catch_except(L, [&] {
    c = load_cloud(path);
    return 0;
  });
  push_cloud(L, std::move(c));
  return 1;
}

int w_cloud_from_rgbd(lua_State* L) {
  check_table_arg(L, 1);
  std::string rgb = opt_path_field(L, 1, "rgb", false),
              depth = opt_path_field(L, 1, "depth", false),
              camera = opt_path_field(L, 1, "camera", false);
  PointCloud c;
  catch_except(L, [&] {
    if (depth.empty() || camera.empty())
      fail("xg.cloud.from_rgbd: 'depth' and 'camera' are required");
    c = cloud_from_rgbd(load_rgbd(rgb, depth, camera));
    return 0;
  });
  push_cloud(L, std::move(c));
  return 1;
}

// The Image in field `key` of the table at idx (nullopt when absent or nil); an error naming
// `who` and the field when it is something else.
std::optional<cv::Mat> opt_image_field(lua_State* L, int idx, const char* key, const char* who) {
  std::optional<cv::Mat> out;
  if (lua_getfield(L, idx, key) != LUA_TNIL) {
    const cv::Mat* m = test_type<cv::Mat>(L, -1, kImageType);
    if (!m) raise_error(L, "%s: %s must be an Image, got %s", who, key, luaL_typename(L, -1));
    out = *m;
  }
  lua_pop(L, 1);
  return out;
}

// Pushes the two results of the camera-scene constructors: the scene (named `name` unless empty)
// and the 16-bit label Image of its segments.
int push_frame_scene(lua_State* L, FrameScene made, const std::string& name) {
  auto s = std::make_shared<Scene>(std::move(made.scene));
  if (!name.empty()) s->name = name;
  push_scene(L, std::move(s));
  push_image(L, std::move(made.segments));
  return 2;
}

int w_scene_from_rgbd(lua_State* L) {
  check_table_arg(L, 1);
  std::string rgb = opt_path_field(L, 1, "rgb", false),
              depth = opt_path_field(L, 1, "depth", false),
              camera = opt_path_field(L, 1, "camera", false);
  const std::string name = opt_field_string(L, 1, "name", "");
  const std::string family = opt_field_string(L, 1, "family", "ground truth");
  const std::optional<cv::Mat> gt = opt_image_field(L, 1, "labels", "xg.scene.from_rgbd");
  SceneFromCloudOptions o = scene_options(L, 1, "xg.scene.from_rgbd");
  FrameScene made;
  catch_except(L, [&] {
    if (depth.empty() || camera.empty())
      fail("xg.scene.from_rgbd: 'depth' and 'camera' are required");
    RgbdFrame f = load_rgbd(rgb, depth, camera);
    if (gt && gt->size() != f.depth.size())
      fail("xg.scene.from_rgbd: labels are ", gt->cols, " x ", gt->rows, ", depth '", depth,
           "' is ", f.depth.cols, " x ", f.depth.rows);
    made = scene_from_camera(f, o, gt ? *gt : cv::Mat(), family, true);
    return 0;
  });
  return push_frame_scene(L, std::move(made), name);
}

// xg.scene.from_views{{rgb =, depth =, camera =, labels =}, ..., <scene options>} -> Scene,
// labels: several posed views fused into one scene (scene_from_views).
int w_scene_from_views(lua_State* L) {
  const char* who = "xg.scene.from_views";
  check_table_arg(L, 1);
  struct View {
    std::string rgb, depth, camera;
    std::optional<cv::Mat> labels;
  };
  std::vector<View> views;
  const lua_Integer n = luaL_len(L, 1);
  for (lua_Integer k = 1; k <= n; ++k) {
    lua_rawgeti(L, 1, k);
    if (!lua_istable(L, -1))
      raise_error(L, "%s: view %d must be a table {rgb =, depth =, camera =}, got %s", who, int(k),
                  luaL_typename(L, -1));
    const int t = lua_gettop(L);
    View v{opt_path_field(L, t, "rgb", false), opt_path_field(L, t, "depth", false),
           opt_path_field(L, t, "camera", false), opt_image_field(L, t, "labels", who)};
    if (v.depth.empty() || v.camera.empty())
      raise_error(L, "%s: view %d: 'depth' and 'camera' are required", who, int(k));
    views.push_back(std::move(v));
    lua_pop(L, 1);
  }
  if (views.empty()) raise_error(L, "%s: no views: give {{depth =, camera =}, ...}", who);
  const std::string name = opt_field_string(L, 1, "name", "");
  const std::string family = opt_field_string(L, 1, "family", "ground truth");
  SceneFromCloudOptions o = scene_options(L, 1, who);
  FrameScene made;
  catch_except(L, [&] {
    std::vector<RgbdFrame> frames;
    std::vector<cv::Mat> gt;
    bool any_labels = false;
    for (const View& v : views) {
      frames.push_back(load_rgbd(v.rgb, v.depth, v.camera));
      if (v.labels && v.labels->size() != frames.back().depth.size())
        fail(who, ": view ", frames.size(), ": labels are ", v.labels->cols, " x ", v.labels->rows,
             ", depth '", v.depth, "' is ", frames.back().depth.cols, " x ",
             frames.back().depth.rows);
      gt.push_back(v.labels ? *v.labels : cv::Mat());
      any_labels = any_labels || v.labels;
    }
    if (!any_labels) gt.clear();
    try {
      made = scene_from_views(frames, o, gt, family, true);
    } catch (const Error& e) {
      // Name the camera files of the views without a pose.
      std::string files;
      for (size_t k = 0; k < frames.size(); ++k)
        if (!frames[k].has_pose) files += (files.empty() ? "'" : ", '") + views[k].camera + "'";
      if (frames.size() > 1 && !files.empty())
        fail(e.what(), " (no world_from_camera in ", files, ")");
      throw;
    }
    return 0;
  });
  return push_frame_scene(L, std::move(made), name);
}

// xg.cloud.frame_labels{...} -> Image, info: a real frame's ground truth in its depth pixels.
int w_cloud_frame_labels(lua_State* L) {
  const char* who = "xg.cloud.frame_labels";
  check_table_arg(L, 1);
  std::string rgb = opt_path_field(L, 1, "rgb", false),
              depth = opt_path_field(L, 1, "depth", false),
              camera = opt_path_field(L, 1, "camera", false),
              mask = opt_path_field(L, 1, "mask", false),
              bg_depth = opt_path_field(L, 1, "background_depth", false),
              bg_rgb = opt_path_field(L, 1, "background_rgb", false);
  FrameLabelOptions fo;
  fo.min_depth_difference_m =
      opt_field_number(L, 1, "min_depth_difference_mm", fo.min_depth_difference_m * 1000) / 1000;
  fo.min_colour_difference =
      opt_field_number(L, 1, "min_colour_difference", fo.min_colour_difference);
  fo.fill_background_px = opt_field_int(L, 1, "fill_background_px", fo.fill_background_px);
  fo.min_object_px = opt_field_int(L, 1, "min_object_px", fo.min_object_px);
  cv::Mat labels;
  std::string source;
  bool colour = false;
  int64_t object_pixels = 0;
  double instances = 0;
  catch_except(L, [&] {
    if (depth.empty() || camera.empty()) fail(who, ": 'depth' and 'camera' are required");
    fo.validate(who);
    if (mask.empty() == bg_depth.empty())
      fail(who, ": give exactly one of 'mask' and 'background_depth'");
    const RgbdFrame frame = load_rgbd(rgb, depth, camera);
    if (!mask.empty()) {
      source = "mask";
      const cv::Mat m = load_image(mask);
      if (m.size() != frame.depth.size())
        fail(who, ": mask '", mask, "' is ", m.cols, " x ", m.rows, ", depth '", depth, "' is ",
             frame.depth.cols, " x ", frame.depth.rows);
      try {
        labels = labels_from_mask(m, fo);
      } catch (const Error& e) {
        fail(who, ": '", mask, "': ", e.what());
      }
    } else {
      source = "background";
      // The background is the same camera's capture: the same intrinsics, size and depth scale.
      const RgbdFrame bg = load_rgbd(bg_rgb, bg_depth, camera);
      colour = !rgb.empty() && !bg_rgb.empty();
      labels = labels_from_background(frame.depth, colour ? frame.rgb : cv::Mat(), bg.depth,
                                      colour ? bg.rgb : cv::Mat(), fo);
    }
    object_pixels = cv::countNonZero(labels);
    cv::minMaxLoc(labels, nullptr, &instances);
    return 0;
  });
  push_image(L, std::move(labels));
  lua_createtable(L, 0, 4);
  lua_pushstring(L, source.c_str());
  lua_setfield(L, -2, "source");
  set_int(L, "objects", int64_t(instances));
  set_int(L, "object_pixels", object_pixels);
  lua_pushboolean(L, colour);
  lua_setfield(L, -2, "colour");
  return 2;
}

int w_scene_jacquard(lua_State* L) {
  std::string prefix = check_path_arg(L, 1, false);
  JacquardOptions o;
  o.size = opt_field_int(L, 2, "size_px", o.size);
  o.m_per_px = opt_field_number(L, 2, "res_mm", o.m_per_px * 1000) / 1000;
  o.workspace_m = opt_field_number(L, 2, "workspace_mm", 0) / 1000;
  o.depth =
      opt_field_bool(L, 2, "stereo", false) ? JacquardDepth::kStereo : JacquardDepth::kPerfect;
  std::shared_ptr<Scene> s;
  std::vector<DatasetGrasp> grasps;
  catch_except(L, [&] {
    JacquardScene j = load_jacquard(prefix, o);
    grasps = std::move(j.grasps);
    s = std::make_shared<Scene>(std::move(j.scene));
    return 0;
  });
  push_scene(L, std::move(s));
  push_grasps(L, grasps);
  return 2;
}

int w_scene_cornell(lua_State* L) {
  std::string path = check_path_arg(L, 1, false);
  CornellOptions o;
  o.scene = scene_options(L, 2, "xg.scene.cornell");
  std::shared_ptr<Scene> s;
  std::vector<DatasetGrasp> grasps;
  catch_except(L, [&] {
    CornellScene c = load_cornell(path, o);
    grasps = std::move(c.positives);
    s = std::make_shared<Scene>(std::move(c.scene));
    return 0;
  });
  push_scene(L, std::move(s));
  push_grasps(L, grasps);
  return 2;
}

// xg.scene.segment(scene [, opts]) -> Scene, labels, segments: the PCL segmentation of a
// canonical scene's own height map (one world point per measured pixel), as a scene whose object
// masks are the segments.
int w_scene_segment(lua_State* L) {
  const Scene& in = check_scene(L, 1);
  SegmentationOptions so;
  so.min_height_m = opt_field_number(L, 2, "min_height_mm", so.min_height_m * 1000) / 1000;
  so.cluster_tolerance_m = opt_field_number(L, 2, "cluster_tolerance_mm", 0) / 1000;
  so.min_cluster_points = opt_field_int(L, 2, "min_cluster_points", so.min_cluster_points);
  so.min_cluster_pixels = opt_field_int(L, 2, "min_cluster_pixels", so.min_cluster_pixels);
  const bool walls = opt_field_bool(L, 2, "walls", true);
  std::shared_ptr<Scene> out;
  cv::Mat labels;
  struct Segment {
    int label;
    int64_t pixels;
    double u, v;
  };
  std::vector<Segment> segments;
  catch_except(L, [&] {
    if (so.cluster_tolerance_m < 0)
      fail("xg.scene.segment: cluster_tolerance_mm must be >= 0, got ",
           so.cluster_tolerance_m * 1000);
    SceneFromCloudOptions o;
    o.rows = in.rows();
    o.cols = in.cols();
    o.m_per_px = in.m_per_px;
    o.fill_holes = false;
    PointCloud cloud;
    for (int v = 0; v < in.rows(); ++v)
      for (int u = 0; u < in.cols(); ++u) {
        if (!in.valid.at<uint8_t>(v, u)) continue;
        const Eigen::Vector2d xy = in.pixel_to_world(u, v);
        const float z = in.height.at<float>(v, u);
        cloud.points.emplace_back(float(xy.x()), float(xy.y()), z);
        // The walls a height map implies: from this pixel down to a lower right or lower
        // neighbour, one point per pixel step (they show no pixel: the top point wins).
        if (!walls) continue;
        for (const auto& [du, dv] :
             {std::pair{1, 0}, std::pair{0, 1}, std::pair{-1, 0}, std::pair{0, -1}}) {
          const int nu = u + du, nv = v + dv;
          if (nu < 0 || nv < 0 || nu >= in.cols() || nv >= in.rows() ||
              !in.valid.at<uint8_t>(nv, nu))
            continue;
          const float low = in.height.at<float>(nv, nu);
          for (double w = z - in.m_per_px; w > low; w -= in.m_per_px)
            cloud.points.emplace_back(float(xy.x()), float(xy.y()), float(w));
        }
      }
    cloud.width = int(cloud.points.size());
    cloud.height = 1;
    labels = segment_objects(cloud, o, so);
    double max_label = 0;
    cv::minMaxLoc(labels, nullptr, &max_label);
    segments.resize(size_t(max_label));
    for (size_t k = 0; k < segments.size(); ++k) segments[k] = {int(k) + 1, 0, 0, 0};
    for (int v = 0; v < labels.rows; ++v)
      for (int u = 0; u < labels.cols; ++u) {
        const int l = labels.at<uint16_t>(v, u);
        if (l == 0) continue;
        Segment& g = segments[size_t(l - 1)];
        ++g.pixels;
        g.u += u;
        g.v += v;
      }
    out = std::make_shared<Scene>(in);
    out->objects = labels.clone();
    out->object_info.clear();
    for (Segment& g : segments) {
      if (g.pixels > 0) g.u /= double(g.pixels), g.v /= double(g.pixels);
      out->object_info.push_back({g.label, "segment", false, 0});
    }
    return 0;
  });
  push_scene(L, std::move(out));
  push_image(L, std::move(labels));
  lua_createtable(L, int(segments.size()), 0);
  for (size_t k = 0; k < segments.size(); ++k) {
    lua_createtable(L, 0, 4);
    set_int(L, "label", segments[k].label);
    set_int(L, "pixels", segments[k].pixels);
    lua_createtable(L, 2, 0);
    lua_pushnumber(L, segments[k].u);
    lua_rawseti(L, -2, 1);
    lua_pushnumber(L, segments[k].v);
    lua_rawseti(L, -2, 2);
    lua_setfield(L, -2, "centroid_px");
    lua_rawseti(L, -2, lua_Integer(k + 1));
  }
  return 3;
}

#define XG_SCENE_OPTIONS                                                               \
  "size_px = 224, res_mm = 1.5, centre_x_mm = 0, centre_y_mm = 0, fill_holes = true, " \
  "fill_surfaces = true"
#define XG_SCENE_OPTIONS_DOC                                                                   \
  "The scene is size_px square at res_mm mm/px, centred on world (centre_x_mm, "               \
  "centre_y_mm); fill_surfaces fills the pixels no camera pixel fell in (a distant or "        \
  "tilted camera) from the small smooth triangles between neighbouring camera pixels, never "  \
  "across an object's edge or into its shadow; fill_holes then fills isolated missing pixels " \
  "from their measured neighbours."
#define XG_WORKSPACE_OPTIONS "workspace = \"auto\" | workspace_mm = {w, h}, centre_mm = {x, y}"
#define XG_WORKSPACE_OPTIONS_DOC                                                               \
  " The workspace sets the scene's size at res_mm instead of size_px: workspace_mm a size in " \
  "mm centred on centre_mm (as centre_x_mm, centre_y_mm), or workspace = \"auto\" fitted to "  \
  "the measured support region after levelling (the points within 10 mm of z = 0, for a bin "  \
  "its floor inside the walls: from the first to the last scene column and row holding at "    \
  "least a tenth of the median count of such points, centred on it). A side beyond 4096 px "   \
  "(or under 32) is an error; scene:workspace() records it."

const Function methods[] = {
    {"size", w_Cloud_size, "cloud:size() -> integer\nThe number of points, NaN ones included."},
    {"finite", w_Cloud_finite, "cloud:finite() -> integer\nThe number of finite points."},
    {"organised", w_Cloud_organised,
     "cloud:organised() -> boolean, width, height\n"
     "Whether the points form an image grid (as from a depth camera), and its size."},
    {"save", w_Cloud_save,
     "cloud:save(path [, {binary = true}])\n"
     "Writes PCD or PLY (by extension) atomically; a PCD keeps the organised grid. Error naming "
     "the path for an unknown extension or a failed write."},
    {"fit_plane", w_Cloud_fit_plane,
     "cloud:fit_plane{threshold_mm = 4} -> {a =, b =, c =, d =, inliers =}\n"
     "The support plane a x + b y + c z + d = 0 (metres) by RANSAC with an inlier band of "
     "threshold_mm; error when no plane is found."},
    {"to_scene", w_Cloud_to_scene,
     "cloud:to_scene{" XG_SCENE_OPTIONS ", " XG_WORKSPACE_OPTIONS
     ", world = false, refine_pose_with_plane = true} -> "
     "Scene, labels\n"
     "The canonical scene of the cloud and a 16-bit label Image of the objects above the table. "
     "A camera-frame cloud (world = false) is levelled on its fitted support plane "
     "first; a world-frame one (world = true) is re-levelled onto the floor fitted in it when "
     "that is off z = 0 (refine_pose_with_plane, as in xg.scene.from_rgbd). " XG_SCENE_OPTIONS_DOC
         XG_WORKSPACE_OPTIONS_DOC},
    {nullptr, nullptr, nullptr}};
const Function functions[] = {
    {"load", w_cloud_load,
     "xg.cloud.load(path) -> Cloud\n"
     "Reads a .pcd or .ply file (organised PCD keeps its grid, colours when present); error "
     "naming the file when it is missing, corrupt, or has no finite point."},
    {"from_rgbd", w_cloud_from_rgbd,
     "xg.cloud.from_rgbd{rgb = PATH, depth = PATH, camera = PATH} -> Cloud\n"
     "The organised camera-frame cloud of a depth image (16-bit PNG scaled by the camera's "
     "depth_scale, or float TIFF in metres) with the camera JSON; rgb is optional. Error when "
     "depth or camera is missing, or naming the file that is bad."},
    {"frame_labels", w_cloud_frame_labels,
     "xg.cloud.frame_labels{depth = PATH, camera = PATH, rgb = PATH, mask = PATH | "
     "background_depth = PATH, background_rgb = PATH, min_depth_difference_mm = 20, "
     "min_colour_difference = 0.3, fill_background_px = 8, min_object_px = 100} -> Image, "
     "{source =, objects =, object_pixels =, colour =}\n"
     "A real frame's ground truth as a 16-bit instance label Image of its depth pixels (0 = no "
     "object, 1..K largest first), for from_rgbd's labels. From mask: a 16-bit label image as "
     "it is; an 8-bit grey or colour label image (two or more values or colours, each on at "
     "least min_object_px pixels) one instance per value; a binary mask's non-zero pixels "
     "split into 8-connected components. From "
     "background_depth (the empty view, same camera): object where the depth is more than "
     "min_depth_difference_mm nearer than the background's (its holes filled from measured "
     "pixels within fill_background_px), or, with rgb and background_rgb, where a colour "
     "channel differs by more than min_colour_difference (of 255); regions and holes under "
     "min_object_px pixels are cleaned. Error naming the file that is missing or does not "
     "match the depth image."},
    {nullptr, nullptr, nullptr}};
const Function scene_functions[] = {
    {"from_rgbd", w_scene_from_rgbd,
     "xg.scene.from_rgbd{rgb = PATH, depth = PATH, camera = PATH, " XG_SCENE_OPTIONS
     ", " XG_WORKSPACE_OPTIONS
     ", refine_pose_with_plane = true, labels = Image, family = \"ground truth\", name = \"\"} "
     "-> Scene, labels\n"
     "The canonical scene of an RGB-D frame (through the camera pose in the JSON, or the fitted "
     "support plane) and a 16-bit label Image of the objects above the table (PCL segments). "
     "With a pose and refine_pose_with_plane, the floor is fitted in the pose's world frame (a "
     "plane within 15 deg of its z, within 10 cm of z = 0 over the canvas) and, when it is more "
     "than 2 mm off z = 0, the scene is re-levelled onto it (scene.json's levelling records it; "
     "a plane further off is not taken for the floor: the pose is kept, with a warning). "
     "labels (16-bit, the depth image's size, e.g. from xg.cloud.frame_labels) is the frame's "
     "ground truth: it travels with the depth pixels through the same levelling and "
     "reprojection, and becomes the scene's object masks (objects of that family). name names "
     "the scene. " XG_SCENE_OPTIONS_DOC XG_WORKSPACE_OPTIONS_DOC},
    {"from_views", w_scene_from_views,
     "xg.scene.from_views{{rgb = PATH, depth = PATH, camera = PATH, labels = Image}, "
     "..., " XG_SCENE_OPTIONS ", " XG_WORKSPACE_OPTIONS
     ", refine_pose_with_plane = true, family = \"ground truth\", name = \"\"} -> Scene, "
     "labels\n"
     "Several cameras, one scene: each view (rgb and labels optional) is levelled with its own "
     "pose and floor as in xg.scene.from_rgbd, workspace = \"auto\" covers the union of the "
     "views' support regions, and the world points of all views are drawn into one height map: "
     "each pixel shows the highest surface any camera measured there, coloured by the camera "
     "whose point it is, valid where any camera measured. Each view's labels keep their own "
     "objects (view k's are offset by the largest label of the views before it). The scene's "
     "camera is the first view's; scene:workspace() counts the views and says how each was "
     "levelled. With several views every camera file needs world_from_camera (an error names "
     "those without); one view is xg.scene.from_rgbd. " XG_SCENE_OPTIONS_DOC
         XG_WORKSPACE_OPTIONS_DOC},
    {"segment", w_scene_segment,
     "xg.scene.segment(scene [, {min_height_mm = 5, cluster_tolerance_mm = 0, "
     "min_cluster_points = 30, min_cluster_pixels = 10, walls = true}]) -> Scene, labels, "
     "segments\n"
     "Objects from geometry alone, for methods that must not see ground truth: the scene's "
     "height map as a cloud (one point per measured pixel; walls adds the vertical steps "
     "between neighbours, one point per pixel of height) segmented by PCL (points above "
     "min_height_mm, Euclidean clusters within cluster_tolerance_mm, 0 = 2 pixels). Returns a "
     "copy of the scene whose object masks are the segments (family \"segment\"; any ground "
     "truth replaced), the 16-bit label Image, and the segments {{label =, pixels =, "
     "centroid_px = {u, v}}, ...} largest first (labels 1..K)."},
    {"jacquard", w_scene_jacquard,
     "xg.scene.jacquard(prefix_or_dir [, {size_px = 224, res_mm = 1.5, workspace_mm = 0, stereo "
     "= false}]) -> Scene, grasps\n"
     "A Jacquard scene by file prefix (\".../0_1a2b3c\") or a folder with one scene: the object "
     "mask as ground truth and the dataset's grasps {{u =, v =, angle_deg =, opening_mm =, "
     "jaw_mm =}, ...} in scene pixels. workspace_mm is the source image's physical width (0: "
     "size_px * res_mm); stereo uses the stereo depth instead of the perfect one."},
    {"cornell", w_scene_cornell,
     "xg.scene.cornell(pcd_path [, {" XG_SCENE_OPTIONS "}]) -> Scene, grasps\n"
     "A Cornell scene from its pcdNNNN.txt file (the PNG and cpos file next to it) and its "
     "positive grasps {{u =, v =, angle_deg =, opening_mm =, jaw_mm =}, ...}."},
    {nullptr, nullptr, nullptr}};

#undef XG_SCENE_OPTIONS
#undef XG_SCENE_OPTIONS_DOC
#undef XG_WORKSPACE_OPTIONS
#undef XG_WORKSPACE_OPTIONS_DOC

}  // namespace

void open_cloud(lua_State* L) {
  register_type(L, kCloudType, methods, "A point cloud (PCL underneath), metres.");
  register_module(L, "cloud", functions, "Point clouds from files and RGB-D frames.");
  // Add the real-input constructors to xg.scene (created by open_scene).
  extend_module(L, "scene", scene_functions);
}

}  // namespace xg::lua
