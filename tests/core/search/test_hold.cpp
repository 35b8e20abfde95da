#include "core/search/hold.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "core/common/error.h"
#include "core/gripper/spec_gripper.h"
#include "core/search/search.h"
#include "tests/core/gripper/grippers.h"

namespace xg {

namespace {

// Three linear fingers 120 degrees apart closing on the centre, 10 mm pads.
GripperSpec radial_3f() {
  GripperSpec s;
  s.name = "test-radial-3f";
  s.source = "test";
  s.w_min_mm = 4;
  s.w_max_mm = 90;
  s.band_mm = 10;
  for (int k = 0; k < 3; ++k) {
    FingerSpec f;
    const double a = k * 2 * M_PI / 3;
    f.root_mm = {45 * std::cos(a), 45 * std::sin(a)};
    f.pad_polygon_mm = {{0, -5}, {6, -5}, {6, 5}, {0, 5}};
    s.fingers.push_back(f);
  }
  return s;
}
const Atlas& radial_atlas() {
  static const Atlas a = Atlas::compute(SpecGripper(radial_3f()));
  return a;
}

// A width index whose opening exceeds `mm` (the smallest).
int width_over(const Atlas& a, double mm) {
  for (int j = 0; j < kNumWidths; ++j)
    if (a.width_m(j) * 1000 > mm) return j;
  return kNumWidths - 1;
}

cv::Mat heights(const cv::Mat& labels, float h) {
  cv::Mat out(labels.size(), CV_32F, cv::Scalar(0));
  out.setTo(h, labels > 0);
  return out;
}

}  // namespace

TEST(Hold, ClosingDirectionsOfAParallelJawAreOpposite) {
  const HoldGeometry g(test::jaw_atlas());
  // At angle 0 the jaw closes along image u: one finger +u, the other -u.
  const cv::Vec2d a = g.closing(0, 0), b = g.closing(1, 0);
  EXPECT_NEAR(std::abs(a[0]), 1, 1e-6);
  EXPECT_NEAR(a[0] + b[0], 0, 1e-6);
  EXPECT_NEAR(a[1], 0, 1e-6);
}

TEST(Hold, APinchAcrossABoxCornerScoresBelowAGraspAcrossItsFaces) {
  cv::Mat l(160, 160, CV_16U, cv::Scalar(0));
  cv::rectangle(l, cv::Rect(60, 50, 24, 60), cv::Scalar(1), cv::FILLED);  // 36 x 90 mm box
  const HoldScene s(l, heights(l, 0.04f));
  const HoldGeometry g(test::jaw_atlas());
  // Across the faces: at the centre, closing along u over the 36 mm side.
  const HoldFeatures faces = s.features(g, 72, 80, 1, 0, width_over(test::jaw_atlas(), 40));
  // Across the corner (60, 50): a 45 degree jaw centred just inside it, closing on the two faces
  // that meet there at 45 degrees to each.
  const HoldFeatures corner = s.features(g, 64, 54, 1, 9, width_over(test::jaw_atlas(), 20));
  ASSERT_EQ(faces.contacts, 2);
  ASSERT_EQ(corner.contacts, 2);
  EXPECT_LT(faces.cone, 0.1);
  EXPECT_GT(corner.cone, 0.5);
  EXPECT_GT(faces.score, 0.8);
  EXPECT_LT(corner.score, 0.5 * faces.score);
}

TEST(Hold, AntipodalContactsOnACylinderScoreAtTheTop) {
  cv::Mat l(160, 160, CV_16U, cv::Scalar(0));
  cv::circle(l, cv::Point(80, 80), 15, cv::Scalar(1), cv::FILLED);  // 45 mm cylinder, upright
  const HoldScene s(l, heights(l, 0.05f));
  const HoldGeometry g(test::jaw_atlas());
  const int j = width_over(test::jaw_atlas(), 50);
  double centred_min = 1;
  for (int i = 0; i < kNumAngles; i += 3) {
    const HoldFeatures f = s.features(g, 80, 80, 1, i, j);
    EXPECT_TRUE(f.force_closure) << "angle " << i;
    EXPECT_LT(f.cone, 0.15) << "angle " << i;
    centred_min = std::min(centred_min, f.score);
  }
  EXPECT_GT(centred_min, 0.85);
  // Off the axis (the jaw's line 18 mm from the centre, the pads reaching the cylinder above its
  // widest) the contacts are no longer antipodal.
  const HoldFeatures off = s.features(g, 80, 92, 1, 0, j);
  EXPECT_GT(off.cone, 0.3);
  EXPECT_LT(off.score, centred_min);
}

TEST(Hold, AThreeFingerGraspWithForceClosureBeatsOneWithout) {
  // An upright cylinder held by the three fingers around its centre: every push is resisted.
  cv::Mat l(200, 200, CV_16U, cv::Scalar(0));
  cv::circle(l, cv::Point(60, 100), 14, cv::Scalar(1), cv::FILLED);
  // A bar whose left face lies 9 px left of the grasp point (140, 100): the two fingers that
  // come from the left meet that one face at 60 degrees, the third closes on air. Every contact
  // force pushes the bar to +u: no force closure.
  cv::rectangle(l, cv::Rect(131, 60, 4, 80), cv::Scalar(2), cv::FILLED);
  const HoldScene s(l, heights(l, 0.04f));
  const HoldGeometry g(radial_atlas());
  const HoldFeatures held = s.features(g, 60, 100, 1, 0, width_over(radial_atlas(), 50));
  ASSERT_EQ(held.contacts, 3);
  EXPECT_TRUE(held.force_closure);
  EXPECT_GT(held.score, 0.8);
  const HoldFeatures one_face = s.features(g, 140, 100, 2, 0, kNumWidths - 1);
  ASSERT_EQ(one_face.contacts, 2);
  EXPECT_FALSE(one_face.force_closure);
  EXPECT_GT(one_face.cone, 1);  // tan 60 degrees over mu = 1
  EXPECT_LT(one_face.score, 0.5 * held.score);
}

TEST(Hold, PositiveSpanOfPlanarWrenches) {
  // Two antipodal friction contacts on a unit disc (mu = 1): force closure.
  std::vector<cv::Vec3d> w;
  for (const double side : {1.0, -1.0})
    for (const double a : {-M_PI / 4, M_PI / 4}) {
      const cv::Vec2d n(-side, 0), r(side, 0);  // inward normal at (side, 0)
      const cv::Vec2d f(n[0] * std::cos(a) - n[1] * std::sin(a),
                        n[0] * std::sin(a) + n[1] * std::cos(a));
      w.emplace_back(f[0], f[1], r[0] * f[1] - r[1] * f[0]);
    }
  EXPECT_TRUE(positively_spanning(w));
  // Without friction the same two contacts cannot resist a tangential push.
  std::vector<cv::Vec3d> frictionless = {{-1, 0, 0}, {1, 0, 0}};
  EXPECT_FALSE(positively_spanning(frictionless));
  // Every force pointing to +x: nothing resists a push along +x.
  std::vector<cv::Vec3d> one_side = {{1, 0.5, 0.1}, {1, -0.5, 0.2}, {1, 0.2, -0.3}, {1, 0, 0}};
  EXPECT_FALSE(positively_spanning(one_side));
}

TEST(Hold, TorqueGrowsWithTheOffsetFromTheVisibleCentroid) {
  cv::Mat l(200, 200, CV_16U, cv::Scalar(0));
  cv::rectangle(l, cv::Rect(90, 20, 20, 160), cv::Scalar(1), cv::FILLED);  // 30 x 240 mm bar
  const HoldScene s(l, heights(l, 0.03f));
  const HoldGeometry g(test::jaw_atlas());
  const int j = width_over(test::jaw_atlas(), 34);
  double last_torque = -1, last_score = 2;
  for (const int dv : {0, 15, 30, 45, 60}) {
    const HoldFeatures f = s.features(g, 100, 100 + dv, 1, 0, j);
    ASSERT_EQ(f.contacts, 2);
    EXPECT_NEAR(f.offset_m, dv * test::jaw_atlas().m_per_px(), 1.5 * test::jaw_atlas().m_per_px());
    EXPECT_GT(f.torque_nm, last_torque) << dv;
    EXPECT_LE(f.score, last_score + 1e-9) << dv;
    last_torque = f.torque_nm;
    last_score = f.score;
  }
  // The bar weighs 500 kg/m^3 x 30 x 240 x 30 mm^3 = 0.108 kg: at 90 mm, 0.095 N m.
  EXPECT_NEAR(last_torque, 0.108 * 9.81 * 0.09, 0.01);
}

TEST(Hold, RejectsBadInput) {
  cv::Mat l(10, 10, CV_16U, cv::Scalar(0));
  EXPECT_THROW(HoldScene(cv::Mat(10, 10, CV_8U, cv::Scalar(0)), cv::Mat()), Error);
  EXPECT_THROW(HoldScene(l, cv::Mat(5, 5, CV_32F, cv::Scalar(0))), Error);
  HoldOptions o;
  o.mu = 0;
  EXPECT_THROW(HoldScene(l, cv::Mat(), o), Error);
  const HoldScene s(l, cv::Mat());
  EXPECT_THROW(s.features(HoldGeometry(test::jaw_atlas()), 5, 5, 1, 72, 0), Error);
}

TEST(Hold, SearchRanksByHoldWhenAsked) {
  cv::Mat l(160, 160, CV_16U, cv::Scalar(0));
  cv::rectangle(l, cv::Rect(60, 50, 24, 60), cv::Scalar(1), cv::FILLED);
  const cv::Mat h = heights(l, 0.04f);
  const RuleAtlas rule(test::jaw_atlas());
  const HoldGeometry g(test::jaw_atlas());
  const HoldScene s(l, h);
  SearchOptions o;
  o.hold_weight = 0;  // the score alone
  const SearchResult plain = search_grasps(rule, l, cv::Mat(), o, {}, {}, {}, {&g, &s});
  o.hold_weight = 1;
  const SearchResult ranked = search_grasps(rule, l, cv::Mat(), o, {}, {}, {}, {&g, &s});
  ASSERT_TRUE(plain.feasible);
  ASSERT_TRUE(ranked.feasible);
  EXPECT_GE(plain.grasps[0].hold, 0.f);  // reported without ranking by it
  EXPECT_GE(ranked.grasps[0].hold, plain.grasps[0].hold - 1e-6f);
  // The score stays the robustness score; the rank is the score times the hold score.
  EXPECT_NEAR(ranked.grasps[0].rank, ranked.grasps[0].score * ranked.grasps[0].hold, 1e-5);
  EXPECT_EQ(plain.grasps[0].rank, plain.grasps[0].score);
  o.hold_candidates = 0;
  EXPECT_THROW(search_grasps(rule, l, cv::Mat(), o, {}, {}, {}, {&g, &s}), Error);
}

}  // namespace xg
