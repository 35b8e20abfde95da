// Heatmaps with colour bars, finger footprints, AWP score maps, bar charts and scatter plots:
// pixel truths that follow from the geometry, error paths, and golden images.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "core/common/error.h"
#include "core/gripper/spec_gripper.h"
#include "tests/core/gripper/grippers.h"
#include "tests/viz/golden.h"
#include "viz/atlas_sheet.h"
#include "viz/footprint.h"
#include "viz/grasp_overlay.h"
#include "viz/heatmap.h"
#include "viz/plot.h"
#include "viz/score_map.h"

namespace xg::viz {

namespace {

Scene grey_scene(int n = 96) {
  Scene s;
  s.rgb = cv::Mat(n, n, CV_8UC3, cv::Scalar(120, 120, 120));
  s.height = cv::Mat(n, n, CV_32F, cv::Scalar(0));
  s.valid = cv::Mat(n, n, CV_8U, cv::Scalar(255));
  // A box in the middle, so that the goldens show something to grasp.
  cv::rectangle(s.rgb, cv::Rect(n / 2 - 8, n / 2 - 14, 16, 28), cv::Scalar(60, 160, 220),
                cv::FILLED);
  return s;
}

GripperSpec four_finger() {
  GripperSpec s = test::parallel_jaw(10, 70, 12, 8);
  s.name = "test-4f";
  for (double side : {1.0, -1.0}) {
    FingerSpec f;
    f.root_mm = {0, side * 35};
    f.pad_polygon_mm = rectangle_pad(12, 8);
    s.fingers.push_back(f);
  }
  return s;
}

int count_near(const cv::Mat& img, cv::Vec3b c, int tol = 30) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      n +=
          std::abs(p[0] - c[0]) < tol && std::abs(p[1] - c[1]) < tol && std::abs(p[2] - c[2]) < tol;
    }
  return n;
}

}  // namespace

TEST(Heatmap, BlendsTheColourMapAndDrawsAColourBar) {
  Scene s = grey_scene();
  cv::Mat heat(96, 96, CV_32F);
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 96; ++x) heat.at<float>(y, x) = float(x) / 95.0f;
  heat.at<float>(10, 90) = std::nanf("");
  HeatmapOptions o;
  o.title = "GPP heatmap";
  o.label = "score";
  cv::Mat img = heatmap_overlay(heat, s.rgb, o);
  const int band = 26;
  ASSERT_EQ(img.rows, band + 96 * 2);
  ASSERT_EQ(img.cols, 96 * 2 + 72);
  // At value 1 the pixel is 0.6 inferno(1) + 0.4 grey(120).
  const cv::Vec3b top = inferno(1.0);
  const cv::Vec3b p = img.at<cv::Vec3b>(band + 2 * 2, 2 * 95);
  for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(p[ch], 0.6 * top[ch] + 0.4 * 120, 2) << ch;
  // The NaN pixel shows the scene under it.
  EXPECT_EQ(img.at<cv::Vec3b>(band + 2 * 10, 2 * 90), cv::Vec3b(120, 120, 120));
  // The colour bar runs from inferno(1) at the top to inferno(0) at the bottom.
  const int bar_x = 96 * 2 + 8 + 7;
  EXPECT_LT(cv::norm(img.at<cv::Vec3b>(band + 23, bar_x), inferno(1.0)), 20);
  EXPECT_LT(cv::norm(img.at<cv::Vec3b>(band + 96 * 2 - 12, bar_x), inferno(0.0)), 20);
  test::expect_golden(img, "heatmap_overlay");
  // Auto range maps the map's own extremes to the ends.
  o.auto_range = true;
  cv::Mat scaled = heat * 0.5;
  cv::Mat auto_img = heatmap_overlay(scaled, s.rgb, o);
  EXPECT_LT(cv::norm(auto_img.at<cv::Vec3b>(band + 4, 2 * 95), img.at<cv::Vec3b>(band + 4, 2 * 95)),
            3);
}

TEST(Heatmap, RejectsBadInput) {
  Scene s = grey_scene();
  EXPECT_THROW(heatmap_overlay(cv::Mat(), s.rgb, {}), Error);
  EXPECT_THROW(heatmap_overlay(cv::Mat(96, 96, CV_8U), s.rgb, {}), Error);
  EXPECT_THROW(heatmap_overlay(cv::Mat(50, 96, CV_32F, 0.f), s.rgb, {}), Error);
  HeatmapOptions bad;
  bad.lo = 1;
  bad.hi = 1;
  EXPECT_THROW(heatmap_overlay(cv::Mat(96, 96, CV_32F, 0.f), s.rgb, bad), Error);
  HeatmapOptions all_nan;
  all_nan.auto_range = true;
  try {
    heatmap_overlay(cv::Mat(8, 8, CV_32F, std::nanf("")), cv::Mat(), all_nan);
    FAIL() << "an all-NaN map with auto range must throw";
  } catch (const Error& e) {
    EXPECT_TRUE(test::contains(e.what(), "heatmap_overlay")) << e.what();
    EXPECT_TRUE(test::contains(e.what(), "no finite value")) << e.what();
  }
  EXPECT_THROW(colour_bar(10, 0, 1, ""), Error);
}

TEST(Footprint, FingerTipsPartitionTheMaskAndCloseInwards) {
  for (const GripperSpec& spec :
       {test::parallel_jaw(6, 84), test::asymmetric_3f(), four_finger()}) {
    Atlas atlas = Atlas::compute(SpecGripper(spec));
    const int c = (atlas.size() - 1) / 2;
    for (int i : {0, 13, 40}) {
      Bitmap all(atlas.size(), atlas.size());
      for (int k = 0; k < atlas.finger_count(); ++k) {
        const Bitmap tip = finger_tip(atlas, k, i, 11);
        EXPECT_GT(tip.count(), 0) << spec.name << " finger " << k;
        all |= tip;
        // Fully closed, each fingertip is nearer the grasp point than wide open (except the test
        // gripper's rotary finger, which swings outwards on its arc by design).
        if (spec.name == "test-3f" && k == 1) continue;
        const cv::Point2d open = bitmap_centroid(tip),
                          shut = bitmap_centroid(finger_tip(atlas, k, i, 0));
        EXPECT_LT(cv::norm(shut - cv::Point2d(c, c)), cv::norm(open - cv::Point2d(c, c)) - 2)
            << spec.name << " finger " << k << " angle " << i;
      }
      EXPECT_EQ(all, atlas.mask(i, 11)) << spec.name;
    }
  }
  EXPECT_EQ(bitmap_centroid(Bitmap(5, 5)), cv::Point2d(-1, -1));
}

TEST(Footprint, DrawsEveryFingerInItsColour) {
  Scene s = grey_scene();
  const cv::Vec3b red(0, 0, 230), orange(0, 150, 255), magenta(200, 0, 200), teal(0, 190, 190);
  struct Case {
    GripperSpec spec;
    int fingers;
  };
  for (const Case& k : {Case{test::parallel_jaw(6, 84), 2}, Case{test::asymmetric_3f(), 3},
                        Case{four_finger(), 4}}) {
    Atlas atlas = Atlas::compute(SpecGripper(k.spec));
    FootprintOptions o;
    o.sweep = false;
    cv::Mat img = grasp_footprints(s, atlas, {48, 48, 0, 11}, o);
    ASSERT_EQ(img.size(), cv::Size(96 * 3, 96 * 3));
    const cv::Vec3b colours[] = {red, orange, magenta, teal};
    for (int f = 0; f < 4; ++f) {
      // A fill blended at 0.55 over grey or the box; outlines in the pure colour.
      const int n = count_near(img, colours[f], 12);
      if (f < k.fingers)
        EXPECT_GT(n, 20) << k.spec.name << " finger " << f;
      else
        EXPECT_EQ(n, 0) << k.spec.name << " finger " << f;
    }
  }
  Atlas three = Atlas::compute(SpecGripper(test::asymmetric_3f()));
  FootprintOptions o;
  o.caption = "test-3f  angle 65 deg  width 11";
  test::expect_golden(grasp_footprints(s, three, {48, 48, 13, 11}, o), "footprints_3f");
  FootprintOptions crop;
  crop.crop_px = 40;
  EXPECT_EQ(grasp_footprints(s, three, {5, 5, 0, 11}, crop).size(), cv::Size(120, 120));
  EXPECT_THROW(grasp_footprints(s, three, {96, 5, 0, 0}), Error);
  EXPECT_THROW(grasp_footprints(s, three, {5, 5, 0, 12}), Error);
  FootprintOptions big;
  big.scale = 9;
  EXPECT_THROW(grasp_footprints(s, three, {5, 5, 0, 0}, big), Error);
  s.m_per_px = 0.002;
  EXPECT_THROW(grasp_footprints(s, three, {5, 5, 0, 0}), Error);
}

TEST(ScoreMap, PlacesEachActionInItsCellAndMarksTheChoice) {
  cv::Mat scores(72, 12, CV_32F);
  for (int i = 0; i < 72; ++i)
    for (int j = 0; j < 12; ++j) scores.at<float>(i, j) = float(std::abs(i - 20) + std::abs(j - 5));
  cv::Mat feasible(72, 12, CV_8U, cv::Scalar(0));
  feasible.at<uint8_t>(20, 5) = feasible.at<uint8_t>(21, 5) = 1;
  ScoreMapOptions o;
  o.title = "AWP distance to prototype";
  o.label = "distance";
  o.low_is_good = true;
  o.chosen_angle = 20;
  o.chosen_width = 5;
  o.feasible = feasible;
  cv::Mat img = score_map(scores, o);
  // Cell (i, j) sits at x = 64 + 8 i, y = 34 + 16 (11 - j); the best (lowest) is brightest.
  auto centre = [](int i, int j) { return cv::Point(64 + 8 * i + 1, 34 + 16 * (11 - j) + 2); };
  const cv::Vec3b best = img.at<cv::Vec3b>(centre(20, 5)), worst = img.at<cv::Vec3b>(centre(71, 0));
  EXPECT_LT(cv::norm(best, inferno(1.0)), 10);
  EXPECT_LT(cv::norm(worst, inferno(0.0)), 10);
  // Feasible cells carry a white dot; the chosen one a green outline.
  EXPECT_EQ(img.at<cv::Vec3b>(34 + 16 * 6 + 8, 64 + 8 * 21 + 4), cv::Vec3b(255, 255, 255));
  EXPECT_NE(img.at<cv::Vec3b>(34 + 16 * 6 + 8, 64 + 8 * 22 + 4), cv::Vec3b(255, 255, 255));
  EXPECT_GT(count_near(img, cv::Vec3b(0, 220, 0), 10), 40);
  test::expect_golden(img, "score_map");

  scores.at<float>(3, 4) = std::nanf("");
  try {
    score_map(scores, o);
    FAIL() << "a NaN score must throw";
  } catch (const Error& e) {
    EXPECT_TRUE(test::contains(e.what(), "action (3, 4)")) << e.what();
  }
  EXPECT_THROW(score_map(cv::Mat(72, 11, CV_32F, 0.f)), Error);
  EXPECT_THROW(score_map(cv::Mat()), Error);
  ScoreMapOptions wrong;
  wrong.feasible = cv::Mat(10, 12, CV_8U, cv::Scalar(0));
  EXPECT_THROW(score_map(cv::Mat(72, 12, CV_32F, 0.f), wrong), Error);
}

TEST(BarChart, BarHeightsFollowTheValues) {
  BarChartOptions o;
  o.title = "success by gripper";
  o.y_label = "success %";
  o.groups = {"wsg50", "robotiq_3f", "dh3"};
  o.y_max = 100;
  cv::Mat img = bar_chart({{"xgrasp", {100, 50, 25}}, {"baseline", {40, NAN, 80}}}, o);
  ASSERT_EQ(img.size(), cv::Size(720, 400));
  // Measure each first-series bar: the run of its colour in the middle of the bar.
  const cv::Vec3b blue(180, 119, 31);
  auto bar_height = [&](int group) {
    const double group_w = (720 - 60 - 16) / 3.0, bar_w = group_w * 0.8 / 2;
    const int x = int(60 + group_w * group + group_w * 0.1 + bar_w / 2);
    int n = 0;
    for (int y = 0; y < img.rows; ++y) n += img.at<cv::Vec3b>(y, x) == blue;
    return n;
  };
  const int h100 = bar_height(0), h50 = bar_height(1), h25 = bar_height(2);
  EXPECT_GT(h100, 200);
  EXPECT_NEAR(double(h50) / h100, 0.5, 0.03);
  EXPECT_NEAR(double(h25) / h100, 0.25, 0.03);
  test::expect_golden(img, "bar_chart");
  EXPECT_THROW(bar_chart({{"short", {1, 2}}}, o), Error);
  EXPECT_THROW(bar_chart({}, o), Error);
  EXPECT_THROW(bar_chart({{"inf", {1, INFINITY, 2}}}, o), Error);
  BarChartOptions none;
  EXPECT_THROW(bar_chart({{"x", {}}}, none), Error);
}

TEST(ScatterPlot, MarksEachMethodWhereItsNumbersAre) {
  PlotOptions o;
  o.title = "success rate vs time";
  o.x_label = "time (ms, log)";
  o.y_label = "success %";
  o.log_x = true;
  cv::Mat img = scatter_plot(
      {{"xgrasp", {11}, {56}}, {"analytic", {4000}, {95}}, {"gr-convnet", {3}, {30}}}, o);
  ASSERT_EQ(img.size(), cv::Size(640, 400));
  // On a log axis the 11 ms point sits between 3 ms and 4000 ms at the log-proportional place.
  auto centroid_of = [&](cv::Vec3b c) {
    double sx = 0, sy = 0;
    int n = 0;
    for (int y = 46; y < 400 - 46; ++y)
      for (int x = 70; x < 640 - 20; ++x)
        if (img.at<cv::Vec3b>(y, x) == c) sx += x, sy += y, ++n;
    return n ? cv::Point2d(sx / n, sy / n) : cv::Point2d(-1, -1);
  };
  const cv::Point2d a = centroid_of({180, 119, 31}), b = centroid_of({14, 127, 255}),
                    g = centroid_of({44, 160, 44});
  ASSERT_GT(a.x, 0);
  ASSERT_GT(b.x, 0);
  ASSERT_GT(g.x, 0);
  const double t = (std::log10(11) - std::log10(3)) / (std::log10(4000) - std::log10(3));
  EXPECT_NEAR((a.x - g.x) / (b.x - g.x), t, 0.03);
  EXPECT_LT(b.y, a.y);  // higher success is higher up
  EXPECT_LT(a.y, g.y);
  test::expect_golden(img, "scatter_plot");
}

// The older pictures against their goldens too: loss curves, the mask/path overlay with the
// heatmap, and an atlas contact sheet.
TEST(Goldens, LinePlotOverlayAndAtlasSheet) {
  PlotOptions o;
  o.title = "training losses";
  o.x_label = "epoch";
  o.y_label = "loss";
  test::expect_golden(line_plot({{"gpp_train", {1, 2, 3, 4}, {0.07, 0.036, 0.031, 0.028}},
                                 {"gpp_val", {1, 2, 3, 4}, {0.069, 0.073, 0.094, 0.081}}},
                                o),
                      "line_plot");
  Scene s = grey_scene();
  Atlas three = Atlas::compute(SpecGripper(test::asymmetric_3f()));
  cv::Mat heat(96, 96, CV_32F, cv::Scalar(0));
  cv::circle(heat, {48, 48}, 10, cv::Scalar(1), cv::FILLED);
  OverlayOptions oo;
  oo.caption = "test-3f";
  oo.others = {{30, 60, 0, 0}};
  test::expect_golden(grasp_overlay(s, three, {48, 48, 13, 8}, heat, oo), "grasp_overlay");
  AtlasSheetOptions so;
  so.angle_stride = 18;
  so.tile_px = 48;
  test::expect_golden(atlas_sheet(three, so), "atlas_sheet");
}

}  // namespace xg::viz
