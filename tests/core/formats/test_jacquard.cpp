// Jacquard scenes: resampling to the canonical scene, height from depth, grasp lines (positions,
// the angle sign, widths), and bad inputs.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/common/error.h"
#include "core/formats/jacquard.h"
#include "tests/core/cloud/synthetic_scene.h"
#include "tests/test_util.h"

namespace xg {

namespace {

using test::error_of;
namespace fs = std::filesystem;

using test::contains;

using test::write_text;

constexpr int kN = 1024;
constexpr double kTable = 1.2;  // table depth, metres
constexpr double kBoxH = 0.03;  // box height, metres
// Box: columns [400, 624), rows [450, 574) of the source image.
bool in_box(int x, int y) {
  return x >= 400 && x < 624 && y >= 450 && y < 574;
}

// Writes scene "<dir>/0_abc" with a box on the table and the given grasp lines.
std::string write_scene(const fs::path& dir, const std::string& grasps,
                        const std::string& name = "0_abc") {
  cv::Mat rgb(kN, kN, CV_8UC3, cv::Scalar(150, 150, 150));
  cv::Mat depth(kN, kN, CV_32F, cv::Scalar(float(kTable)));
  cv::Mat mask(kN, kN, CV_8U, cv::Scalar(0));
  for (int y = 0; y < kN; ++y)
    for (int x = 0; x < kN; ++x)
      if (in_box(x, y)) {
        rgb.at<cv::Vec3b>(y, x) = {20, 30, 220};
        depth.at<float>(y, x) = float(kTable - kBoxH);
        mask.at<uint8_t>(y, x) = 255;
      }
  const std::string prefix = (dir / name).string();
  cv::imwrite(prefix + "_RGB.png", rgb);
  cv::imwrite(prefix + "_perfect_depth.tiff", depth);
  cv::Mat stereo = depth + 0.001f;
  cv::imwrite(prefix + "_stereo_depth.tiff", stereo);
  cv::imwrite(prefix + "_mask.png", mask);
  write_text(prefix + "_grasps.txt", grasps);
  return prefix;
}

const char* kGrasps =
    "512;512;0;80;20\n"
    "612.0;462.0;30.0;100.0;25.0\n"
    "\n"
    "300;700;-45;60;15\n";

}  // namespace

TEST(JacquardLoad, SceneHeightMaskAndResolution) {
  const auto dir = test::temp_dir();
  const std::string prefix = write_scene(dir, kGrasps);
  const JacquardScene j = load_jacquard(prefix);
  const Scene& s = j.scene;
  s.validate("test");
  EXPECT_EQ(s.rows(), kDefaultSceneSize);
  EXPECT_EQ(s.cols(), kDefaultSceneSize);
  EXPECT_DOUBLE_EQ(s.m_per_px, kDefaultMetresPerPixel);
  EXPECT_EQ(s.source, "jacquard");
  EXPECT_EQ(s.name, "0_abc");
  ASSERT_EQ(s.object_info.size(), 1u);
  EXPECT_EQ(s.object_info[0].family, "jacquard:abc");
  EXPECT_NEAR(j.table_depth_m, kTable, 1e-6);
  EXPECT_NEAR(j.source_m_per_px, 0.336 / 1024, 1e-12);
  EXPECT_EQ(j.invalid_depth_pixels, 0u);
  EXPECT_EQ(cv::countNonZero(s.valid), 224 * 224);

  // Box in scene pixels: source [400, 624) x [450, 574) scaled by 224/1024.
  const double k = 224.0 / 1024;
  cv::Mat truth(224, 224, CV_8U, cv::Scalar(0));
  for (int v = 0; v < 224; ++v)
    for (int u = 0; u < 224; ++u) {
      const double x = (u + 0.5) / k - 0.5, y = (v + 0.5) / k - 0.5;
      if (in_box(int(std::lround(x)), int(std::lround(y)))) truth.at<uint8_t>(v, u) = 255;
    }
  cv::Mat objects8;
  s.objects.convertTo(objects8, CV_8U, 255);
  EXPECT_GE(test::iou(objects8, truth), 0.9);
  // Height: 30 mm inside, 0 on the table (away from the edges).
  EXPECT_NEAR(s.height.at<float>(int(512 * k), int(512 * k)), kBoxH, 1e-4);
  EXPECT_NEAR(s.height.at<float>(10, 10), 0.0, 1e-6);
  // Colour resampled: red box.
  EXPECT_EQ(s.rgb.at<cv::Vec3b>(int(512 * k), int(512 * k)), cv::Vec3b(20, 30, 220));

  // A folder holding just this scene loads the same.
  EXPECT_EQ(load_jacquard(dir.string()).grasps.size(), 3u);
  ASSERT_EQ(list_jacquard_scenes(dir.string()).size(), 1u);
  EXPECT_EQ(list_jacquard_scenes(dir.string())[0], prefix);

  // Stereo depth is chosen by option.
  JacquardOptions o;
  o.depth = JacquardDepth::kStereo;
  EXPECT_NEAR(load_jacquard(prefix, o).table_depth_m, kTable + 0.001, 1e-6);
}

TEST(JacquardLoad, GraspPositionsAngleSignAndWidths) {
  const auto dir = test::temp_dir();
  const std::string prefix = write_scene(dir, kGrasps);
  const JacquardScene j = load_jacquard(prefix);
  ASSERT_EQ(j.grasps.size(), 3u);
  const double k = 224.0 / 1024, m = 0.336 / 1024;

  const DatasetGrasp& g0 = j.grasps[0];
  EXPECT_NEAR(g0.centre_px.x(), (512 + 0.5) * k - 0.5, 1e-9);
  EXPECT_NEAR(g0.centre_px.y(), (512 + 0.5) * k - 0.5, 1e-9);
  EXPECT_NEAR(g0.angle_rad, 0, 1e-12);
  EXPECT_NEAR(g0.opening_m, 80 * m, 1e-12);
  EXPECT_NEAR(g0.jaw_m, 20 * m, 1e-12);

  // θ = 30° in Jacquard: the closing axis runs along (cos 30°, sin 30°) in image (x right, y
  // down), i.e. right and down; in xgrasp's counter-clockwise-as-seen convention that is -30°.
  const DatasetGrasp& g1 = j.grasps[1];
  EXPECT_NEAR(g1.angle_rad, -30 * M_PI / 180, 1e-12);
  EXPECT_NEAR(g1.centre_px.x(), (612 + 0.5) * k - 0.5, 1e-9);
  EXPECT_NEAR(g1.centre_px.y(), (462 + 0.5) * k - 0.5, 1e-9);
  const Eigen::Vector2d axis = g1.corners_px[1] - g1.corners_px[0];
  EXPECT_NEAR(axis.norm(), 100 * k, 1e-9);
  EXPECT_NEAR(axis.normalized().x(), std::cos(M_PI / 6), 1e-9);
  EXPECT_NEAR(axis.normalized().y(), std::sin(M_PI / 6), 1e-9);  // downwards in the image
  EXPECT_NEAR((g1.corners_px[2] - g1.corners_px[1]).norm(), 25 * k, 1e-9);
  EXPECT_NEAR(g1.opening_m, 100 * m, 1e-12);
  // Corners are centred on the grasp.
  const Eigen::Vector2d mean =
      (g1.corners_px[0] + g1.corners_px[1] + g1.corners_px[2] + g1.corners_px[3]) / 4;
  EXPECT_LT((mean - g1.centre_px).norm(), 1e-9);

  EXPECT_NEAR(j.grasps[2].angle_rad, 45 * M_PI / 180, 1e-12);  // θ = -45° -> +45°
}

TEST(JacquardLoad, WorkspaceOptionScalesAndPads) {
  const auto dir = test::temp_dir();
  const std::string prefix = write_scene(dir, kGrasps);
  JacquardOptions o;
  o.workspace_m = 0.2;  // the image covers 0.2 m: round(0.2 / 0.0015) = 133 scene pixels
  const JacquardScene j = load_jacquard(prefix, o);
  EXPECT_NEAR(j.source_m_per_px, 133 * 0.0015 / 1024, 1e-12);
  EXPECT_EQ(cv::countNonZero(j.scene.valid), 133 * 133);
  EXPECT_EQ(j.scene.valid.at<uint8_t>(0, 0), 0);  // padding is unknown
  EXPECT_EQ(j.scene.height.at<float>(0, 0), 0.0f);
  const int off = (224 - 133) / 2;
  EXPECT_NEAR(j.grasps[0].centre_px.x(), (512 + 0.5) * 133 / 1024 - 0.5 + off, 1e-9);
  EXPECT_NEAR(j.grasps[0].opening_m, 80 * j.source_m_per_px, 1e-12);
}

TEST(JacquardLoad, NanDepthBecomesMissingAllNanIsAnError) {
  const auto dir = test::temp_dir();
  const std::string prefix = write_scene(dir, kGrasps);
  cv::Mat depth = cv::imread(prefix + "_perfect_depth.tiff", cv::IMREAD_UNCHANGED);
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 100; ++x) depth.at<float>(y, x) = std::numeric_limits<float>::quiet_NaN();
  cv::imwrite(prefix + "_perfect_depth.tiff", depth);
  const JacquardScene j = load_jacquard(prefix);
  EXPECT_EQ(j.invalid_depth_pixels, 10000u);
  EXPECT_EQ(j.scene.valid.at<uint8_t>(2, 2), 0);
  EXPECT_EQ(j.scene.valid.at<uint8_t>(100, 100), 255);

  depth.setTo(std::numeric_limits<float>::infinity());
  cv::imwrite(prefix + "_perfect_depth.tiff", depth);
  const std::string e = error_of([&] { load_jacquard(prefix); });
  EXPECT_TRUE(contains(e, "_perfect_depth.tiff") && contains(e, "no valid depth")) << e;
}

TEST(JacquardLoad, BadInputsGiveClearErrors) {
  const auto dir = test::temp_dir();
  std::string prefix = write_scene(dir, kGrasps);
  std::string e;

  auto grasp_error = [&](const std::string& text) {
    write_text(prefix + "_grasps.txt", text);
    return error_of([&] { load_jacquard(prefix); });
  };
  e = grasp_error("512;512;0;80;20\n1;2;3;4\n");
  EXPECT_TRUE(contains(e, "load_jacquard") && contains(e, "_grasps.txt' line 2") &&
              contains(e, "expected 5"))
      << e;
  e = grasp_error("512;512;0;80;20\n\n512;abc;0;80;20\n");
  EXPECT_TRUE(contains(e, "line 3") && contains(e, "(\"abc\") is not a finite number")) << e;
  e = grasp_error("512;512;0;-80;20\n");
  EXPECT_TRUE(contains(e, "line 1") && contains(e, "w=-80")) << e;
  e = grasp_error("512;512;nan;80;20\n");
  EXPECT_TRUE(contains(e, "line 1") && contains(e, "not a finite number")) << e;
  e = grasp_error("\n\n");
  EXPECT_TRUE(contains(e, "no grasp lines")) << e;
  // A centre off the image was kept as a grasp outside the scene.
  e = grasp_error("512;512;0;80;20\n5000;-7000;0;80;20\n");
  EXPECT_TRUE(contains(e, "line 2") && contains(e, "outside the 1024 x 1024 image")) << e;
  write_text(prefix + "_grasps.txt", kGrasps);

  fs::remove(prefix + "_mask.png");
  e = error_of([&] { load_jacquard(prefix); });
  EXPECT_TRUE(contains(e, "0_abc_mask.png") && contains(e, "missing")) << e;
  cv::imwrite(prefix + "_mask.png", cv::Mat(512, 512, CV_8U, cv::Scalar(0)));
  e = error_of([&] { load_jacquard(prefix); });
  EXPECT_TRUE(contains(e, "_mask.png' is 512 x 512") && contains(e, "_RGB.png' is 1024 x 1024"))
      << e;
  cv::imwrite(prefix + "_mask.png", cv::Mat(kN, kN, CV_8U, cv::Scalar(255)));
  e = error_of([&] { load_jacquard(prefix); });
  EXPECT_TRUE(contains(e, "no background")) << e;
  cv::imwrite(prefix + "_mask.png", cv::Mat(kN, kN, CV_8U, cv::Scalar(0)));
  // An empty mask made a scene with no object.
  e = error_of([&] { load_jacquard(prefix); });
  EXPECT_TRUE(contains(e, "0_abc_mask.png' marks no object pixel")) << e;

  cv::imwrite(prefix + "_perfect_depth.tiff", cv::Mat(kN, kN, CV_16U, cv::Scalar(1200)));
  e = error_of([&] { load_jacquard(prefix); });
  EXPECT_TRUE(contains(e, "_perfect_depth.tiff") && contains(e, "float32")) << e;

  write_text(prefix + "_RGB.png", "not an image");
  e = error_of([&] { load_jacquard(prefix); });
  EXPECT_TRUE(contains(e, "_RGB.png") && contains(e, "not a readable image")) << e;

  write_scene(dir, kGrasps, "1_abc");
  e = error_of([&] { load_jacquard(dir.string()); });
  EXPECT_TRUE(contains(e, "holds 2 scenes")) << e;
  e = error_of([&] { load_jacquard((dir / "9_zzz").string()); });
  EXPECT_TRUE(contains(e, "9_zzz_RGB.png") && contains(e, "missing")) << e;
  JacquardOptions bad;
  bad.table_percentile = 0;
  e = error_of([&] { load_jacquard(prefix, bad); });
  EXPECT_TRUE(contains(e, "table_percentile")) << e;
}

}  // namespace xg
