// The frame-to-scene module (core/scene/from_camera.h): the pixel mappings both ways, the one
// pipeline against its steps composed by hand (what each caller used to do), the workspace (a
// size asked, or fitted to a bin's floor), several posed views fused into one scene, and the
// errors.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cmath>
#include <limits>

#include "core/cloud/segment.h"
#include "core/scene/from_camera.h"
#include "core/scene/grid.h"
#include "tests/core/cloud/synthetic_scene.h"

namespace xg {

namespace {

using test::error_of;

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// Pixel for pixel and bit for bit.
void expect_same_mat(const cv::Mat& a, const cv::Mat& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  ASSERT_EQ(a.type(), b.type()) << what;
  EXPECT_EQ(cv::norm(a != b, cv::NORM_L1), 0) << what;
}

void expect_same_scene(const Scene& a, const Scene& b) {
  expect_same_mat(a.rgb, b.rgb, "rgb");
  expect_same_mat(a.height, b.height, "height");
  expect_same_mat(a.valid, b.valid, "valid");
  EXPECT_EQ(a.objects.empty(), b.objects.empty());
  if (!a.objects.empty()) expect_same_mat(a.objects, b.objects, "objects");
  EXPECT_EQ(a.m_per_px, b.m_per_px);
  EXPECT_EQ(a.source, b.source);
  EXPECT_TRUE(a.world_from_camera.matrix() == b.world_from_camera.matrix())
      << a.world_from_camera.matrix() << "\nvs\n"
      << b.world_from_camera.matrix();
  EXPECT_EQ(a.levelling.method, b.levelling.method);
  EXPECT_EQ(a.camera.has_value(), b.camera.has_value());
}

// The scene frame: the world frame moved so that centre_xy is the origin.
Eigen::Isometry3d shift(const SceneGrid& g) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(-g.centre_xy.x(), -g.centre_xy.y(), 0);
  return t;
}

// A bin: a 60 x 40 cm floor (world z = 0) inside walls 12 cm high and 1 cm thick, standing on a
// table 5 cm lower, with `boxes` on its floor.
constexpr double kBinX = 0.30, kBinY = 0.20, kWall = 0.01, kWallHeight = 0.12, kTable = -0.05;

std::vector<test::SynthBox> bin_walls() {
  const cv::Vec3b grey(90, 90, 90);
  return {{{kBinX + kWall / 2, 0}, {kWall, 2 * (kBinY + kWall)}, kWallHeight, 0, grey},
          {{-kBinX - kWall / 2, 0}, {kWall, 2 * (kBinY + kWall)}, kWallHeight, 0, grey},
          {{0, kBinY + kWall / 2}, {2 * (kBinX + kWall), kWall}, kWallHeight, 0, grey},
          {{0, -kBinY - kWall / 2}, {2 * (kBinX + kWall), kWall}, kWallHeight, 0, grey}};
}

// Exact depth and colour of the bin seen from `pose` (has_pose set).
RgbdFrame render_bin(const Eigen::Isometry3d& pose, const std::vector<test::SynthBox>& boxes) {
  test::SynthScene bin;
  bin.world_from_camera = pose;
  bin.boxes = bin_walls();
  bin.boxes.insert(bin.boxes.end(), boxes.begin(), boxes.end());
  bin.ground = [](const Eigen::Vector3d& o, const Eigen::Vector3d& d, cv::Vec3b& colour) {
    if (!(d.z() < 0)) return std::numeric_limits<double>::infinity();
    const double t0 = -o.z() / d.z(), t1 = (kTable - o.z()) / d.z();
    const Eigen::Vector3d p0 = o + t0 * d, p1 = o + t1 * d;
    if (std::abs(p0.x()) <= kBinX && std::abs(p0.y()) <= kBinY) {
      colour = cv::Vec3b(30, 30, 190);
      return t0;
    }
    colour = cv::Vec3b(150, 150, 150);
    return std::abs(p1.x()) > kBinX + kWall || std::abs(p1.y()) > kBinY + kWall
               ? t1
               : std::numeric_limits<double>::infinity();
  };
  RgbdFrame f = test::render(bin);
  f.has_pose = true;
  f.world_from_camera = pose;
  return f;
}

// Two boxes on the bin floor, one near a corner.
std::vector<test::SynthBox> bin_boxes() {
  return {{{0.05, -0.02}, {0.08, 0.05}, 0.06, 25 * M_PI / 180, {40, 200, 40}},
          {{-0.22, 0.13}, {0.05, 0.05}, 0.09, 0, {200, 60, 40}}};
}

// The true height at world (x, y): a box's top, a wall's top, or the floor (NaN outside the bin).
double true_height(double x, double y) {
  double h = std::abs(x) <= kBinX && std::abs(y) <= kBinY ? 0 : NAN;
  for (const test::SynthBox& b : bin_walls())
    if (b.contains_xy(x, y)) h = b.height;
  for (const test::SynthBox& b : bin_boxes())
    if (b.contains_xy(x, y)) h = b.height;
  return h;
}

}  // namespace

TEST(FromCamera, AutoWorkspaceFitsTheBinFloor) {
  // Straight down from 1 m, a little off the bin's middle: the whole floor in view, and the table
  // around the bin (5 cm lower) too.
  const RgbdFrame frame = render_bin(test::look_at({0.04, -0.03, 1.0}, {0.01, 0, 0}), bin_boxes());
  SceneFromCloudOptions o;
  o.workspace.mode = WorkspaceMode::kAuto;
  const FrameScene made = scene_from_camera(frame, o);
  const Scene& s = made.scene;
  // 600 x 400 mm at 1.5 mm/px: 400 x 267 px, centred on the floor.
  EXPECT_NEAR(s.cols(), 400, 2);
  EXPECT_NEAR(s.rows(), 267, 2);
  EXPECT_EQ(s.workspace.method, "auto");
  EXPECT_LT(s.workspace.centre_xy.norm(), 0.003) << s.workspace.centre_xy.transpose();
  EXPECT_NEAR(s.workspace.size_m.x(), s.cols() * 0.0015, 1e-12);
  EXPECT_NEAR(s.workspace.size_m.y(), s.rows() * 0.0015, 1e-12);
  EXPECT_GT(s.workspace.support_px, 50000);
  EXPECT_EQ(s.workspace.views, 1);
  EXPECT_EQ(s.levelling.method, "pose");
  // The scene's frame has its origin at the workspace centre.
  const Eigen::Isometry3d want =
      shift(SceneGrid{s.rows(), s.cols(), 0.0015, s.workspace.centre_xy}) * frame.world_from_camera;
  EXPECT_LT((s.world_from_camera.matrix() - want.matrix()).norm(), 1e-12);
  // Almost every pixel is measured, and the boxes stand where they are.
  EXPECT_GT(cv::countNonZero(s.valid), s.rows() * s.cols() * 95 / 100);
  const Eigen::Vector2d corner =
      s.world_to_pixel(-0.22 - s.workspace.centre_xy.x(), 0.13 - s.workspace.centre_xy.y());
  EXPECT_NEAR(s.height.at<float>(int(std::lround(corner.y())), int(std::lround(corner.x()))), 0.09,
              0.002);
  // The default stays the 224 px square on the given centre.
  const Scene plain = scene_from_rgbd(frame, SceneFromCloudOptions{});
  EXPECT_EQ(plain.cols(), 224);
  EXPECT_EQ(plain.rows(), 224);
  EXPECT_EQ(plain.workspace.method, "grid");
  EXPECT_EQ(plain.workspace.centre_xy, Eigen::Vector2d::Zero());
}

TEST(FromCamera, WorkspaceSizeIsExactlyTheOneAsked) {
  const RgbdFrame frame = render_bin(test::look_at({0.04, -0.03, 1.0}, {0.01, 0, 0}), bin_boxes());
  SceneFromCloudOptions o;
  o.workspace.mode = WorkspaceMode::kSize;
  o.workspace.size_m = {0.45, 0.3};
  o.centre_xy = {0.02, -0.01};
  const FrameScene made = scene_from_camera(frame, o);
  EXPECT_EQ(made.scene.cols(), 300);
  EXPECT_EQ(made.scene.rows(), 200);
  EXPECT_EQ(made.scene.workspace.method, "size");
  EXPECT_EQ(made.scene.workspace.centre_xy, o.centre_xy);
  EXPECT_NEAR(made.scene.workspace.size_m.x(), 0.45, 1e-12);
  // The same as the grid asked in pixels (the levelling canvas included).
  SceneFromCloudOptions grid = o;
  grid.workspace.mode = WorkspaceMode::kGrid;
  grid.cols = 300;
  grid.rows = 200;
  expect_same_scene(made.scene, scene_from_rgbd(frame, grid));
  // A size between pixels rounds to the nearest: 400 mm is 267 px at 1.5 mm/px.
  o.workspace.size_m = {0.6, 0.4};
  const Scene tote = scene_from_rgbd(frame, o);
  EXPECT_EQ(tote.cols(), 400);
  EXPECT_EQ(tote.rows(), 267);
}

TEST(FromCamera, WorkspaceErrorsNameTheSize) {
  const RgbdFrame frame = render_bin(test::look_at({0.04, -0.03, 1.0}, {0.01, 0, 0}), bin_boxes());
  SceneFromCloudOptions o;
  o.workspace.mode = WorkspaceMode::kSize;
  o.workspace.size_m = {6.9, 0.9};
  std::string e = error_of([&] { scene_from_camera(frame, o); });
  EXPECT_TRUE(has(e,
                  "scene_from_camera: workspace size: the size asked is 6900 x 900 mm (4600 x "
                  "600 px at 1.50 mm/px), beyond the 4096 px a side"))
      << e;
  o.workspace.size_m = {0.03, 0.3};
  e = error_of([&] { scene_from_camera(frame, o); });
  EXPECT_TRUE(has(e, "smaller than the 32 px a side")) << e;
  o.workspace.size_m = {-0.3, 0.3};
  e = error_of([&] { scene_from_camera(frame, o); });
  EXPECT_TRUE(has(e,
                  "scene_from_camera: workspace size must be positive and finite, got -300 x "
                  "300 mm"))
      << e;
  // No support region: the pose puts the floor 0.5 m below z = 0 (and too far to re-level).
  RgbdFrame lifted = frame;
  lifted.world_from_camera.translation().z() += 0.5;
  o.workspace.mode = WorkspaceMode::kAuto;
  e = error_of([&] { scene_from_camera(lifted, o); });
  EXPECT_TRUE(has(e,
                  "scene_from_camera: workspace auto: no support region: 0 scene pixels hold "
                  "points within 10 mm of the floor"))
      << e;
  // Too large a support region at a fine resolution.
  o.m_per_px = 0.00012;
  e = error_of([&] { scene_from_camera(frame, o); });
  EXPECT_TRUE(has(e, "workspace auto: the support region is")) << e;
  EXPECT_TRUE(has(e, "beyond the 4096 px a side")) << e;
}

TEST(FromCamera, TwoViewsFuseIntoOneScene) {
  // Two cameras about 30 degrees off vertical from either side: each misses what the boxes and
  // the walls hide from it.
  const RgbdFrame a = render_bin(test::look_at({0.45, -0.05, 0.8}, {0.02, 0, 0}), bin_boxes());
  const RgbdFrame b = render_bin(test::look_at({-0.42, 0.08, 0.8}, {-0.02, 0, 0}), bin_boxes());
  SceneFromCloudOptions o;
  o.workspace.mode = WorkspaceMode::kAuto;
  const FrameScene fused = scene_from_views({a, b}, o);
  const Scene& s = fused.scene;
  EXPECT_NEAR(s.cols(), 400, 2);
  EXPECT_NEAR(s.rows(), 267, 2);
  EXPECT_LT(s.workspace.centre_xy.norm(), 0.003);
  EXPECT_EQ(s.workspace.views, 2);
  ASSERT_EQ(s.workspace.view_levelling.size(), 2u);
  EXPECT_EQ(s.workspace.view_levelling[1].method, "pose");
  EXPECT_EQ(s.source, "rgbd");
  ASSERT_TRUE(s.camera.has_value());
  const Eigen::Isometry3d first =
      shift(SceneGrid{s.rows(), s.cols(), 0.0015, s.workspace.centre_xy}) * a.world_from_camera;
  EXPECT_LT((s.world_from_camera.matrix() - first.matrix()).norm(), 1e-12);
  // The height map is the boxes, the walls and the floor within a few mm (pixels on an edge
  // aside).
  int compared = 0, off = 0;
  for (int v = 0; v < s.rows(); ++v)
    for (int u = 0; u < s.cols(); ++u) {
      if (!s.valid.at<uint8_t>(v, u)) continue;
      const Eigen::Vector2d xy = s.pixel_to_world(u, v) + s.workspace.centre_xy;
      const double h = true_height(xy.x(), xy.y());
      bool edge = false;  // the truth changes within 2 px
      for (int du = -2; du <= 2 && !edge; du += 4)
        for (int dv = -2; dv <= 2 && !edge; dv += 4) {
          const double n = true_height(xy.x() + du * 0.0015, xy.y() + dv * 0.0015);
          edge = !(n == h);
        }
      if (edge || std::isnan(h)) continue;
      ++compared;
      off += std::abs(s.height.at<float>(v, u) - h) > 0.003;
    }
  EXPECT_GT(compared, s.rows() * s.cols() * 9 / 10);
  EXPECT_LT(off, compared / 200) << off << " of " << compared;
  // Validity is the union of what either camera saw: each view alone on the same grid, without
  // hole filling, against the fusion.
  SceneFromCloudOptions same = o;
  same.workspace.mode = WorkspaceMode::kSize;
  same.workspace.size_m = s.workspace.size_m;
  same.centre_xy = s.workspace.centre_xy;
  same.fill_holes = false;
  const Scene fa = scene_from_rgbd(a, same), fb = scene_from_rgbd(b, same);
  const Scene fab = scene_from_views({a, b}, same).scene;
  ASSERT_EQ(fab.valid.size(), fa.valid.size());
  expect_same_mat(fab.valid, fa.valid | fb.valid, "valid");
  EXPECT_GT(cv::countNonZero(fab.valid), cv::countNonZero(fa.valid) + 1000);
  EXPECT_GT(cv::countNonZero(fab.valid), cv::countNonZero(fb.valid) + 1000);
  // The highest surface per pixel.
  cv::Mat top;
  cv::max(fa.height, fb.height, top);
  expect_same_mat(fab.height, top, "height");
  // One view is scene_from_camera exactly.
  expect_same_scene(scene_from_views({a}, o).scene, scene_from_camera(a, o).scene);
  // Each view's labels keep their objects: view 2's are offset by view 1's largest.
  cv::Mat la(a.depth.size(), CV_16U, cv::Scalar(0)), lb(b.depth.size(), CV_16U, cv::Scalar(0));
  la(cv::Rect(300, 200, 40, 40)).setTo(2);
  lb(cv::Rect(300, 200, 40, 40)).setTo(1);
  const Scene labelled = scene_from_views({a, b}, same, {la, lb}).scene;
  ASSERT_EQ(labelled.object_info.size(), 2u);
  EXPECT_EQ(labelled.object_info[0].label, 2);
  EXPECT_EQ(labelled.object_info[1].label, 3);
}

TEST(FromCamera, ViewsWithoutAPoseAreNotFused) {
  RgbdFrame a = render_bin(test::look_at({0.45, -0.05, 0.8}, {0.02, 0, 0}), bin_boxes());
  RgbdFrame b = render_bin(test::look_at({-0.42, 0.08, 0.8}, {-0.02, 0, 0}), bin_boxes());
  b.has_pose = false;
  SceneFromCloudOptions o;
  std::string e = error_of([&] { scene_from_views({a, b}, o); });
  EXPECT_TRUE(has(e,
                  "scene_from_views: views without world_from_camera cannot be fused: view 2 "
                  "of 2"))
      << e;
  // One view without a pose is levelled on its fitted plane, as ever.
  EXPECT_EQ(scene_from_views({b}, o).scene.levelling.method, "plane");
  e = error_of([&] { scene_from_views({}, o); });
  EXPECT_TRUE(has(e, "scene_from_views: no views given")) << e;
  b.has_pose = true;
  e = error_of([&] { scene_from_views({a, b}, o, {cv::Mat()}); });
  EXPECT_TRUE(has(e, "scene_from_views: 1 label images for 2 views")) << e;
  e = error_of([&] { scene_from_views({a, b}, o, {cv::Mat(), cv::Mat(4, 4, CV_16U)}); });
  EXPECT_TRUE(has(e, "scene_from_views: view 2: labels are 4 x 4")) << e;
}

TEST(FromCamera, CameraPixelWorldRoundTripTiltedPose) {
  const CameraIntrinsics k{615.0, 605.0, 318.4, 243.7, 640, 480};
  // Looking down at the table from the side, tilted about two axes.
  const Eigen::Isometry3d pose = test::look_at({0.21, -0.33, 0.48}, {0.02, 0.05, 0});
  for (double u : {0.0, 17.25, 320.0, 639.0})
    for (double v : {0.0, 101.5, 479.0})
      for (double z : {0.3, 0.62, 1.5}) {
        const Eigen::Vector3d w = deproject(k, pose, u, v, z);
        EXPECT_LT((pose.inverse() * w - deproject(k, u, v, z)).norm(), 1e-12);
        const Eigen::Vector3d back = project(k, pose, w);
        EXPECT_NEAR(back.x(), u, 1e-9);
        EXPECT_NEAR(back.y(), v, 1e-9);
        EXPECT_NEAR(back.z(), z, 1e-12);
        // The ray through the pixel meets the plane at that point's height in that point.
        const auto on = deproject_onto_plane(k, pose, u, v, w.z());
        ASSERT_TRUE(on.has_value());
        EXPECT_LT((*on - w).norm(), 1e-9);
      }
  // The plane behind the camera and a ray parallel to the plane are not met.
  EXPECT_FALSE(deproject_onto_plane(k, pose, 320, 240, 1.0).has_value());
  const Eigen::Isometry3d level = test::look_at({0, 0, 0.5}, {0, 1, 0.5});  // looking sideways
  EXPECT_FALSE(deproject_onto_plane(k, level, k.cx, k.cy, 0).has_value());
  EXPECT_TRUE(deproject_onto_plane(k, level, k.cx, k.cy + 100, 0).has_value());  // below the axis
}

TEST(FromCamera, CloudFromDepthIsTheDeprojection) {
  const CameraIntrinsics k{500.0, 510.0, 15.5, 11.0, 32, 24};
  cv::Mat depth(24, 32, CV_32F);
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) depth.at<float>(v, u) = 0.4f + 0.001f * float(u + 3 * v);
  depth.at<float>(3, 4) = 0;  // missing
  const PointCloud c = cloud_from_depth(depth, k);
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const Eigen::Vector3f& p = c.points[size_t(v * depth.cols + u)];
      if (u == 4 && v == 3) {
        EXPECT_TRUE(std::isnan(p.z()));
        continue;
      }
      const Eigen::Vector3f want = deproject(k, u, v, depth.at<float>(v, u)).cast<float>();
      EXPECT_EQ(p, want) << u << ", " << v;
    }
}

TEST(FromCamera, SceneGridPixelWorldRoundTrip) {
  SceneGrid g;
  EXPECT_EQ(g.rows, 224);
  EXPECT_EQ(g.cols, 224);
  EXPECT_EQ(g.m_per_px, 0.0015);
  EXPECT_EQ(kDefaultSceneSize, 224);
  EXPECT_EQ(kDefaultMetresPerPixel, 0.0015);
  g.rows = 101;
  g.cols = 150;
  g.m_per_px = 0.002;
  g.centre_xy = {0.03, -0.05};
  // The centre pixel shows the centre; image up is world +y.
  const Eigen::Vector2d c = g.pixel_to_world(74.5, 50);
  EXPECT_NEAR(c.x(), 0.03, 1e-15);
  EXPECT_NEAR(c.y(), -0.05, 1e-15);
  EXPECT_GT(g.pixel_to_world(74.5, 10).y(), c.y());
  for (double u : {0.0, 33.3, 149.0})
    for (double v : {0.0, 71.0, 100.0}) {
      const Eigen::Vector2d w = g.pixel_to_world(u, v);
      const Eigen::Vector2d back = g.world_to_pixel(w.x(), w.y());
      EXPECT_NEAR(back.x(), u, 1e-9);
      EXPECT_NEAR(back.y(), v, 1e-9);
    }
  // A Scene's grid: its image size and resolution, centred on its own origin.
  Scene s;
  s.rgb = cv::Mat(20, 30, CV_8UC3);
  s.m_per_px = 0.001;
  const SceneGrid sg = s.grid();
  EXPECT_EQ(sg.rows, 20);
  EXPECT_EQ(sg.cols, 30);
  EXPECT_EQ(sg.m_per_px, 0.001);
  EXPECT_EQ(s.pixel_to_world(3, 4), sg.pixel_to_world(3, 4));
  EXPECT_EQ(s.world_to_pixel(0.01, -0.002), sg.world_to_pixel(0.01, -0.002));
  // The options carry the grid.
  SceneFromCloudOptions o(g);
  EXPECT_EQ(o.rows, 101);
  EXPECT_EQ(o.grid().centre_xy, g.centre_xy);
}

TEST(FromCamera, ScenePointIndexIsTheGridMapping) {
  // The z-buffer bins each point into the grid pixel nearest to it, as written out here.
  const test::SynthScene synth = test::two_boxes();
  RgbdFrame frame = test::render(synth);
  frame.has_pose = true;
  frame.world_from_camera = synth.world_from_camera;
  SceneFromCloudOptions o;
  o.rows = 150;
  o.cols = 170;
  o.m_per_px = 0.0021;
  o.centre_xy = {-0.013, 0.027};
  o.fill_holes = false;
  o.fill_surfaces = false;
  const PointCloud world = world_cloud_from_rgbd(frame, o).cloud;
  const cv::Mat index = scene_point_index(world, o);
  cv::Mat want(o.rows, o.cols, CV_32S, cv::Scalar(-1));
  for (size_t i = 0; i < world.size(); ++i) {
    const Eigen::Vector3f& p = world.points[i];
    if (!p.allFinite()) continue;
    const double u = (p.x() - o.centre_xy.x()) / o.m_per_px + (o.cols - 1) / 2.0;
    const double v = (o.rows - 1) / 2.0 - (p.y() - o.centre_xy.y()) / o.m_per_px;
    const double fu = std::floor(u + 0.5), fv = std::floor(v + 0.5);
    if (fu < 0 || fv < 0 || fu >= o.cols || fv >= o.rows) continue;
    int& w = want.at<int>(int(fv), int(fu));
    if (w < 0 || world.points[size_t(w)].z() < p.z()) w = int(i);
  }
  expect_same_mat(index, want, "index");
  EXPECT_GT(cv::countNonZero(index >= 0), o.rows * o.cols / 2);
}

TEST(FromCamera, DistantTiltedCameraGivesAClosedSurfaceButKeepsItsShadow) {
  // A 6 cm cube seen from 1.2 m at 60 deg off vertical: the camera's pixels land about 4 mm apart
  // along the view on the 1.5 mm grid, so the z-buffer alone leaves most of the floor empty; the
  // triangles between neighbouring camera pixels close it, at the true heights, while the floor
  // hidden behind the cube (its shadow, 10 cm long) stays unmeasured.
  test::SynthScene synth;
  const double tilt = 60 * M_PI / 180, range = 1.2, h = 0.06;
  synth.world_from_camera =
      test::look_at({0, -range * std::sin(tilt), range * std::cos(tilt)}, {0, 0, 0});
  synth.boxes.push_back({{0, 0}, {0.06, 0.06}, h, 0, {40, 200, 40}});
  RgbdFrame frame = test::render(synth);
  frame.has_pose = true;
  frame.world_from_camera = synth.world_from_camera;
  SceneFromCloudOptions bare;  // the z-buffer alone
  bare.refine_pose_with_plane = false;
  bare.fill_surfaces = false;
  bare.fill_holes = false;
  SceneFromCloudOptions surfaces = bare, filled = bare;
  surfaces.fill_surfaces = true;
  filled.fill_surfaces = filled.fill_holes = true;  // the defaults
  const Scene a = scene_from_rgbd(frame, bare), s = scene_from_rgbd(frame, surfaces),
              b = scene_from_rgbd(frame, filled);
  // Measured share and worst height error over a world rectangle.
  auto region = [](const Scene& s, double x0, double x1, double y0, double y1, double want) {
    int n = 0, measured = 0;
    double worst = 0;
    for (int v = 0; v < s.rows(); ++v)
      for (int u = 0; u < s.cols(); ++u) {
        const Eigen::Vector2d xy = s.pixel_to_world(u, v);
        if (xy.x() < x0 || xy.x() > x1 || xy.y() < y0 || xy.y() > y1) continue;
        ++n;
        if (!s.valid.at<uint8_t>(v, u)) continue;
        ++measured;
        worst = std::max(worst, std::abs(s.height.at<float>(v, u) - want));
      }
    return std::make_pair(double(measured) / std::max(n, 1), worst);
  };
  const auto floor_a = region(a, -0.10, 0.10, -0.15, -0.05, 0);
  const auto floor_b = region(b, -0.10, 0.10, -0.15, -0.05, 0);
  const auto top_b = region(b, -0.025, 0.025, -0.025, 0.025, h);
  EXPECT_LT(floor_a.first, 0.5) << "the z-buffer alone should leave gaps at this range";
  EXPECT_GT(floor_b.first, 0.99);
  EXPECT_LT(floor_b.second, 0.001);
  EXPECT_GT(top_b.first, 0.99);
  EXPECT_LT(top_b.second, 0.002);
  // The shadow: from the cube's far side (y = 3 cm) to h tan(tilt) beyond it; its middle.
  const double shadow_end = 0.03 + h * std::tan(tilt);
  const auto shadow_b = region(b, -0.02, 0.02, 0.04, shadow_end - 0.01, 0);
  EXPECT_EQ(shadow_b.first, 0) << "the step at the cube's edge was bridged into its shadow";
  // Where the z-buffer had a point, the surfaces keep it.
  const cv::Mat both = a.valid != 0;
  EXPECT_EQ(cv::norm(a.height, s.height, cv::NORM_INF, both), 0);
}

TEST(FromCamera, FramePipelineEqualsItsSteps) {
  const test::SynthScene synth = test::two_boxes();
  RgbdFrame frame = test::render(synth);
  for (bool posed : {false, true}) {
    frame.has_pose = posed;
    frame.world_from_camera = synth.world_from_camera;
    SceneFromCloudOptions o;
    o.centre_xy = {0.01, -0.02};
    const FrameScene made = scene_from_camera(frame, o, cv::Mat(), "ground truth", true);
    // The steps composed as the callers did before.
    const WorldCloud world = world_cloud_from_rgbd(frame, o);
    Scene want = scene_from_world_cloud(world.cloud, o);
    want.source = "rgbd";
    want.camera = frame.intrinsics;
    want.world_from_camera = shift(o) * world.world_from_camera;
    want.levelling = world.levelling;
    SCOPED_TRACE(posed ? "posed" : "plane");
    expect_same_scene(made.scene, want);
    EXPECT_EQ(made.scene.levelling.method.substr(0, 4), posed ? "pose" : "plan");
    expect_same_mat(made.segments, segment_objects(world.cloud, o), "segments");
    expect_same_mat(made.segments, segment_objects(frame, o), "segments of the frame");
    // The shorthand is the pipeline's scene.
    expect_same_scene(scene_from_rgbd(frame, o), made.scene);
    EXPECT_TRUE(scene_from_camera(frame, o).segments.empty());
  }
}

TEST(FromCamera, CloudPipelineEqualsItsSteps) {
  const test::SynthScene synth = test::two_boxes();
  const RgbdFrame frame = test::render(synth);
  const PointCloud camera = cloud_from_rgbd(frame);
  SceneFromCloudOptions o;
  o.rows = 180;
  o.cols = 200;
  // No pose: the support plane (Scene::from_cloud, Cornell, Cloud:to_scene{world = false}).
  CameraCloudInfo info;
  info.segment = true;
  FrameScene made = scene_from_camera(camera, o, info);
  WorldCloud world = world_cloud_from_camera_cloud(camera, std::nullopt, o);
  Scene want = scene_from_world_cloud(world.cloud, o);
  want.world_from_camera = world.world_from_camera;
  want.levelling = world.levelling;
  expect_same_scene(made.scene, want);
  EXPECT_EQ(made.scene.source, "cloud");
  EXPECT_FALSE(made.scene.camera.has_value());
  ASSERT_TRUE(made.world.plane.has_value());
  expect_same_mat(made.segments, segment_objects(world.cloud, o), "segments");

  // A world-frame cloud (Cloud:to_scene{world = true}): identity pose, levelled on its floor.
  const PointCloud in_world = transform_cloud(camera, synth.world_from_camera);
  info = {};
  info.world_from_camera = Eigen::Isometry3d::Identity();
  info.camera = frame.intrinsics;
  made = scene_from_camera(in_world, o, info);
  world = world_cloud_from_camera_cloud(in_world, Eigen::Isometry3d::Identity(), o);
  want = scene_from_world_cloud(world.cloud, o);
  want.world_from_camera = world.world_from_camera;
  want.levelling = world.levelling;
  want.camera = frame.intrinsics;
  expect_same_scene(made.scene, want);
  EXPECT_EQ(made.scene.levelling.method.substr(0, 4), "pose");
  EXPECT_TRUE(made.segments.empty());

  // Point labels travel with their points.
  std::vector<uint16_t> labels(camera.size(), 0);
  for (size_t i = 0; i < labels.size(); i += 3) labels[i] = 7;
  info = {};
  info.point_labels = &labels;
  info.family = "box";
  made = scene_from_camera(camera, o, info);
  world = world_cloud_from_camera_cloud(camera, std::nullopt, o);
  want = scene_from_world_cloud(world.cloud, o, labels, "box");
  want.world_from_camera = world.world_from_camera;
  want.levelling = world.levelling;
  expect_same_scene(made.scene, want);
  ASSERT_EQ(made.scene.object_info.size(), 1u);
  EXPECT_EQ(made.scene.object_info[0].family, "box");
}

TEST(FromCamera, ErrorsNameTheFunctionAndTheValue) {
  const test::SynthScene synth = test::two_boxes();
  RgbdFrame frame = test::render(synth);
  SceneFromCloudOptions o;

  RgbdFrame bad = frame;
  bad.intrinsics.fx = 0;
  std::string e = error_of([&] { scene_from_camera(bad, o); });
  EXPECT_TRUE(has(e,
                  "scene_from_camera: intrinsics: focal lengths must be in (0, 1e6] px, "
                  "got fx=0"))
      << e;
  bad = frame;
  bad.intrinsics.cy = std::numeric_limits<double>::quiet_NaN();
  e = error_of([&] { scene_from_rgbd(bad, o); });
  EXPECT_TRUE(has(e, "scene_from_camera: intrinsics: principal point")) << e;
  EXPECT_TRUE(has(e, "cy=nan")) << e;
  bad = frame;
  bad.intrinsics.width = 320;
  e = error_of([&] { scene_from_camera(bad, o); });
  EXPECT_TRUE(has(e, "cloud_from_depth: depth is 640 x 480 but the intrinsics say 320 x 480")) << e;

  SceneFromCloudOptions small = o;
  small.rows = 0;
  e = error_of([&] { scene_from_camera(frame, small); });
  EXPECT_TRUE(has(e, "scene_from_camera: scene size must be in [1, 16384], got 224 x 0")) << e;
  SceneFromCloudOptions coarse = o;
  coarse.m_per_px = 0.1;
  e = error_of([&] { scene_from_camera(cloud_from_rgbd(frame), coarse); });
  EXPECT_TRUE(has(e, "scene_from_camera: resolution 100 mm/px is outside (0.1, 50)")) << e;
  SceneGrid g;
  g.centre_xy.x() = std::numeric_limits<double>::infinity();
  e = error_of([&] { g.validate("grid"); });
  EXPECT_TRUE(has(e, "grid: centre_xy must be finite")) << e;

  e = error_of([&] { scene_from_camera(frame, o, cv::Mat(10, 20, CV_16U)); });
  EXPECT_TRUE(has(e, "scene_from_camera: labels are 20 x 10, the depth image is 640 x 480")) << e;
  e = error_of([&] { scene_from_camera(frame, o, cv::Mat(480, 640, CV_32F)); });
  EXPECT_TRUE(has(e, "scene_from_camera: labels must be a 16-bit")) << e;
  std::vector<uint16_t> few(3, 0);
  CameraCloudInfo info;
  info.point_labels = &few;
  e = error_of([&] { scene_from_camera(cloud_from_rgbd(frame), o, info); });
  EXPECT_TRUE(has(e, "3 point labels for 307200 points")) << e;
}

}  // namespace xg
