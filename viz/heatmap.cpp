#include "viz/heatmap.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/common/error.h"

namespace xg::viz {

namespace {

std::string value_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// The inferno ramp as OpenCV defines it, looked up once.
const cv::Mat& inferno_lut() {
  static const cv::Mat lut = [] {
    cv::Mat ramp(1, 256, CV_8U);
    for (int k = 0; k < 256; ++k) ramp.at<uint8_t>(0, k) = uint8_t(k);
    cv::Mat colours;
    cv::applyColorMap(ramp, colours, cv::COLORMAP_INFERNO);
    return colours;
  }();
  return lut;
}

}  // namespace

cv::Vec3b inferno(double t) {
  if (!std::isfinite(t)) t = 0;
  const int k = std::clamp(int(std::lround(t * 255)), 0, 255);
  return inferno_lut().at<cv::Vec3b>(0, k);
}

cv::Mat colour_bar(int height, double lo, double hi, const std::string& label, bool reversed) {
  if (height < 60) fail("colour_bar: height must be at least 60 px, got ", height);
  if (!(lo < hi)) fail("colour_bar: need lo < hi, got ", lo, " and ", hi);
  const int width = 72, bar_x = 8, bar_w = 14, top = 22, bottom = 10;
  cv::Mat out(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int bar_h = height - top - bottom;
  for (int y = 0; y < bar_h; ++y) {
    const cv::Vec3b c = inferno(1.0 - double(y) / std::max(1, bar_h - 1));
    cv::line(out, {bar_x, top + y}, {bar_x + bar_w - 1, top + y}, cv::Scalar(c[0], c[1], c[2]));
  }
  cv::rectangle(out, cv::Rect(bar_x, top, bar_w, bar_h), cv::Scalar(0, 0, 0));
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  for (int t = 0; t <= 2; ++t) {
    const double v = reversed ? lo + (hi - lo) * t / 2 : hi - (hi - lo) * t / 2;
    const int y = top + (bar_h - 1) * t / 2;
    cv::line(out, {bar_x + bar_w, y}, {bar_x + bar_w + 4, y}, cv::Scalar(0, 0, 0));
    cv::putText(out, value_label(v), {bar_x + bar_w + 6, y + 4}, font, 0.36, cv::Scalar(40, 40, 40),
                1, cv::LINE_AA);
  }
  if (!label.empty())
    cv::putText(out, label, {2, 14}, font, 0.36, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return out;
}

cv::Mat heatmap_overlay(const cv::Mat& heat, const cv::Mat& under, const HeatmapOptions& o) {
  if (heat.empty()) fail("heatmap_overlay: the map is empty (0 x 0)");
  if (heat.type() != CV_32F)
    fail("heatmap_overlay: the map must be CV_32F, got type ", heat.type());
  if (!under.empty() && (under.type() != CV_8UC3 || under.size() != heat.size()))
    fail("heatmap_overlay: the image under the map must be BGR at the map's size (", heat.cols,
         " x ", heat.rows, "), got ", under.cols, " x ", under.rows);
  if (o.scale < 1 || o.scale > 8) fail("heatmap_overlay: scale must be in [1, 8], got ", o.scale);
  if (!(o.alpha >= 0 && o.alpha <= 1))
    fail("heatmap_overlay: alpha must be in [0, 1], got ", o.alpha);
  double lo = o.lo, hi = o.hi;
  if (o.auto_range) {
    lo = INFINITY, hi = -INFINITY;
    for (int y = 0; y < heat.rows; ++y)
      for (int x = 0; x < heat.cols; ++x)
        if (const float v = heat.at<float>(y, x); std::isfinite(v))
          lo = std::min(lo, double(v)), hi = std::max(hi, double(v));
    if (!std::isfinite(lo)) fail("heatmap_overlay: the map has no finite value");
    if (hi - lo < 1e-12) hi = lo + 1;
  }
  if (!(lo < hi)) fail("heatmap_overlay: need lo < hi, got ", lo, " and ", hi);

  cv::Mat base;
  if (under.empty()) {
    base = cv::Mat(heat.size(), CV_8UC3, cv::Scalar(255, 255, 255));
  } else if (o.grey_under) {
    cv::Mat grey;
    cv::cvtColor(under, grey, cv::COLOR_BGR2GRAY);
    cv::cvtColor(grey, base, cv::COLOR_GRAY2BGR);
  } else {
    base = under.clone();
  }
  const double alpha = under.empty() ? 1.0 : o.alpha;
  cv::Mat blended = base.clone();
  for (int y = 0; y < heat.rows; ++y)
    for (int x = 0; x < heat.cols; ++x) {
      const float v = heat.at<float>(y, x);
      if (!std::isfinite(v)) continue;
      const cv::Vec3b c = inferno((v - lo) / (hi - lo));
      cv::Vec3b& p = blended.at<cv::Vec3b>(y, x);
      for (int ch = 0; ch < 3; ++ch)
        p[ch] = cv::saturate_cast<uint8_t>(alpha * c[ch] + (1 - alpha) * p[ch]);
    }
  cv::Mat big;
  cv::resize(blended, big, {}, o.scale, o.scale, cv::INTER_NEAREST);

  const int band = o.title.empty() ? 0 : 26;
  const int bar_h = std::max(60, big.rows);
  const cv::Mat bar = o.colour_bar ? colour_bar(bar_h, lo, hi, o.label) : cv::Mat();
  cv::Mat out(band + std::max(big.rows, bar.rows), big.cols + bar.cols, CV_8UC3,
              cv::Scalar(255, 255, 255));
  big.copyTo(out(cv::Rect(0, band, big.cols, big.rows)));
  if (!bar.empty()) bar.copyTo(out(cv::Rect(big.cols, band, bar.cols, bar.rows)));
  if (band)
    cv::putText(out, o.title, {6, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  return out;
}

}  // namespace xg::viz
