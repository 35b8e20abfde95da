#include "viz/atlas_sheet.h"

#include <gtest/gtest.h>

#include "core/common/error.h"
#include "core/gripper/spec_gripper.h"
#include "tests/core/gripper/grippers.h"

namespace xg {

TEST(AtlasSheet, OneTilePerActionWithColoursWhereTheBitmapsAre) {
  Atlas a = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  viz::AtlasSheetOptions o;
  o.tile_px = 32;
  o.labels = false;
  cv::Mat sheet = viz::atlas_sheet(a, o);
  EXPECT_EQ(sheet.cols, 12 * 34 + 2);
  EXPECT_EQ(sheet.rows, 72 * 34 + 2);
  cv::Mat one = viz::action_image(a, 0, 11);
  int red = 0, blue = 0, magenta = 0;
  for (int y = 0; y < one.rows; ++y)
    for (int x = 0; x < one.cols; ++x) {
      cv::Vec3b p = one.at<cv::Vec3b>(y, x);
      bool m = a.mask(0, 11).get(x, y), q = a.path(0, 11).get(x, y);
      if (p == cv::Vec3b(0, 0, 230)) ++red;
      if (p == cv::Vec3b(230, 120, 0)) ++blue;
      if (p == cv::Vec3b(200, 0, 200)) ++magenta;
      if (m && q) {
        ASSERT_EQ(p, cv::Vec3b(200, 0, 200));
      }
      if (!m && q) {
        ASSERT_EQ(p, cv::Vec3b(230, 120, 0));
      }
    }
  EXPECT_EQ(red, 0);  // the mask always lies inside the path
  EXPECT_EQ(magenta, a.mask(0, 11).count());
  EXPECT_EQ(blue, a.path(0, 11).count() - a.mask(0, 11).count());
  o.tile_px = 2;
  EXPECT_THROW(viz::atlas_sheet(a, o), Error);
}

}  // namespace xg
