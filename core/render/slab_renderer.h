#pragma once
// Slab rendering: the top-down footprint of a closed triangle mesh within a depth slab, rendered
// orthographically with OSMesa. A cell is set when the solid meets the slab along the cell's ray:
// a surface lies inside the slab, or the ray is already inside the solid at the slab's top
// (stencil parity of the surfaces above it).
#include <Eigen/Core>

#include <vector>

#include "core/common/bitmap.h"
#include "core/gripper/gripper.h"

namespace xg {

// `triangles`: 3 vertices per triangle in the view frame (x right, y up, z = depth d along the
// viewing direction, metres); `part[t]` in [0, 8) names the solid triangle t belongs to (a
// finger). Sets cells of `out[part]` (each grid.size square) where that solid meets d in
// [d_top, d_bottom]. One render does all parts: each part's parity lives in its own stencil bit
// and its surfaces OR their bit into the colour.
void render_slab(const std::vector<Eigen::Vector3f>& triangles, const std::vector<uint8_t>& part,
                 const FootprintGrid& grid, double d_top, double d_bottom,
                 std::vector<Bitmap>& out);

}  // namespace xg
