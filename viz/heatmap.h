#pragma once
// Heatmap pictures: a scalar map (the GPP heatmap, a quality map) over the scene in a colour map,
// with a colour bar that gives the values, and the colour bar on its own.
#include <opencv2/core.hpp>

#include <string>

namespace xg::viz {

struct HeatmapOptions {
  double alpha = 0.6;       // weight of the colour map over the (greyed) scene, in [0, 1]
  int scale = 2;            // output pixels per map pixel, in [1, 8]
  double lo = 0, hi = 1;    // values mapped to the ends of the colour map (clamped outside)
  bool auto_range = false;  // use the map's finite min and max instead of lo and hi
  bool grey_under = true;   // grey the scene under the map so that the colours read as values
  std::string title;        // drawn above the image (empty: no title band)
  std::string label;        // the colour bar's caption, e.g. "GPP score"
  bool colour_bar = true;
};

// BGR image: `under` (BGR, same size as `heat`, or empty for the map alone) with `heat` (CV_32F)
// blended over it in the inferno colour map, scaled by `scale`, with the colour bar (ticks at
// lo, mid, hi) on the right. Non-finite map values are drawn transparent. Throws xg::Error on an
// empty or non-CV_32F map, a size mismatch, lo >= hi, or options out of range.
cv::Mat heatmap_overlay(const cv::Mat& heat, const cv::Mat& under, const HeatmapOptions& options);

// A vertical colour bar `height` pixels tall (BGR, 72 px wide): the colour map's bright end at
// the top, labelled `hi` (or `lo` when `reversed`, for maps where low values are drawn bright),
// with ticks and `label` above it.
cv::Mat colour_bar(int height, double lo, double hi, const std::string& label,
                   bool reversed = false);

// The colour of value t in [0, 1] (clamped) in the inferno colour map (BGR).
cv::Vec3b inferno(double t);

}  // namespace xg::viz
