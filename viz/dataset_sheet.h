#pragma once
// A sample sheet of a dataset: per scene one row of tiles: the RGB scene with object outlines,
// the height map, and per gripper the grasp points coloured by their feasible-action count
// (grey none, yellow few, green many) with the best action (smallest feasible width) of the
// point with the most feasible actions drawn as mask (red) and path (blue).
#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "core/gripper/atlas.h"

namespace xg::viz {

struct DatasetSheetOptions {
  int scenes = 4;     // rows (the first complete scenes)
  int tile_px = 224;  // each tile
};

// `atlases[g]` belongs to the dataset's gripper g (same order as dataset.json). Throws xg::Error
// naming the folder when it holds no complete scene.
cv::Mat dataset_sheet(const std::string& dir, const std::vector<const Atlas*>& atlases,
                      const DatasetSheetOptions& options = {});

// Draws action (i, j) of `atlas` onto `image` (a scene view, same resolution) at pixel (u, v):
// path blue, mask red, blended.
void draw_action(cv::Mat& image, const Atlas& atlas, int i, int j, int u, int v);

}  // namespace xg::viz
