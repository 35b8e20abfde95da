#include "viz/score_map.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>

#include "core/common/error.h"
#include "core/gripper/gripper.h"
#include "viz/heatmap.h"

namespace xg::viz {

cv::Mat score_map(const cv::Mat& scores, const ScoreMapOptions& o) {
  if (scores.type() != CV_32F || scores.rows != kNumAngles || scores.cols != kNumWidths)
    fail("score_map: scores must be CV_32F with 72 rows (angles) x 12 columns (widths), got ",
         scores.rows, " x ", scores.cols);
  if (o.cell_w < 2 || o.cell_h < 2)
    fail("score_map: cells must be at least 2 x 2 px, got ", o.cell_w, " x ", o.cell_h);
  if (!o.feasible.empty() && (o.feasible.type() != CV_8U || o.feasible.rows != kNumAngles ||
                              o.feasible.cols != kNumWidths))
    fail("score_map: the feasibility map must be CV_8U 72 x 12, got ", o.feasible.rows, " x ",
         o.feasible.cols);
  if (!o.widths_mm.empty() && o.widths_mm.size() != size_t(kNumWidths))
    fail("score_map: widths_mm needs 12 values, got ", o.widths_mm.size());
  double lo = INFINITY, hi = -INFINITY;
  for (int i = 0; i < kNumAngles; ++i)
    for (int j = 0; j < kNumWidths; ++j) {
      const float s = scores.at<float>(i, j);
      if (!std::isfinite(s))
        fail("score_map: the score of action (", i, ", ", j, ") is ", s, " (not finite)");
      lo = std::min(lo, double(s));
      hi = std::max(hi, double(s));
    }
  if (hi - lo < 1e-12) hi = lo + 1;

  const int left = 64, top = o.title.empty() ? 12 : 34, bottom = 44;
  const int grid_w = kNumAngles * o.cell_w, grid_h = kNumWidths * o.cell_h;
  const cv::Mat bar = colour_bar(std::max(60, grid_h), lo, hi, o.label, o.low_is_good);
  cv::Mat img(top + std::max(grid_h, bar.rows) + bottom, left + grid_w + 12 + bar.cols, CV_8UC3,
              cv::Scalar(255, 255, 255));
  auto cell = [&](int i, int j) {
    return cv::Rect(left + i * o.cell_w, top + (kNumWidths - 1 - j) * o.cell_h, o.cell_w, o.cell_h);
  };
  for (int i = 0; i < kNumAngles; ++i)
    for (int j = 0; j < kNumWidths; ++j) {
      double t = (scores.at<float>(i, j) - lo) / (hi - lo);
      if (o.low_is_good) t = 1 - t;
      const cv::Vec3b c = inferno(t);
      cv::rectangle(img, cell(i, j), cv::Scalar(c[0], c[1], c[2]), cv::FILLED);
      if (!o.feasible.empty() && o.feasible.at<uint8_t>(i, j)) {
        const cv::Rect r = cell(i, j);
        const cv::Point centre(r.x + r.width / 2, r.y + r.height / 2);
        const int radius = std::max(1, std::min(r.width, r.height) / 3);
        cv::circle(img, centre, radius + 1, cv::Scalar(0, 0, 0), cv::FILLED);
        cv::circle(img, centre, radius, cv::Scalar(255, 255, 255), cv::FILLED);
      }
    }
  cv::rectangle(img, cv::Rect(left - 1, top - 1, grid_w + 2, grid_h + 2), cv::Scalar(0, 0, 0));
  if (o.chosen_angle >= 0 && o.chosen_width >= 0 && o.chosen_angle < kNumAngles &&
      o.chosen_width < kNumWidths) {
    const cv::Rect r = cell(o.chosen_angle, o.chosen_width);
    cv::rectangle(img, cv::Rect(r.x - 2, r.y - 2, r.width + 4, r.height + 4), cv::Scalar(0, 220, 0),
                  2);
  }
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar ink(40, 40, 40);
  for (int deg = 0; deg <= 360; deg += 45) {
    const int x = left + int(std::lround(deg / kAngleStepDeg * o.cell_w));
    cv::line(img, {x, top + grid_h}, {x, top + grid_h + 4}, ink);
    cv::putText(img, std::to_string(deg), {x - 9, top + grid_h + 17}, font, 0.36, ink, 1,
                cv::LINE_AA);
  }
  cv::putText(img, "angle (deg)", {left + grid_w / 2 - 36, top + grid_h + 36}, font, 0.42,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (int j = 0; j < kNumWidths; j += (o.cell_h >= 12 ? 1 : 3)) {
    const cv::Rect r = cell(0, j);
    char buf[32];
    if (o.widths_mm.empty())
      std::snprintf(buf, sizeof buf, "j=%d", j);
    else
      std::snprintf(buf, sizeof buf, "%.0f mm", o.widths_mm[size_t(j)]);
    cv::putText(img, buf, {4, r.y + r.height / 2 + 4}, font, 0.34, ink, 1, cv::LINE_AA);
  }
  bar.copyTo(img(cv::Rect(left + grid_w + 12, top, bar.cols, bar.rows)));
  if (!o.title.empty())
    cv::putText(img, o.title, {left, 22}, font, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return img;
}

}  // namespace xg::viz
