#include "core/model/grconvnet.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/dataset/dataset.h"
#include "core/gripper/spec_gripper.h"
#include "tests/core/gripper/grippers.h"
#include "tests/core/model/tiny_dataset.h"
#include "tests/test_util.h"

namespace xg {

namespace {

Scene block_scene() {
  Scene s;
  s.m_per_px = kDefaultMetresPerPixel;
  s.rgb = cv::Mat(224, 224, CV_8UC3, cv::Scalar(90, 100, 110));
  s.height = cv::Mat(224, 224, CV_32F, cv::Scalar(0));
  s.valid = cv::Mat(224, 224, CV_8U, cv::Scalar(255));
  cv::rectangle(s.height, cv::Rect(100, 90, 20, 40), cv::Scalar(0.04), cv::FILLED);
  cv::rectangle(s.rgb, cv::Rect(100, 90, 20, 40), cv::Scalar(20, 200, 40), cv::FILLED);
  return s;
}

GrConvMeta meta() {
  GrConvMeta m;
  m.seed = 5;
  m.training_gripper = "test-2f";
  m.w_max_mm = 80;
  return m;
}

double deg(double rad) {
  return rad * 180 / M_PI;
}

// Angle difference modulo 180°, in degrees, in [0, 90].
double half_turn_diff(double a_deg, double b_deg) {
  double d = std::fmod(std::abs(a_deg - b_deg), 180.0);
  return std::min(d, 180 - d);
}

}  // namespace

TEST(GrConvEncoding, AngleRoundTripAndHalfTurnSymmetry) {
  for (int i = 0; i < kNumAngles; ++i) {
    const double theta = Atlas::angle_deg(i) * M_PI / 180;
    const auto cs = grconv_encode_angle(theta);
    EXPECT_NEAR(cs[0] * cs[0] + cs[1] * cs[1], 1, 1e-12);
    const double back = grconv_decode_angle(cs[0], cs[1]);
    EXPECT_GT(back, -M_PI / 2 - 1e-12);
    EXPECT_LE(back, M_PI / 2 + 1e-12);
    EXPECT_LT(half_turn_diff(deg(back), Atlas::angle_deg(i)), 1e-9) << "angle index " << i;
    // θ and θ + 180° are one 2-finger grasp: the same encoding, the same index modulo 36.
    const auto flipped = grconv_encode_angle(theta + M_PI);
    EXPECT_NEAR(flipped[0], cs[0], 1e-12);
    EXPECT_NEAR(flipped[1], cs[1], 1e-12);
    EXPECT_EQ(grconv_angle_index(back) % 36, i % 36) << "angle index " << i;
  }
  // Decoding gives (-90°, 90°]; indices are nearest and in [0, 72).
  EXPECT_NEAR(deg(grconv_decode_angle(-1, 0)), 90, 1e-9);
  EXPECT_NEAR(deg(grconv_decode_angle(0, 1)), 45, 1e-9);
  EXPECT_NEAR(deg(grconv_decode_angle(0, -1)), -45, 1e-9);
  EXPECT_EQ(grconv_angle_index(0), 0);
  EXPECT_EQ(grconv_angle_index(12.4 * M_PI / 180), 2);
  EXPECT_EQ(grconv_angle_index(12.6 * M_PI / 180), 3);
  EXPECT_EQ(grconv_angle_index(-5 * M_PI / 180), 71);
  EXPECT_EQ(grconv_angle_index(-90 * M_PI / 180), 54);
  EXPECT_EQ(grconv_angle_index(90 * M_PI / 180), 18);
}

TEST(GrConvEncoding, WidthMapsToTheNearestIndex) {
  // W(j) = 10 + j * 8 mm for a 10..98 mm gripper.
  EXPECT_EQ(nearest_width_index(10, 10, 98), 0);
  EXPECT_EQ(nearest_width_index(13.9, 10, 98), 0);
  EXPECT_EQ(nearest_width_index(14.1, 10, 98), 1);
  EXPECT_EQ(nearest_width_index(50, 10, 98), 5);
  EXPECT_EQ(nearest_width_index(98, 10, 98), 11);
  EXPECT_EQ(nearest_width_index(500, 10, 98), 11);       // beyond the range: the widest
  EXPECT_EQ(nearest_width_index(-5, 10, 98), 0);         // below it: the narrowest
  EXPECT_EQ(nearest_width_index(0.05, 0.01, 0.098), 5);  // any unit
  EXPECT_EQ(nearest_width_index(30, 40, 40), 0);         // no range
  // Exhaustively: no other index is nearer.
  for (double w = 0; w < 120; w += 0.37) {
    const int j = nearest_width_index(w, 10, 98);
    for (int k = 0; k < kNumWidths; ++k)
      EXPECT_LE(std::abs(10 + 8.0 * j - w), std::abs(10 + 8.0 * k - w) + 1e-9) << w;
  }
}

TEST(GrConvEncoding, PointTargetIsTheSmallestFeasibleWidthAndTheMiddleOfItsAngles) {
  ActionSet none;
  EXPECT_FALSE(grconv_point_target(none, 0, 70).positive);
  // Width 3 feasible at angles 10..14 (and their half turns 46..50), width 5 at angle 30.
  ActionSet f;
  for (int i = 10; i <= 14; ++i) {
    f.set(i, 3);
    f.set(i + 36, 3);
  }
  f.set(30, 5);
  auto t = grconv_point_target(f, 0, 70);
  ASSERT_TRUE(t.positive);
  EXPECT_EQ(t.best_width_index, 3);
  EXPECT_NEAR(t.width, (3 * 70.0 / 11) / 70, 1e-6);
  EXPECT_LT(half_turn_diff(deg(grconv_decode_angle(t.cos2, t.sin2)), 60), 1e-4);  // 12 * 5°
  // A run across 0° (angles 34, 35, 0, 1 modulo 36) has its middle at 177.5°, i.e. -2.5°.
  ActionSet wrap;
  for (int i : {34, 35, 36, 37}) wrap.set(i, 0);
  t = grconv_point_target(wrap, 20, 120);
  EXPECT_NEAR(deg(grconv_decode_angle(t.cos2, t.sin2)), -2.5, 1e-4);
  EXPECT_NEAR(t.width, 20.0 / 120, 1e-6);
  // A quarter turn of the scene turns every action by 18 angle steps: the target's cos 2θ and
  // sin 2θ change sign (what the training augmentation does to the angle maps), the width stays.
  ActionSet turned;
  for (int i = 0; i < kNumAngles; ++i)
    for (int j = 0; j < kNumWidths; ++j)
      if (f.test(i, j)) turned.set((i + 18) % kNumAngles, j);
  const auto a = grconv_point_target(f, 0, 70), b = grconv_point_target(turned, 0, 70);
  EXPECT_NEAR(b.cos2, -a.cos2, 1e-6);
  EXPECT_NEAR(b.sin2, -a.sin2, 1e-6);
  EXPECT_EQ(b.width, a.width);
  // The longer of two runs wins.
  ActionSet two;
  for (int i : {2, 3}) two.set(i, 1);
  for (int i : {20, 21, 22, 23, 24}) two.set(i, 1);
  t = grconv_point_target(two, 0, 70);
  EXPECT_LT(half_turn_diff(deg(grconv_decode_angle(t.cos2, t.sin2)), 110), 1e-4);  // 22 * 5°
}

TEST(GrConvNet, MapsHaveSceneSizeAndRanges) {
  GrConvNet net = GrConvNet::create(meta());
  EXPECT_GT(net.parameter_count(), 100000);
  EXPECT_LT(net.parameter_count(), 1000000);  // small enough to ship and to train on a CPU
  Scene s = block_scene();
  GrConvMaps m = net.maps(s);
  for (const cv::Mat* map : {&m.quality, &m.cos2, &m.sin2, &m.width}) {
    EXPECT_EQ(map->rows, 224);
    EXPECT_EQ(map->cols, 224);
    EXPECT_EQ(map->type(), CV_32F);
  }
  double lo, hi;
  cv::minMaxLoc(m.quality, &lo, &hi);
  EXPECT_GE(lo, 0);
  EXPECT_LE(hi, 1);
  // Scene mismatches name both values.
  Scene coarse = s;
  coarse.m_per_px = 0.002;
  try {
    net.maps(coarse);
    FAIL() << "no error for a 2 mm/px scene";
  } catch (const Error& e) {
    EXPECT_TRUE(test::contains(e.what(), "2 mm/px does not match the model's 1.5 mm/px"))
        << e.what();
  }
  Scene small = s;
  cv::resize(s.rgb, small.rgb, cv::Size(112, 112));
  EXPECT_THROW(net.maps(small), Error);
}

TEST(GrConvNet, PredictIsTheSmoothedArgmaxWithValidIndices) {
  GrConvNet net = GrConvNet::create(meta());
  Atlas atlas = Atlas::compute(SpecGripper(test::parallel_jaw(10, 98)));
  Scene s = block_scene();
  GrConvGrasp g = net.predict(s, atlas);
  EXPECT_GE(g.u, 0);
  EXPECT_LT(g.u, 224);
  EXPECT_GE(g.v, 0);
  EXPECT_LT(g.v, 224);
  EXPECT_GE(g.angle_index, 0);
  EXPECT_LT(g.angle_index, kNumAngles);
  EXPECT_GE(g.width_index, 0);
  EXPECT_LT(g.width_index, kNumWidths);
  EXPECT_GT(g.total_ms, 0);
  // The point is the argmax of the quality map smoothed with σ = 2 px.
  GrConvMaps m = net.maps(s);
  cv::Mat q;
  cv::GaussianBlur(m.quality, q, cv::Size(0, 0), 2, 2, cv::BORDER_REPLICATE);
  cv::Point best;
  cv::minMaxLoc(q, nullptr, nullptr, nullptr, &best);
  EXPECT_EQ(g.u, best.x);
  EXPECT_EQ(g.v, best.y);
  // Without smoothing the angle and width are read at the point, then mapped.
  GrConvPredictOptions raw;
  raw.angle_sigma_px = raw.width_sigma_px = 0;
  GrConvGrasp r = net.predict(s, atlas, raw);
  const double theta = grconv_decode_angle(m.cos2.at<float>(r.v, r.u), m.sin2.at<float>(r.v, r.u));
  EXPECT_NEAR(r.angle_rad, theta, 1e-6);
  EXPECT_EQ(r.angle_index, grconv_angle_index(theta));
  const double w_mm = std::max(0.f, m.width.at<float>(r.v, r.u)) * 80.0;
  EXPECT_NEAR(r.width_mm, w_mm, 1e-3);
  EXPECT_EQ(r.width_index, nearest_width_index(w_mm, 10, 98));
  // The Gripper gives the same answer as its atlas; the margin widens, capped at 11.
  SpecGripper gripper(test::parallel_jaw(10, 98));
  EXPECT_EQ(net.predict(s, gripper, raw).width_index, r.width_index);
  GrConvPredictOptions wide = raw;
  wide.width_margin = 11;
  EXPECT_EQ(net.predict(s, atlas, wide).width_index, 11);
  wide.width_margin = 12;
  EXPECT_THROW(net.predict(s, atlas, wide), Error);
  // An atlas at another resolution is an error.
  AtlasOptions ao;
  ao.m_per_px = 0.002;
  Atlas coarse = Atlas::compute(gripper, ao);
  EXPECT_THROW(net.predict(s, coarse), Error);
}

TEST(GrConvNet, SaveLoadRoundTripAndBadFiles) {
  auto dir = test::temp_dir();
  GrConvNet net = GrConvNet::create(meta());
  net.meta().notes = "round trip";
  const std::string d = (dir / "net").string();
  net.save(d);
  GrConvNet back = GrConvNet::load(d);
  EXPECT_EQ(back.meta().training_gripper, "test-2f");
  EXPECT_EQ(back.meta().w_max_mm, 80);
  EXPECT_EQ(back.meta().notes, "round trip");
  Scene s = block_scene();
  GrConvMaps a = net.maps(s), b = back.maps(s);
  for (auto [x, y] : {std::pair{&a.quality, &b.quality},
                      {&a.cos2, &b.cos2},
                      {&a.sin2, &b.sin2},
                      {&a.width, &b.width}})
    EXPECT_EQ(cv::norm(*x, *y, cv::NORM_INF), 0);
  // A different seed gives a different network.
  GrConvMeta other = meta();
  other.seed = 6;
  EXPECT_GT(cv::norm(GrConvNet::create(other).maps(s).cos2, a.cos2, cv::NORM_INF), 0);

  auto expect_error = [](const std::string& folder, const std::string& file,
                         const std::string& needle) {
    try {
      GrConvNet::load(folder);
      ADD_FAILURE() << "no error loading " << folder;
    } catch (const Error& e) {
      EXPECT_TRUE(test::contains(e.what(), file)) << e.what();
      EXPECT_TRUE(test::contains(e.what(), needle)) << e.what();
    }
  };
  auto copy = [&](const std::string& name) {
    const auto to = dir / name;
    std::filesystem::copy(d, to);
    return to;
  };
  // Truncated weights.
  auto cut = copy("cut");
  std::filesystem::resize_file(cut / "weights.pt", 1000);
  expect_error(cut.string(), (cut / "weights.pt").string(), "truncated or corrupt");
  // Truncated model.json.
  auto half = copy("half");
  std::filesystem::resize_file(half / "model.json", 40);
  expect_error(half.string(), (half / "model.json").string(), "not valid JSON");
  // Another kind, another version, a missing folder.
  auto edit = [&](const std::string& name, const std::string& from, const std::string& to) {
    auto p = copy(name);
    std::ifstream in(p / "model.json");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    test::write_text(p / "model.json", text);
    return p;
  };
  auto kind = edit("kind", "\"kind\": \"grconvnet\"", "\"kind\": \"xgrasp\"");
  expect_error(kind.string(), (kind / "model.json").string(), "has kind 'xgrasp'");
  auto version = edit("version", "\"version\": 1", "\"version\": 7");
  expect_error(version.string(), (version / "model.json").string(), "has version 7");
  expect_error((dir / "none").string(), (dir / "none" / "model.json").string(), "cannot read");
  // An XGrasp model folder (no "kind") is not a GR-ConvNet.
  auto xgrasp = edit("xgrasp", "\"kind\": \"grconvnet\",", "");
  expect_error(xgrasp.string(), (xgrasp / "model.json").string(), "has kind 'xgrasp'");
}

TEST(GrConvTrainer, LossFallsCheckpointsResumeAndTheModelLoads) {
  auto dir = test::temp_dir();
  Atlas atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  GrConvTrainOptions o;
  o.data_dir = test::tiny_dataset(dir, atlas);
  o.out_dir = (dir / "net").string();
  o.gripper = atlas.gripper_name();
  o.epochs = 1;
  o.batch = 2;
  o.val_fraction = 0;
  o.threads = 1;
  int steps = 0;
  o.on_step = [&](const GrConvTrainProgress& p) {
    ++steps;
    EXPECT_EQ(p.steps, 2);
    EXPECT_TRUE(std::isfinite(p.loss));
  };
  auto first = train_grconvnet(o);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(steps, 2);
  EXPECT_TRUE(std::isfinite(first[0].train));
  EXPECT_NEAR(first[0].train, first[0].quality_train + first[0].angle_train + first[0].width_train,
              1e-6);
  EXPECT_TRUE(std::filesystem::exists(o.out_dir + ".checkpoint/model.json"));
  EXPECT_TRUE(std::filesystem::exists(o.out_dir + ".checkpoint/optimiser.pt"));
  // Resume to 4 epochs: the first is kept, training continues, and on four scenes the loss falls.
  o.epochs = 4;
  o.resume = true;
  auto all = train_grconvnet(o);
  ASSERT_EQ(all.size(), 4u);
  EXPECT_DOUBLE_EQ(all[0].train, first[0].train);
  EXPECT_LT(all[3].train, all[0].train);
  GrConvNet net = GrConvNet::load(o.out_dir);
  EXPECT_EQ(net.meta().training_gripper, atlas.gripper_name());
  EXPECT_EQ(net.meta().w_max_mm, 84);
  EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/losses.csv"));
}

TEST(GrConvTrainer, BadOptionsAreErrorsNamingTheValue) {
  auto dir = test::temp_dir();
  Atlas atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  GrConvTrainOptions o;
  o.data_dir = test::tiny_dataset(dir, atlas);
  o.out_dir = (dir / "net").string();
  o.gripper = "3f-v9";
  try {
    train_grconvnet(o);
    FAIL() << "no error for a gripper the dataset lacks";
  } catch (const Error& e) {
    EXPECT_TRUE(test::contains(e.what(), "'3f-v9'")) << e.what();
    EXPECT_TRUE(test::contains(e.what(), atlas.gripper_name())) << e.what();
  }
  o.gripper = atlas.gripper_name();
  o.epochs = 0;
  EXPECT_THROW(train_grconvnet(o), Error);
  o.epochs = 1;
  o.batch = 0;
  EXPECT_THROW(train_grconvnet(o), Error);
  o.batch = 1;
  o.data_dir = (dir / "nowhere").string();
  EXPECT_THROW(train_grconvnet(o), Error);
}

}  // namespace xg
