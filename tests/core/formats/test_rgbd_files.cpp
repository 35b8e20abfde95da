// RGB-D capture files: depth PNG (mm) / TIFF (m), camera JSON, and their errors.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/cloud/reproject.h"
#include "core/common/error.h"
#include "core/formats/rgbd_files.h"
#include "tests/core/cloud/synthetic_scene.h"
#include "tests/test_util.h"

namespace xg {

namespace {

using test::error_of;
namespace fs = std::filesystem;

using test::contains;

using test::write_text;

std::string camera_json(const CameraIntrinsics& k, const std::string& extra = "") {
  std::ostringstream o;
  o.precision(17);
  o << "{\"fx\": " << k.fx << ", \"fy\": " << k.fy << ", \"cx\": " << k.cx << ", \"cy\": " << k.cy
    << ", \"width\": " << k.width << ", \"height\": " << k.height << extra << "}";
  return o.str();
}

std::string pose_json(const Eigen::Isometry3d& pose) {
  std::ostringstream o;
  o.precision(17);
  o << ", \"world_from_camera\": [";
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) o << (r || c ? ", " : "") << pose.matrix()(r, c);
  o << "]";
  return o.str();
}

// Writes rgb.png, depth_mm.png (16-bit mm) and depth_m.tiff (float metres) of the synthetic scene.
test::SynthScene write_capture(const fs::path& dir) {
  const test::SynthScene synth = test::two_boxes();
  const RgbdFrame f = test::render(synth);
  cv::imwrite((dir / "rgb.png").string(), f.rgb);
  cv::Mat mm;
  f.depth.convertTo(mm, CV_16U, 1000.0);
  cv::imwrite((dir / "depth_mm.png").string(), mm);
  cv::imwrite((dir / "depth_m.tiff").string(), f.depth);
  return synth;
}

}  // namespace

TEST(RgbdFiles, LoadsPngMillimetresAndTiffMetres) {
  const auto dir = test::temp_dir();
  const test::SynthScene synth = write_capture(dir);
  write_text(dir / "cam.json", camera_json(synth.k, ", \"depth_scale\": 0.001"));
  const RgbdFrame truth = test::render(synth);

  const RgbdFrame png = load_rgbd((dir / "rgb.png").string(), (dir / "depth_mm.png").string(),
                                  (dir / "cam.json").string());
  EXPECT_FALSE(png.has_pose);
  EXPECT_DOUBLE_EQ(png.intrinsics.fx, 600);
  ASSERT_EQ(png.depth.size(), truth.depth.size());
  ASSERT_EQ(png.depth.type(), CV_32F);
  double worst = 0;
  for (int v = 0; v < truth.depth.rows; ++v)
    for (int u = 0; u < truth.depth.cols; ++u)
      worst = std::max(worst,
                       double(std::abs(png.depth.at<float>(v, u) - truth.depth.at<float>(v, u))));
  EXPECT_LT(worst, 0.0006);  // mm quantisation
  EXPECT_EQ(cv::norm(png.rgb, truth.rgb, cv::NORM_INF), 0);

  const RgbdFrame tiff = load_rgbd((dir / "rgb.png").string(), (dir / "depth_m.tiff").string(),
                                   (dir / "cam.json").string());
  EXPECT_EQ(cv::norm(tiff.depth, truth.depth, cv::NORM_INF), 0);

  // depth_scale applies to integer depth: 0.0001 m per unit reads a tenth of the distance.
  write_text(dir / "cam10.json", camera_json(synth.k, ", \"depth_scale\": 0.0001"));
  const RgbdFrame scaled =
      load_rgbd("", (dir / "depth_mm.png").string(), (dir / "cam10.json").string());
  EXPECT_NEAR(scaled.depth.at<float>(240, 320), png.depth.at<float>(240, 320) / 10, 1e-6);
  EXPECT_EQ(scaled.rgb.at<cv::Vec3b>(0, 0), cv::Vec3b(128, 128, 128));  // no colour: grey
}

TEST(RgbdFiles, PoseFromJsonDrivesTheScene) {
  const auto dir = test::temp_dir();
  const test::SynthScene synth = write_capture(dir);
  write_text(dir / "cam.json", camera_json(synth.k, pose_json(synth.world_from_camera)));
  const RgbdFrame f = load_rgbd((dir / "rgb.png").string(), (dir / "depth_m.tiff").string(),
                                (dir / "cam.json").string());
  ASSERT_TRUE(f.has_pose);
  EXPECT_TRUE(f.world_from_camera.isApprox(synth.world_from_camera, 1e-12));
  const Scene s = scene_from_rgbd(f, {});
  // Box 1 (50 mm tall) stands at world (-0.07, 0.06): with the pose the scene frame is the world.
  const Eigen::Vector2d px = s.world_to_pixel(-0.07, 0.06);
  EXPECT_NEAR(s.height.at<float>(int(std::lround(px.y())), int(std::lround(px.x()))), 0.05, 0.002);
}

TEST(RgbdFiles, NanAndInfDepthAreCountedAndBecomeMissing) {
  const auto dir = test::temp_dir();
  cv::Mat d(4, 6, CV_32F, cv::Scalar(0.8f));
  d.at<float>(0, 0) = std::numeric_limits<float>::quiet_NaN();
  d.at<float>(1, 2) = std::numeric_limits<float>::infinity();
  d.at<float>(2, 3) = -0.5f;
  d.at<float>(3, 5) = 0;
  cv::imwrite((dir / "d.tiff").string(), d);
  const DepthImage img = load_depth_image((dir / "d.tiff").string());
  EXPECT_EQ(img.invalid, 3u);
  EXPECT_EQ(img.missing, 4u);
  EXPECT_EQ(img.metres.at<float>(0, 0), 0.0f);
  EXPECT_EQ(img.metres.at<float>(1, 2), 0.0f);
  EXPECT_FLOAT_EQ(img.metres.at<float>(1, 1), 0.8f);

  cv::Mat all_nan(4, 6, CV_32F, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  cv::imwrite((dir / "nan.tiff").string(), all_nan);
  const std::string e = error_of([&] { load_depth_image((dir / "nan.tiff").string()); });
  EXPECT_TRUE(contains(e, "nan.tiff") && contains(e, "no valid depth") && contains(e, "24 of 24"))
      << e;
}

TEST(RgbdFiles, BadInputsGiveClearErrors) {
  const auto dir = test::temp_dir();
  const test::SynthScene synth = write_capture(dir);
  const std::string rgb = (dir / "rgb.png").string(), depth = (dir / "depth_mm.png").string();
  auto json_error = [&](const std::string& name, const std::string& text) {
    write_text(dir / name, text);
    return error_of([&] { load_rgbd(rgb, depth, (dir / name).string()); });
  };
  CameraIntrinsics k = synth.k;
  std::string e;

  k.fx = 0;
  e = json_error("fx0.json", camera_json(k));
  EXPECT_TRUE(contains(e, "fx0.json") && contains(e, "fx=0")) << e;
  k = synth.k;
  k.fy = -600;
  e = json_error("fyneg.json", camera_json(k));
  EXPECT_TRUE(contains(e, "fyneg.json") && contains(e, "fy=-600")) << e;
  e = json_error("nocy.json",
                 "{\"fx\": 600, \"fy\": 600, \"cx\": 319.5, \"width\": 640, \"height\": 480}");
  EXPECT_TRUE(contains(e, "nocy.json") && contains(e, "missing \"cy\"")) << e;
  e = json_error("text.json", "{\"fx\": \"600\"");
  EXPECT_TRUE(contains(e, "text.json") && contains(e, "not valid JSON")) << e;
  e = json_error("size0.json", camera_json({600, 600, 319.5, 239.5, 0, 480}));
  EXPECT_TRUE(contains(e, "size0.json") && contains(e, "image size")) << e;
  e = json_error("scale.json", camera_json(synth.k, ", \"depth_scale\": 0"));
  EXPECT_TRUE(contains(e, "scale.json") && contains(e, "depth_scale")) << e;
  e = json_error(
      "pose15.json",
      camera_json(synth.k, ", \"world_from_camera\": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0]"));
  EXPECT_TRUE(contains(e, "pose15.json") && contains(e, "16 numbers")) << e;
  e = json_error(
      "skew.json",
      camera_json(synth.k, ", \"world_from_camera\": [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]"));
  EXPECT_TRUE(contains(e, "skew.json") && contains(e, "not orthonormal")) << e;
  e = error_of([&] { load_camera_json((dir / "absent.json").string()); });
  EXPECT_TRUE(contains(e, "absent.json") && contains(e, "missing")) << e;

  write_text(dir / "cam.json", camera_json(synth.k));
  const std::string cam = (dir / "cam.json").string();
  e = error_of([&] { load_rgbd(rgb, (dir / "nodepth.png").string(), cam); });
  EXPECT_TRUE(contains(e, "nodepth.png") && contains(e, "missing")) << e;
  write_text(dir / "corrupt.png", "\x89PNG\r\n\x1a\n this is not really a png");
  e = error_of([&] { load_rgbd(rgb, (dir / "corrupt.png").string(), cam); });
  EXPECT_TRUE(contains(e, "corrupt.png") && contains(e, "not a readable image")) << e;
  e = error_of([&] { load_rgbd((dir / "corrupt.png").string(), depth, cam); });
  EXPECT_TRUE(contains(e, "corrupt.png") && contains(e, "not a readable image")) << e;

  // Mismatched sizes name both files.
  cv::Mat small;
  cv::resize(cv::imread(rgb), small, cv::Size(320, 240));
  cv::imwrite((dir / "small.png").string(), small);
  e = error_of([&] { load_rgbd((dir / "small.png").string(), depth, cam); });
  EXPECT_TRUE(contains(e, "small.png") && contains(e, "320 x 240") && contains(e, "640 x 480"))
      << e;
  write_text(dir / "cam320.json", camera_json({300, 300, 160, 120, 320, 240}));
  e = error_of([&] { load_rgbd(rgb, depth, (dir / "cam320.json").string()); });
  EXPECT_TRUE(contains(e, "depth_mm.png") && contains(e, "cam320.json")) << e;

  // 8-bit and colour depth images are refused.
  cv::imwrite((dir / "d8.png").string(), cv::Mat(480, 640, CV_8U, cv::Scalar(9)));
  e = error_of([&] { load_rgbd(rgb, (dir / "d8.png").string(), cam); });
  EXPECT_TRUE(contains(e, "d8.png") && contains(e, "8-bit")) << e;
  e = error_of([&] { load_rgbd(rgb, rgb, cam); });
  EXPECT_TRUE(contains(e, "rgb.png") && contains(e, "channels")) << e;
}

}  // namespace xg
