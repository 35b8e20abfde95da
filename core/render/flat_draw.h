#pragma once
// Coloured triangles and lines in pixel coordinates, drawn with OpenGL (OSMesa, off screen): what
// the 3D scatter plot (viz/scatter.cpp) draws its cubes, panes and grid with.
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace xg {

// Vertices: x, y in pixels (x right, y down), z = depth in [-4, 4] (larger is nearer the eye);
// colours RGB, one triple per vertex.
struct FlatBatch {
  std::vector<float> xyz;
  std::vector<uint8_t> rgb;
};

// A width x height RGBA image (rows top first) on white: `under` triangles in order without depth
// test, then `solid` triangles with the depth test, then `lines` (line_width pixels) hidden where
// a solid is nearer. Throws xg::Error when OpenGL reports an error.
cv::Mat draw_flat_batches(int width, int height, const FlatBatch& under, const FlatBatch& solid,
                          const FlatBatch& lines, float line_width);

}  // namespace xg
