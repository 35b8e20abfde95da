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

const RuleAtlas& jaw_rule() {
  static const RuleAtlas r(test::jaw_atlas());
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

TEST(Search, TheOtherCandidatesAreCheckedInBatchesUpToTheFirstFeasibleOne) {
  // The speck first, then the box's centre: in batches of max_points (1) the search stops at the
  // box's centre, the first candidate with a feasible action; all at once it checks every
  // candidate of both objects and the speck.
  cv::Mat l = scene_labels();
  l.at<uint16_t>(140, 140) = 3;
  cv::Mat prior(l.size(), CV_32F, cv::Scalar(0));
  prior.at<float>(140, 140) = 1.f;
  prior.at<float>(60, 40) = 0.5f;  // the box's centre, on the stride-2 grid
  SearchOptions o;
  o.max_points = 1;
  o.fallback_no_clearance = false;
  SearchResult r = search_grasps(jaw_rule(), l, prior, o);
  EXPECT_EQ(r.points_checked, 2);
  ASSERT_TRUE(r.feasible);
  EXPECT_EQ(r.grasps[0].u, 40);
  EXPECT_EQ(r.grasps[0].v, 60);
  EXPECT_TRUE(passes(l, r.grasps[0]));
  o.fallback_in_batches = false;
  r = search_grasps(jaw_rule(), l, prior, o);
  const int grid_points = 10 * 20 + 1;       // the box's stride-2 grid and the speck...
  EXPECT_GT(r.points_checked, grid_points);  // ...and the disc's
  ASSERT_TRUE(r.feasible);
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

TEST(Search, TheClearanceFallbackStopsAtItsBudgetAndTriesTheSameCandidatesBare) {
  // The ringed disc first (its prior 1), the box after it (prior 0): with the ring nothing on the
  // disc fits under the clearance, and only the box does. With a budget of 3 candidates the
  // clearance pass stops after the disc's three deepest points and the same three are tried
  // without the clearance, which holds the disc; without a budget the clearance pass goes on
  // through the disc to the box.
  const cv::Mat l = scene_labels();
  const cv::Mat occupancy = ringed_occupancy(l);
  cv::Mat prior(l.size(), CV_32F, cv::Scalar(0));
  prior.setTo(1.0, l == 2);
  SearchOptions o;
  o.max_points = 1;
  o.collision_threshold = 0.2;
  o.fallback_budget_points = 3;
  SearchResult r = search_grasps(jaw_rule(), l, prior, o, occupancy);
  ASSERT_TRUE(r.feasible);
  EXPECT_TRUE(r.clearance_dropped);
  EXPECT_EQ(r.grasps[0].target, 2);
  EXPECT_EQ(r.points_checked, 3 + 1);  // three with the clearance, the first of them bare
  EXPECT_TRUE(passes(l, r.grasps[0]));
  o.fallback_budget_points = 0;
  r = search_grasps(jaw_rule(), l, prior, o, occupancy);
  ASSERT_TRUE(r.feasible);
  EXPECT_FALSE(r.clearance_dropped);
  EXPECT_EQ(r.grasps[0].target, 1);
  EXPECT_GT(r.points_checked, 3);
  // Nothing within the budget either way (a speck first, prior 2): the candidates beyond it are
  // still checked, with the clearance first, so the box is found as without a budget.
  cv::Mat speck = l.clone();
  speck.at<uint16_t>(140, 140) = 3;
  prior.at<float>(140, 140) = 2.f;
  o.fallback_budget_points = 1;
  r = search_grasps(jaw_rule(), speck, prior, o, occupancy);
  ASSERT_TRUE(r.feasible);
  EXPECT_FALSE(r.clearance_dropped);
  EXPECT_EQ(r.grasps[0].target, 1);
  o.fallback_budget_points = -1;
  EXPECT_THROW(search_grasps(jaw_rule(), l, prior, o, occupancy), Error);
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

namespace {

// Whether the fingertip mask of grasp g touches a pixel `blocked` says is blocked, or leaves
// the canvas (rows x cols).
template <typename Blocked>
bool mask_touches(const SearchGrasp& g, int rows, int cols, Blocked blocked) {
  const Bitmap& m = test::jaw_atlas().mask(g.angle_index, g.width_index);
  const int c = (test::jaw_atlas().size() - 1) / 2;
  for (int y = 0; y < m.height(); ++y)
    for (int x = 0; x < m.width(); ++x) {
      if (!m.get(x, y)) continue;
      const int u = g.u + x - c, v = g.v + y - c;
      if (u < 0 || v < 0 || u >= cols || v >= rows || blocked(u, v)) return true;
    }
  return false;
}

bool leaves_canvas(const SearchGrasp& g, int rows, int cols) {
  return mask_touches(g, rows, cols, [](int, int) { return false; });
}

// Every feasible point's best grasps, no clearance and no fallback: the rule itself.
SearchOptions exhaustive() {
  SearchOptions o;
  o.top_k = 100000;
  o.min_distance_px = 0;
  o.max_points = 0;
  o.grow_px = o.shrink_px = 0;
  o.fallback_no_clearance = false;
  return o;
}

}  // namespace

TEST(Search, FingertipsNeverLeaveTheCanvas) {
  // A 24 x 60 mm box 3 px from the left edge, and a 21 mm wide bar along the whole right edge:
  // any closing line across the bar ends off the canvas, where nothing was seen, so the jaw has
  // no grasp on it. Embedded in a wider free canvas, the same labels do have grasps with a
  // finger beyond the edge, on both: the edge is what rules them out.
  cv::Mat l(160, 160, CV_16U, cv::Scalar(0));
  cv::rectangle(l, cv::Rect(3, 60, 16, 40), cv::Scalar(1), cv::FILLED);
  cv::rectangle(l, cv::Rect(146, 0, 14, 160), cv::Scalar(2), cv::FILLED);
  const SearchOptions o = exhaustive();
  const SearchResult r = search_grasps(jaw_rule(), l, cv::Mat(), o);
  ASSERT_TRUE(r.feasible);
  for (const auto& g : r.grasps) {
    EXPECT_FALSE(leaves_canvas(g, l.rows, l.cols)) << g.u << "," << g.v << " a " << g.angle_index;
    EXPECT_EQ(g.target, 1);  // the bar has no grasp within the canvas
    EXPECT_TRUE(passes(l, g));
  }
  const int pad = 60;
  cv::Mat wide;
  cv::copyMakeBorder(l, wide, pad, pad, pad, pad, cv::BORDER_CONSTANT, cv::Scalar(0));
  const SearchResult w = search_grasps(jaw_rule(), wide, cv::Mat(), o);
  int off = 0;
  std::set<int> targets;
  for (SearchGrasp g : w.grasps) {
    g.u -= pad;
    g.v -= pad;
    off += leaves_canvas(g, l.rows, l.cols);
    targets.insert(g.target);
  }
  EXPECT_GT(off, 0);
  EXPECT_EQ(targets, (std::set<int>{1, 2}));
  // The clearance pass and its fallback keep to the canvas as well.
  const SearchResult d = search_grasps(jaw_rule(), l, cv::Mat(), SearchOptions());
  ASSERT_TRUE(d.feasible);
  for (const auto& g : d.grasps) EXPECT_FALSE(leaves_canvas(g, l.rows, l.cols));
  cv::Mat bar = l.clone();
  bar.setTo(0, l == 1);
  EXPECT_FALSE(search_grasps(jaw_rule(), bar, cv::Mat(), SearchOptions()).feasible);
}

TEST(Search, UnseenPixelsAreObstaclesAndNeverTargets) {
  // The disc is labelled but was not measured (an instance the scene network put in unseen
  // space), and so is a band 4 px left of the box: no grasp may aim at the disc, no fingertip
  // may land on either, and the box is then held only from above and below.
  const cv::Mat l = scene_labels();
  cv::Mat unseen(l.size(), CV_8U, cv::Scalar(0));
  cv::circle(unseen, cv::Point(115, 110), 12, cv::Scalar(255), cv::FILLED);
  cv::rectangle(unseen, cv::Rect(14, 30, 12, 60), cv::Scalar(255), cv::FILLED);
  cv::Mat with_unseen = l.clone();  // the unseen pixels as an object of their own, for R1
  with_unseen.setTo(cv::Scalar(9), unseen);
  auto on_unseen = [&](int u, int v) { return unseen.at<uint8_t>(v, u) != 0; };
  const SearchOptions o = exhaustive();
  // Without the obstacles the disc is a target and box grasps reach into the band.
  const SearchResult free = search_grasps(jaw_rule(), l, cv::Mat(), o);
  std::set<int> targets;
  int touching = 0;
  for (const auto& g : free.grasps) {
    targets.insert(g.target);
    touching += mask_touches(g, l.rows, l.cols, on_unseen);
  }
  EXPECT_EQ(targets, (std::set<int>{1, 2}));
  EXPECT_GT(touching, 0);
  const SearchResult r = search_grasps(jaw_rule(), l, cv::Mat(), o, cv::Mat(), unseen);
  ASSERT_TRUE(r.feasible);
  EXPECT_EQ(r.instances, 1);  // the disc is gone
  for (const auto& g : r.grasps) {
    EXPECT_EQ(g.target, 1);
    EXPECT_EQ(unseen.at<uint8_t>(g.v, g.u), 0);
    EXPECT_FALSE(mask_touches(g, l.rows, l.cols, on_unseen)) << g.u << "," << g.v;
    auto pts = assign_targets(l, {{g.u, g.v}});
    EXPECT_TRUE(
        label_points(jaw_rule(), with_unseen, pts, 1).front().test(g.angle_index, g.width_index));
  }
  // The default search, and its no-clearance fallback (the box ringed by what might be object,
  // so only the fallback finds a grasp), keep the obstacles.
  cv::Mat occupancy(l.size(), CV_32F, cv::Scalar(0));
  cv::rectangle(occupancy, cv::Rect(0, 0, 80, 120), cv::Scalar(0.3), cv::FILLED);
  occupancy.setTo(1.0, l > 0);
  SearchOptions d = exhaustive();
  d.fallback_no_clearance = true;
  d.collision_threshold = 0.2;
  const SearchResult f = search_grasps(jaw_rule(), l, cv::Mat(), d, occupancy, unseen);
  ASSERT_TRUE(f.feasible);
  EXPECT_TRUE(f.clearance_dropped);
  for (const auto& g : f.grasps) {
    EXPECT_EQ(g.target, 1);
    EXPECT_FALSE(mask_touches(g, l.rows, l.cols, on_unseen)) << g.u << "," << g.v;
  }
  cv::Mat box = l.clone();  // the box alone, so that without obstacles the fallback runs too
  box.setTo(0, l == 2);
  const SearchResult f_free = search_grasps(jaw_rule(), box, cv::Mat(), d, occupancy);
  ASSERT_TRUE(f_free.clearance_dropped);
  int fallback_touching = 0;
  for (const auto& g : f_free.grasps)
    fallback_touching += mask_touches(g, l.rows, l.cols, on_unseen);
  EXPECT_GT(fallback_touching, 0);  // without the obstacles the fallback would land there
  // Everything unseen: nothing to grasp.
  const cv::Mat all(l.size(), CV_8U, cv::Scalar(255));
  const SearchResult none = search_grasps(jaw_rule(), l, cv::Mat(), d, occupancy, all);
  EXPECT_FALSE(none.feasible);
  EXPECT_EQ(none.instances, 0);
  EXPECT_THROW(search_grasps(jaw_rule(), l, cv::Mat(), d, occupancy, cv::Mat(10, 10, CV_8U)),
               Error);
  EXPECT_THROW(search_grasps(jaw_rule(), l, cv::Mat(), d, occupancy, cv::Mat(l.size(), CV_16U)),
               Error);
}

TEST(Search, HolesAreNeverCentresAndKeptClearOfWithTheClearance) {
  // The box of scene_labels() alone, 20 x 40 px. A dropout on its top (rows 50-59, all columns)
  // and a shadow beside it, 2 px off its left side: no centre on the dropout, no fingertip in the
  // shadow while the clearance holds, and the dropout still counts as the box's for R2/R3.
  cv::Mat l = scene_labels();
  l.setTo(0, l == 2);
  cv::Mat holes(l.size(), CV_8U, cv::Scalar(0));
  holes(cv::Rect(30, 50, 20, 10)).setTo(255);  // on the box
  holes(cv::Rect(16, 36, 12, 48)).setTo(255);  // the shadow, columns 16-27
  auto in_holes = [&](int u, int v) { return holes.at<uint8_t>(v, u) != 0; };
  SearchOptions o = exhaustive();
  const SearchResult r = search_grasps(jaw_rule(), l, cv::Mat(), o, cv::Mat(), cv::Mat(), holes);
  ASSERT_TRUE(r.feasible);
  EXPECT_EQ(r.instances, 1);
  bool across_the_dropout = false;
  for (const auto& g : r.grasps) {
    EXPECT_FALSE(in_holes(g.u, g.v)) << g.u << "," << g.v;
    EXPECT_FALSE(mask_touches(g, l.rows, l.cols, in_holes)) << g.u << "," << g.v;
    EXPECT_TRUE(passes(l, g));  // the dropout is the box's: the rule on the whole box holds
    across_the_dropout = across_the_dropout || (g.v >= 46 && g.v <= 63);
  }
  EXPECT_TRUE(across_the_dropout);  // centres right beside the dropout, contact across it
  // Without the holes, centres on the dropout and fingertips in the shadow (the test could fail).
  const SearchResult free = search_grasps(jaw_rule(), l, cv::Mat(), o);
  int centres = 0, touching = 0;
  for (const auto& g : free.grasps) {
    centres += in_holes(g.u, g.v);
    touching += mask_touches(g, l.rows, l.cols, in_holes);
  }
  EXPECT_GT(centres, 0);
  EXPECT_GT(touching, 0);
  // Shadows on every side (3 to 30 px from the box, more than the jaw reaches): nothing passes
  // with the clearance; the no-clearance fallback may put a fingertip in a shadow, never a centre
  // on the dropout.
  cv::Mat near, far;
  cv::dilate(l > 0, near, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
  cv::dilate(l > 0, far, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(61, 61)));
  cv::Mat ringed = far & ~near;
  ringed(cv::Rect(30, 50, 20, 10)).setTo(255);
  o.fallback_no_clearance = true;
  const SearchResult f = search_grasps(jaw_rule(), l, cv::Mat(), o, cv::Mat(), cv::Mat(), ringed);
  ASSERT_TRUE(f.feasible);
  EXPECT_TRUE(f.clearance_dropped);
  for (const auto& g : f.grasps) EXPECT_EQ(ringed.at<uint8_t>(g.v, g.u), 0);
  o.fallback_no_clearance = false;
  EXPECT_FALSE(search_grasps(jaw_rule(), l, cv::Mat(), o, cv::Mat(), cv::Mat(), ringed).feasible);
  EXPECT_THROW(
      search_grasps(jaw_rule(), l, cv::Mat(), o, cv::Mat(), cv::Mat(), cv::Mat(4, 4, CV_8U)),
      Error);
}

TEST(Search, UnmeasuredRegionsOpenToTheEdgeAreUnseenTheRestHoles) {
  cv::Mat valid(60, 80, CV_8U, cv::Scalar(255));
  std::vector<cv::Point> corner = {{0, 0}, {20, 0}, {0, 20}};
  cv::fillPoly(valid, std::vector<std::vector<cv::Point>>{corner}, cv::Scalar(0));
  valid(cv::Rect(30, 20, 10, 10)).setTo(0);  // enclosed: a hole
  valid(cv::Rect(70, 40, 10, 6)).setTo(0);   // 6 px thick, reaching the right edge: unseen
  valid(cv::Rect(45, 25, 25, 2)).setTo(0);   // a 2 px crack...
  valid(cv::Rect(68, 27, 2, 13)).setTo(0);   // ...joined to that region at (69, 39): a hole
  for (int u = 5; u < 80; u += 3) valid.col(u).rowRange(50, 60).setTo(0);  // sampling gaps
  cv::Mat unseen, holes;
  split_unmeasured(valid, unseen, holes);
  EXPECT_EQ(cv::countNonZero(unseen | holes), cv::countNonZero(valid == 0));
  EXPECT_EQ(cv::countNonZero(unseen & holes), 0);
  EXPECT_NE(unseen.at<uint8_t>(2, 2), 0);
  EXPECT_NE(unseen.at<uint8_t>(5, 5), 0);
  EXPECT_EQ(cv::countNonZero(unseen(cv::Rect(70, 40, 10, 6))), 60);
  EXPECT_NE(holes.at<uint8_t>(25, 35), 0);
  EXPECT_EQ(cv::countNonZero(holes(cv::Rect(30, 20, 10, 10))), 100);
  EXPECT_NE(holes.at<uint8_t>(26, 46), 0);  // the crack reaches the edge, but it is thin
  EXPECT_NE(holes.at<uint8_t>(30, 68), 0);
  EXPECT_EQ(cv::countNonZero(unseen(cv::Rect(0, 50, 80, 10))), 0);  // the gaps reach it too
  // Without the thickness every region that reaches the edge is unseen.
  split_unmeasured(valid, unseen, holes, 0);
  EXPECT_NE(unseen.at<uint8_t>(26, 46), 0);
  EXPECT_EQ(cv::countNonZero(holes), 100);
  split_unmeasured(cv::Mat(60, 80, CV_8U, cv::Scalar(255)), unseen, holes);
  EXPECT_EQ(cv::countNonZero(unseen) + cv::countNonZero(holes), 0);
  EXPECT_THROW(split_unmeasured(cv::Mat(), unseen, holes), Error);
  EXPECT_THROW(split_unmeasured(valid, unseen, holes, -1), Error);
}

TEST(Search, GeometryAgreementIsTheIouOverDecidedMeasuredPixels) {
  cv::Mat height(40, 60, CV_32F, cv::Scalar(0)), valid(40, 60, CV_8U, cv::Scalar(255));
  cv::Mat learned(40, 60, CV_16U, cv::Scalar(0));
  height(cv::Rect(0, 0, 10, 10)).setTo(0.02);   // 100 px object, rows 0-9...
  learned(cv::Rect(0, 0, 10, 5)).setTo(1);      // ...learned on rows 0-4: found within 2 px: 0-6
  learned(cv::Rect(30, 0, 5, 4)).setTo(2);      // 20 px learned on the flat table
  height(cv::Rect(40, 20, 5, 5)).setTo(0.006);  // 25 px undecided (3-10 mm)...
  learned(cv::Rect(39, 19, 7, 7)).setTo(3);     // ...learned with a 1 px flat rim: no count
  height(cv::Rect(50, 30, 4, 4)).setTo(0.05);   // 16 px unmeasured object: no count
  valid(cv::Rect(50, 30, 4, 4)).setTo(0);
  GeometryAgreement a = geometry_agreement(learned, height, valid);
  EXPECT_EQ(a.both, 70);
  EXPECT_EQ(a.missed, 30);
  EXPECT_EQ(a.phantom, 20);
  EXPECT_DOUBLE_EQ(a.agreement, 70.0 / 120.0);
  // Without the edge tolerance the rim and the mask's edge count.
  GeometryOptions exact;
  exact.edge_px = 0;
  a = geometry_agreement(learned, height, valid, exact);
  EXPECT_EQ(a.both, 50);
  EXPECT_EQ(a.missed, 50);
  EXPECT_EQ(a.phantom, 20 + 24);
  // A CV_8U map is read the same; without a validity mask the hidden object counts as missed.
  a = geometry_agreement(learned > 0, height, cv::Mat());
  EXPECT_EQ(a.missed, 46);
  // Nothing on the table and nothing learned, or too little decided to tell: full agreement.
  const cv::Mat flat(40, 60, CV_32F, cv::Scalar(0));
  const cv::Mat none(40, 60, CV_8U, cv::Scalar(0));
  EXPECT_DOUBLE_EQ(geometry_agreement(none, flat, valid).agreement, 1.0);
  cv::Mat speck = none.clone();
  speck(cv::Rect(20, 20, 5, 5)).setTo(1);  // 25 px phantom, fewer than min_pixels (30)
  a = geometry_agreement(speck, flat, valid);
  EXPECT_EQ(a.phantom, 25);
  EXPECT_DOUBLE_EQ(a.agreement, 1.0);
  speck(cv::Rect(20, 20, 6, 6)).setTo(1);  // 36 px: now it disagrees
  EXPECT_DOUBLE_EQ(geometry_agreement(speck, flat, valid).agreement, 0.0);
  GeometryOptions bad;
  bad.flat_height_m = 0.02;  // above object_height_m
  EXPECT_THROW(geometry_agreement(learned, height, valid, bad), Error);
  bad = GeometryOptions();
  bad.edge_px = -1;
  EXPECT_THROW(geometry_agreement(learned, height, valid, bad), Error);
  EXPECT_THROW(geometry_agreement(cv::Mat(4, 4, CV_8U), height, valid), Error);
  EXPECT_THROW(geometry_agreement(learned, height, cv::Mat(4, 4, CV_8U)), Error);
}

TEST(Search, InstancesFromHeightSplitAtStepsAndDropBumps) {
  cv::Mat height(80, 100, CV_32F, cv::Scalar(0)), valid(80, 100, CV_8U, cv::Scalar(255));
  height(cv::Rect(10, 10, 20, 20)).setTo(0.03);   // a box...
  height(cv::Rect(30, 10, 20, 20)).setTo(0.08);   // ...touching a taller one: split at the step
  height(cv::Rect(60, 50, 20, 20)).setTo(0.007);  // a 7 mm bump: above 5 mm, nowhere 10 mm
  height(cv::Rect(90, 5, 4, 4)).setTo(0.05);      // 16 px: below min_pixels
  height(cv::Rect(10, 50, 20, 20)).setTo(0.04);   // an object seen only in part...
  valid(cv::Rect(10, 50, 10, 20)).setTo(0);       // ...its left half unmeasured
  const cv::Mat l = instances_from_height(height, valid);
  double n = 0;
  cv::minMaxLoc(l, nullptr, &n);
  EXPECT_EQ(n, 3);
  EXPECT_NE(l.at<uint16_t>(20, 15), 0);
  EXPECT_NE(l.at<uint16_t>(20, 45), 0);
  EXPECT_NE(l.at<uint16_t>(20, 15), l.at<uint16_t>(20, 45));
  EXPECT_EQ(cv::countNonZero(l(cv::Rect(10, 10, 40, 20))), 800);  // every pixel of both boxes
  EXPECT_EQ(cv::countNonZero(l(cv::Rect(60, 50, 20, 20))), 0);
  EXPECT_EQ(l.at<uint16_t>(6, 91), 0);
  EXPECT_EQ(cv::countNonZero(l(cv::Rect(10, 50, 10, 20))), 0);  // unmeasured: never object
  EXPECT_EQ(cv::countNonZero(l(cv::Rect(20, 50, 10, 20))), 200);
  EXPECT_EQ(cv::countNonZero(l), 1000);
  // A sparse measurement: every other column of a box unmeasured. The gaps are bridged: one
  // instance, all of it.
  cv::Mat sparse = valid.clone();
  for (int u = 11; u < 30; u += 2) sparse.col(u).rowRange(10, 30).setTo(0);
  cv::Mat box = height.clone();
  box(cv::Rect(30, 10, 20, 20)).setTo(0.03);  // no step now
  const cv::Mat s = instances_from_height(box, sparse);
  EXPECT_EQ(s.at<uint16_t>(20, 11), s.at<uint16_t>(20, 40));
  EXPECT_NE(s.at<uint16_t>(20, 11), 0);
  EXPECT_EQ(cv::countNonZero(s(cv::Rect(10, 10, 40, 20))), 800);
  GeometryOptions o;
  o.step_m = 0.1;  // the 5 cm step no longer splits
  cv::minMaxLoc(instances_from_height(height, valid, o), nullptr, &n);
  EXPECT_EQ(n, 2);
  o.step_m = 0;
  EXPECT_THROW(instances_from_height(height, valid, o), Error);
  EXPECT_THROW(instances_from_height(cv::Mat(4, 4, CV_8U), cv::Mat()), Error);
}

TEST(Search, HeightLevelsRiseWithTheSupportsOwnUnevenness) {
  cv::Mat height(80, 100, CV_32F, cv::Scalar(0)), valid(80, 100, CV_8U, cv::Scalar(255));
  height(cv::Rect(20, 20, 20, 20)).setTo(0.03);  // a box on a clean, flat support
  GeometryOptions o;
  HeightLevels flat = height_levels(height, valid, o);
  EXPECT_DOUBLE_EQ(flat.support_m, 0);
  EXPECT_DOUBLE_EQ(flat.segment_m, o.segment_height_m);  // a render: the options' own heights
  EXPECT_DOUBLE_EQ(flat.object_m, o.object_height_m);
  // The floor curving up to a wall: its last 30 columns stand 8 mm high, and a box straddles
  // the rise. With the fixed 5 mm the box and the rise are one object; measured, the support
  // stands 8 mm high at its 90th percentile, the segmentation rises above it and finds the box.
  cv::Mat bin(80, 100, CV_32F, cv::Scalar(0));
  bin.colRange(70, 100).setTo(0.008);
  bin(cv::Rect(60, 30, 20, 20)).setTo(0.02);  // a step of 12 mm to the rise: no split
  const HeightLevels raised = height_levels(bin, valid, o);
  EXPECT_NEAR(raised.support_m, 0.008, 1e-6);
  EXPECT_NEAR(raised.segment_m, 0.008 + o.support_margin_m, 1e-6);
  EXPECT_NEAR(raised.object_m, o.object_height_m + raised.segment_m - o.segment_height_m, 1e-6);
  const cv::Mat l = instances_from_height(bin, valid, o);
  double n = 0;
  cv::minMaxLoc(l, nullptr, &n);
  EXPECT_EQ(n, 1);
  EXPECT_EQ(cv::countNonZero(l), 400);  // the box, all of it and nothing else
  GeometryOptions fixed = o;
  fixed.support_quantile = 0;
  EXPECT_DOUBLE_EQ(height_levels(bin, valid, fixed).segment_m, o.segment_height_m);
  const cv::Mat merged = instances_from_height(bin, valid, fixed);
  EXPECT_GT(cv::countNonZero(merged), 2000);  // the rise joined the box
  // geometry_agreement decides object with the raised height too: the rise is no object.
  cv::Mat box_only(80, 100, CV_8U, cv::Scalar(0));
  box_only(cv::Rect(60, 30, 20, 20)).setTo(1);
  EXPECT_GT(geometry_agreement(box_only, bin, valid, o).agreement, 0.9);
  // Unmeasured pixels are no support: the same floor with the rise unmeasured stays flat.
  cv::Mat unmeasured_rise = valid.clone();
  unmeasured_rise.colRange(80, 100).setTo(0);
  bin.colRange(80, 100).setTo(0.5);  // garbage where nothing was measured
  EXPECT_LT(height_levels(bin, unmeasured_rise, o).support_m, 0.0081);
  GeometryOptions bad = o;
  bad.support_quantile = 1.5;
  EXPECT_THROW(height_levels(bin, valid, bad), Error);
  bad = o;
  bad.support_margin_m = -0.001;
  EXPECT_THROW(instances_from_height(bin, valid, bad), Error);
  bad = o;
  bad.support_gap_px = 40;
  EXPECT_THROW(geometry_agreement(box_only, bin, valid, bad), Error);
}

TEST(Search, DepthPriorIsOneAtEveryInstancesDeepestPixel) {
  cv::Mat l(60, 80, CV_16U, cv::Scalar(0));
  cv::rectangle(l, cv::Rect(5, 5, 41, 41), cv::Scalar(1), cv::FILLED);  // deepest: 21 px in
  cv::rectangle(l, cv::Rect(60, 10, 5, 5), cv::Scalar(2), cv::FILLED);  // deepest: 3 px in
  const cv::Mat p = depth_prior(l);
  EXPECT_FLOAT_EQ(p.at<float>(25, 25), 1.f);
  EXPECT_FLOAT_EQ(p.at<float>(12, 62), 1.f);  // the small one's centre ranks with the big one's
  EXPECT_LT(p.at<float>(5, 25), 0.1f);        // an edge
  EXPECT_EQ(p.at<float>(50, 70), 0.f);        // off the instances
  EXPECT_THROW(depth_prior(cv::Mat(4, 4, CV_8U)), Error);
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

TEST(Search, GrownContactHoldsOnTheTargetShrunkAndGrown) {
  // R2/R3 must hold whether the object ends grow_px beyond its outline or shrink_px inside it.
  const cv::Mat l = scene_labels();
  SearchOptions o;
  o.grow_px = 3;
  o.shrink_px = 1;
  o.grown_contact = true;
  o.top_k = 6;
  const SearchResult r = search_grasps(jaw_rule(), l, cv::Mat(), o);
  ASSERT_TRUE(r.feasible);
  ASSERT_FALSE(r.clearance_dropped);
  const int pad = jaw_rule().radius() + 2;
  const cv::Mat grown = grow_labels(l, 3), shrunk = shrink_labels(l, 1);
  const ObjectPlanes grown_planes(grown.ptr<uint16_t>(), grown.rows, grown.cols, pad);
  const ObjectPlanes shrunk_planes(shrunk.ptr<uint16_t>(), shrunk.rows, shrunk.cols, pad);
  for (const auto& g : r.grasps) {
    const GraspPoint point{int16_t(g.u), int16_t(g.v), g.target};
    ActionSet on_grown, on_shrunk;
    jaw_rule().evaluate_batch(grown_planes, grown_planes, &point, 1, &on_grown);
    jaw_rule().evaluate_batch(grown_planes, shrunk_planes, &point, 1, &on_shrunk);
    EXPECT_TRUE(on_grown.test(g.angle_index, g.width_index)) << g.u << "," << g.v;
    EXPECT_TRUE(on_shrunk.test(g.angle_index, g.width_index)) << g.u << "," << g.v;
  }
}

TEST(Search, StabilityMarginKeepsTheContactCentreInside) {
  const cv::Mat l = scene_labels();
  SearchOptions o;
  o.grow_px = 0;
  o.shrink_px = 0;
  o.stability_margin_mm = 3;
  o.top_k = 6;
  const SearchResult r = search_grasps(jaw_rule(), l, cv::Mat(), o);
  ASSERT_TRUE(r.feasible);
  ASSERT_FALSE(r.clearance_dropped);
  const ObjectPlanes planes(l.ptr<uint16_t>(), l.rows, l.cols, jaw_rule().radius() + 2);
  for (const auto& g : r.grasps) {
    const ActionCheck c =
        jaw_rule().explain(planes, g.u, g.v, g.angle_index, g.width_index, g.target);
    EXPECT_TRUE(c.passes());
    EXPECT_LE(c.centre_offset_mm, kStabilityToleranceMm - 3 + 1e-9) << g.u << "," << g.v;
  }
  o.stability_margin_mm = 4.5;
  EXPECT_THROW(search_grasps(jaw_rule(), l, cv::Mat(), o), Error);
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
