#include "core/render/scene_renderer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/common/error.h"
#include "core/objects/primitives.h"
#include "core/scene/synthetic.h"

namespace xg {

namespace {

// A box with its base on the table, centred at (x, y), size in metres.
RenderItem box_item(double x, double y, double sx, double sy, double sz, uint16_t label) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(x, y, sz / 2);
  Part p = make_box(Eigen::Vector3d(sx / 2, sy / 2, sz / 2), pose);
  RenderItem item;
  item.mesh = p.mesh;
  item.colour = {20, 40, 200};
  item.label = label;
  return item;
}

}  // namespace

TEST(SceneRenderer, TopDownBoxHasItsHeightFootprintAndPlace) {
  // 45 x 30 mm box, 40 mm tall, centred 50 mm right of and 30 mm above the scene centre.
  Scene s = render_top_down({box_item(0.05, 0.03, 0.045, 0.030, 0.040, 3)});
  ASSERT_EQ(s.rows(), kDefaultSceneSize);
  Eigen::Vector2d px = s.world_to_pixel(0.05, 0.03);
  EXPECT_GT(px.x(), (s.cols() - 1) / 2.0);  // right
  EXPECT_LT(px.y(), (s.rows() - 1) / 2.0);  // up in the image
  EXPECT_EQ(s.objects.at<uint16_t>(int(std::round(px.y())), int(std::round(px.x()))), 3);
  EXPECT_NEAR(s.height.at<float>(int(std::round(px.y())), int(std::round(px.x()))), 0.040, 0.001);
  EXPECT_FLOAT_EQ(s.height.at<float>(5, 5), 0.f);
  int n = cv::countNonZero(s.objects);
  EXPECT_NEAR(n, 0.045 * 0.030 / (0.0015 * 0.0015), 2 * (30 + 20));  // area within a pixel ring
  // Round trip of the pixel/world mapping.
  Eigen::Vector2d w = s.pixel_to_world(px.x(), px.y());
  EXPECT_NEAR(w.x(), 0.05, 1e-12);
  EXPECT_NEAR(w.y(), 0.03, 1e-12);
  EXPECT_NO_THROW(s.validate("test"));
}

TEST(SceneRenderer, PerspectiveDepthMatchesTheGeometry) {
  CameraRenderOptions o;
  o.noise.enabled = false;
  o.world_from_camera = look_at({0, 0, 0.5}, {0, 0, 0});
  RgbdFrame f = render_camera({box_item(0, 0, 0.06, 0.06, 0.05, 1)}, o);
  const auto& K = o.intrinsics;
  float centre = f.depth.at<float>(int(K.cy), int(K.cx));
  EXPECT_NEAR(centre, 0.45, 0.001);
  // A table pixel near the corner: depth along the optical axis is the camera height.
  EXPECT_NEAR(f.depth.at<float>(10, 10), 0.5, 0.001);
  // Back-projecting a box pixel lands on the box top (z = 0.05) within a millimetre.
  int u = int(K.cx) + 10, v = int(K.cy) - 10;
  double z = f.depth.at<float>(v, u);
  Eigen::Vector3d p_cam((u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z);
  Eigen::Vector3d p = f.world_from_camera * p_cam;
  EXPECT_NEAR(p.z(), 0.05, 0.001);
  EXPECT_LT(std::abs(p.x()), 0.03);
  // Image right is world +x and image up is world +y for this camera (look_at's convention).
  EXPECT_GT(p.x(), 0);
  EXPECT_GT(p.y(), 0);
}

TEST(SceneRenderer, NoiseIsDeterministicAndRoughlyAsSpecified) {
  CameraRenderOptions o;
  o.world_from_camera = look_at({0, 0, 0.6}, {0, 0, 0});
  o.seed = 5;
  std::vector<RenderItem> items = {box_item(0, 0, 0.06, 0.06, 0.05, 1)};
  RgbdFrame a = render_camera(items, o), b = render_camera(items, o);
  EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0.0);
  o.seed = 6;
  RgbdFrame c = render_camera(items, o);
  EXPECT_GT(cv::norm(a.depth, c.depth, cv::NORM_INF), 0.0);
  // Table pixels: missing about `dropout` of the time; error sigma about base + quad (0.2)^2.
  int missing = 0, total = 0;
  double sq = 0;
  for (int v = 0; v < 40; ++v)
    for (int u = 0; u < 60; ++u) {
      ++total;
      float z = a.depth.at<float>(v, u);
      if (z == 0) {
        ++missing;
        continue;
      }
      sq += (z - 0.6) * (z - 0.6);
    }
  double sigma = std::sqrt(sq / (total - missing));
  EXPECT_NEAR(double(missing) / total, o.noise.dropout, 0.01);
  EXPECT_NEAR(sigma, o.noise.sigma_base_m + o.noise.sigma_quad_per_m * 0.04, 0.0004);
  // Depth edges lose their pixels: the box outline row has missing pixels.
  int edge_missing = 0;
  for (int v = 0; v < a.depth.rows; ++v)
    for (int u = 1; u < a.depth.cols; ++u)
      if (a.depth.at<float>(v, u) == 0 && a.depth.at<float>(v, u - 1) > 0.5) ++edge_missing;
  EXPECT_GT(edge_missing, 20);
}

TEST(SyntheticScene, DeterministicLabelledAndSplitAware) {
  SyntheticSceneOptions o;
  o.seed = 17;
  o.max_objects = 3;
  o.multi_fraction = 1.0;
  SyntheticScene a = generate_scene(o), b = generate_scene(o);
  EXPECT_EQ(cv::norm(a.scene.rgb, b.scene.rgb, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.scene.height, b.scene.height, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.camera.depth, b.camera.depth, cv::NORM_INF), 0.0);
  ASSERT_GE(a.objects.size(), 1u);
  ASSERT_EQ(a.scene.object_info.size(), a.objects.size());
  for (const auto& info : a.scene.object_info) {
    EXPECT_GT(cv::countNonZero(a.scene.objects == info.label), 0) << info.family;
    EXPECT_EQ(info.complex, family_info(info.family).complexity == Complexity::Complex);
  }
  // Objects rest on the table: the lowest point of each is at z = 0.
  for (const auto& item : a.items) {
    double low = 1e9;
    for (const auto& v : item.mesh.vertices) low = std::min(low, v.z());
    EXPECT_NEAR(low, 0.0, 1e-6);
  }
  // Test scenes draw from the test split: over many seeds a held-out family appears.
  bool held_out = false;
  for (uint64_t seed = 0; seed < 30 && !held_out; ++seed) {
    SyntheticSceneOptions t;
    t.split = Split::Test;
    t.seed = seed;
    t.render_camera = false;
    for (const auto& info : generate_scene(t).scene.object_info)
      held_out = held_out || family_info(info.family).test_only;
  }
  EXPECT_TRUE(held_out);
}

}  // namespace xg
