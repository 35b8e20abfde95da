#include "core/gripper/spec_gripper.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/common/error.h"
#include "tests/core/gripper/grippers.h"

namespace xg {

TEST(SpecGripper, ContactPointsFollowTheWidth) {
  SpecGripper g(test::parallel_jaw(10, 80));
  for (int j = 0; j < kNumWidths; ++j) {
    double s = Gripper::opening(j);
    double gap = (g.contact_m(0, s) - g.contact_m(1, s)).norm();
    EXPECT_NEAR(gap, g.width_m(j), 1e-12) << "j=" << j;
  }
  EXPECT_NEAR(g.width_m(0), 0.010, 1e-12);
  EXPECT_NEAR(g.width_m(11), 0.080, 1e-12);
  EXPECT_THROW(g.width_m(12), Error);
  EXPECT_THROW(g.width_m(-1), Error);
}

TEST(SpecGripper, RotaryFingerTurnsAboutItsPivot) {
  SpecGripper g(test::asymmetric_3f());
  const FingerSpec& f = g.spec().fingers[1];
  Eigen::Vector2d pivot = f.pivot_mm / 1000;
  double r_open = (g.contact_m(1, 1.0) - pivot).norm();
  double r_closed = (g.contact_m(1, 0.0) - pivot).norm();
  EXPECT_NEAR(r_open, r_closed, 1e-12);
  Eigen::Vector2d a = g.contact_m(1, 1.0) - pivot, b = g.contact_m(1, 0.0) - pivot;
  double turned = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b)) * 180 / M_PI;
  EXPECT_NEAR(turned, f.sweep_deg, 1e-9);
}

TEST(SpecGripper, FillPolygonCoversCellCentresInside) {
  Bitmap b(20, 20);
  fill_polygon({{2.5, 2.5}, {7.5, 2.5}, {7.5, 5.5}, {2.5, 5.5}}, b);  // centres 3..7 x 3..5
  EXPECT_EQ(b.count(), 5 * 3);
  EXPECT_TRUE(b.get(3, 3));
  EXPECT_TRUE(b.get(7, 5));
  EXPECT_FALSE(b.get(2, 3));
  EXPECT_FALSE(b.get(8, 3));
  Bitmap tri(40, 40);
  fill_polygon({{0, 0}, {30, 0}, {0, 30}}, tri);
  // Centres with x, y >= 0 and x + y <= 30, top edge excluded by the half-open rule.
  EXPECT_EQ(tri.count(), 495);
}

TEST(SpecGripper, ValidationNamesTheField) {
  auto expect_error = [](GripperSpec s, const std::string& needle) {
    try {
      SpecGripper g(s);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  GripperSpec s = test::parallel_jaw();
  s.w_min_mm = -1;
  expect_error(s, "w_min_mm");
  s = test::parallel_jaw();
  s.w_max_mm = 0;
  expect_error(s, "w_max_mm");
  s = test::parallel_jaw();
  s.fingers.clear();
  expect_error(s, "fingers");
  s = test::parallel_jaw();
  s.fingers[1].pad_polygon_mm.resize(2);
  expect_error(s, "fingers[2]");
  s = test::parallel_jaw();
  s.fingers[0].pad_polygon_mm = {{0, 0}, {1, 1}, {2, 2}};
  expect_error(s, "zero area");
  s = test::parallel_jaw();
  s.band_mm = NAN;
  expect_error(s, "band_mm");
  s = test::parallel_jaw();
  s.fingers[0].root_mm.x() = INFINITY;
  expect_error(s, "root_mm");
  s = test::parallel_jaw();
  s.name = "bad name!";
  expect_error(s, "name");
  // A 100 000-character name overflowed the stack of the regular expression that checked it.
  s = test::parallel_jaw();
  s.name = std::string(100000, 'n');
  expect_error(s, "at most 100");
  s = test::parallel_jaw();
  s.name = "..";
  expect_error(s, "not a file name");
  // Two fingers in one place drew as one finger and passed the check.
  s = test::parallel_jaw();
  s.fingers[1].root_mm = s.fingers[0].root_mm;
  expect_error(s, "fingers[2].root_mm is the same as fingers[1]");
}

}  // namespace xg
