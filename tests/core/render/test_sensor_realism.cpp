// The renderer's optional real-sensor terms (DepthNoise, Material, ColourResponse, rgb shift) and
// SceneRealism in generate_scene.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "core/objects/primitives.h"
#include "core/render/scene_renderer.h"
#include "core/scene/synthetic.h"

namespace xg {

namespace {

RenderItem box(double x, double y, double sx, double sy, double sz, uint16_t label) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(x, y, sz / 2);
  RenderItem item;
  item.mesh = make_box(Eigen::Vector3d(sx / 2, sy / 2, sz / 2), pose).mesh;
  item.colour = {20, 40, 200};
  item.label = label;
  return item;
}

CameraRenderOptions clean_camera() {  // straight down from 0.6 m, only the terms a test turns on
  CameraRenderOptions o;
  o.world_from_camera = look_at({0, 0, 0.6}, {0, 0, 0});
  o.noise.sigma_base_m = o.noise.sigma_quad_per_m = 0;
  o.noise.dropout = 0;
  o.noise.edge_width_px = 0;
  o.seed = 3;
  return o;
}

// Missing pixels in the row through the image centre, left and right of the box.
std::pair<int, int> missing_beside(const RgbdFrame& f) {
  const int v = int(f.intrinsics.cy), c = int(f.intrinsics.cx);
  int left = 0, right = 0;
  for (int u = 0; u < f.depth.cols; ++u)
    if (f.depth.at<float>(v, u) == 0) (u < c ? left : right)++;
  return {left, right};
}

}  // namespace

TEST(SensorRealism, DefaultsRenderAsBefore) {
  // Every new option at its default leaves the render bit for bit as the plain one.
  std::vector<RenderItem> items = {box(0, 0, 0.06, 0.06, 0.05, 1)};
  CameraRenderOptions o;
  o.world_from_camera = look_at({0.1, 0, 0.6}, {0, 0, 0});
  RgbdFrame a = render_camera(items, o);
  CameraRenderOptions p = o;
  p.noise.baseline_m = 0;
  p.response.enabled = false;
  RgbdFrame b = render_camera(items, p);
  EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.rgb, b.rgb, cv::NORM_INF), 0.0);
}

TEST(SensorRealism, ShadowsFallOnOneSideOnly) {
  std::vector<RenderItem> items = {box(0, 0, 0.06, 0.06, 0.1, 1)};
  CameraRenderOptions o = clean_camera();
  RgbdFrame none = render_camera(items, o);
  EXPECT_EQ(missing_beside(none), std::make_pair(0, 0));
  o.noise.baseline_m = 0.05;  // projector at camera +x: shadows to the left of the box
  auto [left, right] = missing_beside(render_camera(items, o));
  // fx b (1/z_top - 1/z_table) = 320 * 0.05 * (1/0.5 - 1/0.6) = 5.3 px
  EXPECT_NEAR(left, 5, 1);
  EXPECT_EQ(right, 0);
  o.noise.baseline_m = -0.05;
  auto [left2, right2] = missing_beside(render_camera(items, o));
  EXPECT_EQ(left2, 0);
  EXPECT_NEAR(right2, 5, 1);
}

TEST(SensorRealism, QuantisationStepsGrowWithDistance) {
  CameraRenderOptions o = clean_camera();
  o.noise.inverse_depth_step_per_m = 0.01;                   // dz = z^2 * 0.01: 3.6 mm at 0.6 m
  o.world_from_camera = look_at({0, -0.5, 0.6}, {0, 0, 0});  // oblique: depths vary over the table
  RgbdFrame f = render_camera({}, o);
  std::set<float> values;
  for (int v = 0; v < f.depth.rows; ++v)
    for (int u = 0; u < f.depth.cols; ++u) {
      const float z = f.depth.at<float>(v, u);
      if (z <= 0) continue;
      values.insert(z);
      const double steps = 1 / (z * o.noise.inverse_depth_step_per_m);
      EXPECT_NEAR(steps, std::round(steps), 1e-3) << z;
    }
  ASSERT_GT(values.size(), 3u);
  // Neighbouring levels are z^2 * step apart.
  std::vector<float> sorted(values.begin(), values.end());
  for (size_t k = 0; k + 1 < sorted.size(); ++k) {
    const double z = sorted[k];
    EXPECT_NEAR(sorted[k + 1] - z, z * z * 0.01, 0.2 * z * z * 0.01 + 1e-5);
  }
}

TEST(SensorRealism, FlyingPixelsLieBetweenBothSides) {
  std::vector<RenderItem> items = {box(0, 0, 0.06, 0.06, 0.1, 1)};
  CameraRenderOptions o = clean_camera();
  o.noise.edge_width_px = 1;
  RgbdFrame dropped = render_camera(items, o);
  o.noise.flying_pixels = 1;
  RgbdFrame flying = render_camera(items, o);
  int between = 0, lost = 0;
  for (int v = 0; v < flying.depth.rows; ++v)
    for (int u = 0; u < flying.depth.cols; ++u) {
      if (dropped.depth.at<float>(v, u) > 0) continue;
      ++lost;
      const float z = flying.depth.at<float>(v, u);
      if (z > 0.501f && z < 0.599f) ++between;
      EXPECT_TRUE(z == 0 || (z >= 0.499f && z <= 0.601f)) << z;
    }
  EXPECT_GT(lost, 50);
  EXPECT_GT(between, lost / 2);
}

TEST(SensorRealism, DarkAndShinySurfacesLoseDepth) {
  CameraRenderOptions o = clean_camera();
  RenderItem dark = box(-0.05, 0, 0.04, 0.04, 0.03, 1), shiny = box(0.05, 0, 0.04, 0.04, 0.03, 2);
  dark.colour = {10, 10, 10};
  shiny.colour = {200, 200, 200};
  shiny.material.depth_dropout = 0.5;
  o.noise.dark_threshold = 0.5;
  o.noise.dark_dropout = 1;
  RgbdFrame f = render_camera({dark, shiny}, o);
  auto missing_around = [&](double x) {
    int n = 0, all = 0;
    const auto& K = f.intrinsics;
    const int u0 = int(K.cx + K.fx * x / 0.57), v0 = int(K.cy);
    for (int v = v0 - 8; v <= v0 + 8; ++v)
      for (int u = u0 - 8; u <= u0 + 8; ++u, ++all) n += f.depth.at<float>(v, u) == 0;
    return double(n) / all;
  };
  EXPECT_GT(missing_around(-0.05), 0.6);  // image x is world x for this camera
  const double s = missing_around(0.05);
  EXPECT_GT(s, 0.1);
  EXPECT_LT(s, 0.9);
  EXPECT_EQ(missing_around(0.0), 0.0);  // the grey table between them keeps its depth
}

TEST(SensorRealism, ColourShiftAndResponse) {
  std::vector<RenderItem> items = {box(0, 0, 0.06, 0.06, 0.05, 1)};
  CameraRenderOptions o = clean_camera();
  RgbdFrame a = render_camera(items, o);
  o.rgb_shift_px = {3, -2};
  RgbdFrame b = render_camera(items, o);
  EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0.0);  // depth stays
  for (int v = 10; v < a.rgb.rows - 10; v += 7)
    for (int u = 10; u < a.rgb.cols - 10; u += 7)
      ASSERT_EQ(b.rgb.at<cv::Vec3b>(v, u), a.rgb.at<cv::Vec3b>(v + 2, u - 3));
  o.rgb_shift_px = {0, 0};
  o.response.enabled = true;
  o.response.gains = {1, 1, 0.5};  // red halved
  RgbdFrame c = render_camera(items, o);
  const cv::Vec3b pa = a.rgb.at<cv::Vec3b>(5, 5), pc = c.rgb.at<cv::Vec3b>(5, 5);
  EXPECT_EQ(pc[0], pa[0]);
  EXPECT_NEAR(pc[2], pa[2] / 2.0, 1.0);
}

TEST(SensorRealism, PatternsChangeColourNotGeometry) {
  std::vector<RenderItem> items = {box(0.02, 0, 0.05, 0.04, 0.03, 1)};
  TopDownOptions flat;
  Scene a = render_top_down(items, flat);
  for (Pattern p :
       {Pattern::Noise, Pattern::Wood, Pattern::Laminate, Pattern::Cloth, Pattern::Stripes}) {
    TopDownOptions t = flat;
    t.table_material.pattern = p;
    t.table_material.colour2 = {30, 60, 90};
    t.table_material.scale_m = 0.01;
    Scene b = render_top_down(items, t);
    EXPECT_EQ(cv::norm(a.height, b.height, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::countNonZero(a.objects != b.objects), 0);
    cv::Scalar mean, sd;
    cv::meanStdDev(b.rgb, mean, sd, b.objects == 0);
    EXPECT_GT(sd[0], 3.0) << int(p);  // the table is no longer one colour
    cv::meanStdDev(b.rgb, mean, sd, b.objects > 0);
    cv::Scalar mean_a, sd_a;
    cv::meanStdDev(a.rgb, mean_a, sd_a, a.objects > 0);
    EXPECT_NEAR(mean[2], mean_a[2], 2.0);  // the flat object keeps its colour
  }
}

TEST(SyntheticRealism, DeterministicSameObjectsAndWithinRanges) {
  std::set<std::string> sensors;
  int walls = 0, edge_objects = 0;
  for (uint64_t seed = 1; seed <= 24; ++seed) {
    SyntheticSceneOptions o;
    o.seed = seed;
    SyntheticScene plain = generate_scene(o);
    o.realism.enabled = true;
    SyntheticScene a = generate_scene(o), b = generate_scene(o);
    EXPECT_EQ(cv::norm(a.scene.rgb, b.scene.rgb, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(a.camera.depth, b.camera.depth, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(a.camera.rgb, b.camera.rgb, cv::NORM_INF), 0.0);
    // The objects of the plain scene are there, in the same poses; edge objects come after.
    ASSERT_GE(a.objects.size(), plain.objects.size());
    for (size_t k = 0; k < plain.poses.size(); ++k)
      EXPECT_TRUE(a.poses[k].isApprox(plain.poses[k], 1e-12));
    edge_objects += int(a.objects.size() - plain.objects.size());
    // Every listed object shows on the canvas; heights away from edge objects are as before.
    ASSERT_EQ(a.scene.object_info.size(), a.objects.size());
    for (const auto& info : a.scene.object_info)
      EXPECT_GT(cv::countNonZero(a.scene.objects == info.label), 0);
    if (a.objects.size() == plain.objects.size())
      EXPECT_EQ(cv::norm(a.scene.height, plain.scene.height, cv::NORM_INF), 0.0);
    // Walls and distractors stay off the canvas: label 0 and outside it.
    const double half = o.view.cols * o.view.m_per_px / 2;
    for (const auto& item : a.surroundings) {
      EXPECT_EQ(item.label, 0);
      bool inside = false;
      for (const auto& v : item.mesh.vertices)
        inside = inside || (std::abs(v.x()) < half - 1e-9 && std::abs(v.y()) < half - 1e-9);
      EXPECT_FALSE(inside);
    }
    walls += a.surroundings.size() == 4 && a.surroundings[0].mesh.vertices.size() == 36;
    // Camera: 0.4-1.2 m above the table, at most 45 degrees off vertical.
    const Eigen::Vector3d eye = a.camera.world_from_camera.translation();
    EXPECT_GE(eye.z(), 0.4 * std::cos(25 * M_PI / 180) - 1e-9);
    EXPECT_LE(eye.z(), 1.2 + 1e-9);
    const Eigen::Vector3d axis = a.camera.world_from_camera.linear().col(2);
    EXPECT_LE(std::acos(-axis.z()), 45.5 * M_PI / 180);
    EXPECT_GE(a.camera.intrinsics.fx, 300);
    EXPECT_LE(a.camera.intrinsics.fx, 625);
    sensors.insert(a.sensor);
  }
  EXPECT_GE(sensors.size(), 4u);
  EXPECT_GT(walls, 0);
  EXPECT_GT(edge_objects, 0);
}

}  // namespace xg
