#include "viz/grasp_overlay.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>

#include "core/common/error.h"
#include "viz/dataset_sheet.h"

namespace xg::viz {

cv::Mat heat_colours(const cv::Mat& heat, const cv::Mat& under, double alpha) {
  if (heat.type() != CV_32F || under.type() != CV_8UC3 || heat.size() != under.size())
    fail("heat_colours: need a CV_32F map and a BGR image of the same size");
  cv::Mat h8;
  cv::Mat clamped = cv::max(cv::min(heat, 1.0), 0.0);
  clamped.convertTo(h8, CV_8U, 255);
  cv::Mat colours;
  cv::applyColorMap(h8, colours, cv::COLORMAP_INFERNO);
  cv::Mat out;
  cv::addWeighted(colours, alpha, under, 1 - alpha, 0, out);
  return out;
}

cv::Mat grasp_overlay(const Scene& scene, const Atlas& atlas, const OverlayGrasp& g,
                      const cv::Mat& heatmap, const OverlayOptions& o) {
  atlas.check_resolution(scene.m_per_px, "grasp_overlay");
  if (!heatmap.empty() && (heatmap.type() != CV_32F || heatmap.size() != scene.rgb.size()))
    fail("grasp_overlay: the heatmap must be CV_32F at the scene size (", scene.cols(), " x ",
         scene.rows(), ")");
  if (o.scale < 1 || o.scale > 8) fail("grasp_overlay: scale must be in [1, 8], got ", o.scale);
  if (g.angle_index < 0 || g.angle_index >= kNumAngles || g.width_index < 0 ||
      g.width_index >= kNumWidths)
    fail("grasp_overlay: action (", g.angle_index, ", ", g.width_index, ") is outside 72 x 12");
  cv::Mat left = scene.rgb.clone();
  draw_action(left, atlas, g.angle_index, g.width_index, g.u, g.v);
  std::vector<cv::Mat> panels;
  auto up = [&](const cv::Mat& m) {
    cv::Mat big;
    cv::resize(m, big, {}, o.scale, o.scale, cv::INTER_NEAREST);
    return big;
  };
  panels.push_back(up(left));
  if (!heatmap.empty()) {
    cv::Mat grey, grey3;
    cv::cvtColor(scene.rgb, grey, cv::COLOR_BGR2GRAY);
    cv::cvtColor(grey, grey3, cv::COLOR_GRAY2BGR);
    cv::Mat right = up(heat_colours(heatmap, grey3, 0.6));
    for (const auto& other : o.others)
      cv::drawMarker(right, {other.u * o.scale, other.v * o.scale}, {255, 255, 0},
                     cv::MARKER_TILTED_CROSS, 8, 1);
    cv::drawMarker(right, {g.u * o.scale, g.v * o.scale}, {0, 255, 0}, cv::MARKER_CROSS, 14, 2);
    panels.push_back(right);
  }
  cv::Mat row;
  cv::hconcat(panels, row);
  const int band = o.caption.empty() ? 0 : 24;
  cv::Mat out(row.rows + band, row.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  row.copyTo(out(cv::Rect(0, 0, row.cols, row.rows)));
  if (band)
    cv::putText(out, o.caption, {6, row.rows + 17}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return out;
}

}  // namespace xg::viz
