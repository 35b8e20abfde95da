// Cloud area: depth -> cloud, PCD/PLY files, support plane, world frame, reprojection into the
// canonical scene and segmentation, checked against analytic box-on-table fixtures.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/cloud/cloud_io.h"
#include "core/cloud/plane.h"
#include "core/cloud/point_cloud.h"
#include "core/cloud/reproject.h"
#include "core/cloud/segment.h"
#include "core/common/error.h"
#include "tests/core/cloud/synthetic_scene.h"
#include "tests/test_util.h"

namespace xg {

namespace {

using test::error_of;

using test::contains;

// Median of the scene heights over the pixels set in `mask` shrunk by `margin` pixels.
double median_height(const Scene& s, const cv::Mat& mask, int margin) {
  std::vector<float> h;
  for (int v = margin; v < s.rows() - margin; ++v)
    for (int u = margin; u < s.cols() - margin; ++u) {
      bool inside = true;
      for (int dv = -margin; dv <= margin && inside; ++dv)
        for (int du = -margin; du <= margin && inside; ++du)
          inside = mask.at<uint8_t>(v + dv, u + du) != 0;
      if (inside && s.valid.at<uint8_t>(v, u)) h.push_back(s.height.at<float>(v, u));
    }
  if (h.empty()) return -1;
  std::nth_element(h.begin(), h.begin() + long(h.size() / 2), h.end());
  return h[h.size() / 2];
}

cv::Mat above(const Scene& s, double z) {
  cv::Mat m(s.rows(), s.cols(), CV_8U, cv::Scalar(0));
  for (int v = 0; v < s.rows(); ++v)
    for (int u = 0; u < s.cols(); ++u)
      if (s.valid.at<uint8_t>(v, u) && s.height.at<float>(v, u) > z) m.at<uint8_t>(v, u) = 255;
  return m;
}

PointCloud small_cloud(bool organised, bool color) {
  PointCloud c;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> uni(-1.f, 1.f);
  const int w = 7, h = organised ? 5 : 1;
  const int n = organised ? w * h : 40;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int i = 0; i < n; ++i) {
    if (organised && i % 6 == 2)
      c.points.emplace_back(nan, nan, nan);
    else
      c.points.emplace_back(uni(rng), uni(rng), 0.5f + uni(rng) * 0.25f);
    if (color) c.colors.emplace_back(uint8_t(i * 5), uint8_t(255 - i * 3), uint8_t(i * 7 % 256));
  }
  c.width = organised ? w : n;
  c.height = h;
  return c;
}

using test::write_text;

}  // namespace

TEST(CloudDepth, BackProjectsThroughThePinhole) {
  CameraIntrinsics k{500, 400, 3.5, 2.0, 8, 5};
  cv::Mat depth(5, 8, CV_32F, cv::Scalar(2.0f));
  depth.at<float>(1, 1) = 0;                                        // missing
  depth.at<float>(2, 2) = std::numeric_limits<float>::quiet_NaN();  // invalid
  depth.at<float>(3, 3) = -1;                                       // invalid
  cv::Mat bgr(5, 8, CV_8UC3, cv::Scalar(1, 2, 3));
  const PointCloud c = cloud_from_depth(depth, k, bgr);
  ASSERT_EQ(c.width, 8);
  ASSERT_EQ(c.height, 5);
  ASSERT_TRUE(c.organised());
  EXPECT_EQ(c.count_finite(), 40u - 3u);
  const Eigen::Vector3f p = c.points[size_t(4 * 8 + 7)];  // (u, v) = (7, 4)
  EXPECT_NEAR(p.x(), (7 - 3.5) * 2.0 / 500, 1e-6);
  EXPECT_NEAR(p.y(), (4 - 2.0) * 2.0 / 400, 1e-6);
  EXPECT_NEAR(p.z(), 2.0, 1e-6);
  EXPECT_TRUE(std::isnan(c.points[size_t(1 * 8 + 1)].x()));
  EXPECT_EQ(c.colors[5], cv::Vec3b(1, 2, 3));

  EXPECT_TRUE(contains(error_of([&] {
                         cloud_from_depth(depth, {0, 400, 3.5, 2, 8, 5});
                       }),
                       "focal lengths"));
  EXPECT_TRUE(contains(error_of([&] {
                         cloud_from_depth(depth, {500, 400, 3.5, 2, 9, 5});
                       }),
                       "depth is 8 x 5 but the intrinsics say 9 x 5"));
  cv::Mat d16(5, 8, CV_16U, cv::Scalar(1));
  EXPECT_TRUE(contains(error_of([&] { cloud_from_depth(d16, k); }), "CV_32F"));
}

TEST(CloudIo, PcdAndPlyRoundTripPreservePoints) {
  const auto dir = test::temp_dir();
  for (bool color : {false, true})
    for (bool binary : {false, true}) {
      const PointCloud org = small_cloud(true, color);
      const std::string pcd =
          (dir / ("c" + std::to_string(color) + std::to_string(binary) + ".pcd")).string();
      save_cloud(org, pcd, {binary});
      const PointCloud back = load_cloud(pcd);
      ASSERT_EQ(back.width, org.width);
      ASSERT_EQ(back.height, org.height);
      ASSERT_EQ(back.size(), org.size());
      EXPECT_EQ(back.has_color(), color);
      for (size_t i = 0; i < org.size(); ++i) {
        if (!org.points[i].allFinite()) {
          EXPECT_FALSE(back.points[i].allFinite()) << i;
          continue;
        }
        EXPECT_LT((back.points[i] - org.points[i]).norm(), 1e-6) << pcd << " point " << i;
        if (color) {
          EXPECT_EQ(back.colors[i], org.colors[i]) << i;
        }
      }

      // PLY keeps the finite points, in order.
      const std::string ply =
          (dir / ("c" + std::to_string(color) + std::to_string(binary) + ".ply")).string();
      save_cloud(org, ply, {binary});
      const PointCloud pb = load_cloud(ply);
      const PointCloud finite = remove_invalid(org);
      ASSERT_EQ(pb.size(), finite.size()) << ply;
      EXPECT_EQ(pb.has_color(), color);
      for (size_t i = 0; i < finite.size(); ++i) {
        EXPECT_LT((pb.points[i] - finite.points[i]).norm(), 1e-6) << ply << " point " << i;
        if (color) {
          EXPECT_EQ(pb.colors[i], finite.colors[i]) << i;
        }
      }
    }
  // No temporary files are left behind.
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_FALSE(contains(e.path().filename().string(), ".tmp.")) << e.path();
}

TEST(CloudIo, BadFilesGiveClearErrors) {
  const auto dir = test::temp_dir();
  const std::string missing = (dir / "none.pcd").string();
  std::string e = error_of([&] { load_cloud(missing); });
  EXPECT_TRUE(contains(e, "load_cloud") && contains(e, missing) && contains(e, "missing")) << e;

  write_text(dir / "empty.pcd", "");
  e = error_of([&] { load_cloud((dir / "empty.pcd").string()); });
  EXPECT_TRUE(contains(e, "empty.pcd") && contains(e, "empty")) << e;

  write_text(dir / "junk.pcd", "this is not a point cloud\n\x01\x02\x03 garbage\n");
  e = error_of([&] { load_cloud((dir / "junk.pcd").string()); });
  EXPECT_TRUE(contains(e, "junk.pcd") && contains(e, "corrupt")) << e;

  write_text(dir / "junk.ply", "ply\nformat nonsense 9.9\nelement vertex banana\n");
  e = error_of([&] { load_cloud((dir / "junk.ply").string()); });
  EXPECT_TRUE(contains(e, "junk.ply") && contains(e, "corrupt")) << e;

  write_text(
      dir / "nan.pcd",
      "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\nnan nan nan\nnan nan nan\nnan nan nan\n");
  e = error_of([&] { load_cloud((dir / "nan.pcd").string()); });
  EXPECT_TRUE(contains(e, "nan.pcd") && contains(e, "none is finite")) << e;

  // Words in ASCII data: PCL read them as numbers and loaded the cloud.
  write_text(dir / "words.pcd",
             "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
             "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n0 0 1\none two three\n");
  e = error_of([&] { load_cloud((dir / "words.pcd").string()); });
  EXPECT_TRUE(contains(e, "words.pcd") && contains(e, "'one' is not a number")) << e;

  write_text(dir / "nopoints.pcd",
             "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\nHEIGHT 1\n"
             "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n");
  e = error_of([&] { load_cloud((dir / "nopoints.pcd").string()); });
  EXPECT_TRUE(contains(e, "nopoints.pcd") && (contains(e, "no points") || contains(e, "corrupt")))
      << e;

  // Truncated binary files (PCL's own readers would crash or read past the end).
  for (const char* name : {"cut.pcd", "cut.ply"}) {
    const auto p = dir / name;
    save_cloud(small_cloud(false, true), p.string(), {true});
    std::ifstream in(p, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const size_t header_end = bytes.find(contains(name, ".pcd") ? "DATA binary\n" : "end_header\n");
    ASSERT_NE(header_end, std::string::npos);
    std::filesystem::resize_file(p, header_end + 12 + 100);  // header + 100 bytes of data
    e = error_of([&] { load_cloud(p.string()); });
    EXPECT_TRUE(contains(e, name) && contains(e, "truncated")) << e;
  }
  save_cloud(small_cloud(false, false), (dir / "cut_ascii.pcd").string(), {false});
  std::filesystem::resize_file(dir / "cut_ascii.pcd",
                               std::filesystem::file_size(dir / "cut_ascii.pcd") / 2);
  e = error_of([&] { load_cloud((dir / "cut_ascii.pcd").string()); });
  EXPECT_TRUE(contains(e, "cut_ascii.pcd") && (contains(e, "truncated") || contains(e, "corrupt")))
      << e;

  // Counts whose product with the entry size wraps around 64 bits (PCL's PLY reader asserted
  // on these; a 300-byte file claiming 200 M vertices ran for minutes).
  write_text(dir / "wrap.ply",
             "ply\nformat binary_little_endian 1.0\nelement vertex 4611686018427387904\n"
             "property float x\nproperty float y\nproperty float z\nend_header\n0123456789ab");
  e = error_of([&] { load_cloud((dir / "wrap.ply").string()); });
  EXPECT_TRUE(contains(e, "wrap.ply") && contains(e, "more than the file's")) << e;
  write_text(dir / "huge.ply",
             "ply\nformat ascii 1.0\nelement vertex 200000000\nproperty float x\n"
             "property float y\nproperty float z\nend_header\n0 0 0\n");
  e = error_of([&] { load_cloud((dir / "huge.ply").string()); });
  EXPECT_TRUE(contains(e, "huge.ply") && contains(e, "200000000")) << e;
  write_text(dir / "wrap.pcd",
             "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 4611686018427387904\n"
             "WIDTH 4\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA binary\n0123456789");
  e = error_of([&] { load_cloud((dir / "wrap.pcd").string()); });
  EXPECT_TRUE(contains(e, "wrap.pcd") && contains(e, "COUNT")) << e;
  write_text(dir / "wide.pcd",
             "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
             "WIDTH 3037000500\nHEIGHT 3037000500\nVIEWPOINT 0 0 0 1 0 0 0\nDATA binary\n0123");
  e = error_of([&] { load_cloud((dir / "wide.pcd").string()); });
  EXPECT_TRUE(contains(e, "wide.pcd") && contains(e, "WIDTH")) << e;

  e = error_of([&] { load_cloud((dir / "cloud.xyz").string()); });
  EXPECT_TRUE(contains(e, "cloud.xyz") && contains(e, ".pcd or .ply")) << e;
  e = error_of([&] { save_cloud(small_cloud(false, false), (dir / "c.obj").string()); });
  EXPECT_TRUE(contains(e, "c.obj")) << e;
  e = error_of([&] { save_cloud(PointCloud{}, (dir / "c.pcd").string()); });
  EXPECT_TRUE(contains(e, "no points")) << e;
  EXPECT_FALSE(std::filesystem::exists(dir / "c.pcd"));
}

TEST(CloudPlane, RecoversTheTablePlane) {
  const test::SynthScene synth = test::two_boxes();
  const PointCloud cloud = cloud_from_rgbd(test::render(synth));
  const Plane plane = fit_support_plane(cloud);
  const auto [n, d] = test::true_plane(synth);
  const double angle_deg = std::acos(std::clamp(plane.normal.dot(n), -1.0, 1.0)) * 180 / M_PI;
  EXPECT_LT(angle_deg, 0.5);
  EXPECT_NEAR(plane.d, d, 0.001);
  EXPECT_GT(plane.inliers, plane.finite_points / 2);
  EXPECT_LE(plane.inliers, plane.finite_points);
  EXPECT_LT(plane.rms_m, 0.001);
  EXPECT_GT(plane.d, 0);  // the camera is on the positive side
  // Deterministic.
  const Plane again = fit_support_plane(cloud);
  EXPECT_EQ(again.inliers, plane.inliers);
  EXPECT_EQ(again.normal, plane.normal);
}

TEST(CloudPlane, NoPlaneIsAnError) {
  PointCloud noise;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> uni(-0.5f, 0.5f);
  for (int i = 0; i < 20000; ++i) noise.points.emplace_back(uni(rng), uni(rng), 1.0f + uni(rng));
  noise.width = int(noise.size());
  noise.height = 1;
  std::string e = error_of([&] { fit_support_plane(noise); });
  EXPECT_TRUE(contains(e, "fit_support_plane: no plane") && contains(e, "inliers of 20000")) << e;

  PointCloud two;
  two.points = {{0, 0, 1}, {1, 0, 1}};
  two.width = 2;
  two.height = 1;
  e = error_of([&] { fit_support_plane(two); });
  EXPECT_TRUE(contains(e, "no plane") && contains(e, "2 finite points")) << e;
}

TEST(CloudPlane, WorldFrameFromThePlane) {
  const test::SynthScene synth = test::two_boxes();
  const auto [n, d] = test::true_plane(synth);
  Plane plane;
  plane.normal = n;
  plane.d = d;
  const Eigen::Isometry3d w = world_from_plane(plane);
  // Camera is above the plane at height d; the camera's x axis stays in the world xz plane.
  EXPECT_NEAR(w.translation().z(), d, 1e-9);
  const Eigen::Vector3d cam_x_in_world = w.linear() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(cam_x_in_world.y(), 0, 1e-9);
  EXPECT_GT(cam_x_in_world.x(), 0);
  EXPECT_NEAR(w.linear().determinant(), 1, 1e-9);
  // The origin is where the optical axis meets the plane: the look-at target.
  const Eigen::Vector3d target_in_cam = synth.world_from_camera.inverse() * Eigen::Vector3d::Zero();
  EXPECT_LT((w * target_in_cam).norm(), 1e-9);
  // Every table point maps to z = 0; the camera looks down (+z towards the camera).
  const Eigen::Vector3d p_cam = synth.world_from_camera.inverse() * Eigen::Vector3d(0.1, -0.05, 0);
  EXPECT_NEAR((w * p_cam).z(), 0, 1e-9);
  EXPECT_LT((w.linear() * Eigen::Vector3d::UnitZ()).z(), 0);

  // A camera straight above looking down: the scene shows the image unmirrored (up = +y).
  Plane down;
  down.normal = {0, 0, -1};
  down.d = 0.5;
  const Eigen::Isometry3d wd = world_from_plane(down);
  EXPECT_LT((wd.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_LT((wd.linear() * Eigen::Vector3d::UnitY() + Eigen::Vector3d::UnitY()).norm(), 1e-12);

  Plane through;
  through.normal = {0, 0, -1};
  through.d = 0;
  EXPECT_TRUE(contains(error_of([&] { world_from_plane(through); }), "passes through the camera"));
}

TEST(CloudReproject, SceneFromRgbdWithFittedPlane) {
  const test::SynthScene synth = test::two_boxes();
  const RgbdFrame frame = test::render(synth);
  SceneFromCloudOptions opt;
  const Scene s = scene_from_rgbd(frame, opt);
  s.validate("test");
  EXPECT_EQ(s.rows(), kDefaultSceneSize);
  EXPECT_EQ(s.cols(), kDefaultSceneSize);
  EXPECT_DOUBLE_EQ(s.m_per_px, kDefaultMetresPerPixel);
  EXPECT_EQ(s.source, "rgbd");
  ASSERT_TRUE(s.camera.has_value());
  EXPECT_EQ(s.camera->width, 640);

  for (int b = 0; b < 2; ++b) {
    const cv::Mat truth = test::analytic_footprint(synth, s, b);
    const double h = synth.boxes[size_t(b)].height;
    EXPECT_NEAR(median_height(s, truth, 2), h, 0.002) << "box " << b;
    // Footprint: pixels higher than half the box, restricted to this box's neighbourhood.
    cv::Mat measured = above(s, h / 2);
    cv::Mat near_box;
    cv::dilate(truth, near_box, cv::Mat::ones(9, 9, CV_8U));
    measured &= near_box;
    EXPECT_GE(test::iou(measured, truth), 0.9) << "box " << b;
  }
  // The table reads as height 0 away from the boxes, and is mostly measured.
  cv::Mat near_boxes;
  cv::dilate(test::analytic_footprint(synth, s), near_boxes, cv::Mat::ones(7, 7, CV_8U));
  int table = 0, table_valid = 0;
  for (int v = 0; v < s.rows(); ++v)
    for (int u = 0; u < s.cols(); ++u)
      if (!near_boxes.at<uint8_t>(v, u)) {
        ++table;
        if (s.valid.at<uint8_t>(v, u)) {
          ++table_valid;
          ASSERT_LT(s.height.at<float>(v, u), 0.001f) << u << ", " << v;
        }
      }
  EXPECT_GT(table_valid, table * 9 / 10);
  // Colour comes from the points: the first box is red (BGR 40,40,200) at its centre pixel.
  const Eigen::Isometry3d scene_from_true = s.world_from_camera * synth.world_from_camera.inverse();
  const Eigen::Vector3d c = scene_from_true * Eigen::Vector3d(0.03, -0.01, 0.03);
  const Eigen::Vector2d px = s.world_to_pixel(c.x(), c.y());
  EXPECT_EQ(s.rgb.at<cv::Vec3b>(int(std::lround(px.y())), int(std::lround(px.x()))),
            cv::Vec3b(40, 40, 200));
}

TEST(CloudReproject, SceneFromRgbdWithKnownPoseAndOffsetCentre) {
  const test::SynthScene synth = test::two_boxes();
  RgbdFrame frame = test::render(synth);
  frame.has_pose = true;
  frame.world_from_camera = synth.world_from_camera;
  SceneFromCloudOptions opt;
  opt.rows = 120;
  opt.cols = 160;
  opt.m_per_px = 0.002;
  opt.centre_xy = {0.03, -0.01};  // centre on box 0
  const Scene s = scene_from_rgbd(frame, opt);
  ASSERT_EQ(s.rows(), 120);
  ASSERT_EQ(s.cols(), 160);
  // Scene world = true world shifted by the centre.
  Eigen::Isometry3d expected = synth.world_from_camera;
  expected.translation() -= Eigen::Vector3d(0.03, -0.01, 0);
  EXPECT_TRUE(s.world_from_camera.isApprox(expected, 1e-12));
  const cv::Mat truth = test::analytic_footprint(synth, s, 0);
  EXPECT_NEAR(median_height(s, truth, 2), 0.03, 0.002);
  cv::Mat measured = above(s, 0.015);
  cv::Mat near_box;
  cv::dilate(truth, near_box, cv::Mat::ones(9, 9, CV_8U));
  measured &= near_box;
  EXPECT_GE(test::iou(measured, truth), 0.9);
  // Box 0 is centred in the scene.
  EXPECT_GT(s.height.at<float>(59, 79), 0.028f);
}

TEST(CloudReproject, ZBufferAndOnePixelHoleFill) {
  SceneFromCloudOptions opt;
  opt.rows = 5;
  opt.cols = 5;
  opt.m_per_px = 0.01;
  PointCloud c;
  // Two points in the centre pixel: the higher wins.
  c.points = {{0, 0, 0.02f}, {0.001f, 0.001f, 0.05f}, {0.02f, 0.02f, 0.01f}};
  c.colors = {{1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  c.width = 3;
  c.height = 1;
  opt.fill_holes = false;
  Scene s = scene_from_world_cloud(c, opt);
  EXPECT_FLOAT_EQ(s.height.at<float>(2, 2), 0.05f);
  EXPECT_EQ(s.rgb.at<cv::Vec3b>(2, 2), cv::Vec3b(2, 2, 2));
  EXPECT_EQ(s.valid.at<uint8_t>(0, 4), 255);  // (0.02, 0.02) -> u = 4, v = 0
  EXPECT_EQ(cv::countNonZero(s.valid), 2);
  EXPECT_FLOAT_EQ(s.height.at<float>(2, 3), 0.0f);

  // A one-pixel hole in a measured patch is filled; the far corner (no neighbours) stays empty.
  PointCloud grid;
  for (int v = 0; v < 3; ++v)
    for (int u = 0; u < 3; ++u)
      if (!(u == 1 && v == 1))
        grid.points.emplace_back((u - 2) * 0.01f, (2 - v) * 0.01f, 0.01f * (u + 1));
  grid.width = int(grid.size());
  grid.height = 1;
  opt.fill_holes = true;
  opt.fill_min_neighbours = 2;
  s = scene_from_world_cloud(grid, opt);
  EXPECT_EQ(s.valid.at<uint8_t>(1, 1), 255);         // (row, col): the hole
  EXPECT_FLOAT_EQ(s.height.at<float>(1, 1), 0.03f);  // takes the highest neighbour
  EXPECT_EQ(s.valid.at<uint8_t>(1, 3), 255);         // 3 measured neighbours: filled
  EXPECT_FLOAT_EQ(s.height.at<float>(1, 3), 0.03f);
  EXPECT_EQ(s.valid.at<uint8_t>(3, 3), 0);  // 1 measured neighbour: < 2, left empty
  EXPECT_EQ(s.valid.at<uint8_t>(4, 4), 0);  // no measured neighbour
  EXPECT_EQ(s.valid.at<uint8_t>(0, 4), 0);  // one pass: filled pixels do not spread
}

TEST(CloudSegment, FindsExactlyThePlacedObjects) {
  const test::SynthScene synth = test::two_boxes();
  const RgbdFrame frame = test::render(synth);
  SceneFromCloudOptions opt;
  const Scene s = scene_from_rgbd(frame, opt);
  const cv::Mat labels = segment_objects(frame, opt);
  ASSERT_EQ(labels.type(), CV_16U);
  ASSERT_EQ(labels.size(), s.rgb.size());
  double lo, hi;
  cv::minMaxLoc(labels, &lo, &hi);
  EXPECT_EQ(hi, 2);
  // Box 0 (70 x 45 mm) has the larger footprint: label 1.
  for (int l = 1; l <= 2; ++l) {
    const cv::Mat mine = labels == l;
    const cv::Mat truth = test::analytic_footprint(synth, s, l - 1);
    EXPECT_GE(test::iou(mine, truth), 0.85) << "label " << l;
  }
  // Labels agree with the scene: labelled pixels are valid and above the table.
  for (int v = 0; v < s.rows(); ++v)
    for (int u = 0; u < s.cols(); ++u)
      if (labels.at<uint16_t>(v, u)) {
        ASSERT_EQ(s.valid.at<uint8_t>(v, u), 255);
        ASSERT_GT(s.height.at<float>(v, u), 0.005f);
      }

  // A table alone has no objects; a third box adds a third label.
  test::SynthScene empty = synth;
  empty.boxes.clear();
  EXPECT_EQ(cv::countNonZero(segment_objects(test::render(empty), opt)), 0);
  test::SynthScene three = synth;
  three.boxes.push_back({{0.09, 0.08}, {0.025, 0.03}, 0.02, 0.3, {0, 200, 0}});
  cv::minMaxLoc(segment_objects(test::render(three), opt), &lo, &hi);
  EXPECT_EQ(hi, 3);
}

}  // namespace xg
