#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/gripper/spec_gripper.h"
#include "tests/core/gripper/grippers.h"
#include "viz/grasp_overlay.h"
#include "viz/plot.h"

namespace xg::viz {

namespace {

int count_colour(const cv::Mat& img, cv::Vec3b c, int tol = 40) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      n +=
          std::abs(p[0] - c[0]) < tol && std::abs(p[1] - c[1]) < tol && std::abs(p[2] - c[2]) < tol;
    }
  return n;
}

}  // namespace

TEST(Plot, DrawsEachSeriesInItsColourAndRejectsBadInput) {
  PlotSeries rising{"rising", {0, 1, 2, 3}, {0, 1, 2, 3}};
  PlotSeries flat{"flat", {0, 3}, {1.5, 1.5}};
  cv::Mat img = line_plot({rising, flat}, {"losses", "epoch", "loss"});
  ASSERT_EQ(img.size(), cv::Size(640, 400));
  EXPECT_GT(count_colour(img, {180, 119, 31}), 200);  // first series colour
  EXPECT_GT(count_colour(img, {14, 127, 255}), 200);  // second
  // The rising series goes from the lower left to the upper right of the plot area.
  std::vector<cv::Point> blue;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 70; x < img.cols - 140; ++x)
      if (count_colour(img(cv::Rect(x, y, 1, 1)), {180, 119, 31}, 20)) blue.push_back({x, y});
  ASSERT_FALSE(blue.empty());
  auto left = *std::min_element(blue.begin(), blue.end(),
                                [](cv::Point a, cv::Point b) { return a.x < b.x; });
  auto right = *std::max_element(blue.begin(), blue.end(),
                                 [](cv::Point a, cv::Point b) { return a.x < b.x; });
  EXPECT_GT(left.y, right.y + 100);
  PlotSeries bad{"bad", {0, 1}, {1}};
  EXPECT_THROW(line_plot({bad}, {}), Error);
  PlotOptions tiny;
  tiny.width = 50;
  EXPECT_THROW(line_plot({rising}, tiny), Error);
  // NaN values and a log axis with zeros are skipped, not drawn.
  PlotOptions log;
  log.log_y = true;
  EXPECT_NO_THROW(line_plot({{"gaps", {0, 1, 2}, {0, std::nan(""), 10}}}, log));
}

TEST(GraspOverlay, MarksTheActionAtThePointAndChecksItsInputs) {
  Atlas atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  Scene s;
  s.rgb = cv::Mat(224, 224, CV_8UC3, cv::Scalar(120, 120, 120));
  s.height = cv::Mat(224, 224, CV_32F, cv::Scalar(0));
  s.valid = cv::Mat(224, 224, CV_8U, cv::Scalar(255));
  cv::Mat heat(224, 224, CV_32F, cv::Scalar(0));
  heat.at<float>(100, 90) = 1;
  OverlayOptions o;
  o.caption = "test";
  cv::Mat img = grasp_overlay(s, atlas, {90, 100, 0, 11}, heat, o);
  EXPECT_EQ(img.cols, 2 * 224 * 2);
  EXPECT_EQ(img.rows, 224 * 2 + 24);
  // θ = 0, widest: the pads (red) sit left and right of the point, 28 px = 42 mm away.
  auto at = [&](int u, int v) { return img.at<cv::Vec3b>(v * 2, u * 2); };
  EXPECT_EQ(at(90 + 30, 100), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(at(90 - 30, 100), cv::Vec3b(0, 0, 255));
  EXPECT_NE(at(90, 100 + 40), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(at(5, 5), cv::Vec3b(120, 120, 120));
  EXPECT_THROW(grasp_overlay(s, atlas, {90, 100, 72, 0}, heat), Error);
  EXPECT_THROW(grasp_overlay(s, atlas, {90, 100, 0, 0}, cv::Mat(10, 10, CV_32F)), Error);
  s.m_per_px = 0.002;
  EXPECT_THROW(grasp_overlay(s, atlas, {90, 100, 0, 0}, heat), Error);
  // Without a heatmap: one panel.
  s.m_per_px = atlas.m_per_px();
  EXPECT_EQ(grasp_overlay(s, atlas, {90, 100, 0, 0}, cv::Mat()).cols, 224 * 2);
}

}  // namespace xg::viz
