#pragma once
// Jacquard dataset scenes (Depierre et al. 2018). One scene is five files sharing a prefix
// "<i>_<object id>": _RGB.png, _perfect_depth.tiff and _stereo_depth.tiff (float32, metres from
// the camera), _mask.png (object = white) and _grasps.txt (lines "x;y;θ;w;h").
//
// Jacquard images are rendered top-down, so a scene is a resampling, not a reprojection. The
// dataset gives no camera scale: `workspace_m` states the physical width of the source image
// (default: the scene's own width, rows * m_per_px = 224 * 1.5 mm = 336 mm, so the 1024-px image
// fills the canonical scene exactly). The image is scaled to round(workspace_m / m_per_px) scene
// pixels across and centred in the scene (cropped or padded with invalid pixels); the effective
// workspace is that whole number of pixels times m_per_px.
//
// Height = table depth − depth (clamped to >= 0), with the table depth a robust high percentile
// (`table_percentile`) of the valid depth over the mask's background.
//
// Grasp lines: x (column) and y (row) of the centre in source pixels, θ in degrees, w the opening
// (along the closing axis) and h the jaw size, both in source pixels. Jacquard's θ is measured
// clockwise as seen in the image (from +x towards +y, y pointing down; GR-ConvNet negates it on
// load), so angle_rad = −θ in xgrasp's convention (core/formats/dataset_grasp.h). Equivalently,
// the closing axis runs along (cos θ, sin θ) in image (x right, y down) coordinates.
#include <string>
#include <vector>

#include "core/formats/dataset_grasp.h"
#include "core/scene/scene.h"

namespace xg {

enum class JacquardDepth { kPerfect, kStereo };

struct JacquardOptions {
  int size = kDefaultSceneSize;              // scene rows = cols, pixels
  double m_per_px = kDefaultMetresPerPixel;  // scene resolution
  double workspace_m = 0;  // physical width of the source image; 0 = size*m_per_px
  JacquardDepth depth = JacquardDepth::kPerfect;
  double table_percentile = 0.9;  // in (0, 1]: quantile of background depth = table
};

// One grasp line as written in the file (source pixels, degrees).
struct JacquardGraspLine {
  double x = 0, y = 0, theta_deg = 0, w = 0, h = 0;
  int line = 0;  // 1-based line number in the file
};

struct JacquardScene {
  Scene scene;                       // source "jacquard"; objects = label 1 from the mask
  std::vector<DatasetGrasp> grasps;  // every grasp line, in scene pixels / metres
  double table_depth_m = 0;          // the estimated table depth
  size_t invalid_depth_pixels = 0;   // NaN/inf/negative depth pixels (treated as missing)
  double source_m_per_px = 0;        // effective metres per source pixel
};

// The scene prefixes ("<dir>/<i>_<id>") of every *_grasps.txt in `dir`, sorted. Throws when `dir`
// is not a folder.
std::vector<std::string> list_jacquard_scenes(const std::string& dir);
// Reads a _grasps.txt. Throws xg::Error "load_jacquard: 'path' line N: ..." for a line that is not
// five ';'-separated finite numbers or has w <= 0 or h <= 0, and when the file has no grasp.
std::vector<JacquardGraspLine> read_jacquard_grasps(const std::string& path);
// Loads one scene given its prefix (".../0_1a2b3c"), or a folder holding exactly one scene. Throws
// xg::Error naming the file: missing or corrupt files, depth that is not float, all-invalid depth,
// images of different sizes, a mask with no background, bad options, bad grasp lines.
JacquardScene load_jacquard(const std::string& prefix_or_dir, const JacquardOptions& options = {});

}  // namespace xg
