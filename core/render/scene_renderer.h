#pragma once
// Scene rendering with OSMesa: objects on a table (z = 0, z up, metres), seen
//   - from straight above, orthographically: the canonical Scene (RGB, height, valid, labels);
//   - through a pinhole camera: an RgbdFrame (RGB, depth along the optical axis), optionally
//     with a sensor noise model.
// Colour is flat-shaded per triangle from one directional light; labels come from a second pass
// that writes each object's label as its colour. Optionally (all off by default, which keeps the
// renders as they were): procedural surface patterns per item and for the table (Material), the
// light (Lighting), the sensor's colour response (ColourResponse), and depth as real sensors give
// it (DepthNoise: one-sided shadows, flying pixels, holes on dark and shiny surfaces, quantisation
// in inverse depth, colour/depth misregistration).
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

#include "core/gripper/mesh.h"
#include "core/scene/scene.h"

namespace xg {

// A procedural surface pattern in world coordinates: the albedo mixes the item's colour with
// colour2 by a pattern value in [0, 1]. Flat (the default) is the item's colour alone.
enum class Pattern : uint8_t {
  Flat,
  Noise,     // fractal value noise (mottled plastic, paper, stone)
  Wood,      // rings about an axis along `angle_rad`, distorted by noise
  Laminate,  // planks along `angle_rad`, each its own shade, with streaks along the grain
  Cloth,     // a weave of period scale_m, with noise
  Stripes,   // bands across `angle_rad` (printed packaging)
};

struct Material {
  Pattern pattern = Pattern::Flat;
  cv::Vec3b colour2{0, 0, 0};  // BGR
  double scale_m = 0.02;       // the pattern's feature size
  double angle_rad = 0;        // grain or stripe direction in the xy plane
  double contrast = 1;         // 0: the item's colour; 1: the full mix towards colour2
  uint32_t seed = 0;
  // Camera views: the share of this item's pixels without depth (shiny or transparent surfaces),
  // in blobs of about 1 cm.
  double depth_dropout = 0;
};

struct RenderItem {
  TriangleSoup mesh;   // world frame, metres
  cv::Vec3b colour;    // BGR
  uint16_t label = 0;  // > 0 for an object
  Material material;
};

// Per-triangle Lambert shading: colour * (ambient + diffuse * |n . direction|).
struct Lighting {
  Eigen::Vector3d direction{0.3, -0.4, 1.0};  // towards the light, world frame (normalised)
  double ambient = 0.4, diffuse = 0.6;
};

// The sensor's colour response, applied to the shaded image: per channel
//   out = 255 * clamp(exposure * gain_c * in / 255)^(1 / gamma) + N(0, noise_sigma).
// Off by default.
struct ColourResponse {
  bool enabled = false;
  double exposure = 1;
  cv::Vec3d gains{1, 1, 1};  // B, G, R (white balance)
  double gamma = 1;
  double noise_sigma = 0;  // grey levels
  uint64_t seed = 0;       // the noise's seed
};

struct TopDownOptions {
  int rows = kDefaultSceneSize, cols = kDefaultSceneSize;
  double m_per_px = kDefaultMetresPerPixel;
  Eigen::Vector2d centre_xy{0, 0};        // world point at the image centre
  cv::Vec3b table_colour{150, 160, 170};  // BGR
  Material table_material;
  Lighting light;
  ColourResponse response;
};

// The canonical top-down view. height = max z under each pixel (0 on the table), valid = 255
// everywhere, objects = label of the top surface.
Scene render_top_down(const std::vector<RenderItem>& items, const TopDownOptions& options = {});

struct DepthNoise {
  bool enabled = true;
  double sigma_base_m = 0.001;  // depth noise sigma = base + quad * (z - 0.4 m)^2
  double sigma_quad_per_m = 0.0019;
  double edge_jump_m = 0.01;  // depth discontinuities above this lose their pixels...
  int edge_width_px = 1;      // ...this far on each side
  double dropout = 0.01;      // fraction of other pixels lost at random
  // Real sensors (all off by default):
  // A projector (structured light) or second camera `baseline_m` along camera +x (negative: -x):
  // surfaces it cannot see from there have no depth, a one-sided shadow beside every
  // discontinuity, as wide as fx * |baseline| * (1/z_near - 1/z_far) pixels.
  double baseline_m = 0;
  // Depth quantised in steps of inverse depth (1/m), as disparity is: dz = z^2 * step.
  double inverse_depth_step_per_m = 0;
  // The share of the pixels beside a depth jump (above edge_jump_m) that keep a depth between
  // both sides (flying pixels) instead of losing it; drawn from their own generator.
  double flying_pixels = 0;
  // Pixels darker than this luminance L (0..1, of the rendered colour) lose their depth with
  // probability min(dark_dropout, 0.9) * (1 - L / dark_threshold) (dark surfaces return too little
  // light).
  double dark_threshold = 0;
  double dark_dropout = 0;
};

struct CameraRenderOptions {
  CameraIntrinsics intrinsics{320, 320, 159.5, 119.5, 320, 240};
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  DepthNoise noise;
  uint64_t seed = 0;  // noise seed
  double table_half_extent_m = 1.0;
  cv::Vec3b table_colour{150, 160, 170};
  Material table_material;
  Lighting light;
  ColourResponse response;
  // Colour/depth misregistration: the colour image is shifted by this many pixels (x right,
  // y down) against the depth image.
  cv::Point rgb_shift_px{0, 0};
};

// A perspective RGB-D view (depth 0 = missing). Deterministic for a seed.
RgbdFrame render_camera(const std::vector<RenderItem>& items, const CameraRenderOptions& options);

// A camera at `eye` looking at `target` with world +z as the up hint (camera y down in image).
Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

}  // namespace xg
