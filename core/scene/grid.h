#pragma once
// SceneGrid: the pixel grid of a canonical Scene (docs/design.md "Canonical scene") — its size,
// its resolution and where it lies in the world — and the one mapping between its pixels and
// world xy. The grid half of the frame-to-scene module (core/scene/from_camera.h), kept free of
// other xgrasp headers so that the atlas (drawn at the scene resolution) and Scene include it.
//
// World (table) frame: z up. Pixel (u, v) (u right, v down; continuous, pixel centres at
// integers) shows world point
//   x = centre.x + (u - (cols - 1) / 2) * m_per_px,   y = centre.y + ((rows - 1) / 2 - v) *
//   m_per_px,
// so image up is world +y; a point falls in the pixel whose centre is nearest.
#include <Eigen/Core>

#include <string>

#include "core/common/error.h"

namespace xg {

// The default grid, recorded in every scene, atlas and model file: 224 x 224 px at 1.5 mm/px, a
// 336 mm square.
inline constexpr int kDefaultSceneSize = 224;             // pixels
inline constexpr double kDefaultMetresPerPixel = 0.0015;  // metres per pixel

struct SceneGrid {
  int rows = kDefaultSceneSize;  // pixels
  int cols = kDefaultSceneSize;
  double m_per_px = kDefaultMetresPerPixel;             // metres per pixel
  Eigen::Vector2d centre_xy = Eigen::Vector2d::Zero();  // world xy (metres) at the grid centre

  // World point (x, y) in metres of pixel (u, v), and back (continuous pixel coordinates).
  Eigen::Vector2d pixel_to_world(double u, double v) const {
    return {(u - (cols - 1) / 2.0) * m_per_px + centre_xy.x(),
            ((rows - 1) / 2.0 - v) * m_per_px + centre_xy.y()};
  }
  Eigen::Vector2d world_to_pixel(double x, double y) const {
    return {(x - centre_xy.x()) / m_per_px + (cols - 1) / 2.0,
            (rows - 1) / 2.0 - (y - centre_xy.y()) / m_per_px};
  }

  // Throws xg::Error naming `what` and the bad value: a size outside [1, 16384], a resolution
  // outside (0.1, 50) mm/px, a centre that is not finite.
  void validate(const std::string& what) const {
    if (rows < 1 || cols < 1 || rows > 16384 || cols > 16384)
      fail(what, ": scene size must be in [1, 16384], got ", cols, " x ", rows);
    validate_resolution(m_per_px, what);
    if (!centre_xy.allFinite()) fail(what, ": centre_xy must be finite");
  }
  // The resolution check alone (a Scene's size is that of its images).
  static void validate_resolution(double m_per_px, const std::string& what) {
    if (!(m_per_px > 0.0001 && m_per_px < 0.05))
      fail(what, ": resolution ", m_per_px * 1000, " mm/px is outside (0.1, 50)");
  }
};

}  // namespace xg
