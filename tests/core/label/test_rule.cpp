#include "core/label/rule.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <random>

#include "core/common/error.h"
#include "core/gripper/spec_gripper.h"
#include "tests/core/gripper/grippers.h"

namespace xg {

namespace {

// A label image with axis-aligned boxes and discs (pixels), for rule tests.
struct Labels {
  int rows, cols;
  std::vector<uint16_t> data;
  Labels(int r, int c) : rows(r), cols(c), data(size_t(r) * c, 0) {}
  void box(uint16_t l, int u0, int v0, int u1, int v1) {
    for (int v = std::max(0, v0); v <= std::min(rows - 1, v1); ++v)
      for (int u = std::max(0, u0); u <= std::min(cols - 1, u1); ++u)
        data[size_t(v) * cols + u] = l;
  }
  void disc(uint16_t l, int cu, int cv, int r) {
    for (int v = cv - r; v <= cv + r; ++v)
      for (int u = cu - r; u <= cu + r; ++u)
        if ((u - cu) * (u - cu) + (v - cv) * (v - cv) <= r * r && u >= 0 && v >= 0 && u < cols &&
            v < rows)
          data[size_t(v) * cols + u] = l;
  }
  uint16_t at(int u, int v) const {
    return (u < 0 || v < 0 || u >= cols || v >= rows) ? 0 : data[size_t(v) * cols + u];
  }
};

// The rule written the slow, obvious way on whole bitmaps.
ActionSet reference_rule(const Atlas& a, const Labels& l, int u, int v, uint16_t target) {
  ActionSet out;
  const int c = (a.size() - 1) / 2;
  const double tol = kStabilityToleranceMm / 1000 / a.m_per_px();
  for (int i = 0; i < kNumAngles; ++i)
    for (int j = 0; j < kNumWidths; ++j) {
      bool collides = false;
      for (int y = 0; y < a.size() && !collides; ++y)
        for (int x = 0; x < a.size() && !collides; ++x)
          collides = a.mask(i, j).get(x, y) && l.at(u + x - c, v + y - c) != 0;
      if (collides) continue;
      bool every_finger = true;
      for (int k = 0; k < a.finger_count() && every_finger; ++k) {
        int hits = 0;
        for (int y = 0; y < a.size(); ++y)
          for (int x = 0; x < a.size(); ++x)
            hits += a.finger_path(k, i, j).get(x, y) && l.at(u + x - c, v + y - c) == target;
        every_finger = hits >= kMinContactPixels;
      }
      if (!every_finger) continue;
      double n = 0, sx = 0, sy = 0;
      for (int y = 0; y < a.size(); ++y)
        for (int x = 0; x < a.size(); ++x)
          if (a.path(i, j).get(x, y) && l.at(u + x - c, v + y - c) == target) {
            n += 1;
            sx += x - c;
            sy += y - c;
          }
      if (n > 0 && std::hypot(sx / n, sy / n) <= tol) out.set(i, j);
    }
  return out;
}

}  // namespace

TEST(Rule, QualityRanksDistinctWidthsSmallestFirst) {
  ActionSet s;
  s.set(0, 2);
  s.set(10, 2);
  s.set(3, 5);
  s.set(7, 7);
  EXPECT_EQ(s.count(), 4);
  // |S| = 4; widths 2, 5, 7 have ranks 1, 2, 3 (both j = 2 actions share rank 1).
  EXPECT_DOUBLE_EQ(action_quality(s, 0, 2), 1.0);
  EXPECT_DOUBLE_EQ(action_quality(s, 10, 2), 1.0);
  EXPECT_DOUBLE_EQ(action_quality(s, 3, 5), 1.0 - 1.0 / 3);
  EXPECT_DOUBLE_EQ(action_quality(s, 7, 7), 1.0 - 2.0 / 3);
  EXPECT_DOUBLE_EQ(action_quality(s, 7, 8), 0.0);
  auto q = action_qualities(s);
  for (int i = 0; i < kNumAngles; ++i)
    for (int j = 0; j < kNumWidths; ++j)
      EXPECT_FLOAT_EQ(q[size_t(i * 12 + j)], float(action_quality(s, i, j)));
  ActionSet one;
  one.set(5, 9);
  EXPECT_DOUBLE_EQ(action_quality(one, 5, 9), 1.0);
}

TEST(Rule, ObjectPlanesFetchMatchesTheLabels) {
  Labels l(50, 130);
  std::mt19937 rng(3);
  for (auto& x : l.data) x = (rng() % 5 == 0) ? uint16_t(1 + rng() % 3) : 0;
  ObjectPlanes p(l.data.data(), l.rows, l.cols, 80);
  for (int v = -10; v < l.rows + 10; v += 3)
    for (int u = -70; u < l.cols + 10; u += 7) {
      uint64_t all = p.fetch(0, u, v), two = p.fetch(p.plane_index(2), u, v);
      for (int b = 0; b < 56; ++b) {
        ASSERT_EQ(bool((all >> b) & 1), l.at(u + b, v) != 0) << u << "," << v << "," << b;
        ASSERT_EQ(bool((two >> b) & 1), l.at(u + b, v) == 2);
      }
    }
  EXPECT_EQ(p.plane_index(9), -1);
  EXPECT_EQ(p.labels().size(), 3u);
}

TEST(Rule, CentredParallelGraspOnABox) {
  // A 30 mm (20 px) wide, 60 mm tall box, grasped at its centre.
  const Atlas& a = test::jaw_atlas();
  RuleAtlas rule(a);
  Labels l(224, 224);
  l.box(1, 102, 92, 121, 131);  // 20 x 40 px
  ObjectPlanes planes(l.data.data(), l.rows, l.cols, rule.radius() + 2);
  ActionSet s = rule.evaluate(planes, 111, 111, 1);  // centre between columns 111 and 112
  // Closing along x (θ = 0, 180): widths whose pads clear the 20 px box pass; narrower collide.
  for (int j = 0; j < kNumWidths; ++j) {
    double gap_px = a.width_m(j) / a.m_per_px();
    if (gap_px > 22) {
      EXPECT_TRUE(s.test(0, j) && s.test(36, j)) << j;
    }
    if (gap_px < 19) {
      EXPECT_FALSE(s.test(0, j) || s.test(36, j)) << j;
    }
  }
  // Closing along y across the 40 px length: 84 mm = 56 px opens wide enough only near full open.
  EXPECT_FALSE(s.test(18, 0));
  EXPECT_TRUE(s.test(18, 11));
  // Smallest feasible width is the best: quality 1 at the narrowest feasible j.
  int best = -1;
  for (int j = 0; j < kNumWidths && best < 0; ++j)
    if (s.test(0, j)) best = j;
  ASSERT_GE(best, 0);
  EXPECT_DOUBLE_EQ(action_quality(s, 0, best), 1.0);
  EXPECT_EQ(s.count(), reference_rule(a, l, 111, 111, 1).count());
  EXPECT_EQ(s.bits, reference_rule(a, l, 111, 111, 1).bits);
}

TEST(Rule, OffCentreGraspFailsStability) {
  const Atlas& a = test::jaw_atlas();
  RuleAtlas rule(a);
  Labels l(224, 224);
  l.box(1, 102, 92, 121, 131);
  ObjectPlanes planes(l.data.data(), l.rows, l.cols, rule.radius() + 2);
  // 15 mm (10 px) above the box centre, closing along y: the path covers the box off-centre.
  ActionSet s = rule.evaluate(planes, 111, 101, 1);
  for (int j = 0; j < kNumWidths; ++j) EXPECT_FALSE(s.test(18, j) || s.test(54, j)) << j;
}

TEST(Rule, OneFingerTouchIsNotAGrasp) {
  // A tall wall to the right: at θ = 0 only the right finger's path reaches it. A 3-finger
  // gripper with two fingers on one side makes R3 pass while R2 must fail.
  const Atlas& a = test::jaw_atlas();
  RuleAtlas rule(a);
  Labels l(224, 224);
  l.box(1, 130, 0, 200, 223);
  ObjectPlanes planes(l.data.data(), l.rows, l.cols, rule.radius() + 2);
  ActionSet s = rule.evaluate(planes, 112, 112, 1);
  for (int j = 0; j < kNumWidths; ++j) EXPECT_FALSE(s.test(0, j)) << j;
  EXPECT_EQ(s.bits, reference_rule(a, l, 112, 112, 1).bits);
}

TEST(Rule, FastRuleEqualsTheReferenceOnRandomScenes) {
  for (const GripperSpec& spec : {test::parallel_jaw(6, 84), test::asymmetric_3f()}) {
    Atlas a = Atlas::compute(SpecGripper(spec));
    RuleAtlas rule(a);
    std::mt19937 rng(11);
    for (int scene = 0; scene < 3; ++scene) {
      Labels l(224, 224);
      for (uint16_t k = 1; k <= 3; ++k) {
        int cu = 50 + int(rng() % 124), cv = 50 + int(rng() % 124);
        if (rng() % 2)
          l.disc(k, cu, cv, 6 + int(rng() % 14));
        else
          l.box(k, cu - 5 - int(rng() % 15), cv - 5 - int(rng() % 15), cu + 5 + int(rng() % 15),
                cv + 5 + int(rng() % 15));
      }
      ObjectPlanes planes(l.data.data(), l.rows, l.cols, rule.radius() + 2);
      for (int p = 0; p < 6; ++p) {
        int u = 40 + int(rng() % 144), v = 40 + int(rng() % 144);
        uint16_t target = uint16_t(1 + rng() % 3);
        if (planes.plane_index(target) < 0) continue;
        ASSERT_EQ(rule.evaluate(planes, u, v, target).bits, reference_rule(a, l, u, v, target).bits)
            << spec.name << " scene " << scene << " point " << u << "," << v;
      }
    }
  }
}

TEST(Rule, ExplainNamesThePartThatFailsAndAgreesWithEvaluate) {
  const Atlas& a = test::jaw_atlas();
  RuleAtlas rule(a);
  Labels l(224, 224);
  l.box(1, 102, 92, 121, 131);  // the box of CentredParallelGraspOnABox
  ObjectPlanes planes(l.data.data(), l.rows, l.cols, rule.radius() + 2);
  const ActionSet set = rule.evaluate(planes, 111, 111, 1);
  int r1_failures = 0;
  for (int i = 0; i < kNumAngles; ++i)
    for (int j = 0; j < kNumWidths; ++j) {
      const ActionCheck c = rule.explain(planes, 111, 111, i, j, 1);
      ASSERT_EQ(c.passes(), set.test(i, j)) << i << "," << j;
      ASSERT_EQ(c.contact_pixels.size(), size_t(a.finger_count()));
      EXPECT_EQ(c.r1, c.collision_pixels == 0);
      if (!c.r1) ++r1_failures;
    }
  EXPECT_GT(r1_failures, 0);
  // Closing along x at the narrowest width: the pads land on the box itself.
  const ActionCheck narrow = rule.explain(planes, 111, 111, 0, 0, 1);
  EXPECT_FALSE(narrow.r1);
  EXPECT_EQ(narrow.collided, 1);
  // Around the box every part of the rule is the one that fails somewhere, and explain agrees
  // with evaluate at every point and action.
  int r3_only = 0, r2_failures = 0;
  for (int v = 80; v <= 140; v += 10)
    for (int u = 95; u <= 130; u += 7) {
      const ActionSet at = rule.evaluate(planes, u, v, 1);
      for (int i = 0; i < kNumAngles; i += 3)
        for (int j = 0; j < kNumWidths; ++j) {
          const ActionCheck c = rule.explain(planes, u, v, i, j, 1);
          ASSERT_EQ(c.passes(), at.test(i, j)) << u << "," << v << " " << i << "," << j;
          r3_only += c.r1 && c.r2 && !c.r3;
          r2_failures += !c.r2;
          if (c.r1 && c.r2 && !c.r3) EXPECT_GT(c.centre_offset_mm, kStabilityToleranceMm);
        }
    }
  EXPECT_GT(r3_only, 0);
  EXPECT_GT(r2_failures, 0);
  // A point that misses every target: no contact and no centre.
  const ActionCheck none = rule.explain(planes, 30, 30, 0, 0, 1);
  EXPECT_FALSE(none.r2);
  EXPECT_EQ(none.centre_offset_mm, -1);
  EXPECT_THROW(rule.explain(planes, 111, 111, 72, 0, 1), Error);
  EXPECT_THROW(rule.explain(planes, 111, 111, 0, 12, 1), Error);
}

TEST(Rule, AnOuterContactTargetAddsItsR3ToTheInnerOnes) {
  // R3 against an outer target (what the object may be: here a foot 10 px wide on one side) as
  // well as against the inner one: the same as both evaluations ANDed (R2 on the outer target
  // follows from R2 on the inner one).
  const Atlas& a = test::jaw_atlas();
  RuleAtlas rule(a);
  Labels inner(224, 224), outer(224, 224);
  inner.box(1, 102, 92, 121, 131);
  outer.box(1, 102, 92, 131, 131);
  const int pad = rule.radius() + 2;
  ObjectPlanes in(inner.data.data(), 224, 224, pad), out(outer.data.data(), 224, 224, pad);
  int differ = 0;
  for (int v = 96; v <= 128; v += 8)
    for (int u = 104; u <= 120; u += 4) {
      const GraspPoint point{int16_t(u), int16_t(v), 1};
      ActionSet both, on_inner, on_outer;
      rule.evaluate_batch(out, in, &point, 1, &both, kStabilityToleranceMm, &out);
      rule.evaluate_batch(out, in, &point, 1, &on_inner);
      rule.evaluate_batch(out, out, &point, 1, &on_outer);
      for (size_t b = 0; b < both.bits.size(); ++b) {
        ASSERT_EQ(both.bits[b], on_inner.bits[b] & on_outer.bits[b]) << u << "," << v;
        differ += std::popcount(both.bits[b] ^ on_inner.bits[b]);
      }
    }
  EXPECT_GT(differ, 0);  // the outer target rules out some actions the inner one allows
}

TEST(Rule, TooLittlePaddingIsAnError) {
  RuleAtlas rule(test::jaw_atlas());
  Labels l(50, 50);
  l.box(1, 10, 10, 20, 20);
  ObjectPlanes planes(l.data.data(), l.rows, l.cols, 3);
  EXPECT_THROW(rule.evaluate(planes, 25, 25, 1), Error);
}

}  // namespace xg
