#pragma once
// The ground truth of real camera frames, in the depth image's pixels, for the frame-to-scene
// pipeline (core/scene/from_camera.h: camera data → canonical Scene, included here for the
// callers that reach it through this header).
#include <opencv2/core.hpp>

#include "core/scene/from_camera.h"

namespace xg {

// ---- Ground truth of a real frame, in the depth image's pixels ----------------------------------
// A real-frame folder (docs/design.md "Real cameras") marks its objects with a mask image or with
// an empty capture of the same view (the background). Both give a CV_16U instance label image of
// the depth image's size (0 = no object; labels 1..K, the largest instance first) for
// scene_from_rgbd.

struct FrameLabelOptions {
  // Background: a pixel is object where its depth is more than this much nearer than the
  // background's (both measured; a reading farther than the background is sensor noise at edges,
  // not an object, since objects can only occlude the empty view).
  double min_depth_difference_m = 0.02;
  // ... or where some colour channel differs from the background's by more than this fraction of
  // 255 (both colours given): thin, flat objects that a depth difference cannot tell.
  double min_colour_difference = 0.3;
  // Background depth missing (shadows, dark or shiny spots) is filled from the nearest measured
  // background pixels within this many pixels, so that an object standing in front of a hole is
  // still found by depth; farther from any measurement only the colour decides.
  int fill_background_px = 8;
  // Specks: 8-connected object regions of fewer pixels are dropped, and holes of fewer pixels
  // inside an object are filled (background difference and binary masks alike).
  int min_object_px = 100;
  // Throws xg::Error naming `what` and the bad value.
  void validate(const std::string& what) const;
};

// Labels from an empty capture: `depth` and `background_depth` CV_32F metres (0, NaN = missing),
// `bgr` and `background_bgr` CV_8UC3 (either may be empty: depth alone then decides). Object
// pixels (depth or colour difference, above), specks cleaned, split into instances by 8-connected
// components. A pixel without frame depth is object only by colour. Throws xg::Error naming the
// sizes when the images disagree, or for wrong types.
cv::Mat labels_from_background(const cv::Mat& depth, const cv::Mat& bgr,
                               const cv::Mat& background_depth, const cv::Mat& background_bgr,
                               const FrameLabelOptions& options = {});

// Labels from a mask image: CV_16U with two or more distinct non-zero values is a label image
// (kept as it is); so is an 8-bit grey or colour image with two or more values (colours) other
// than 0 (black) that each cover at least min_object_px pixels: each such value is an instance,
// the largest first, and rarer values (an anti-aliased rim) are dropped. Otherwise (a binary
// mask: one such value) its non-zero pixels are object, specks cleaned, split into instances by
// 8-connected components. An alpha channel is never read. Throws xg::Error for an empty image or
// one of another depth.
cv::Mat labels_from_mask(const cv::Mat& mask, const FrameLabelOptions& options = {});

}  // namespace xg
