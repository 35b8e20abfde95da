#pragma once
// The picture of a prediction: the scene with the chosen action's fingertip mask (red) and
// closing path (blue) at the grasp point, next to the GPP heatmap over the scene in grey, both
// scaled up for reading, with a caption.
#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "core/gripper/atlas.h"
#include "core/scene/scene.h"

namespace xg::viz {

struct OverlayGrasp {
  int u = 0, v = 0;  // scene pixel
  int angle_index = 0, width_index = 0;
};

struct OverlayOptions {
  int scale = 2;                     // output pixels per scene pixel
  std::string caption;               // drawn under the images
  std::vector<OverlayGrasp> others;  // further candidates, marked as small crosses
};

// BGR image, (2 * cols * scale) x (rows * scale + caption band). `heatmap` is CV_32F in [0, 1]
// at scene size, or empty (the right panel is then left out). Throws xg::Error when the atlas
// resolution differs from the scene's or the heatmap size differs.
cv::Mat grasp_overlay(const Scene& scene, const Atlas& atlas, const OverlayGrasp& grasp,
                      const cv::Mat& heatmap, const OverlayOptions& options = {});

// A CV_32F map in [0, 1] (clamped) as a colour image (inferno-like ramp), blended over `under`
// (BGR, same size) with weight `alpha` for the map.
cv::Mat heat_colours(const cv::Mat& heat, const cv::Mat& under, double alpha);

}  // namespace xg::viz
