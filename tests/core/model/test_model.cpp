#include "core/model/model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/gripper/spec_gripper.h"
#include "core/io/atomic_file.h"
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
  auto patch = awp_scene_patch(s, 112, 112, kAwpPatchPx, kAwpPatchDownsample);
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
  EXPECT_THROW(awp_scene_patch(s, -1, 5, kAwpPatchPx, kAwpPatchDownsample), Error);
}

TEST(ModelInputs, GripperImagesAreTheCanonicalActionsPooled) {
  auto imgs = awp_gripper_images(atlas(), kAwpCropPx, kAwpDownsample);
  const int c = (kAwpCropPx - 1) / 2, plane = kAwpCropPx * kAwpCropPx;
  // j = 11: pads at +-42 mm = +-28 scene px = +-7 crop px (plus the 10 mm pad behind).
  const float* mask11 = imgs.data() + size_t(11) * 2 * plane;
  EXPECT_EQ(mask11[c * kAwpCropPx + c + 8], 1.f);
  EXPECT_EQ(mask11[c * kAwpCropPx + c - 8], 1.f);
  EXPECT_EQ(mask11[c * kAwpCropPx + c], 0.f);
  // The path at j = 11 covers the centre line between the pads; the mask does not.
  const float* path11 = mask11 + plane;
  EXPECT_EQ(path11[c * kAwpCropPx + c + 4], 1.f);
  EXPECT_EQ(mask11[c * kAwpCropPx + c + 4], 0.f);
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
  const auto version_at = json.find("\"version\": 2");  // the overlap AWP's format
  ASSERT_NE(version_at, std::string::npos) << json;
  std::string v9 = json, v1 = json;
  v9.replace(version_at, 12, "\"version\": 9");
  test::write_text(dir / "v9/model.json", v9);
  expect_error([&] { GraspModel::load((dir / "v9").string()); }, "model version 9");
  // Version 1 is the additive AWP: a version 1 file that claims the overlap term is refused.
  v1.replace(version_at, 12, "\"version\": 1");
  test::write_text(dir / "v9/model.json", v1);
  expect_error([&] { GraspModel::load((dir / "v9").string()); }, "1 the additive one");
  expect_error([&] { GraspModel::load((dir / "none").string()); }, "cannot read");
  // Resolution and size mismatches name both values.
  Scene coarse = blank_scene(0.002);
  expect_error([&] { m.heatmap(coarse, atlas()); }, "2 mm/px does not match the model's 1.5 mm/px");
  AtlasOptions o;
  o.m_per_px = 0.002;
  Atlas coarse_atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)), o);
  expect_error([&] { m.awp(blank_scene(), 100, 100, coarse_atlas); }, "does not match atlas");
}

TEST(ModelInputs, HeatmapPeaksAreHottestFirstAndSpaced) {
  cv::Mat heat(100, 120, CV_32F, cv::Scalar(0));
  heat.at<float>(20, 30) = 0.9f;
  heat.at<float>(21, 31) = 0.8f;  // next to the hottest: skipped at spacing 8
  heat.at<float>(70, 90) = 0.7f;
  heat.at<float>(50, 10) = 0.6f;
  auto peaks = heatmap_peaks(heat, 3, 8);
  ASSERT_EQ(peaks.size(), 3u);
  EXPECT_EQ(peaks[0], (std::array<int, 2>{30, 20}));
  EXPECT_EQ(peaks[1], (std::array<int, 2>{90, 70}));
  EXPECT_EQ(peaks[2], (std::array<int, 2>{10, 50}));
  // Without spacing the neighbour comes second.
  EXPECT_EQ(heatmap_peaks(heat, 2, 0)[1], (std::array<int, 2>{31, 21}));
}

TEST(Model, PredictRanksCandidatesAndNeedsAPrototype) {
  GraspModel m = GraspModel::create(meta());
  Scene s = blank_scene();
  cv::rectangle(s.height, cv::Rect(100, 100, 20, 30), cv::Scalar(0.04), cv::FILLED);
  EXPECT_THROW(m.predict(s, atlas(), {}), Error);  // untrained: no prototype
  AwpOutput any = m.awp(s, 60, 60, atlas());
  m.meta().prototype.assign(any.embeddings.begin() + 5 * kEmbeddingDim,
                            any.embeddings.begin() + 6 * kEmbeddingDim);
  PredictOptions o;
  o.top_k = 7;
  o.pick = "nearest";
  o.points = 1;
  o.heat_blur_px = 0;
  o.rank = "score";
  Prediction p = m.predict(s, atlas(), o);
  ASSERT_EQ(p.candidates.size(), 7u);
  // One point: the heatmap's hottest pixel, and the AWP's ranking there.
  cv::Point hottest;
  cv::minMaxLoc(p.heatmap, nullptr, nullptr, nullptr, &hottest);
  AwpOutput there = m.awp(s, hottest.x, hottest.y, atlas());
  for (size_t k = 0; k < p.candidates.size(); ++k) {
    const GraspCandidate& c = p.candidates[k];
    EXPECT_EQ(c.u, hottest.x);
    EXPECT_EQ(c.v, hottest.y);
    EXPECT_EQ(c.angle_index * kNumWidths + c.awp_width_index, there.ranking[k]);
    EXPECT_EQ(c.width_index, std::min(11, c.awp_width_index + PredictOptions{}.width_margin));
    EXPECT_NEAR(c.score, c.heat * (1 - c.distance / 4), 1e-6);
    if (k > 0) {
      EXPECT_LE(c.score, p.candidates[k - 1].score);
    }
  }
  EXPECT_GT(p.gpp_ms, 0);
  EXPECT_GT(p.awp_ms, 0);
  EXPECT_NEAR(p.total_ms, p.gpp_ms + p.awp_ms, 1e-6);
  // Several points: candidates may come from any of them, still best first.
  o.points = 3;
  o.top_k = 30;
  Prediction q = m.predict(s, atlas(), o);
  auto peaks = heatmap_peaks(q.heatmap, 3, o.peak_spacing_px);
  for (const auto& c : q.candidates) {
    bool at_peak = false;
    for (const auto& pk : peaks) at_peak = at_peak || (pk[0] == c.u && pk[1] == c.v);
    EXPECT_TRUE(at_peak) << c.u << ", " << c.v;
  }
  EXPECT_GE(q.candidates[0].score, p.candidates[0].score - 1e-6);
  // Without the margin the action is the nearest itself.
  o.width_margin = 0;
  for (const auto& c : m.predict(s, atlas(), o).candidates)
    EXPECT_EQ(c.width_index, c.awp_width_index);
  o.width_margin = 12;
  EXPECT_THROW(m.predict(s, atlas(), o), Error);
  o.width_margin = 1;
  o.points = 0;
  EXPECT_THROW(m.predict(s, atlas(), o), Error);
  o.points = 3;
  o.rank = "nearest";
  EXPECT_THROW(m.predict(s, atlas(), o), Error);
  o.rank = "score";
  o.heat_blur_px = -1;
  EXPECT_THROW(m.predict(s, atlas(), o), Error);
  o.heat_blur_px = 33;
  EXPECT_THROW(m.predict(s, atlas(), o), Error);
  // Rank "distance": the point and action nearest the prototype first, whatever their heat.
  o.heat_blur_px = 0;
  o.rank = "distance";
  Prediction d = m.predict(s, atlas(), o);
  for (size_t k = 1; k < d.candidates.size(); ++k) {
    const GraspCandidate &a = d.candidates[k - 1], &b = d.candidates[k];
    EXPECT_TRUE(a.distance < b.distance || (a.distance == b.distance && a.score >= b.score)) << k;
  }
  float nearest = 4;
  for (const auto& pk : peaks) {
    const AwpOutput at_peak = m.awp(s, pk[0], pk[1], atlas());
    nearest = std::min(nearest, at_peak.distance[size_t(at_peak.ranking[0])]);
  }
  EXPECT_FLOAT_EQ(d.candidates[0].distance, nearest);
  // The heat blur: the peak is the hottest pixel of the heatmap's 5 x 5 box mean (zero outside).
  o.points = 1;
  o.heat_blur_px = 2;
  Prediction b = m.predict(s, atlas(), o);
  const cv::Mat h = m.heatmap(s, atlas());
  // The heatmap returned is the GPP's own, not the blurred one the peaks came from.
  EXPECT_EQ(cv::norm(b.heatmap, h, cv::NORM_INF), 0.0);
  auto box_mean = [&h](int u, int v) {
    double sum = 0;
    for (int y = v - 2; y <= v + 2; ++y)
      for (int x = u - 2; x <= u + 2; ++x)
        if (x >= 0 && y >= 0 && x < h.cols && y < h.rows) sum += h.at<float>(y, x);
    return sum / 25;
  };
  double best_mean = -1;
  for (int v = 0; v < h.rows; ++v)
    for (int u = 0; u < h.cols; ++u) best_mean = std::max(best_mean, box_mean(u, v));
  const GraspCandidate& top = b.candidates[0];
  EXPECT_NEAR(box_mean(top.u, top.v), best_mean, 1e-5);
  EXPECT_FLOAT_EQ(top.heat, h.at<float>(top.v, top.u));  // the heat itself, not the mean
  // The default pick: the window ranking of the same distances, at one widened width.
  PredictOptions w;
  w.top_k = 5;
  w.points = 1;
  w.heat_blur_px = 0;
  EXPECT_EQ(w.pick, "window");
  Prediction pw = m.predict(s, atlas(), w);
  ASSERT_EQ(pw.candidates.size(), 5u);
  auto ranked = window_ranking(there.distance, w.width_margin, w.angle_window, 5);
  const int j0 = there.ranking[0] % kNumWidths;
  for (size_t k = 0; k < pw.candidates.size(); ++k) {
    const GraspCandidate& c = pw.candidates[k];
    EXPECT_EQ(c.u, hottest.x);
    EXPECT_EQ(c.angle_index, ranked[k].angle_index);
    EXPECT_EQ(c.awp_width_index, j0);
    EXPECT_EQ(c.width_index, std::min(11, j0 + w.width_margin));
    EXPECT_FLOAT_EQ(c.distance, ranked[k].distance);
  }
  w.top_k = 100;  // one candidate per angle at most
  EXPECT_EQ(m.predict(s, atlas(), w).candidates.size(), size_t(kNumAngles));
  w.pick = "best";
  EXPECT_THROW(m.predict(s, atlas(), w), Error);
  w.pick = "window";
  w.angle_window = 36;
  EXPECT_THROW(m.predict(s, atlas(), w), Error);
}

TEST(ModelInputs, WindowRankingPrefersANeighbourhoodToALoneNearestAction) {
  std::vector<float> d(kNumActions, 4.f);
  auto at = [&](int i, int j) -> float& { return d[size_t(i * kNumWidths + j)]; };
  at(10, 3) = 0.f;  // the nearest action, alone: its neighbours are far
  for (int i = 40; i <= 42; ++i)
    for (int j = 3; j <= 5; ++j) at(i, j) = 0.5f;  // a valley, nearest in its middle
  at(41, 4) = 0.4f;
  auto r = window_ranking(d, 2, 1, 3);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].angle_index, 41);
  EXPECT_EQ(r[0].awp_width_index, 3);  // the nearest action's width, before the margin
  EXPECT_NEAR(r[0].distance, (8 * 0.5f + 0.4f) / 9, 1e-6);
  EXPECT_EQ(r[1].angle_index, 40);  // 40 and 42 tie (6 valley cells each): the lower first
  EXPECT_EQ(r[2].angle_index, 42);
  // Without a window the pick is the nearest action itself.
  auto lone = window_ranking(d, 0, 0, 1);
  EXPECT_EQ(lone[0].angle_index, 10);
  EXPECT_EQ(lone[0].distance, 0.f);
  // The window wraps around 0: angle 0 sees 71 and 1.
  std::vector<float> e(kNumActions, 4.f);
  for (int i : {71, 0, 1}) e[size_t(i * kNumWidths + 6)] = 1.f;
  e[size_t(35 * kNumWidths + 6)] = 0.f;
  EXPECT_EQ(window_ranking(e, 0, 1, 1)[0].angle_index, 0);
  EXPECT_EQ(window_ranking(e, 0, 1, 100).size(), size_t(kNumAngles));
  // Near the widest the window keeps its width_margin + 1 widths by reaching down: nearest at
  // width 10, margin 3 -> picked width 11, window widths 8..11. Angle 20 has a valley there,
  // angle 50 is near only at 10 and 11 (what a window cut to 10..11 would prefer).
  std::vector<float> f(kNumActions, 4.f);
  auto fat = [&](int i, int j) -> float& { return f[size_t(i * kNumWidths + j)]; };
  for (int j = 8; j <= 11; ++j) fat(20, j) = 1.f;
  fat(50, 10) = 0.f;
  fat(50, 11) = 0.5f;
  auto capped = window_ranking(f, 3, 0, 2);
  EXPECT_EQ(capped[0].angle_index, 20);
  EXPECT_EQ(capped[0].awp_width_index, 10);
  EXPECT_NEAR(capped[0].distance, 1.f, 1e-6);
  EXPECT_EQ(capped[1].angle_index, 50);
  EXPECT_NEAR(capped[1].distance, (4.f + 4.f + 0.f + 0.5f) / 4, 1e-6);
  EXPECT_THROW(window_ranking(std::vector<float>(10, 0.f), 2, 1, 1), Error);
  EXPECT_THROW(window_ranking(d, 2, 36, 1), Error);
  EXPECT_THROW(window_ranking(d, 12, 1, 1), Error);
}

TEST(Model, TheGripperChangesTheHeatmapAndCachingDoesNot) {
  GraspModel m = GraspModel::create(meta());
  Scene s = blank_scene();
  cv::rectangle(s.height, cv::Rect(100, 100, 20, 30), cv::Scalar(0.04), cv::FILLED);
  Atlas wide = Atlas::compute(SpecGripper(test::parallel_jaw(20, 140)));
  cv::Mat a1 = m.heatmap(s, atlas()), b = m.heatmap(s, wide), a2 = m.heatmap(s, atlas());
  EXPECT_EQ(cv::norm(a1, a2, cv::NORM_INF), 0.0);  // the cached gripper branch is the same
  EXPECT_GT(cv::norm(a1, b, cv::NORM_INF), 1e-6);
}

TEST(ModelInputs, GripperChannelSelectionZeroesTheOtherChannel) {
  const size_t plane = 4;
  std::vector<float> images(2 * 2 * plane, 1.f);  // two images, mask and path all ones
  auto mask_only = images;
  select_gripper_channels(mask_only, 2, plane, "mask");
  auto path_only = images;
  select_gripper_channels(path_only, 2, plane, "path");
  auto both = images;
  select_gripper_channels(both, 2, plane, "both");
  for (size_t n = 0; n < 2; ++n)
    for (size_t k = 0; k < plane; ++k) {
      EXPECT_EQ(mask_only[(2 * n) * plane + k], 1.f);
      EXPECT_EQ(mask_only[(2 * n + 1) * plane + k], 0.f);
      EXPECT_EQ(path_only[(2 * n) * plane + k], 0.f);
      EXPECT_EQ(path_only[(2 * n + 1) * plane + k], 1.f);
    }
  EXPECT_EQ(both, images);
  EXPECT_THROW(select_gripper_channels(both, 2, plane, "rgb"), Error);
  EXPECT_THROW(select_gripper_channels(both, 3, plane, "mask"), Error);  // wrong size
}

TEST(Model, GripperChannelsRoundTripAndChangeTheAwp) {
  auto dir = test::temp_dir();
  ModelMeta m = meta();
  m.prototype.assign(kEmbeddingDim, 0.f);
  m.prototype[0] = 1.f;
  GraspModel both = GraspModel::create(m);
  m.gripper_channels = "mask";
  GraspModel mask = GraspModel::create(m);
  mask.save((dir / "mask").string());
  GraspModel loaded = GraspModel::load((dir / "mask").string());
  EXPECT_EQ(loaded.meta().gripper_channels, "mask");
  Scene scene = blank_scene();
  cv::rectangle(scene.height, cv::Rect(100, 90, 20, 40), cv::Scalar(0.04), cv::FILLED);
  // Same weights (same seed); only the gripper input differs.
  auto a = both.awp(scene, 110, 110, atlas()), b = mask.awp(scene, 110, 110, atlas()),
       c = loaded.awp(scene, 110, 110, atlas());
  EXPECT_NE(a.embeddings, b.embeddings);
  EXPECT_EQ(b.embeddings, c.embeddings);
  // A model file with an unknown channel choice is refused, naming it.
  auto text = read_file((dir / "mask" / "model.json").string(), "test");
  auto at = text.find("\"mask\"");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 6, "\"rgbd\"");
  write_file_atomic((dir / "mask" / "model.json").string(), text);
  try {
    GraspModel::load((dir / "mask").string());
    ADD_FAILURE() << "loaded a model with gripper_channels rgbd";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rgbd"), std::string::npos) << e.what();
  }
}

TEST(Model, AwpOverlapIsRecordedAndFilesWithoutItLoadAsTheAdditiveAwp) {
  auto dir = test::temp_dir();
  ModelMeta m = meta();
  EXPECT_TRUE(m.awp_overlap);  // new models have the overlap term
  GraspModel overlap = GraspModel::create(m);
  m.awp_overlap = false;
  GraspModel additive = GraspModel::create(m);
  EXPECT_GT(overlap.parameter_counts().second, additive.parameter_counts().second);
  Scene scene = blank_scene();
  cv::rectangle(scene.height, cv::Rect(100, 90, 20, 40), cv::Scalar(0.04), cv::FILLED);
  // A file written before the term existed has no "awp_overlap" key: it is the additive AWP.
  additive.save((dir / "old").string());
  const std::string old_json = (dir / "old" / "model.json").string();
  auto text = read_file(old_json, "test");
  const std::string key = "\"awp_overlap\": false,";
  auto at = text.find(key);
  ASSERT_NE(at, std::string::npos) << text;
  text.erase(at, key.size());
  write_file_atomic(old_json, text);
  GraspModel old = GraspModel::load((dir / "old").string());
  EXPECT_FALSE(old.meta().awp_overlap);
  EXPECT_EQ(old.awp(scene, 110, 110, atlas()).embeddings,
            additive.awp(scene, 110, 110, atlas()).embeddings);
  // Overlap weights under a file that says additive (and format 1) do not fit: an error naming
  // the weights file and the weights it has no place for.
  overlap.save((dir / "new").string());
  const std::string new_json = (dir / "new" / "model.json").string();
  text = read_file(new_json, "test");
  at = text.find("\"awp_overlap\": true");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 19, "\"awp_overlap\": false");
  at = text.find("\"version\": 2");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 12, "\"version\": 1");
  write_file_atomic(new_json, text);
  try {
    GraspModel::load((dir / "new").string());
    ADD_FAILURE() << "loaded overlap weights as an additive AWP";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("weights.pt"), std::string::npos) << what;
    EXPECT_NE(what.find("that this model (awp_overlap false"), std::string::npos) << what;
  }
}

TEST(Model, TheAlignedAwpRoundTripsAsFormat3AndItsKindIsChecked) {
  auto dir = test::temp_dir();
  ModelMeta m = meta();
  m.awp_overlap = false;
  m.awp_aligned = true;
  m.prototype.assign(kEmbeddingDim, 0.f);
  m.prototype[0] = 1.f;
  GraspModel model = GraspModel::create(m);
  Scene scene = blank_scene();
  cv::rectangle(scene.height, cv::Rect(100, 90, 20, 40), cv::Scalar(0.04), cv::FILLED);
  const AwpOutput before = model.awp(scene, 110, 110, atlas());
  ASSERT_EQ(before.embeddings.size(), size_t(kNumActions) * kEmbeddingDim);
  ASSERT_EQ(before.ranking.size(), size_t(kNumActions));
  for (int r = 1; r < kNumActions; ++r)
    ASSERT_LE(before.distance[size_t(before.ranking[size_t(r - 1)])],
              before.distance[size_t(before.ranking[size_t(r)])]);
  model.save((dir / "aligned").string());
  const std::string json_path = (dir / "aligned" / "model.json").string();
  auto text = read_file(json_path, "test");
  EXPECT_NE(text.find("\"awp_fusion\": \"aligned\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"version\": 3"), std::string::npos) << text;
  GraspModel back = GraspModel::load((dir / "aligned").string());
  EXPECT_TRUE(back.meta().awp_aligned);
  EXPECT_FALSE(back.meta().awp_overlap);
  EXPECT_EQ(back.awp(scene, 110, 110, atlas()).embeddings, before.embeddings);
  // predict goes through the same embeddings (scene maps once, then the point).
  PredictOptions po;
  po.points = 2;
  Prediction p = back.predict(scene, atlas(), po);
  ASSERT_FALSE(p.candidates.empty());
  EXPECT_EQ(p.awp.embeddings.size(), before.embeddings.size());
  // Both kinds at once cannot be made; a file that says aligned under format 2 is refused.
  m.awp_overlap = true;
  EXPECT_THROW(GraspModel::create(m), Error);
  const auto at = text.find("\"version\": 3");
  text.replace(at, 12, "\"version\": 2");
  write_file_atomic(json_path, text);
  try {
    GraspModel::load((dir / "aligned").string());
    ADD_FAILURE() << "loaded an aligned AWP as format 2";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("version 3 is the aligned AWP"), std::string::npos)
        << e.what();
  }
  // A point off the scene is an error naming it.
  EXPECT_THROW(back.awp(scene, -1, 5, atlas()), Error);
}

}  // namespace xg
