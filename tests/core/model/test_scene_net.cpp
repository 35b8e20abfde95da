#include "core/model/scene_net.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/common/error.h"
#include "core/gripper/spec_gripper.h"
#include "core/model/predictor.h"
#include "core/scene/synthetic.h"
#include "tests/core/gripper/grippers.h"
#include "tests/core/model/tiny_dataset.h"
#include "tests/test_util.h"

namespace xg {

namespace {

Scene small_scene(uint64_t seed) {
  SyntheticSceneOptions o;
  o.seed = seed;
  o.render_camera = false;
  return generate_scene(o).scene;
}

}  // namespace

TEST(SceneNet, ChannelsCarryColourHeightAndValidity) {
  Scene s = small_scene(3);
  s.valid.at<uint8_t>(5, 7) = 0;
  const auto ch = scene_net_channels(s);
  const size_t plane = size_t(s.rows()) * s.cols();
  ASSERT_EQ(ch.size(), kSceneNetInputChannels * plane);
  const size_t k = size_t(5) * s.cols() + 7;
  EXPECT_EQ(ch[4 * plane + k], 0.f);  // invalid: no height, validity 0
  EXPECT_EQ(ch[3 * plane + k], 0.f);
  const size_t c = size_t(100) * s.cols() + 100;
  EXPECT_FLOAT_EQ(ch[3 * plane + c], s.height.at<float>(100, 100) / 0.1f);
  EXPECT_FLOAT_EQ(ch[2 * plane + c], s.rgb.at<cv::Vec3b>(100, 100)[2] / 255.f);
  EXPECT_EQ(ch[4 * plane + c], 1.f);
}

TEST(SceneNet, TargetsMarkObjectsAndWhereTwoMeet) {
  cv::Mat l(20, 20, CV_16U, cv::Scalar(0));
  l(cv::Rect(2, 2, 6, 6)).setTo(1);
  l(cv::Rect(8, 2, 6, 6)).setTo(2);   // touching label 1 at column 7 | 8
  l(cv::Rect(2, 14, 4, 4)).setTo(3);  // alone
  cv::Mat occ, sep;
  scene_net_targets(l, occ, sep);
  EXPECT_EQ(cv::countNonZero(occ), 36 + 36 + 16);
  EXPECT_EQ(sep.at<uint8_t>(4, 7), 1);
  EXPECT_EQ(sep.at<uint8_t>(4, 6), 1);  // 2 px from label 2
  EXPECT_EQ(sep.at<uint8_t>(4, 5), 0);  // 3 px
  EXPECT_EQ(sep.at<uint8_t>(4, 9), 1);
  EXPECT_EQ(cv::countNonZero(sep(cv::Rect(0, 12, 20, 8))), 0);  // label 3 touches nothing
  EXPECT_EQ(sep.at<uint8_t>(0, 0), 0);
  EXPECT_THROW(scene_net_targets(cv::Mat(4, 4, CV_8U), occ, sep), Error);
}

TEST(SceneNet, MapsAreProbabilitiesAtSceneSizeAndFilesRoundTrip) {
  auto dir = test::temp_dir();
  SceneNetMeta meta;
  meta.seed = 5;
  meta.training_grippers = {"a", "b"};
  SceneNet net = SceneNet::create(meta);
  EXPECT_GT(net.parameter_count(), 10000);
  const Scene s = small_scene(4);
  const SceneMaps m = net.maps(s);
  for (const cv::Mat* x : {&m.occupancy, &m.separation, &m.prior}) {
    ASSERT_EQ(x->size(), s.rgb.size());
    double lo = 0, hi = 0;
    cv::minMaxLoc(*x, &lo, &hi);
    EXPECT_GE(lo, 0);
    EXPECT_LE(hi, 1);
  }
  net.save((dir / "net").string());
  SceneNet back = SceneNet::load((dir / "net").string());
  EXPECT_EQ(back.meta().training_grippers, meta.training_grippers);
  const SceneMaps m2 = back.maps(s);
  EXPECT_EQ(cv::norm(m.occupancy, m2.occupancy, cv::NORM_INF), 0);
  EXPECT_LT(cv::norm(m.prior, net.maps_unfused(s).prior, cv::NORM_INF), 1e-4);
  // Another resolution is refused with both values.
  Scene other = s;
  other.m_per_px = 0.002;
  try {
    net.maps(other);
    FAIL();
  } catch (const Error& e) {
    EXPECT_TRUE(test::contains(e.what(), "2 mm/px does not match the model's 1.5 mm/px"));
  }
  // A GPP + AWP folder is not a scene network.
  test::write_text(dir / "net" / "model.json", R"({"format": "xgrasp-model", "kind": "xgrasp"})");
  EXPECT_THROW(SceneNet::load((dir / "net").string()), Error);
}

TEST(SceneNet, MapsAnySceneSizeAsTheSamePaddedScene) {
  SceneNetMeta meta;
  meta.seed = 5;
  SceneNet net = SceneNet::create(meta);
  // A 60 x 40 cm workspace at 1.5 mm/px: 400 x 267 px, no side a multiple of 32.
  SyntheticSceneOptions o;
  o.seed = 11;
  o.render_camera = false;
  o.view.cols = 400;
  o.view.rows = 267;
  const Scene s = generate_scene(o).scene;
  const SceneMaps m = net.maps(s);
  for (const cv::Mat* x : {&m.occupancy, &m.separation, &m.prior}) {
    ASSERT_EQ(x->cols, 400);
    ASSERT_EQ(x->rows, 267);
    double lo = 0, hi = 0;
    cv::minMaxLoc(*x, &lo, &hi);
    EXPECT_GE(lo, 0);
    EXPECT_LE(hi, 1);
  }
  EXPECT_LT(cv::norm(m.occupancy, net.maps_unfused(s).occupancy, cv::NORM_INF), 1e-4);
  // It is the scene padded on the right and at the bottom with unmeasured pixels (416 x 288), its
  // maps cropped: the same numbers, bit for bit.
  Scene padded;
  padded.m_per_px = s.m_per_px;
  padded.rgb = cv::Mat(288, 416, CV_8UC3, cv::Scalar::all(0));
  padded.height = cv::Mat(288, 416, CV_32F, cv::Scalar(0));
  padded.valid = cv::Mat(288, 416, CV_8U, cv::Scalar(0));
  const cv::Rect inside(0, 0, 400, 267);
  s.rgb.copyTo(padded.rgb(inside));
  s.height.copyTo(padded.height(inside));
  s.valid.copyTo(padded.valid(inside));
  const SceneMaps big = net.maps(padded);
  EXPECT_EQ(cv::norm(m.occupancy, big.occupancy(inside), cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(m.prior, big.prior(inside), cv::NORM_INF), 0);
  // Sizes beyond the range are refused, naming the size.
  Scene tiny = small_scene(4);
  const cv::Rect corner(0, 0, 16, 20);
  tiny.rgb = tiny.rgb(corner).clone();
  tiny.height = tiny.height(corner).clone();
  tiny.valid = tiny.valid(corner).clone();
  tiny.objects = tiny.objects(corner).clone();
  try {
    net.maps(tiny);
    FAIL();
  } catch (const Error& e) {
    EXPECT_TRUE(test::contains(e.what(), "scene is 16 x 20 px")) << e.what();
  }
}

TEST(SceneNet, TrainingLearnsOccupancyResumesAndFeedsTheSearch) {
  auto dir = test::temp_dir();
  Atlas atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  SceneNetTrainOptions o;
  o.data_dir = test::tiny_dataset(dir, atlas, true);
  o.out_dir = (dir / "net").string();
  o.epochs = 2;
  o.batch = 2;
  o.val_fraction = 0;
  o.learning_rate = 5e-3;
  o.threads = 1;
  auto first = train_scene_net(o);
  ASSERT_EQ(first.size(), 2u);
  EXPECT_TRUE(std::isfinite(first[1].train));
  EXPECT_TRUE(std::filesystem::exists(o.out_dir + ".checkpoint/model.json"));
  o.epochs = 25;
  o.resume = true;
  auto all = train_scene_net(o);
  ASSERT_EQ(all.size(), 25u);
  EXPECT_DOUBLE_EQ(all[0].train, first[0].train);  // the resumed history is the same
  EXPECT_LT(all.back().train, 0.6 * all.front().train);
  // The trained network finds the objects of a training scene well enough for the search.
  SceneNet net = SceneNet::load(o.out_dir);
  const Scene s = load_scene(o.data_dir + "/scenes/scene-000000");
  const SceneMaps m = net.maps(s);
  cv::Mat truth = s.objects > 0, pred = m.occupancy > 0.5;
  const double iou = double(cv::countNonZero(truth & pred)) / cv::countNonZero(truth | pred);
  EXPECT_GT(iou, 0.5);
  // The fused inference (batch norms folded, oneDNN, the last layer in C++) is the training
  // graph up to float rounding, with trained (non-trivial) batch-norm statistics.
  const SceneMaps ref = net.maps_unfused(s);
  EXPECT_LT(cv::norm(m.occupancy, ref.occupancy, cv::NORM_INF), 1e-4);
  EXPECT_LT(cv::norm(m.separation, ref.separation, cv::NORM_INF), 1e-4);
  EXPECT_LT(cv::norm(m.prior, ref.prior, cv::NORM_INF), 1e-4);
  auto p = make_search_predictor(net);
  PredictorResult r = p->predict(s, atlas, PredictorOptions());
  EXPECT_EQ(r.method, "search");
  EXPECT_GT(r.instances, 0);
  EXPECT_GT(r.scene_ms, 0);
  // Bad options are errors naming the value.
  o.camera_views = 2;
  EXPECT_THROW(train_scene_net(o), Error);
}

TEST(Predictor, TruthSearchNeedsMasksAndAgreesWithTheRule) {
  Atlas atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  auto truth = make_truth_predictor();
  const Scene s = small_scene(8);
  PredictorOptions o;
  o.top_k = 3;
  const PredictorResult r = truth->predict(s, atlas, o);
  ASSERT_TRUE(r.feasible);
  auto rule = cached_rule_atlas(atlas);
  EXPECT_EQ(rule.get(), cached_rule_atlas(atlas).get());  // compiled once
  Scene bare = s;
  bare.objects.release();
  EXPECT_THROW(truth->analyse(bare), Error);
}

}  // namespace xg
