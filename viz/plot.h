#pragma once
// Line plots (loss curves, success rates) drawn with OpenCV: axes with ticks, one colour per
// series, a legend. Non-finite values are skipped.
#include <opencv2/core.hpp>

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
};

// BGR image of the series. Throws xg::Error when a series has x and y of different lengths or
// the size is below 160 x 120.
cv::Mat line_plot(const std::vector<PlotSeries>& series, const PlotOptions& options);

}  // namespace xg::viz
