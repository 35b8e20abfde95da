// Levelling posed frames on their floor (core/cloud/reproject.h level_on_floor,
// SceneFromCloudOptions refine_pose_with_plane): a pose a few cm / degrees off is corrected onto
// the fitted floor, an exact pose is left alone, and a plane too far from the pose's z = 0 is not
// taken for the floor.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <vector>

#include <unistd.h>

#include "core/cloud/reproject.h"
#include "core/common/error.h"
#include "core/scene/scene.h"
#include "tests/core/cloud/synthetic_scene.h"

namespace xg {

namespace {

using test::error_of;

constexpr double kDeg = M_PI / 180;
constexpr double kBoxHeight = 0.04;

// A 40 mm box on a table, camera 0.6 m up, tilted and turned a little.
test::SynthScene box_on_table() {
  test::SynthScene s;
  s.world_from_camera = test::look_at({0.06, -0.14, 0.6}, {0, 0, 0});
  s.boxes.push_back({{0.02, 0.01}, {0.07, 0.05}, kBoxHeight, 15 * kDeg, {40, 40, 200}});
  return s;
}

// The true pose made wrong on the world side: tilted by `tilt` about `axis` (through the world
// origin), then lifted by `dz` (the true floor then lies `dz` above the pose's z = 0 at the
// origin).
Eigen::Isometry3d off_pose(const Eigen::Isometry3d& truth, const Eigen::Vector3d& axis, double tilt,
                           double dz) {
  Eigen::Isometry3d err = Eigen::Isometry3d::Identity();
  err.linear() = Eigen::AngleAxisd(tilt, axis.normalized()).toRotationMatrix();
  err.translation() = Eigen::Vector3d(0, 0, dz);
  return err * truth;
}

RgbdFrame posed(const test::SynthScene& synth, const Eigen::Isometry3d& pose) {
  RgbdFrame f = test::render(synth);
  f.has_pose = true;
  f.world_from_camera = pose;
  return f;
}

// Median scene height over the pixels of `mask` (shrunk by `margin`) that are measured.
double median_height(const Scene& s, const cv::Mat& mask, int margin) {
  cv::Mat inner;
  cv::erode(mask, inner, cv::Mat::ones(2 * margin + 1, 2 * margin + 1, CV_8U));
  std::vector<float> h;
  for (int v = 0; v < s.rows(); ++v)
    for (int u = 0; u < s.cols(); ++u)
      if (inner.at<uint8_t>(v, u) && s.valid.at<uint8_t>(v, u))
        h.push_back(s.height.at<float>(v, u));
  if (h.empty()) return -1;
  std::nth_element(h.begin(), h.begin() + long(h.size() / 2), h.end());
  return h[h.size() / 2];
}

// Floor of the levelled scene: the largest |height| (scene pixels) and |z| (world points, so
// nothing hides below z = 0 where the scene clamps) of the table away from the box.
struct FloorError {
  double scene_max_m = 0;
  double cloud_max_m = 0;
  int pixels = 0;
};
FloorError floor_error(const test::SynthScene& synth, const RgbdFrame& frame, const Scene& s,
                       const SceneFromCloudOptions& opt) {
  FloorError e;
  cv::Mat near_box;
  cv::dilate(test::analytic_footprint(synth, s), near_box, cv::Mat::ones(9, 9, CV_8U));
  for (int v = 0; v < s.rows(); ++v)
    for (int u = 0; u < s.cols(); ++u)
      if (!near_box.at<uint8_t>(v, u) && s.valid.at<uint8_t>(v, u)) {
        ++e.pixels;
        e.scene_max_m = std::max(e.scene_max_m, double(std::abs(s.height.at<float>(v, u))));
      }
  const WorldCloud wc = world_cloud_from_rgbd(frame, opt);
  const double hx = opt.cols * opt.m_per_px / 2, hy = opt.rows * opt.m_per_px / 2;
  for (size_t i = 0; i < wc.cloud.size(); ++i) {
    const Eigen::Vector3f& p = wc.cloud.points[i];
    if (!p.allFinite() || wc.cloud.colors[i] != synth.table_bgr) continue;
    if (std::abs(p.x() - opt.centre_xy.x()) > hx || std::abs(p.y() - opt.centre_xy.y()) > hy)
      continue;
    e.cloud_max_m = std::max(e.cloud_max_m, double(std::abs(p.z())));
  }
  return e;
}

void expect_same_scene(const Scene& a, const Scene& b) {
  EXPECT_EQ(cv::countNonZero(a.valid != b.valid), 0);
  EXPECT_EQ(cv::norm(a.height, b.height, cv::NORM_INF), 0);
  EXPECT_TRUE(a.world_from_camera.isApprox(b.world_from_camera, 1e-12));
}

}  // namespace

// A pose 4 cm off in z and 5 degrees off in tilt, either way: the floor is found, the points are
// re-levelled onto it (floor at 0 ± 2 mm, the box top at its true height ± 3 mm), the recorded
// world_from_camera puts the box where its heights are, and without the refinement the scene is
// wrong (the problem this fixes: a 40 mm floor, or every height clamped to 0).
TEST(CloudPoseLevelling, CorrectsAPoseOffBy4cmAnd5Degrees) {
  const test::SynthScene synth = box_on_table();
  struct Case {
    Eigen::Vector3d axis;
    double tilt, dz;
  };
  for (const Case& c : {Case{{1, 0.4, 0}, 5 * kDeg, 0.04}, Case{{-0.3, 1, 0}, -5 * kDeg, -0.04}}) {
    SCOPED_TRACE("dz " + std::to_string(c.dz));
    const RgbdFrame frame = posed(synth, off_pose(synth.world_from_camera, c.axis, c.tilt, c.dz));
    SceneFromCloudOptions opt;
    const Scene s = scene_from_rgbd(frame, opt);
    s.validate("test");
    EXPECT_EQ(s.levelling.method, "pose+plane");
    EXPECT_TRUE(s.levelling.floor_found);
    EXPECT_EQ(s.levelling.warning, "");
    EXPECT_NEAR(s.levelling.floor_tilt_rad, 5 * kDeg, 0.2 * kDeg);
    // The true floor passes 4 cm above (below) the pose's origin, the canvas centre.
    EXPECT_NEAR(s.levelling.floor_offset_m, c.dz, 0.001);

    const FloorError fe = floor_error(synth, frame, s, opt);
    EXPECT_GT(fe.pixels, s.rows() * s.cols() / 2);
    EXPECT_LE(fe.scene_max_m, 0.002);
    EXPECT_LE(fe.cloud_max_m, 0.002);
    const cv::Mat box = test::analytic_footprint(synth, s, 0);
    ASSERT_GT(cv::countNonZero(box), 500);
    EXPECT_NEAR(median_height(s, box, 2), kBoxHeight, 0.003);
    cv::Mat raised = s.height > kBoxHeight / 2;
    cv::Mat near_box;
    cv::dilate(box, near_box, cv::Mat::ones(9, 9, CV_8U));
    raised &= near_box;
    EXPECT_GE(test::iou(raised, box), 0.85);
    // The canvas stays centred where the pose put it: the box is where that pose puts it (within
    // the few mm the 5 degree tilt moves a point 40 mm up).
    const Eigen::Vector3d box_top(0.02, 0.01, kBoxHeight);
    const Eigen::Vector3d given =
        frame.world_from_camera * synth.world_from_camera.inverse() * box_top;
    const Eigen::Vector2d px = s.world_to_pixel(given.x(), given.y());
    cv::Moments m = cv::moments(box, true);
    EXPECT_NEAR(m.m10 / m.m00, px.x(), 5);
    EXPECT_NEAR(m.m01 / m.m00, px.y(), 5);

    // Without the refinement the given pose is taken as it is: a raised floor or a flat scene.
    SceneFromCloudOptions plain = opt;
    plain.refine_pose_with_plane = false;
    const Scene p = scene_from_rgbd(frame, plain);
    EXPECT_EQ(p.levelling.method, "pose");
    EXPECT_FALSE(p.levelling.floor_found);
    double hmax = 0;
    cv::minMaxLoc(p.height, nullptr, &hmax);
    if (c.dz > 0)
      EXPECT_GT(floor_error(synth, frame, p, plain).scene_max_m, 0.02);
    else
      EXPECT_LT(hmax, 0.02);  // the box is 40 mm tall
  }
}

// The exact pose: the floor is found and agrees, and the scene is exactly the one without the
// refinement (also with 1 mm of depth noise: the synthetic camera views stay as they are).
TEST(CloudPoseLevelling, ExactPoseIsLeftAlone) {
  const test::SynthScene synth = box_on_table();
  RgbdFrame frame = posed(synth, synth.world_from_camera);
  for (int noisy = 0; noisy < 2; ++noisy) {
    SCOPED_TRACE(noisy ? "noisy" : "exact");
    if (noisy) {
      std::mt19937 rng(11);
      std::normal_distribution<float> n(0, 0.001f);
      for (int v = 0; v < frame.depth.rows; ++v)
        for (int u = 0; u < frame.depth.cols; ++u)
          if (frame.depth.at<float>(v, u) > 0) frame.depth.at<float>(v, u) += n(rng);
    }
    SceneFromCloudOptions opt;
    const Scene s = scene_from_rgbd(frame, opt);
    EXPECT_EQ(s.levelling.method, "pose");
    EXPECT_TRUE(s.levelling.floor_found);
    EXPECT_EQ(s.levelling.warning, "");
    EXPECT_LT(std::abs(s.levelling.floor_offset_m), 0.0005);
    EXPECT_LT(s.levelling.floor_tilt_rad, 0.1 * kDeg);
    SceneFromCloudOptions plain = opt;
    plain.refine_pose_with_plane = false;
    expect_same_scene(s, scene_from_rgbd(frame, plain));
    Eigen::Isometry3d expected = synth.world_from_camera;
    EXPECT_TRUE(s.world_from_camera.isApprox(expected, 1e-12));
  }
}

// A pose 30 degrees off: the floor lies outside the 15 degree cone, so nothing level is the floor
// and the pose is kept as given, with a warning; nothing is "corrected" onto a wrong plane.
TEST(CloudPoseLevelling, APose30DegreesOffIsNotCorrected) {
  const test::SynthScene synth = box_on_table();
  for (const Eigen::Vector3d& axis : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.5, -1, 0)}) {
    const RgbdFrame frame = posed(synth, off_pose(synth.world_from_camera, axis, 30 * kDeg, 0.01));
    SceneFromCloudOptions opt;
    const Scene s = scene_from_rgbd(frame, opt);
    EXPECT_EQ(s.levelling.method, "pose");
    EXPECT_FALSE(s.levelling.floor_found);
    EXPECT_NE(s.levelling.warning, "");
    EXPECT_NE(s.levelling.warning.find("the pose is kept"), std::string::npos)
        << s.levelling.warning;
    SceneFromCloudOptions plain = opt;
    plain.refine_pose_with_plane = false;
    expect_same_scene(s, scene_from_rgbd(frame, plain));
  }
}

// Corrections beyond the bounds are refused: a level plane 12 cm from z = 0 (found when the
// search band is widened) is not the floor.
TEST(CloudPoseLevelling, ACorrectionBeyondTheBoundKeepsThePose) {
  const test::SynthScene synth = box_on_table();
  const RgbdFrame frame = posed(synth, off_pose(synth.world_from_camera, {1, 0, 0}, 0, 0.12));
  SceneFromCloudOptions opt;
  opt.pose_refine.search_band_m = 0.2;
  const Scene s = scene_from_rgbd(frame, opt);
  EXPECT_EQ(s.levelling.method, "pose");
  EXPECT_NE(s.levelling.warning.find("not taken for the floor"), std::string::npos)
      << s.levelling.warning;
  EXPECT_TRUE(s.world_from_camera.isApprox(frame.world_from_camera, 1e-12));
  // With the default band (10 cm) nothing is near z = 0 at all.
  const Scene d = scene_from_rgbd(frame, {});
  EXPECT_EQ(d.levelling.method, "pose");
  EXPECT_NE(d.levelling.warning.find("no floor"), std::string::npos) << d.levelling.warning;
}

// A flat object top that outnumbers the floor over the canvas is not the floor: the lower plane
// under it is.
TEST(CloudPoseLevelling, TheFloorIsTheLowestPlaneNotTheLargest) {
  test::SynthScene synth;
  synth.world_from_camera = test::look_at({0.02, -0.05, 0.6}, {0, 0, 0});
  synth.boxes.push_back({{0.0, 0.0}, {0.29, 0.29}, 0.025, 0, {40, 40, 200}});
  const RgbdFrame frame =
      posed(synth, off_pose(synth.world_from_camera, {0, 1, 0}, 3 * kDeg, 0.03));
  SceneFromCloudOptions opt;
  const Scene s = scene_from_rgbd(frame, opt);
  EXPECT_EQ(s.levelling.method, "pose+plane");
  EXPECT_NEAR(s.levelling.floor_offset_m, 0.03, 0.002);
  const cv::Mat box = test::analytic_footprint(synth, s, 0);
  EXPECT_GT(cv::countNonZero(box), s.rows() * s.cols() / 2);  // the top is most of the canvas
  EXPECT_NEAR(median_height(s, box, 3), 0.025, 0.003);
  EXPECT_LE(floor_error(synth, frame, s, opt).cloud_max_m, 0.002);
}

// No pose: the support plane is the world, recorded as "plane".
TEST(CloudPoseLevelling, FittedPlaneIsRecorded) {
  const test::SynthScene synth = box_on_table();
  const Scene s = scene_from_rgbd(test::render(synth), {});
  EXPECT_EQ(s.levelling.method, "plane");
  EXPECT_TRUE(s.levelling.floor_found);
  EXPECT_EQ(s.levelling.warning, "");
}

TEST(CloudPoseLevelling, BadOptionsNameTheValue) {
  const test::SynthScene synth = box_on_table();
  const RgbdFrame frame = posed(synth, synth.world_from_camera);
  SceneFromCloudOptions opt;
  opt.pose_refine.tolerance_m = -0.001;
  EXPECT_NE(error_of([&] { scene_from_rgbd(frame, opt); }).find("pose_refine.tolerance"),
            std::string::npos);
  opt = {};
  opt.pose_refine.max_normal_angle_rad = 95 * kDeg;
  EXPECT_NE(error_of([&] { scene_from_rgbd(frame, opt); }).find("max_normal_angle"),
            std::string::npos);
  // Switched off, the refinement's options are not looked at.
  opt.refine_pose_with_plane = false;
  EXPECT_NO_THROW(scene_from_rgbd(frame, opt));
}

// scene.json keeps the record; a folder written before it existed loads with an empty one.
TEST(CloudPoseLevelling, SceneFolderKeepsTheLevelling) {
  const test::SynthScene synth = box_on_table();
  const RgbdFrame frame =
      posed(synth, off_pose(synth.world_from_camera, {1, 0, 0}, 2 * kDeg, 0.02));
  SceneFromCloudOptions opt;
  opt.rows = opt.cols = 64;
  Scene s = scene_from_rgbd(frame, opt);
  ASSERT_EQ(s.levelling.method, "pose+plane");
  s.levelling.warning = "a note";
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("xg-levelling-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  save_scene(s, dir.string());
  const Scene back = load_scene(dir.string());
  EXPECT_EQ(back.levelling.method, "pose+plane");
  EXPECT_TRUE(back.levelling.floor_found);
  EXPECT_NEAR(back.levelling.floor_offset_m, s.levelling.floor_offset_m, 1e-9);
  EXPECT_NEAR(back.levelling.floor_tilt_rad, s.levelling.floor_tilt_rad, 1e-9);
  EXPECT_EQ(back.levelling.warning, "a note");
  // An old scene.json: no "levelling" key.
  Scene old = s;
  old.levelling = {};
  save_scene(old, dir.string());
  const Scene old_back = load_scene(dir.string());
  EXPECT_EQ(old_back.levelling.method, "");
  EXPECT_FALSE(old_back.levelling.floor_found);
  std::ifstream in(dir / "scene.json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.find("levelling"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace xg
