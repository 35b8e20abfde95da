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

// Tick positions (in axis units: log10 of the value on a log axis) at round values: 1, 2 or 5
// times a power of ten apart, or whole decades on a log axis that spans at least two.
std::vector<double> nice_ticks(double lo, double hi, bool log_axis) {
  std::vector<double> ticks;
  if (log_axis && hi - lo >= 1.0) {
    for (double d = std::ceil(lo); d <= hi + 1e-9; d += 1) ticks.push_back(d);
    return ticks;
  }
  const double raw = (hi - lo) / 4;
  const double mag = std::pow(10, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step)
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  return ticks;
}

// Text that ends inside [0, width): shifted left when it would run off the right edge.
void put_clipped(cv::Mat& img, const std::string& text, cv::Point at, double scale,
                 const cv::Scalar& colour) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
  at.x = std::max(0, std::min(at.x, img.cols - size.width - 2));
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

cv::Mat draw_plot(const std::vector<PlotSeries>& series, const PlotOptions& o, bool lines,
                  const char* fn) {
  if (o.width < 160 || o.height < 120)
    fail(fn, ": the image must be at least 160 x 120, got ", o.width, " x ", o.height);
  auto ty = [&](double y) { return o.log_y ? std::log10(y) : y; };
  auto tx = [&](double x) { return o.log_x ? std::log10(x) : x; };
  auto usable = [&](double x, double y) {
    return std::isfinite(x) && std::isfinite(y) && (!o.log_y || y > 0) && (!o.log_x || x > 0);
  };
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : series) {
    if (s.x.size() != s.y.size())
      fail(fn, ": series '", s.name, "' has ", s.x.size(), " x values and ", s.y.size(),
           " y values");
    for (size_t k = 0; k < s.x.size(); ++k) {
      if (!usable(s.x[k], s.y[k])) continue;
      x0 = std::min(x0, tx(s.x[k]));
      x1 = std::max(x1, tx(s.x[k]));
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
  if (!lines) {  // markers and their labels need room at the ends
    const double xpad = 0.08 * (x1 - x0);
    x0 -= xpad;
    x1 += xpad;
  }

  cv::Mat img(o.height, o.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 70, right = 20, top = 46, bottom = 46;
  const cv::Rect area(left, top, o.width - left - right, o.height - top - bottom);
  auto px = [&](double x) { return area.x + (x - x0) / (x1 - x0) * area.width; };
  auto py = [&](double y) { return area.y + area.height - (y - y0) / (y1 - y0) * area.height; };
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar grid(230, 230, 230), ink(60, 60, 60);
  for (double fx : nice_ticks(x0, x1, o.log_x)) {
    const int X = int(std::lround(px(fx)));
    cv::line(img, {X, area.y}, {X, area.y + area.height}, grid);
    put_clipped(img, tick_label(o.log_x ? std::pow(10, fx) : fx),
                {X - 10, area.y + area.height + 16}, 0.38, ink);
  }
  for (double fy : nice_ticks(y0, y1, o.log_y)) {
    const int Y = int(std::lround(py(fy)));
    cv::line(img, {area.x, Y}, {area.x + area.width, Y}, grid);
    cv::putText(img, tick_label(o.log_y ? std::pow(10, fy) : fy), {4, Y + 4}, font, 0.38, ink, 1,
                cv::LINE_AA);
  }
  cv::rectangle(img, area, cv::Scalar(0, 0, 0));
  cv::putText(img, o.title, {left, 20}, font, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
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
      cv::Point p(int(std::lround(px(tx(s.x[i])))), int(std::lround(py(ty(s.y[i])))));
      if (lines && have_prev) cv::line(img, prev, p, colour, 2, cv::LINE_AA);
      cv::circle(img, p, lines ? 2 : 6, colour, cv::FILLED, cv::LINE_AA);
      if (!lines) {
        cv::circle(img, p, 6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
        int baseline = 0;
        const int w = cv::getTextSize(s.name, font, 0.38, 1, &baseline).width;
        const int lx = p.x + 9 + w < area.x + area.width ? p.x + 9 : p.x - 9 - w;
        cv::putText(img, s.name, {lx, p.y - 8}, font, 0.38, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      }
      prev = p;
      have_prev = true;
    }
    if (!lines) continue;  // markers carry their names: no legend
    const int ly = area.y + 16 + int(k) * 16;
    cv::line(img, {area.x + area.width - 120, ly - 4}, {area.x + area.width - 100, ly - 4}, colour,
             2);
    cv::putText(img, s.name, {area.x + area.width - 95, ly}, font, 0.4, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  return img;
}

}  // namespace

cv::Mat line_plot(const std::vector<PlotSeries>& series, const PlotOptions& options) {
  return draw_plot(series, options, true, "line_plot");
}

cv::Mat scatter_plot(const std::vector<PlotSeries>& series, const PlotOptions& options) {
  return draw_plot(series, options, false, "scatter_plot");
}

cv::Mat bar_chart(const std::vector<BarSeries>& series, const BarChartOptions& o) {
  if (o.width < 200 || o.height < 150)
    fail("bar_chart: the image must be at least 200 x 150, got ", o.width, " x ", o.height);
  if (o.groups.empty()) fail("bar_chart: no groups (bars need at least one group name)");
  if (series.empty()) fail("bar_chart: no series");
  double y1 = o.y_max, y0 = 0;
  bool auto_max = !std::isfinite(y1);
  if (auto_max) y1 = 0;
  for (const auto& s : series) {
    if (s.values.size() != o.groups.size())
      fail("bar_chart: series '", s.name, "' has ", s.values.size(), " values for ",
           o.groups.size(), " groups");
    for (double v : s.values) {
      if (std::isnan(v)) continue;
      if (!std::isfinite(v)) fail("bar_chart: series '", s.name, "' has an infinite value");
      if (auto_max) y1 = std::max(y1, v * 1.1);
      y0 = std::min(y0, v);
    }
  }
  if (y1 - y0 < 1e-12) y1 = y0 + 1;
  cv::Mat img(o.height, o.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 60, right = 16, top = 34 + 16 * int((series.size() + 2) / 3), bottom = 56;
  const cv::Rect area(left, top, o.width - left - right, o.height - top - bottom);
  if (area.height < 40)
    fail("bar_chart: ", series.size(), " series leave no room in ", o.height, " px");
  auto py = [&](double y) { return area.y + area.height - (y - y0) / (y1 - y0) * area.height; };
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  for (int t = 0; t <= 4; ++t) {
    const double fy = y0 + (y1 - y0) * t / 4;
    const int Y = int(std::lround(py(fy)));
    cv::line(img, {area.x, Y}, {area.x + area.width, Y}, cv::Scalar(230, 230, 230));
    cv::putText(img, tick_label(fy), {4, Y + 4}, font, 0.38, cv::Scalar(60, 60, 60), 1,
                cv::LINE_AA);
  }
  const double group_w = double(area.width) / double(o.groups.size());
  const double bar_w = group_w * 0.8 / double(series.size());
  for (size_t g = 0; g < o.groups.size(); ++g) {
    const double gx = area.x + group_w * double(g) + group_w * 0.1;
    for (size_t k = 0; k < series.size(); ++k) {
      const double v = series[k].values[g];
      if (std::isnan(v)) continue;
      const cv::Scalar colour = kColours[k % (sizeof kColours / sizeof kColours[0])];
      const int xa = int(std::lround(gx + bar_w * double(k))),
                xb = int(std::lround(gx + bar_w * double(k + 1))) - 1;
      const int ya = int(std::lround(py(std::max(v, 0.0)))),
                yb = int(std::lround(py(std::min(v, 0.0))));
      cv::rectangle(img, cv::Point(xa, ya), cv::Point(std::max(xa, xb), std::max(ya, yb)), colour,
                    cv::FILLED);
      if (o.value_labels && bar_w >= 14)
        cv::putText(img, tick_label(v), {xa, ya - 3}, font, 0.3, cv::Scalar(30, 30, 30), 1,
                    cv::LINE_AA);
    }
    const std::string& name = o.groups[g];
    int baseline = 0;
    const cv::Size ts = cv::getTextSize(name, font, 0.38, 1, &baseline);
    cv::putText(img, name,
                {int(std::lround(gx + group_w * 0.4)) - ts.width / 2, area.y + area.height + 16},
                font, 0.38, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::rectangle(img, area, cv::Scalar(0, 0, 0));
  cv::putText(img, o.title, {left, 22}, font, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, o.y_label, {4, top - 8}, font, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (size_t k = 0; k < series.size(); ++k) {
    const cv::Scalar colour = kColours[k % (sizeof kColours / sizeof kColours[0])];
    const int lx = left + int(k % 3) * ((o.width - left) / 3), ly = 40 + 16 * int(k / 3);
    cv::rectangle(img, cv::Rect(lx, ly - 9, 12, 10), colour, cv::FILLED);
    cv::putText(img, series[k].name, {lx + 16, ly}, font, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  return img;
}

cv::Mat text_panel(const std::vector<std::string>& lines, int width, int height) {
  if (width < 40 || height < 20)
    fail("text_panel: the panel must be at least 40 x 20, got ", width, " x ", height);
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  int y = 20;
  for (const std::string& line : lines) {
    if (y > height - 4) break;
    cv::putText(img, line, {8, y}, cv::FONT_HERSHEY_PLAIN, 1.0, cv::Scalar(20, 20, 20), 1,
                cv::LINE_AA);
    y += 18;
  }
  return img;
}

cv::Mat add_caption(const cv::Mat& image, const std::vector<std::string>& lines) {
  if (image.empty()) fail("add_caption: the image is empty (0 x 0)");
  if (image.type() != CV_8UC3)
    fail("add_caption: the image must be 8-bit BGR, got type ", image.type());
  cv::Mat out(image.rows + 22 * int(lines.size()) + (lines.empty() ? 0 : 4), image.cols, CV_8UC3,
              cv::Scalar(255, 255, 255));
  image.copyTo(out(cv::Rect(0, 0, image.cols, image.rows)));
  for (size_t k = 0; k < lines.size(); ++k)
    cv::putText(out, lines[k], {6, image.rows + 17 + 22 * int(k)}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return out;
}

}  // namespace xg::viz
