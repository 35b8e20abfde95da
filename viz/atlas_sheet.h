#pragma once
// Atlas contact sheet in the style of the paper's Fig. 2(b): one tile per action, rows = angles,
// columns = widths; mask red, path blue (mask over path shows magenta), each labelled.
#include <opencv2/core.hpp>

#include "core/gripper/atlas.h"

namespace xg::viz {

struct AtlasSheetOptions {
  int tile_px = 64;      // each action's tile, square
  int angle_stride = 1;  // draw every k-th angle (1 = all 72)
  bool labels = true;    // angle on each row, width index + mm on each column
};

// A BGR image of the whole atlas. Throws xg::Error on bad options.
cv::Mat atlas_sheet(const Atlas& atlas, const AtlasSheetOptions& options = {});

// One action as a BGR image at atlas size: mask red, path blue, grasp point as a cross.
cv::Mat action_image(const Atlas& atlas, int i, int j);

}  // namespace xg::viz
