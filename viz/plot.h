#pragma once
// Line plots (loss curves, success rates) drawn with OpenCV: axes with ticks, one colour per
// series, a legend. Non-finite values are skipped.
#include <opencv2/core.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace xg::viz {

struct PlotSeries {
  std::string name;
  std::vector<double> x, y;  // same length
};

struct PlotOptions {
  std::string title, x_label, y_label;
  int width = 640, height = 400;  // pixels
  bool log_y = false;             // logarithmic y axis (values <= 0 are skipped)
  bool log_x = false;             // logarithmic x axis (values <= 0 are skipped)
};

// BGR image of the series. Throws xg::Error when a series has x and y of different lengths or
// the size is below 160 x 120.
cv::Mat line_plot(const std::vector<PlotSeries>& series, const PlotOptions& options);

// The same axes with each series as markers, each marker labelled with its series' name (the
// paper's Fig. 7: success rate against time, one point per method). Same errors as line_plot.
cv::Mat scatter_plot(const std::vector<PlotSeries>& series, const PlotOptions& options);

struct BarSeries {
  std::string name;            // legend entry (a method)
  std::vector<double> values;  // one per group; NaN leaves the bar out
};

struct BarChartOptions {
  std::string title, y_label;
  std::vector<std::string> groups;  // x-axis groups (e.g. grippers)
  int width = 720, height = 400;    // pixels
  double y_max = NAN;               // top of the axis; NaN: 10 % above the largest value
  bool value_labels = true;         // the value above each bar, where it fits
};

// Grouped bars: per group one bar per series, a legend above. Throws xg::Error when a series has
// not one value per group, a value is infinite, there are no groups or series, or the image is
// below 200 x 150.
cv::Mat bar_chart(const std::vector<BarSeries>& series, const BarChartOptions& options);

// A white panel `width` x `height` with `lines` of text from the top left (monospace-like, 18 px
// per line); lines that do not fit are cut. For help screens and captions next to images.
// Throws xg::Error when the size is below 40 x 20.
cv::Mat text_panel(const std::vector<std::string>& lines, int width, int height);

// `image` (BGR) with a white band of `lines` of text under it (22 px per line). Throws
// xg::Error on an empty or non-BGR image.
cv::Mat add_caption(const cv::Mat& image, const std::vector<std::string>& lines);

}  // namespace xg::viz
