#include "core/search/lift_head.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "core/common/error.h"
#include "core/search/search.h"
#include "tests/core/gripper/grippers.h"
#include "tests/test_util.h"

namespace xg {

namespace {

// A head file whose weights are all zero but the one at `k`.
std::string head_with(int k, double w, const std::string& calibration = "") {
  std::string ws;
  for (int i = 0; i < kLiftFeatures; ++i) ws += (i ? "," : "") + std::to_string(i == k ? w : 0.0);
  return R"({"format": "xgrasp-hold-head", "version": 1, "weights": [)" + ws + "]" +
         (calibration.empty() ? "" : ", \"calibration\": " + calibration) + "}";
}

}  // namespace

TEST(LiftHead, FeaturesFollowTheHoldFeatures) {
  HoldFeatures h;
  h.contacts = 2;
  h.nested = 0;
  h.cone = 0.25;
  h.force_closure = true;
  h.pad_m = 0.003;     // half of the 6 mm at which the pad term is full
  h.depth_m = 0.020;   // past the 10 mm at which the depth term is full
  h.offset_m = 0.010;  // half of 20 mm
  h.torque_nm = 0.05;
  h.score = 0.4;
  const auto x = lift_features(h, 2, 11);
  EXPECT_EQ(x[0], 1);
  EXPECT_DOUBLE_EQ(x[1], 0.75);
  EXPECT_EQ(x[2], 1);
  EXPECT_DOUBLE_EQ(x[3], 0.5);
  EXPECT_DOUBLE_EQ(x[4], 1);
  EXPECT_DOUBLE_EQ(x[5], std::log(2.0));
  EXPECT_DOUBLE_EQ(x[6], 0.5);
  EXPECT_DOUBLE_EQ(x[7], 1);  // both fingers touch
  EXPECT_DOUBLE_EQ(x[8], 0);
  EXPECT_DOUBLE_EQ(x[9], 0.4);
  EXPECT_DOUBLE_EQ(x[10], 1);
  EXPECT_EQ(x[11], 1);
  // Every touching finger nested in a corner: the cone does not apply.
  h.nested = 2;
  h.cone = 3;
  EXPECT_DOUBLE_EQ(lift_features(h, 3, 0)[1], 1);
  EXPECT_EQ(lift_features(h, 3, 0)[11], 0);
}

TEST(LiftHead, ReadsAFileAndMapsThroughItsCalibration) {
  const auto dir = test::temp_dir();
  // Only the bias: p = sigmoid(0.5) for any action.
  test::write_text(dir / "bias.json", head_with(0, 0.5));
  const LiftHead plain = read_lift_head((dir / "bias.json").string());
  const HoldFeatures h;
  EXPECT_NEAR(lift_confidence(plain, h, 2, 3), 1 / (1 + std::exp(-0.5)), 1e-12);
  // A step map: p = 0.62 falls in the second step.
  test::write_text(dir / "cal.json", head_with(0, 0.5, R"({"x": [0.3, 0.7], "y": [0.1, 0.9]})"));
  EXPECT_DOUBLE_EQ(lift_confidence(read_lift_head((dir / "cal.json").string()), h, 2, 3), 0.9);
  test::write_text(dir / "low.json", head_with(0, -5, R"({"x": [0.3, 0.7], "y": [0.1, 0.9]})"));
  EXPECT_DOUBLE_EQ(lift_confidence(read_lift_head((dir / "low.json").string()), h, 2, 3), 0.1);
  test::write_text(dir / "high.json", head_with(0, 5, R"({"x": [0.3, 0.7], "y": [0.1, 0.8]})"));
  EXPECT_DOUBLE_EQ(lift_confidence(read_lift_head((dir / "high.json").string()), h, 2, 3), 0.8);
  std::filesystem::remove_all(dir);
}

TEST(LiftHead, RefusesBadFilesNamingThem) {
  const auto dir = test::temp_dir();
  const auto expect_error = [&](const std::string& name, const std::string& text,
                                const std::string& part) {
    test::write_text(dir / name, text);
    try {
      read_lift_head((dir / name).string());
      ADD_FAILURE() << name << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expect_error("text.json", "not json", "not JSON");
  expect_error("format.json", R"({"format": "other", "version": 1, "weights": []})",
               "xgrasp-hold-head");
  expect_error("short.json", R"({"format": "xgrasp-hold-head", "version": 1, "weights": [1, 2]})",
               "weights must be 12");
  std::string bad = head_with(0, 1);
  bad.replace(bad.find("1.000000"), 8, "\"a\"");
  expect_error("string.json", bad, "weight 1");
  expect_error("order.json", head_with(0, 1, R"({"x": [0.7, 0.3], "y": [0.1, 0.9]})"),
               "must not decrease");
  expect_error("range.json", head_with(0, 1, R"({"x": [0.3], "y": [1.5]})"), "in [0, 1]");
  expect_error("lengths.json", head_with(0, 1, R"({"x": [0.3, 0.5], "y": [0.5]})"),
               "equal, non-zero lengths");
  EXPECT_THROW(read_lift_head((dir / "missing.json").string()), Error);
  std::filesystem::remove_all(dir);
}

TEST(LiftHead, SearchRanksByTheLiftConfidenceWhenAsked) {
  cv::Mat l(160, 160, CV_16U, cv::Scalar(0));
  cv::rectangle(l, cv::Rect(60, 50, 24, 60), cv::Scalar(1), cv::FILLED);
  cv::Mat h(l.size(), CV_32F, cv::Scalar(0));
  h.setTo(0.04f, l > 0);
  const RuleAtlas rule(test::jaw_atlas());
  const HoldGeometry g(test::jaw_atlas());
  const HoldScene s(l, h);
  const auto dir = test::temp_dir();
  // A head that likes wide openings: its probability rises with the width index alone.
  test::write_text(dir / "wide.json", head_with(10, 8));
  SearchOptions o;
  EXPECT_EQ(o.lift_weight, 1);  // ranked by it wherever there is a head
  o.lift_weight = 0;
  o.lift_head = std::make_shared<const LiftHead>(read_lift_head((dir / "wide.json").string()));
  std::filesystem::remove_all(dir);
  const SearchResult reported = search_grasps(rule, l, cv::Mat(), o, {}, {}, {}, {&g, &s});
  o.lift_weight = 1;
  const SearchResult ranked = search_grasps(rule, l, cv::Mat(), o, {}, {}, {}, {&g, &s});
  ASSERT_TRUE(reported.feasible);
  ASSERT_TRUE(ranked.feasible);
  // Reported without ranking by it, and equal to the head on the grasp's own features.
  const SearchGrasp& b = reported.grasps[0];
  EXPECT_EQ(b.rank, b.score);
  EXPECT_NEAR(
      b.lift,
      lift_confidence(*o.lift_head, s.features(g, b.u, b.v, b.target, b.angle_index, b.width_index),
                      2, b.width_index),
      1e-6);
  // Ranked by it: the lift_candidates best grasps re-ordered by score x lift, so the first is
  // the one of them with the largest product, and only top_k come back.
  o.top_k = 1;
  o.lift_weight = 0;
  SearchOptions five = o;
  five.top_k = o.lift_candidates;
  const SearchResult best_five = search_grasps(rule, l, cv::Mat(), five, {}, {}, {}, {&g, &s});
  ASSERT_EQ(int(best_five.grasps.size()), o.lift_candidates);
  float top = -1;
  for (const auto& c : best_five.grasps) top = std::max(top, c.score * c.lift);
  o.lift_weight = 1;
  const SearchResult one = search_grasps(rule, l, cv::Mat(), o, {}, {}, {}, {&g, &s});
  ASSERT_EQ(one.grasps.size(), 1u);
  const SearchGrasp& r = one.grasps[0];
  EXPECT_NEAR(r.rank, r.score * r.lift, 1e-6);
  EXPECT_NEAR(r.rank, top, 1e-6);
  EXPECT_GE(r.lift, b.lift);
  EXPECT_EQ(ranked.grasps.size(), reported.grasps.size());
  o.lift_weight = -1;
  EXPECT_THROW(search_grasps(rule, l, cv::Mat(), o, {}, {}, {}, {&g, &s}), Error);
  o.lift_weight = 1;
  o.lift_candidates = 0;
  EXPECT_THROW(search_grasps(rule, l, cv::Mat(), o, {}, {}, {}, {&g, &s}), Error);
  // No head: nothing reported, nothing ranked.
  SearchOptions none;
  none.lift_weight = 1;
  EXPECT_LT(search_grasps(rule, l, cv::Mat(), none, {}, {}, {}, {&g, &s}).grasps[0].lift, 0.f);
}

}  // namespace xg
