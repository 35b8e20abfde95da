#include "core/model/predictor.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <set>
#include <string>
#include <vector>

#include "core/common/error.h"
#include "core/gripper/spec_gripper.h"
#include "core/label/labeler.h"
#include "tests/core/gripper/grippers.h"
#include "tests/core/model/predictor_fixtures.h"

namespace xg {

namespace {

using test::jaw_atlas;
using test::search_predictor;

// A levelled camera frame as `predict --rgb --depth` makes it: 224 x 224 at 1.5 mm/px, the
// corners the tilted camera never saw unmeasured (triangles with 60 px legs). Two measured
// objects: a 30 x 54 mm box, 30 mm tall, and a 42 mm disc, 40 mm tall. In each unseen corner the
// heights and the ground truth have a 30 mm disc, 50 mm tall (what a hole filler or a fooled
// scene network might put there), inside the triangle and clear of the canvas edge, so the jaw
// could hold it: only the rule that unseen space is never grasped keeps a grasp out of it.
struct Frame {
  Scene scene;
  cv::Mat unseen;  // CV_8U 255 where not measured
};

// An empty, fully measured table of rows x cols pixels, grey, with no objects yet.
Scene empty_table(const std::string& name, int rows, int cols) {
  Scene s;
  s.name = name;
  s.source = "rgbd";
  s.rgb = cv::Mat(rows, cols, CV_8UC3, cv::Scalar(90, 110, 130));
  s.height = cv::Mat(rows, cols, CV_32F, cv::Scalar(0));
  s.valid = cv::Mat(rows, cols, CV_8U, cv::Scalar(255));
  s.objects = cv::Mat(rows, cols, CV_16U, cv::Scalar(0));
  return s;
}

Frame corner_frame() {
  Frame f;
  f.scene = empty_table("corners", 224, 224);
  Scene& s = f.scene;
  cv::rectangle(s.objects, cv::Rect(70, 90, 20, 36), cv::Scalar(1), cv::FILLED);
  cv::circle(s.objects, cv::Point(150, 120), 14, cv::Scalar(2), cv::FILLED);
  s.height.setTo(0.03, s.objects == 1);
  s.height.setTo(0.04, s.objects == 2);
  const int leg = 60, n = 223;
  const std::vector<std::vector<cv::Point>> corners = {{{0, 0}, {leg, 0}, {0, leg}},
                                                       {{n, 0}, {n - leg, 0}, {n, leg}},
                                                       {{0, n}, {leg, n}, {0, n - leg}},
                                                       {{n, n}, {n - leg, n}, {n, n - leg}}};
  const std::vector<cv::Point> hidden = {{20, 20}, {n - 20, 20}, {20, n - 20}, {n - 20, n - 20}};
  f.unseen = cv::Mat(224, 224, CV_8U, cv::Scalar(0));
  cv::fillPoly(f.unseen, corners, cv::Scalar(255));
  for (size_t k = 0; k < hidden.size(); ++k)
    cv::circle(s.objects, hidden[k], 10, cv::Scalar(double(3 + k)), cv::FILLED);
  s.height.setTo(0.05, s.objects > 2);
  s.valid.setTo(0, f.unseen);
  return f;
}

// The scene network's analysis as a network fooled by the corners would give it: every
// labelled pixel object (the corners included), and the grasp prior highest in the corners.
SceneAnalysis fooled_analysis(const Scene& s) {
  SceneAnalysis a;
  a.instances = s.objects.clone();
  a.maps.occupancy = cv::Mat(s.objects.size(), CV_32F, cv::Scalar(0));
  a.maps.occupancy.setTo(1.0, s.objects > 0);
  a.maps.separation = cv::Mat(s.objects.size(), CV_32F, cv::Scalar(0));
  a.maps.prior = cv::Mat(s.objects.size(), CV_32F, cv::Scalar(0));
  a.maps.prior.setTo(0.2, s.objects > 0);
  a.maps.prior.setTo(1.0, s.objects > 2);
  return a;
}

PredictorOptions many(int top_k = 40) {
  PredictorOptions o;
  o.top_k = top_k;
  o.search.min_distance_px = 2;
  o.search.max_points = 0;
  return o;
}

// Whether the fingertip mask of a grasp touches a pixel where `blocked` is nonzero, or leaves
// the canvas.
bool mask_touches(const PredictedGrasp& g, const cv::Mat& blocked) {
  const Bitmap& m = jaw_atlas().mask(g.angle_index, g.width_index);
  const int c = (jaw_atlas().size() - 1) / 2;
  for (int y = 0; y < m.height(); ++y)
    for (int x = 0; x < m.width(); ++x) {
      if (!m.get(x, y)) continue;
      const int u = g.u + x - c, v = g.v + y - c;
      if (u < 0 || v < 0 || u >= blocked.cols || v >= blocked.rows || blocked.at<uint8_t>(v, u))
        return true;
    }
  return false;
}

// Distance in pixels from each pixel to the nearest unmeasured one.
cv::Mat distance_to_unseen(const cv::Mat& unseen) {
  cv::Mat d;
  cv::distanceTransform(unseen == 0, d, cv::DIST_L2, 3);
  return d;
}

}  // namespace

TEST(Predictor, UnseenCornersAreNeverGrasped) {
  const Frame f = corner_frame();
  const cv::Mat distance = distance_to_unseen(f.unseen);
  const SceneAnalysis fooled = fooled_analysis(f.scene);
  // What the corners would draw without the rule: the fooled instances searched as they are
  // have grasps there (the test could fail).
  {
    SearchOptions so = many().search;
    so.top_k = 1000;
    auto rule = cached_rule_atlas(jaw_atlas());
    const SearchResult bare = search_grasps(*rule, fooled.instances, fooled.maps.prior, so);
    int in_corners = 0;
    for (const auto& g : bare.grasps) in_corners += g.target >= 3;
    EXPECT_GT(in_corners, 0);
  }
  const cv::Mat seen_objects = (f.scene.objects > 0) & (f.scene.objects < 3);
  auto check = [&](const PredictorResult& r, const std::string& what) {
    ASSERT_TRUE(r.feasible) << what;
    ASSERT_GE(r.grasps.size(), 5u) << what;
    EXPECT_EQ(r.instances, 2) << what;  // the corners' instances are gone
    for (const auto& g : r.grasps) {
      const std::string at = what + " grasp at " + std::to_string(g.u) + "," + std::to_string(g.v);
      // The centre on a measured object pixel, at least 15 mm from anything unseen...
      EXPECT_NE(seen_objects.at<uint8_t>(g.v, g.u), 0) << at;
      EXPECT_GE(distance.at<float>(g.v, g.u), 10.f) << at;
      EXPECT_TRUE(g.target == 1 || g.target == 2) << at;
      // ...and no fingertip on an unmeasured pixel or off the canvas.
      EXPECT_FALSE(mask_touches(g, f.unseen)) << at;
    }
  };
  const PredictorResult s = search_predictor()->predict(f.scene, fooled, jaw_atlas(), many());
  check(s, "search");
  // The labels it searched: the corners' instances are gone, the rest is as learned.
  EXPECT_EQ(cv::countNonZero(s.labels > 2), 0);
  EXPECT_EQ(cv::countNonZero((s.labels != fooled.instances) & (fooled.instances < 3)), 0);
  // The heights agree with the measured part of the learned objects: no fallback.
  EXPECT_FALSE(s.geometry_fallback);
  EXPECT_DOUBLE_EQ(s.agreement, 1.0);
  // The same with the default options (clearance, capped candidates, both fallbacks).
  const PredictorResult d =
      search_predictor()->predict(f.scene, fooled, jaw_atlas(), PredictorOptions());
  ASSERT_TRUE(d.feasible);
  for (const auto& g : d.grasps) {
    EXPECT_NE(seen_objects.at<uint8_t>(g.v, g.u), 0);
    EXPECT_FALSE(mask_touches(g, f.unseen));
  }
  // With nothing graspable measured, the search says so: its fallbacks (every point, then no
  // clearance) do not reach into the corners either.
  SceneAnalysis corners_only = fooled;
  corners_only.instances.setTo(0, (f.scene.objects == 1) | (f.scene.objects == 2));
  corners_only.maps.occupancy.setTo(0, (f.scene.objects == 1) | (f.scene.objects == 2));
  Scene bare = f.scene;
  bare.height = f.scene.height.clone();
  bare.height.setTo(0, (f.scene.objects == 1) | (f.scene.objects == 2));
  const PredictorResult none =
      search_predictor()->predict(bare, corners_only, jaw_atlas(), PredictorOptions());
  EXPECT_FALSE(none.feasible);
  EXPECT_EQ(none.instances, 0);
  // The truth predictor, whose ground truth has objects in the corners too.
  const auto truth = make_truth_predictor();
  const PredictorResult t = truth->predict(f.scene, jaw_atlas(), many());
  check(t, "truth");
  EXPECT_EQ(t.agreement, -1);  // the truth is not checked against the heights
  // A disc near a corner: its grasps keep their fingertips out of the corner too.
  Frame near = corner_frame();
  cv::circle(near.scene.objects, cv::Point(40, 40), 12, cv::Scalar(7), cv::FILLED);  // 2 px off
  ASSERT_EQ(cv::countNonZero(near.unseen & (near.scene.objects == 7)), 0);
  near.scene.height.setTo(0.03, near.scene.objects == 7);
  const PredictorResult n = truth->predict(near.scene, jaw_atlas(), many(200));
  ASSERT_TRUE(n.feasible);
  int on_seven = 0;
  for (const auto& g : n.grasps) {
    EXPECT_EQ(near.unseen.at<uint8_t>(g.v, g.u), 0);
    EXPECT_FALSE(mask_touches(g, near.unseen)) << g.u << "," << g.v;
    on_seven += g.target == 7;
  }
  EXPECT_GT(on_seven, 0);
}

TEST(Predictor, EveryCornerOfAWholeToteIsFoundAndGrasped) {
  // A 60 x 40 cm tote at 1.5 mm/px (400 x 267 px) with a 40 x 30 mm box, 30 mm tall, in each
  // corner, 15 mm from the walls: the search covers the whole scene, whatever its size, and the
  // network runs on all of it.
  Scene s = empty_table("tote", 267, 400);
  const std::vector<cv::Rect> boxes = {
      {10, 10, 27, 20}, {363, 10, 27, 20}, {10, 237, 27, 20}, {363, 237, 27, 20}};
  for (size_t k = 0; k < boxes.size(); ++k) s.objects(boxes[k]).setTo(int(k + 1));
  s.height.setTo(0.03, s.objects > 0);
  const auto analysis = search_predictor()->analyse(s);
  EXPECT_EQ(analysis->maps.occupancy.size(), s.height.size());
  EXPECT_EQ(analysis->instances.size(), s.height.size());
  // Each box alone is what is left of the scene: the search finds it and the grasp passes the rule
  // against the true masks (the seeded network's objects are random, so the heights decide).
  const auto rule = cached_rule_atlas(jaw_atlas());
  PredictorOptions o = many(5);
  o.min_agreement = 1;  // always the height segmentation
  const PredictorResult r = search_predictor()->predict(s, *analysis, jaw_atlas(), o);
  ASSERT_TRUE(r.feasible);
  EXPECT_EQ(r.instances, 4);
  for (const auto& g : r.grasps)
    EXPECT_NE(s.objects.at<uint16_t>(g.v, g.u), 0) << g.u << "," << g.v;
  for (int k = 1; k <= 4; ++k) {
    Scene one = s;
    one.height = s.height.clone();
    one.objects = s.objects.clone();
    one.height.setTo(0, (s.objects != k) & (s.objects != 0));
    one.objects.setTo(0, s.objects != k);
    const PredictorResult alone =
        search_predictor()->predict(one, *search_predictor()->analyse(one), jaw_atlas(), o);
    ASSERT_TRUE(alone.feasible) << "box " << k;
    const PredictedGrasp& g = alone.grasps.front();
    EXPECT_EQ(one.objects.at<uint16_t>(g.v, g.u), k) << "box " << k;
    const ObjectPlanes planes(one.objects.ptr<uint16_t>(), one.rows(), one.cols(),
                              rule->radius() + 1);
    EXPECT_TRUE(rule->evaluate(planes, g.u, g.v, uint16_t(k)).test(g.angle_index, g.width_index))
        << "box " << k;
  }
}

TEST(Predictor, HolesInTheViewAreNeverGraspCentres) {
  // The corner frame with two holes inside the view: a dropout across the middle of the box
  // and the shadow beside the disc, where a finger would go. The shadow is kept clear of, and no
  // centre lies on either; with holes_are_unseen they are unseen space as the corners are.
  Frame f = corner_frame();
  cv::Mat holes(224, 224, CV_8U, cv::Scalar(0));
  holes(cv::Rect(70, 104, 20, 8)).setTo(255);    // across the box (rows 90-125)
  holes(cv::Rect(166, 100, 10, 40)).setTo(255);  // 2 px right of the disc (columns 136-164)
  f.scene.valid.setTo(0, holes);
  const SceneAnalysis a = fooled_analysis(f.scene);
  auto on = [](const cv::Mat& m, const PredictedGrasp& g) { return m.at<uint8_t>(g.v, g.u) != 0; };
  const PredictorResult r = search_predictor()->predict(f.scene, a, jaw_atlas(), many());
  ASSERT_TRUE(r.feasible);
  std::set<int> targets;
  for (const auto& g : r.grasps) {
    EXPECT_FALSE(on(holes, g)) << g.u << "," << g.v;
    EXPECT_FALSE(mask_touches(g, holes | f.unseen)) << g.u << "," << g.v;
    targets.insert(g.target);
  }
  EXPECT_EQ(targets, (std::set<int>{1, 2}));
  // Strict: the same, and the dropout is no longer the box's (the box is two pieces now).
  PredictorOptions strict = many();
  strict.holes_are_unseen = true;
  const PredictorResult s = search_predictor()->predict(f.scene, a, jaw_atlas(), strict);
  ASSERT_TRUE(s.feasible);
  for (const auto& g : s.grasps) {
    EXPECT_FALSE(on(holes, g));
    EXPECT_FALSE(mask_touches(g, holes | f.unseen));
  }
}

TEST(Predictor, WhenTheLearnedObjectsDisagreeWithTheHeightsTheGeometryWins) {
  Frame f = corner_frame();
  // A network that found the box, missed the disc and saw an object on the empty table.
  SceneAnalysis wrong = fooled_analysis(f.scene);
  cv::Mat phantom(224, 224, CV_8U, cv::Scalar(0));
  cv::rectangle(phantom, cv::Rect(100, 40, 24, 30), cv::Scalar(255), cv::FILLED);
  wrong.instances.setTo(0, f.scene.objects == 2);
  wrong.instances.setTo(8, phantom);
  wrong.maps.occupancy = cv::Mat(224, 224, CV_32F, cv::Scalar(0));
  wrong.maps.occupancy.setTo(1.0, wrong.instances > 0);
  wrong.maps.prior.setTo(0);
  wrong.maps.prior.setTo(1.0, phantom);
  const GeometryAgreement expect =
      geometry_agreement(wrong.instances, f.scene.height, f.scene.valid);
  EXPECT_EQ(expect.both, cv::countNonZero(f.scene.objects == 1));
  EXPECT_EQ(expect.missed, cv::countNonZero(f.scene.objects == 2));
  EXPECT_EQ(expect.phantom, 24 * 30);
  ASSERT_LT(expect.agreement, kMinGeometryAgreement);
  auto on_phantom = [](const PredictorResult& r) {
    int n = 0;
    for (const auto& g : r.grasps) n += g.target == 8;
    return n;
  };
  // Unchecked, the search believes the network and grasps the phantom. (By the score alone: the
  // hold score reads the heights too and ranks the phantom's grasps, 0 mm deep, after the rest.)
  PredictorOptions off = many();
  off.geometry_check = false;
  off.search.hold_weight = 0;
  const PredictorResult believed = search_predictor()->predict(f.scene, wrong, jaw_atlas(), off);
  ASSERT_TRUE(believed.feasible);
  EXPECT_GT(on_phantom(believed), 0);
  EXPECT_EQ(believed.agreement, -1);
  EXPECT_FALSE(believed.geometry_fallback);
  // Checked: the fallback to the height segmentation, on the real objects only.
  const PredictorResult r = search_predictor()->predict(f.scene, wrong, jaw_atlas(), many());
  ASSERT_TRUE(r.feasible);
  EXPECT_TRUE(r.geometry_fallback);
  EXPECT_DOUBLE_EQ(r.agreement, expect.agreement);
  EXPECT_EQ(r.instances, 2);
  std::set<int> objects;
  for (const auto& g : r.grasps) {
    EXPECT_GT(f.scene.height.at<float>(g.v, g.u), 0.02f) << g.u << "," << g.v;
    EXPECT_NE(f.scene.valid.at<uint8_t>(g.v, g.u), 0);
    EXPECT_EQ(phantom.at<uint8_t>(g.v, g.u), 0);
    EXPECT_FALSE(mask_touches(g, f.unseen));
    objects.insert(f.scene.objects.at<uint16_t>(g.v, g.u));
    // The confidence says so: the score is the robustness-based score times the agreement.
    EXPECT_LE(g.score, float(r.agreement) + 1e-6f);
    EXPECT_GT(g.score, 0.f);
  }
  EXPECT_EQ(objects, (std::set<int>{1, 2}));
  // The scores are the unchecked search's on the geometric instances, times the agreement.
  PredictorResult plain;
  {
    SceneAnalysis geo;
    geo.instances = instances_from_height(f.scene.height, f.scene.valid);
    PredictorOptions o = many();
    o.geometry_check = false;
    o.search.grow_px = o.geometry_grow_px;  // the fallback's clearance
    // The fallback's R1 map: every measured pixel above the segmentation height.
    geo.maps.occupancy = cv::Mat(224, 224, CV_32F, cv::Scalar(0));
    geo.maps.occupancy.setTo(1.0, (f.scene.height > 0.005) & (f.scene.valid != 0));
    geo.maps.prior = depth_prior(geo.instances);
    plain = search_predictor()->predict(f.scene, geo, jaw_atlas(), o);
  }
  ASSERT_EQ(plain.grasps.size(), r.grasps.size());
  EXPECT_EQ(cv::countNonZero(r.labels != plain.labels), 0);  // the geometric instances
  EXPECT_EQ(cv::countNonZero(r.labels != instances_from_height(f.scene.height, f.scene.valid)), 0);
  for (size_t k = 0; k < r.grasps.size(); ++k) {
    EXPECT_EQ(plain.grasps[k].u, r.grasps[k].u);
    EXPECT_EQ(plain.grasps[k].v, r.grasps[k].v);
    EXPECT_NEAR(r.grasps[k].score, plain.grasps[k].score * r.agreement, 1e-6);
  }
  // With min_agreement 0 it never falls back, but still reports the agreement.
  PredictorOptions never = many();
  never.min_agreement = 0;
  never.search.hold_weight = 0;
  const PredictorResult kept = search_predictor()->predict(f.scene, wrong, jaw_atlas(), never);
  EXPECT_FALSE(kept.geometry_fallback);
  EXPECT_DOUBLE_EQ(kept.agreement, expect.agreement);
  EXPECT_GT(on_phantom(kept), 0);
  never.min_agreement = 1.5;
  EXPECT_THROW(search_predictor()->predict(f.scene, wrong, jaw_atlas(), never), Error);
}

TEST(Predictor, TheGeometryFallbackKeepsItsFingersGeometryGrowPxClear) {
  // Two boxes 12 px apart: on the height segmentation every grasp keeps geometry_grow_px clear
  // of both (the measured objects' real extent is uncertain), and geometry_grow_px -1 gives the
  // learned path's grow_px back. (That the fallback's grasps are those of a search at that
  // clearance is checked in WhenTheLearnedObjectsDisagreeWithTheHeightsTheGeometryWins.)
  Scene s = empty_table("two boxes", 224, 224);
  cv::rectangle(s.objects, cv::Rect(80, 90, 16, 40), cv::Scalar(1), cv::FILLED);
  cv::rectangle(s.objects, cv::Rect(108, 90, 16, 40), cv::Scalar(2), cv::FILLED);
  s.height.setTo(0.03, s.objects > 0);
  const SceneAnalysis a = *search_predictor()->analyse(s);
  const cv::Mat measured = s.height > 0.005;
  auto clear_by = [&](const PredictorResult& r, int px) {
    cv::Mat grown;
    cv::dilate(measured, grown,
               cv::getStructuringElement(cv::MORPH_RECT, {2 * px + 1, 2 * px + 1}));
    int touching = 0;
    for (const auto& g : r.grasps) touching += mask_touches(g, grown);
    return touching;
  };
  PredictorOptions o = many();
  o.min_agreement = 1;  // always the height segmentation
  ASSERT_EQ(o.geometry_grow_px, 3);
  const PredictorResult wide = search_predictor()->predict(s, a, jaw_atlas(), o);
  ASSERT_TRUE(wide.feasible);
  ASSERT_TRUE(wide.geometry_fallback);
  ASSERT_FALSE(wide.clearance_dropped);
  EXPECT_EQ(clear_by(wide, 3), 0);
  // -1: the learned path's grow_px (1 here), exactly.
  o.geometry_grow_px = -1;
  const PredictorResult narrow = search_predictor()->predict(s, a, jaw_atlas(), o);
  o.geometry_grow_px = 1;
  const PredictorResult one = search_predictor()->predict(s, a, jaw_atlas(), o);
  ASSERT_TRUE(narrow.feasible);
  EXPECT_EQ(clear_by(narrow, 1), 0);
  ASSERT_EQ(narrow.grasps.size(), one.grasps.size());
  for (size_t k = 0; k < one.grasps.size(); ++k) {
    EXPECT_EQ(narrow.grasps[k].u, one.grasps[k].u);
    EXPECT_EQ(narrow.grasps[k].v, one.grasps[k].v);
    EXPECT_EQ(narrow.grasps[k].angle_index, one.grasps[k].angle_index);
  }
  o.geometry_grow_px = 11;
  EXPECT_THROW(search_predictor()->predict(s, a, jaw_atlas(), o), Error);
}

TEST(Predictor, AwpCentresLieOnMeasuredPixels) {
  ModelMeta meta;
  meta.seed = 3;
  meta.training_grippers = {"test-2f"};
  GraspModel m = GraspModel::create(meta);
  Frame f = corner_frame();
  f.scene.valid.setTo(255);
  const AwpOutput any = m.awp(f.scene, 80, 100, jaw_atlas());
  m.meta().prototype.assign(any.embeddings.begin() + 5 * kEmbeddingDim,
                            any.embeddings.begin() + 6 * kEmbeddingDim);
  const auto awp = make_awp_predictor(m);
  PredictorOptions o;
  o.top_k = 20;
  o.awp.points = 8;
  o.awp.rank = "score";
  // Only a window around the disc will be measured.
  const cv::Rect window(130, 100, 40, 40);
  auto outside = [&](const PredictorResult& r) {
    int n = 0;
    for (const auto& g : r.grasps) n += !window.contains(cv::Point(g.u, g.v));
    return n;
  };
  // Everything measured: the GPP's peaks lie all over the canvas (the test could fail).
  EXPECT_GT(outside(awp->predict(f.scene, jaw_atlas(), o)), 0);
  f.scene.valid.setTo(0);
  f.scene.valid(window).setTo(255);
  const PredictorResult r = awp->predict(f.scene, jaw_atlas(), o);
  ASSERT_TRUE(r.feasible);
  EXPECT_EQ(outside(r), 0);
  for (const auto& g : r.grasps) EXPECT_NE(f.scene.valid.at<uint8_t>(g.v, g.u), 0);
  // Nothing measured at all: no candidate rather than one in unseen space.
  f.scene.valid.setTo(0);
  EXPECT_FALSE(awp->predict(f.scene, jaw_atlas(), o).feasible);
}

}  // namespace xg
