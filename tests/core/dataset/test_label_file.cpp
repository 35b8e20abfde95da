#include "core/dataset/label_file.h"

#include <gtest/gtest.h>

#include "core/common/error.h"
#include "tests/test_util.h"

namespace xg {

namespace {

LabelFile two_points() {
  LabelFile l;
  l.gripper = "jaw";
  l.gripper_hash = 42;
  l.finger_count = 2;
  l.mm_per_px = 1.5;
  GraspPoint a, b;
  a.u = 3, a.v = 4, a.target = 1;
  b.u = 99, b.v = 0, b.target = 2;
  l.points = {a, b};
  ActionSet f;
  f.set(7, 3);
  l.feasible = {f, ActionSet()};
  return l;
}

}  // namespace

TEST(LabelFile, RoundTripsAndRefusesCorruption) {
  auto dir = test::temp_dir();
  const std::string path = (dir / "labels-jaw.xgl").string();
  write_labels(path, two_points());
  const LabelFile back = read_labels(path);
  EXPECT_EQ(back.gripper, "jaw");
  EXPECT_EQ(back.gripper_hash, 42u);
  ASSERT_EQ(back.points.size(), 2u);
  EXPECT_EQ(back.points[1].u, 99);
  EXPECT_TRUE(back.feasible[0].test(7, 3));
  EXPECT_FALSE(back.feasible[1].any());
  std::string bytes = encode_labels(two_points());
  bytes[40] ^= 1;
  test::write_text(dir / "bad.xgl", bytes);
  try {
    read_labels((dir / "bad.xgl").string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_TRUE(test::contains(e.what(), "bad.xgl")) << e.what();
  }
}

TEST(LabelFile, PointsOutsideTheSceneAreRefusedNamingTheFile) {
  // Intact (its checksum matches) but not this scene's: point 1 is at u = 99.
  const LabelFile l = two_points();
  EXPECT_NO_THROW(check_label_points(l, 100, 10, "a.xgl"));
  try {
    check_label_points(l, 64, 64, "scene-000003/labels-jaw.xgl");
    FAIL();
  } catch (const Error& e) {
    EXPECT_TRUE(test::contains(e.what(),
                               "scene-000003/labels-jaw.xgl' point 1 at (99, 0) lies "
                               "outside the 64 x 64 scene"))
        << e.what();
  }
  LabelFile negative = two_points();
  negative.points[0].v = -2;
  EXPECT_THROW(check_label_points(negative, 100, 10, "a.xgl"), Error);
}

}  // namespace xg
