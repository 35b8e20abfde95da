#include "core/search/search.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <set>

#include "core/common/error.h"
#include "core/gripper/spec_gripper.h"
#include "core/label/labeler.h"
#include "tests/core/gripper/grippers.h"

namespace xg {

namespace {

const Atlas& jaw_atlas() {  // 6-84 mm parallel jaw, 20 mm pads
  static const Atlas a = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  return a;
}
const RuleAtlas& jaw_rule() {
  static const RuleAtlas r(jaw_atlas());
  return r;
}

cv::Mat scene_labels() {
  cv::Mat l(160, 160, CV_16U, cv::Scalar(0));
  cv::rectangle(l, cv::Rect(30, 40, 20, 40), cv::Scalar(1), cv::FILLED);  // 30 x 60 mm box
  cv::circle(l, cv::Point(115, 110), 12, cv::Scalar(2), cv::FILLED);      // 36 mm disc
  return l;
}

// The rule at a point against the true labels, as the labeller and `evaluate` judge a grasp.
bool passes(const cv::Mat& labels, const SearchGrasp& g) {
  auto pts = assign_targets(labels, {{g.u, g.v}});
  return label_points(jaw_rule(), labels, pts, 1).front().test(g.angle_index, g.width_index);
}

}  // namespace

TEST(Search, EveryReturnedGraspPassesTheRuleOnTheLabels) {
  const cv::Mat l = scene_labels();
  SearchOptions o;
  o.top_k = 6;
  const SearchResult r = search_grasps(jaw_rule(), l, cv::Mat(), o);
  ASSERT_TRUE(r.feasible);
  EXPECT_EQ(r.instances, 2);
  EXPECT_GT(r.points_checked, 0);
  ASSERT_GE(r.grasps.size(), 2u);
  for (const auto& g : r.grasps) {
    EXPECT_TRUE(passes(l, g)) << g.u << "," << g.v << " a " << g.angle_index << " w "
                              << g.width_index;
    EXPECT_EQ(g.target, l.at<uint16_t>(g.v, g.u));
    EXPECT_GT(g.robustness, 0.f);
    EXPECT_LE(g.robustness, 1.f);
  }
  // Best first.
  for (size_t k = 1; k < r.grasps.size(); ++k) EXPECT_GE(r.grasps[k - 1].score, r.grasps[k].score);
}

TEST(Search, TopKGraspsAreDistinct) {
  SearchOptions o;
  o.top_k = 8;
  const SearchResult r = search_grasps(jaw_rule(), scene_labels(), cv::Mat(), o);
  for (size_t a = 0; a < r.grasps.size(); ++a)
    for (size_t b = a + 1; b < r.grasps.size(); ++b) {
      const auto &p = r.grasps[a], &q = r.grasps[b];
      const double d = std::hypot(p.u - q.u, p.v - q.v);
      int da = std::abs(p.angle_index - q.angle_index) % 72;
      da = std::min(da, 72 - da);
      EXPECT_TRUE(d > o.min_distance_px || da * 5 >= o.min_angle_deg) << a << " vs " << b;
    }
}

TEST(Search, ClearanceKeepsFingertipsOffTheObject) {
  // With grow_px = 3 the chosen mask must clear the object by 3 px: R1 still passes when the
  // object is dilated by 3 px.
  const cv::Mat l = scene_labels();
  SearchOptions o;
  o.grow_px = 3;
  o.shrink_px = 0;
  const SearchResult r = search_grasps(jaw_rule(), l, cv::Mat(), o);
  ASSERT_TRUE(r.feasible);
  const cv::Mat grown = grow_labels(l, 3);
  for (const auto& g : r.grasps) {
    auto pts = assign_targets(l, {{g.u, g.v}});
    pts[0].target = g.target;
    EXPECT_TRUE(label_points(jaw_rule(), grown, pts, 1).front().test(g.angle_index, g.width_index));
  }
}

TEST(Search, EmptyOrUngraspableScenesSayNoneIsFeasible) {
  cv::Mat empty(120, 120, CV_16U, cv::Scalar(0));
  SearchResult r = search_grasps(jaw_rule(), empty, cv::Mat());
  EXPECT_FALSE(r.feasible);
  EXPECT_TRUE(r.grasps.empty());
  EXPECT_EQ(r.instances, 0);
  // A 1.5 mm speck: the jaw stops at 6 mm, so no width brings both fingers onto it.
  cv::Mat speck(120, 120, CV_16U, cv::Scalar(0));
  speck.at<uint16_t>(60, 60) = 1;
  SearchOptions all;
  all.stride_px = 1;
  all.grow_px = all.shrink_px = 0;
  r = search_grasps(jaw_rule(), speck, cv::Mat(), all);
  EXPECT_EQ(r.instances, 1);
  EXPECT_FALSE(r.feasible);
  EXPECT_GT(r.points_checked, 0);
}

TEST(Search, PriorOrdersTheCappedCandidates) {
  // With max_points 1 only the point of highest prior is checked.
  const cv::Mat l = scene_labels();
  cv::Mat prior(l.size(), CV_32F, cv::Scalar(0));
  prior.at<float>(110, 114) = 1.f;  // on the disc (even coordinates: on the stride-2 grid)
  SearchOptions o;
  o.max_points = 1;
  const SearchResult r = search_grasps(jaw_rule(), l, prior, o);
  EXPECT_EQ(r.points_checked, 1);
  ASSERT_TRUE(r.feasible);
  EXPECT_EQ(r.grasps[0].u, 114);
  EXPECT_EQ(r.grasps[0].v, 110);
  EXPECT_EQ(r.grasps[0].target, 2);
  EXPECT_FLOAT_EQ(r.grasps[0].prior, 1.f);
}

TEST(Search, WhenTheCappedPointsHaveNoneTheOtherCandidatesAreChecked) {
  // The prior points at a 1.5 mm speck no width of the jaw can hold; the box is graspable.
  cv::Mat l = scene_labels();
  l.at<uint16_t>(140, 140) = 3;
  cv::Mat prior(l.size(), CV_32F, cv::Scalar(0));
  prior.at<float>(140, 140) = 1.f;
  SearchOptions o;
  o.max_points = 1;
  o.fallback_all_points = false;
  o.fallback_no_clearance = false;
  SearchResult r = search_grasps(jaw_rule(), l, prior, o);
  EXPECT_EQ(r.points_checked, 1);
  EXPECT_FALSE(r.feasible);
  o.fallback_all_points = true;
  r = search_grasps(jaw_rule(), l, prior, o);
  EXPECT_GT(r.points_checked, 1);
  ASSERT_TRUE(r.feasible);
  EXPECT_NE(r.grasps[0].target, 3);
  EXPECT_TRUE(passes(l, r.grasps[0]));
}

namespace {

// Occupancy 0.3 out to 30 px around the 36 mm disc of scene_labels(), 1 on the objects: not an
// instance (occupancy <= 0.5), but with collision_threshold 0.2 no fingertip may end in it, and
// 90 mm is more than the jaw opens, so the disc can no longer be held; the box still can.
cv::Mat ringed_occupancy(const cv::Mat& labels) {
  cv::Mat occupancy(labels.size(), CV_32F, cv::Scalar(0));
  cv::circle(occupancy, cv::Point(115, 110), 30, cv::Scalar(0.3), cv::FILLED);
  occupancy.setTo(1.0, labels > 0);
  return occupancy;
}

}  // namespace

TEST(Search, CollisionThresholdKeepsClearOfWhatMightBeObject) {
  const cv::Mat l = scene_labels();
  const cv::Mat occupancy = ringed_occupancy(l);
  cv::Mat with_ring = l.clone();
  with_ring.setTo(cv::Scalar(9), (occupancy > 0.2) & (l == 0));
  SearchOptions o;
  o.top_k = 100000;  // every point's best grasps
  o.min_distance_px = 0;
  o.max_points = 0;
  o.grow_px = o.shrink_px = 0;  // the threshold alone, so the check below is exact
  o.fallback_no_clearance = false;
  auto targets = [](const SearchResult& r) {
    std::set<int> t;
    for (const auto& g : r.grasps) t.insert(g.target);
    return t;
  };
  o.collision_threshold = 1;  // off
  SearchResult r = search_grasps(jaw_rule(), l, cv::Mat(), o, occupancy);
  ASSERT_TRUE(r.feasible);
  EXPECT_EQ(targets(r), (std::set<int>{1, 2}));
  o.collision_threshold = 0.2;
  r = search_grasps(jaw_rule(), l, cv::Mat(), o, occupancy);
  ASSERT_TRUE(r.feasible);
  EXPECT_EQ(targets(r), std::set<int>{1});
  for (const auto& g : r.grasps) {
    auto pts = assign_targets(l, {{g.u, g.v}});
    EXPECT_TRUE(
        label_points(jaw_rule(), with_ring, pts, 1).front().test(g.angle_index, g.width_index));
  }
  o.collision_threshold = -1;
  EXPECT_THROW(search_grasps(jaw_rule(), l, cv::Mat(), o, occupancy), Error);
  o.collision_threshold = 0.2;
  EXPECT_THROW(search_grasps(jaw_rule(), l, cv::Mat(), o, cv::Mat(10, 10, CV_32F)), Error);
}

TEST(Search, WithoutAnyFitUnderTheClearanceTheBareInstancesAreSearched) {
  // The disc alone, ringed: nothing passes with the threshold; the fallback drops it.
  cv::Mat l = scene_labels();
  l.setTo(0, l == 1);
  const cv::Mat occupancy = ringed_occupancy(l);
  SearchOptions o;
  o.collision_threshold = 0.2;
  o.fallback_no_clearance = false;
  SearchResult r = search_grasps(jaw_rule(), l, cv::Mat(), o, occupancy);
  EXPECT_FALSE(r.feasible);
  o.fallback_no_clearance = true;
  r = search_grasps(jaw_rule(), l, cv::Mat(), o, occupancy);
  ASSERT_TRUE(r.feasible);
  EXPECT_TRUE(r.clearance_dropped);
  EXPECT_EQ(r.grasps[0].target, 2);
  EXPECT_TRUE(passes(l, r.grasps[0]));  // the bare search is the rule on the instances itself
  r = search_grasps(jaw_rule(), scene_labels(), cv::Mat(), o);
  ASSERT_TRUE(r.feasible);
  EXPECT_FALSE(r.clearance_dropped);  // where the clearance leaves a fit, it is kept
}

TEST(Search, PointWindowAveragesTheShareOverTheNeighbouringPoints) {
  const cv::Mat l = scene_labels();
  SearchOptions o;
  o.grow_px = o.shrink_px = 0;  // the search's rule is then the rule on the labels
  o.max_points = 0;             // every grid point evaluated
  o.top_k = 3;
  o.point_window = 0;
  SearchResult alone = search_grasps(jaw_rule(), l, cv::Mat(), o);
  ASSERT_TRUE(alone.feasible);
  for (const auto& g : alone.grasps) EXPECT_FLOAT_EQ(g.score, g.robustness);
  o.point_window = 1;
  SearchResult r = search_grasps(jaw_rule(), l, cv::Mat(), o);
  ASSERT_TRUE(r.feasible);
  for (const auto& g : r.grasps) {
    // The same action's window share at the grid points around (u, v) that lie on an object.
    double sum = 0;
    int n = 0;
    for (int dv = -2; dv <= 2; dv += 2)
      for (int du = -2; du <= 2; du += 2) {
        const int u = g.u + du, v = g.v + dv;
        if (u < 0 || v < 0 || u >= l.cols || v >= l.rows || !l.at<uint16_t>(v, u)) continue;
        GraspPoint p;
        p.u = int16_t(u);
        p.v = int16_t(v);
        p.target = l.at<uint16_t>(v, u);
        const ActionSet f = label_points(jaw_rule(), l, {p}, 1).front();
        sum += action_robustness(
            f, o.angle_window, o.width_window)[size_t(g.angle_index * kNumWidths + g.width_index)];
        ++n;
      }
    EXPECT_NEAR(g.score, sum / n, 1e-5) << g.u << "," << g.v;
  }
  o.point_window = 5;
  EXPECT_THROW(search_grasps(jaw_rule(), l, cv::Mat(), o), Error);
}

TEST(Search, RobustnessIsTheWindowShare) {
  ActionSet f;
  for (int i = 10; i <= 14; ++i) f.set(i, 5);  // five angles at one width
  const auto r = action_robustness(f, 2, 0);
  EXPECT_FLOAT_EQ(r[12 * 12 + 5], 1.f);        // the middle: its whole window
  EXPECT_FLOAT_EQ(r[10 * 12 + 5], 3.f / 5.f);  // an end: 3 of 5
  EXPECT_FLOAT_EQ(r[9 * 12 + 5], 0.f);         // infeasible
  const auto w = action_robustness(f, 0, 1);
  EXPECT_FLOAT_EQ(w[12 * 12 + 5], 1.f / 3.f);  // widths 4, 5, 6: one of three
  ActionSet edge;
  edge.set(0, 11);
  edge.set(0, 10);
  EXPECT_FLOAT_EQ(action_robustness(edge, 0, 1)[0 * 12 + 11], 1.f);        // clamped: widths 10, 11
  EXPECT_FLOAT_EQ(action_robustness(edge, 1, 0)[0 * 12 + 11], 1.f / 3.f);  // wraps: 71, 0, 1
}

TEST(Search, GrowAndShrinkLabels) {
  cv::Mat l(40, 40, CV_16U, cv::Scalar(0));
  cv::rectangle(l, cv::Rect(10, 10, 10, 10), cv::Scalar(3), cv::FILLED);
  l.at<uint16_t>(30, 30) = 5;  // a single pixel
  const cv::Mat g = grow_labels(l, 2), s = shrink_labels(l, 2);
  EXPECT_EQ(cv::countNonZero(g == 3), 14 * 14);
  EXPECT_EQ(cv::countNonZero(s == 3), 6 * 6);
  EXPECT_EQ(cv::countNonZero(s == 5), 1);  // would vanish: keeps its pixel
  EXPECT_EQ(cv::countNonZero(g == 5), 25);
  EXPECT_THROW(grow_labels(l, -1), Error);
  EXPECT_EQ(cv::countNonZero(shrink_labels(l, 0) != l), 0);
}

TEST(Search, InstancesSplitTouchingObjectsAtTheSeparation) {
  cv::Mat occ(60, 80, CV_32F, cv::Scalar(0)), sep(60, 80, CV_32F, cv::Scalar(0));
  cv::rectangle(occ, cv::Rect(10, 10, 60, 30), cv::Scalar(1), cv::FILLED);  // one blob...
  cv::rectangle(sep, cv::Rect(38, 10, 4, 30), cv::Scalar(1), cv::FILLED);   // ...split here
  occ.at<float>(55, 5) = 1;  // a speck below min_pixels
  const cv::Mat inst = instances_from_maps(occ, sep);
  double n = 0;
  cv::minMaxLoc(inst, nullptr, &n);
  EXPECT_EQ(n, 2);
  EXPECT_EQ(inst.at<uint16_t>(55, 5), 0);
  EXPECT_NE(inst.at<uint16_t>(20, 15), inst.at<uint16_t>(20, 65));
  // Every object pixel got a label (the separation pixels the nearest core's).
  EXPECT_EQ(cv::countNonZero(inst), 60 * 30);
  // Without separation: one component.
  cv::minMaxLoc(instances_from_maps(occ, cv::Mat()), nullptr, &n);
  EXPECT_EQ(n, 1);
  EXPECT_THROW(instances_from_maps(occ, cv::Mat(10, 10, CV_32F)), Error);
}

TEST(Search, BadOptionsAreErrorsNamingTheValue) {
  const cv::Mat l = scene_labels();
  SearchOptions o;
  o.stride_px = 0;
  try {
    search_grasps(jaw_rule(), l, cv::Mat(), o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("stride_px must be in [1, 64], got 0"), std::string::npos);
  }
  o = SearchOptions();
  o.angle_window = 40;
  EXPECT_THROW(search_grasps(jaw_rule(), l, cv::Mat(), o), Error);
  EXPECT_THROW(search_grasps(jaw_rule(), cv::Mat(10, 10, CV_8U), cv::Mat()), Error);
}

}  // namespace xg
