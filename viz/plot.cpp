#include "viz/plot.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/common/error.h"

namespace xg::viz {

namespace {

const cv::Scalar kColours[] = {{180, 119, 31}, {14, 127, 255},  {44, 160, 44},
                               {40, 39, 214},  {189, 103, 148}, {75, 86, 140}};

std::string tick_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

cv::Mat line_plot(const std::vector<PlotSeries>& series, const PlotOptions& o) {
  if (o.width < 160 || o.height < 120)
    fail("line_plot: the image must be at least 160 x 120, got ", o.width, " x ", o.height);
  auto ty = [&](double y) { return o.log_y ? std::log10(y) : y; };
  auto usable = [&](double x, double y) {
    return std::isfinite(x) && std::isfinite(y) && (!o.log_y || y > 0);
  };
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : series) {
    if (s.x.size() != s.y.size())
      fail("line_plot: series '", s.name, "' has ", s.x.size(), " x values and ", s.y.size(),
           " y values");
    for (size_t k = 0; k < s.x.size(); ++k) {
      if (!usable(s.x[k], s.y[k])) continue;
      x0 = std::min(x0, s.x[k]);
      x1 = std::max(x1, s.x[k]);
      y0 = std::min(y0, ty(s.y[k]));
      y1 = std::max(y1, ty(s.y[k]));
    }
  }
  if (!(x0 <= x1)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;  // nothing to draw: empty axes
  if (x1 - x0 < 1e-12) x0 -= 0.5, x1 += 0.5;
  if (y1 - y0 < 1e-12) y0 -= 0.5, y1 += 0.5;
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad;
  y1 += pad;

  cv::Mat img(o.height, o.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 70, right = 20, top = 34, bottom = 46;
  const cv::Rect area(left, top, o.width - left - right, o.height - top - bottom);
  auto px = [&](double x) { return area.x + (x - x0) / (x1 - x0) * area.width; };
  auto py = [&](double y) { return area.y + area.height - (y - y0) / (y1 - y0) * area.height; };
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  for (int t = 0; t <= 4; ++t) {
    const double fx = x0 + (x1 - x0) * t / 4, fy = y0 + (y1 - y0) * t / 4;
    const int X = int(std::lround(px(fx))), Y = int(std::lround(py(fy)));
    cv::line(img, {X, area.y}, {X, area.y + area.height}, cv::Scalar(230, 230, 230));
    cv::line(img, {area.x, Y}, {area.x + area.width, Y}, cv::Scalar(230, 230, 230));
    cv::putText(img, tick_label(fx), {X - 14, area.y + area.height + 16}, font, 0.38,
                cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
    cv::putText(img, tick_label(o.log_y ? std::pow(10, fy) : fy), {4, Y + 4}, font, 0.38,
                cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  cv::rectangle(img, area, cv::Scalar(0, 0, 0));
  cv::putText(img, o.title, {left, 22}, font, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, o.x_label, {area.x + area.width / 2 - 20, o.height - 10}, font, 0.45,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, o.y_label, {4, top - 8}, font, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    const cv::Scalar colour = kColours[k % (sizeof kColours / sizeof kColours[0])];
    cv::Point prev;
    bool have_prev = false;
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!usable(s.x[i], s.y[i])) {
        have_prev = false;
        continue;
      }
      cv::Point p(int(std::lround(px(s.x[i]))), int(std::lround(py(ty(s.y[i])))));
      if (have_prev) cv::line(img, prev, p, colour, 2, cv::LINE_AA);
      cv::circle(img, p, 2, colour, cv::FILLED, cv::LINE_AA);
      prev = p;
      have_prev = true;
    }
    const int ly = area.y + 16 + int(k) * 16;
    cv::line(img, {area.x + area.width - 120, ly - 4}, {area.x + area.width - 100, ly - 4}, colour,
             2);
    cv::putText(img, s.name, {area.x + area.width - 95, ly}, font, 0.4, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  return img;
}

}  // namespace xg::viz
