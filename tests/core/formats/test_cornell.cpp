// Cornell scenes: the PCD text (mm, index = row * width + col), plane fit and reprojection, the
// grasp rectangles mapped top-down, and bad inputs.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/common/error.h"
#include "core/formats/cornell.h"
#include "tests/core/cloud/synthetic_scene.h"
#include "tests/test_util.h"

namespace xg {

namespace {

using test::error_of;
namespace fs = std::filesystem;

using test::contains;

using test::write_text;

const char* kHeader =
    "# .PCD v.7 - Point Cloud Data file format\n"
    "FIELDS x y z rgb index\n"
    "SIZE 4 4 4 4 4\n"
    "TYPE F F F F U\n"
    "COUNT 1 1 1 1 1\n";

// A grasp rectangle in the synthetic world: centre, closing-axis angle (world xy, ccw from +x),
// opening and jaw size (metres), at height z.
struct WorldRect {
  Eigen::Vector2d centre;
  double angle, opening, jaw, z;
  std::array<Eigen::Vector3d, 4> corners() const {
    const Eigen::Vector2d a(std::cos(angle), std::sin(angle)), b(-std::sin(angle), std::cos(angle));
    const Eigen::Vector2d ha = a * opening / 2, hb = b * jaw / 2;
    const Eigen::Vector2d c[4] = {centre - ha - hb, centre + ha - hb, centre + ha + hb,
                                  centre - ha + hb};
    std::array<Eigen::Vector3d, 4> out;
    for (int i = 0; i < 4; ++i) out[size_t(i)] = {c[i].x(), c[i].y(), z};
    return out;
  }
};

std::string rect_lines(const test::SynthScene& s, const WorldRect& r) {
  std::string out;
  for (const auto& p : r.corners()) {
    const Eigen::Vector3d q = s.world_from_camera.inverse() * p;
    char line[64];
    std::snprintf(line, sizeof line, "%.2f %.2f\n", s.k.fx * q.x() / q.z() + s.k.cx,
                  s.k.fy * q.y() / q.z() + s.k.cy);
    out += line;
  }
  return out;
}

const WorldRect kOnBox{{0.03, -0.01}, (20 + 90) * M_PI / 180, 0.06, 0.015, 0.03};
const WorldRect kOnTable{{0.10, -0.08}, 10 * M_PI / 180, 0.05, 0.02, 0.0};

// Writes pcd0100.txt / pcd0100r.png / pcd0100cpos.txt / pcd0100cneg.txt of the synthetic scene.
// `flip_y` writes the cloud with y pointing up (a different sensor convention).
std::string write_cornell(const fs::path& dir, const test::SynthScene& s, bool flip_y = false) {
  const RgbdFrame f = test::render(s);
  const std::string stem = (dir / "pcd0100").string();
  cv::imwrite(stem + "r.png", f.rgb);
  std::string body;
  int n = 0;
  char line[128];
  for (int v = 0; v < f.depth.rows; ++v)
    for (int u = 0; u < f.depth.cols; ++u) {
      const double z = f.depth.at<float>(v, u);
      if (!(z > 0)) continue;
      const double x = (u - s.k.cx) * z / s.k.fx, y = (v - s.k.cy) * z / s.k.fy;
      const cv::Vec3b c = f.rgb.at<cv::Vec3b>(v, u);
      const double rgb = double((uint32_t(c[2]) << 16) | (uint32_t(c[1]) << 8) | c[0]);
      std::snprintf(line, sizeof line, "%g %g %g %g %d\n", x * 1000, (flip_y ? -y : y) * 1000,
                    z * 1000, rgb, v * f.depth.cols + u);
      body += line;
      ++n;
    }
  std::ostringstream head;
  head << kHeader << "WIDTH " << n << "\nHEIGHT 1\nPOINTS " << n << "\nDATA ascii\n";
  write_text(stem + ".txt", head.str() + body);
  write_text(stem + "cpos.txt", rect_lines(s, kOnBox) + "NaN NaN\nNaN NaN\nNaN NaN\nNaN NaN\n" +
                                    rect_lines(s, kOnTable));
  write_text(stem + "cneg.txt", rect_lines(s, {{0.03, -0.01}, 20 * M_PI / 180, 0.03, 0.01, 0.03}));
  return stem + ".txt";
}

test::SynthScene one_box() {
  test::SynthScene s = test::two_boxes();
  s.boxes.resize(1);
  return s;
}

// Where a true-world point / direction lands in the loaded scene.
Eigen::Vector2d scene_px(const test::SynthScene& synth, const Scene& s, const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = s.world_from_camera * synth.world_from_camera.inverse() * p;
  return s.world_to_pixel(q.x(), q.y());
}
double scene_angle(const test::SynthScene& synth, const Scene& s, double world_angle) {
  const Eigen::Vector3d d = (s.world_from_camera * synth.world_from_camera.inverse()).linear() *
                            Eigen::Vector3d(std::cos(world_angle), std::sin(world_angle), 0);
  return normalize_half_turn(std::atan2(d.y(), d.x()));  // image up = world +y
}

}  // namespace

TEST(CornellLoad, SceneAndRectanglesFromSyntheticCapture) {
  const auto dir = test::temp_dir();
  const test::SynthScene synth = one_box();
  const std::string pcd = write_cornell(dir, synth);
  const CornellScene c = load_cornell(pcd);
  const Scene& s = c.scene;
  s.validate("test");
  EXPECT_EQ(s.source, "cornell");
  EXPECT_EQ(s.name, "pcd0100");
  EXPECT_FALSE(s.has_ground_truth());
  ASSERT_TRUE(c.fitted_camera.has_value());
  EXPECT_NEAR(c.fitted_camera->fx, 600, 0.5);
  EXPECT_NEAR(c.fitted_camera->cy, 239.5, 0.5);
  EXPECT_LT(c.camera_fit_rms_px, 0.2);
  const auto [n, d] = test::true_plane(synth);
  EXPECT_LT(std::acos(std::min(1.0, c.plane.normal.dot(n))) * 180 / M_PI, 0.5);
  EXPECT_NEAR(c.plane.d, d, 0.001);

  // The box stands 30 mm tall at its centre; colour is the box's.
  const Eigen::Vector2d box_px = scene_px(synth, s, {0.03, -0.01, 0.03});
  const int bu = int(std::lround(box_px.x())), bv = int(std::lround(box_px.y()));
  EXPECT_NEAR(s.height.at<float>(bv, bu), 0.03, 0.002);
  EXPECT_EQ(s.rgb.at<cv::Vec3b>(bv, bu), synth.boxes[0].bgr);

  // Positive rectangles: the NaN one is skipped, the other two land where they were drawn.
  ASSERT_EQ(c.positives.size(), 2u);
  EXPECT_EQ(c.skipped_rectangles, 1);
  ASSERT_EQ(c.negatives.size(), 1u);
  for (int i = 0; i < 2; ++i) {
    const WorldRect& r = i == 0 ? kOnBox : kOnTable;
    const DatasetGrasp& g = c.positives[size_t(i)];
    const Eigen::Vector2d want = scene_px(synth, s, {r.centre.x(), r.centre.y(), r.z});
    EXPECT_LT((g.centre_px - want).norm(), 1.0) << "rectangle " << i;
    const double want_angle = scene_angle(synth, s, r.angle);
    EXPECT_LT(std::abs(normalize_half_turn(g.angle_rad - want_angle)), 2 * M_PI / 180)
        << "rectangle " << i << ": " << g.angle_rad * 180 / M_PI << " vs "
        << want_angle * 180 / M_PI;
    EXPECT_NEAR(g.opening_m, r.opening, 0.0015) << "rectangle " << i;
    EXPECT_NEAR(g.jaw_m, r.jaw, 0.0015) << "rectangle " << i;
  }
  // Angle sign: the on-table rectangle's closing axis is turned 10 degrees counter-clockwise
  // (seen from above) from world +x, and scene x is about world +x here (2 degrees off).
  EXPECT_GT(c.positives[1].angle_rad, 5 * M_PI / 180);
  EXPECT_LT(c.positives[1].angle_rad, 20 * M_PI / 180);
}

TEST(CornellLoad, CloudWithYUpGivesTheSameScene) {
  const auto dir = test::temp_dir();
  const test::SynthScene synth = one_box();
  fs::create_directories(dir / "a");
  fs::create_directories(dir / "b");
  const CornellScene a = load_cornell(write_cornell(dir / "a", synth, false));
  const CornellScene b = load_cornell(write_cornell(dir / "b", synth, true));
  EXPECT_LT(cv::norm(a.scene.height, b.scene.height, cv::NORM_INF), 1e-5);
  EXPECT_EQ(cv::norm(a.scene.valid, b.scene.valid, cv::NORM_L1), 0);
  ASSERT_EQ(b.positives.size(), a.positives.size());
  EXPECT_LT((a.positives[0].centre_px - b.positives[0].centre_px).norm(), 1e-6);
}

TEST(CornellLoad, BadInputsGiveClearErrors) {
  const auto dir = test::temp_dir();
  const std::string pcd = (dir / "pcd0001.txt").string();
  auto pcd_error = [&](const std::string& text) {
    write_text(pcd, text);
    return error_of([&] { read_cornell_pcd(pcd, 640, 480, nullptr); });
  };
  const std::string head3 = std::string(kHeader) + "WIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n";
  std::string e;
  e = pcd_error(head3 + "1 2 600 4.2e+06 0\n1 2 600 4.2e+06\n1 2 600 4.2e+06 2\n");
  EXPECT_TRUE(contains(e, "load_cornell: '" + pcd + "' line 11: expected 5 numbers, got 4")) << e;
  e = pcd_error(head3 + "1 2 600 4.2e+06 0\n1 2 600 4.2e+06 307200\n1 2 600 4.2e+06 2\n");
  EXPECT_TRUE(contains(e, "line 11: index 307200 is outside [0, 307200)")) << e;
  e = pcd_error(head3 + "1 2 600 4.2e+06 0\n1 two 600 4.2e+06 1\n1 2 600 4.2e+06 2\n");
  EXPECT_TRUE(contains(e, "line 11: \"two\" is not a number")) << e;
  e = pcd_error(head3 + "1 2 600 4.2e+06 0\n");
  EXPECT_TRUE(contains(e, "declares 3 points but has 1 data lines (truncated?)")) << e;
  e = pcd_error(std::string(kHeader) + "WIDTH 3\nHEIGHT 1\nPOINTS 3\n");
  EXPECT_TRUE(contains(e, "no DATA line")) << e;
  e = pcd_error(std::string(kHeader) + "WIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA binary\n");
  EXPECT_TRUE(contains(e, "line 9: only DATA ascii")) << e;
  e = pcd_error("FIELDS x y z rgb\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3 4\n");
  EXPECT_TRUE(contains(e, "lacks \"index\"")) << e;
  e = pcd_error(head3 + "nan nan nan 0 0\nnan nan nan 0 1\nnan nan nan 0 2\n");
  EXPECT_TRUE(contains(e, "no finite point")) << e;
  // WIDTH x HEIGHT without POINTS overflowed (found by fuzz/fuzz_cornell.cpp).
  e = pcd_error(std::string(kHeader) +
                "WIDTH 1000000000000\nHEIGHT 1000000000000\nDATA ascii\n1 2 600 4.2e+06 0\n");
  EXPECT_TRUE(contains(e, "is more points than a file can hold")) << e;
  e = pcd_error("hello world\n");
  EXPECT_TRUE(contains(e, "line 1: unexpected header line")) << e;

  // Rectangles.
  const std::string cpos = (dir / "pcd0001cpos.txt").string();
  write_text(cpos, "1 2\n3 4 5\n5 6\n7 8\n");
  e = error_of([&] { read_cornell_rectangles(cpos); });
  EXPECT_TRUE(contains(e, "load_cornell: '" + cpos + "' line 2: expected 2 numbers")) << e;
  write_text(cpos, "1 2\n3 4\n5 6\n7 8\n9 10\n");
  e = error_of([&] { read_cornell_rectangles(cpos); });
  EXPECT_TRUE(contains(e, "5 corner lines, not a multiple of 4")) << e;
  write_text(cpos, "1 2\n3 x\n5 6\n7 8\n");
  e = error_of([&] { read_cornell_rectangles(cpos); });
  EXPECT_TRUE(contains(e, "line 2: expected 2 numbers")) << e;
  write_text(cpos, "1 2\n3 4\n5 6\n7 8\nnan 1\n2 3\n4 5\n6 7\n");
  int skipped = 0;
  EXPECT_EQ(read_cornell_rectangles(cpos, &skipped).size(), 1u);
  EXPECT_EQ(skipped, 1);

  // Missing companions of a scene.
  write_text(pcd, head3 + "1 2 600 4.2e+06 0\n1 2 600 4.2e+06 1\n1 2 600 4.2e+06 2\n");
  e = error_of([&] { load_cornell(pcd); });
  EXPECT_TRUE(contains(e, "pcd0001r.png' is missing")) << e;
  cv::imwrite((dir / "pcd0001r.png").string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar(1, 2, 3)));
  fs::remove(cpos);
  e = error_of([&] { load_cornell(pcd); });
  EXPECT_TRUE(contains(e, "pcd0001cpos.txt' is missing")) << e;
  write_text(cpos, "1 2\n3 4\n5 6\n7 8\n");
  e = error_of([&] { load_cornell(pcd); });
  EXPECT_TRUE(contains(e, "no plane")) << e;  // three points: no table
  e = error_of([&] { load_cornell((dir / "pcd0002.txt").string()); });
  EXPECT_TRUE(contains(e, "pcd0002.txt' is missing")) << e;
}

}  // namespace xg
