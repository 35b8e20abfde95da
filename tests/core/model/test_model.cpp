#include "core/model/model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/gripper/spec_gripper.h"
#include "tests/core/gripper/grippers.h"
#include "tests/test_util.h"

namespace xg {

namespace {

Scene blank_scene(double m_per_px = kDefaultMetresPerPixel) {
  Scene s;
  s.m_per_px = m_per_px;
  s.rgb = cv::Mat(224, 224, CV_8UC3, cv::Scalar(100, 100, 100));
  s.height = cv::Mat(224, 224, CV_32F, cv::Scalar(0));
  s.valid = cv::Mat(224, 224, CV_8U, cv::Scalar(255));
  return s;
}

const Atlas& atlas() {
  static const Atlas a = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  return a;
}

ModelMeta meta() {
  ModelMeta m;
  m.seed = 3;
  m.training_grippers = {"test-2f"};
  return m;
}

}  // namespace

TEST(ModelInputs, PatchIsAxisAlignedAndGridsTurnWithTheAngle) {
  // A 30 mm tall block 30 scene px above the grasp point (image up).
  Scene s = blank_scene();
  cv::rectangle(s.height, cv::Rect(105, 75, 14, 14), cv::Scalar(0.03), cv::FILLED);
  const int c = (kAwpPatchPx - 1) / 2, plane = kAwpPatchPx * kAwpPatchPx;
  auto patch = awp_scene_patch(s, 112, 112, kAwpPatchPx, kAwpDownsample);
  ASSERT_EQ(patch.size(), size_t(4) * plane);
  auto height_at = [&](int x, int y) {
    return patch[size_t(3) * plane + size_t(y) * kAwpPatchPx + x];
  };
  EXPECT_NEAR(height_at(c, c - 15), 0.3f, 1e-6);  // 15 patch px = 30 scene px up
  EXPECT_NEAR(height_at(c + 15, c), 0.0f, 1e-6);
  EXPECT_NEAR(height_at(0, 0), 0.0f, 1e-6);  // beyond the scene: zero
  // The grid's gripper +x: image right at θ = 0, image up at 90°, left at 180°.
  const int g = (kAwpGrid - 1) / 2;
  auto right = awp_grid_point(0, g + 1, g, kAwpGrid, kAwpCellPx, kAwpPatchPx);
  EXPECT_NEAR(right[0], c + kAwpCellPx, 1e-9);
  EXPECT_NEAR(right[1], c, 1e-9);
  auto up = awp_grid_point(18, g + 1, g, kAwpGrid, kAwpCellPx, kAwpPatchPx);
  EXPECT_NEAR(up[0], c, 1e-9);
  EXPECT_NEAR(up[1], c - kAwpCellPx, 1e-9);
  auto left = awp_grid_point(36, g + 1, g, kAwpGrid, kAwpCellPx, kAwpPatchPx);
  EXPECT_NEAR(left[0], c - kAwpCellPx, 1e-9);
  // Every grid of every angle stays inside the patch.
  for (int i = 0; i < kNumAngles; ++i)
    for (int gy : {0, kAwpGrid - 1})
      for (int gx : {0, kAwpGrid - 1}) {
        auto p = awp_grid_point(i, gx, gy, kAwpGrid, kAwpCellPx, kAwpPatchPx);
        EXPECT_GE(p[0], 0);
        EXPECT_LE(p[0], kAwpPatchPx - 1);
      }
  EXPECT_THROW(awp_scene_patch(s, -1, 5, kAwpPatchPx, kAwpDownsample), Error);
}

TEST(ModelInputs, GripperImagesAreTheCanonicalActionsPooled) {
  auto imgs = awp_gripper_images(atlas(), kAwpCropPx, kAwpDownsample);
  const int c = (kAwpCropPx - 1) / 2, plane = kAwpCropPx * kAwpCropPx;
  // j = 11: pads at +-42 mm = +-28 scene px = +-14 AWP px (plus the 10 mm pad behind).
  const float* mask11 = imgs.data() + size_t(11) * 2 * plane;
  EXPECT_EQ(mask11[c * kAwpCropPx + c + 16], 1.f);
  EXPECT_EQ(mask11[c * kAwpCropPx + c - 16], 1.f);
  EXPECT_EQ(mask11[c * kAwpCropPx + c], 0.f);
  // The path at j = 11 covers the centre line between the pads; the mask does not.
  const float* path11 = mask11 + plane;
  EXPECT_EQ(path11[c * kAwpCropPx + c + 8], 1.f);
  EXPECT_EQ(mask11[c * kAwpCropPx + c + 8], 0.f);
  auto canvas = gripper_canvas(atlas(), 224, 224);
  EXPECT_EQ(canvas[112 * 224 + 112 + 30], 1.f);  // mask, right pad
  EXPECT_EQ(canvas[112 * 224 + 112], 0.f);
}

TEST(Model, ShapesRangesAndDeterminism) {
  GraspModel m = GraspModel::create(meta());
  auto [gpp, awp] = m.parameter_counts();
  EXPECT_GT(gpp, 10000);
  EXPECT_GT(awp, 10000);
  Scene s = blank_scene();
  cv::rectangle(s.height, cv::Rect(100, 100, 20, 30), cv::Scalar(0.04), cv::FILLED);
  cv::Mat h = m.heatmap(s, atlas());
  ASSERT_EQ(h.rows, 224);
  ASSERT_EQ(h.type(), CV_32F);
  double lo, hi;
  cv::minMaxLoc(h, &lo, &hi);
  EXPECT_GT(lo, 0.0);
  EXPECT_LT(hi, 1.0);
  AwpOutput out = m.awp(s, 110, 115, atlas());
  ASSERT_EQ(out.embeddings.size(), size_t(kNumActions) * kEmbeddingDim);
  for (int a : {0, 100, 863}) {
    double norm = 0;
    for (int k = 0; k < kEmbeddingDim; ++k)
      norm += std::pow(out.embeddings[size_t(a) * kEmbeddingDim + k], 2);
    EXPECT_NEAR(norm, 1.0, 1e-4);
  }
  // Actions differ: every action gets its own embedding.
  double diff = 0;
  for (int k = 0; k < kEmbeddingDim; ++k)
    diff += std::abs(out.embeddings[k] - out.embeddings[size_t(13) * kEmbeddingDim + k]);
  EXPECT_GT(diff, 1e-4);
  EXPECT_TRUE(out.ranking.empty());  // no prototype yet
  GraspModel again = GraspModel::create(meta());
  EXPECT_EQ(again.awp(s, 110, 115, atlas()).embeddings, out.embeddings);
}

TEST(Model, SaveLoadRoundTripAndRankingByPrototype) {
  auto dir = test::temp_dir();
  GraspModel m = GraspModel::create(meta());
  Scene s = blank_scene();
  cv::rectangle(s.height, cv::Rect(100, 100, 20, 30), cv::Scalar(0.04), cv::FILLED);
  AwpOutput before = m.awp(s, 110, 115, atlas());
  m.meta().prototype.assign(before.embeddings.begin() + 37 * kEmbeddingDim,
                            before.embeddings.begin() + 38 * kEmbeddingDim);
  m.save((dir / "model").string());
  GraspModel back = GraspModel::load((dir / "model").string());
  EXPECT_EQ(back.meta().training_grippers, std::vector<std::string>{"test-2f"});
  AwpOutput after = back.awp(s, 110, 115, atlas());
  for (size_t k = 0; k < before.embeddings.size(); k += 97)
    EXPECT_NEAR(after.embeddings[k], before.embeddings[k], 1e-6);
  ASSERT_EQ(after.ranking.size(), size_t(kNumActions));
  EXPECT_EQ(after.ranking[0], 37);  // the prototype is action 37's own embedding
  EXPECT_NEAR(after.distance[37], 0.0, 1e-9);
  EXPECT_LE(after.distance[size_t(after.ranking[0])], after.distance[size_t(after.ranking[1])]);
}

TEST(Model, BadFilesAndMismatchesAreClearErrors) {
  auto dir = test::temp_dir();
  GraspModel m = GraspModel::create(meta());
  m.save((dir / "model").string());
  auto expect_error = [](const std::function<void()>& f, const std::string& needle) {
    try {
      f();
      ADD_FAILURE() << "no error, expected: " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  // Truncated weights.
  std::filesystem::copy(dir / "model", dir / "cut", std::filesystem::copy_options::recursive);
  std::filesystem::resize_file(dir / "cut/weights.pt",
                               std::filesystem::file_size(dir / "cut/weights.pt") / 2);
  expect_error([&] { GraspModel::load((dir / "cut").string()); }, "truncated or corrupt");
  // Another version.
  std::filesystem::copy(dir / "model", dir / "v9", std::filesystem::copy_options::recursive);
  std::string json;
  {
    std::ifstream in(dir / "v9/model.json");
    json.assign(std::istreambuf_iterator<char>(in), {});
  }
  json.replace(json.find("\"version\": 1"), 12, "\"version\": 9");
  test::write_text(dir / "v9/model.json", json);
  expect_error([&] { GraspModel::load((dir / "v9").string()); }, "model version 9");
  expect_error([&] { GraspModel::load((dir / "none").string()); }, "cannot read");
  // Resolution and size mismatches name both values.
  Scene coarse = blank_scene(0.002);
  expect_error([&] { m.heatmap(coarse, atlas()); }, "2 mm/px does not match the model's 1.5 mm/px");
  AtlasOptions o;
  o.m_per_px = 0.002;
  Atlas coarse_atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)), o);
  expect_error([&] { m.awp(blank_scene(), 100, 100, coarse_atlas); }, "does not match atlas");
}

}  // namespace xg
