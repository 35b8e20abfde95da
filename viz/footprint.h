#pragma once
// The chosen grasp drawn as its fingers: each fingertip's footprint at the grasp width in its own
// colour (outline and fill), the area the fingers sweep while closing in light blue, and per
// finger an arrow from the fingertip to where it stops when fully closed. Works for any finger
// count (2, 3, 4, ...), because it reads each finger's own path from the atlas.
#include <opencv2/core.hpp>

#include <string>

#include "core/gripper/atlas.h"
#include "core/scene/scene.h"
#include "viz/grasp_overlay.h"

namespace xg::viz {

struct FootprintOptions {
  int scale = 3;        // output pixels per scene pixel, in [1, 8]
  int crop_px = 0;      // > 0: a square of this many scene pixels around the grasp; 0: whole scene
  bool sweep = true;    // draw the closing sweep
  std::string caption;  // drawn under the image (empty: none)
};

// BGR image. Throws xg::Error when the atlas resolution differs from the scene's, the action is
// outside 72 x 12, the point is outside the scene, or an option is out of range.
cv::Mat grasp_footprints(const Scene& scene, const Atlas& atlas, const OverlayGrasp& grasp,
                         const FootprintOptions& options = {});

// The fingertip of finger k of action (i, j) as a bitmap at atlas size: the part of the action's
// mask on that finger's own path.
Bitmap finger_tip(const Atlas& atlas, int k, int i, int j);

// Centroid (x, y) of the set pixels of `b`, in its pixel coordinates; (-1, -1) when empty.
cv::Point2d bitmap_centroid(const Bitmap& b);

}  // namespace xg::viz
