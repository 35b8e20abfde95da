#pragma once
// Cornell grasping dataset scenes (Jiang, Moun, Saxena 2011). One scene is pcdNNNN.txt (PCD v0.7
// ASCII, FIELDS x y z rgb index, millimetres, unorganised: index = row * image width + col),
// pcdNNNNr.png (the 640 x 480 colour image) and pcdNNNNcpos.txt / pcdNNNNcneg.txt (grasp
// rectangles: 4 lines "x y" of image pixels per rectangle; rectangles with NaN are skipped).
//
// Pipeline: the points are placed on the image grid by their index (colour from the PNG), a
// pinhole camera is fitted to (index, point) by least squares (u = fx x/z + cx, v = fy y/z + cy;
// axes are flipped if needed so that the cloud is in a proper camera frame: x right, y down, z
// forward), and the cloud goes through the frame-to-scene pipeline without a pose
// (core/scene/from_camera.h scene_from_camera: the support plane is fitted, the world cloud
// reprojected into the scene; default centre: where the optical axis meets the table, never the
// ground truth). Rectangle corners are cast from the image through the fitted camera onto the
// horizontal plane at the surface height around the rectangle's centre (median of the points
// within a few pixels), which gives their top-down position. When no pinhole fits (RMS > 1.5 px)
// each corner takes the world position of the nearest valid image pixel instead.
//
// Rectangle edges: p0 -> p1 is the closing axis (opening = |p1 - p0|, jaw = |p2 - p1|), as
// GR-ConvNet reads them.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/cloud/plane.h"
#include "core/cloud/point_cloud.h"
#include "core/formats/dataset_grasp.h"
#include "core/scene/from_camera.h"
#include "core/scene/scene.h"

namespace xg {

struct CornellOptions {
  SceneFromCloudOptions scene;  // scene size, resolution, centre, plane fit, hole filling
  bool load_negatives = true;   // read pcdNNNNcneg.txt when present
};

struct CornellScene {
  Scene scene;                                    // source "cornell"; no ground-truth objects
  std::vector<DatasetGrasp> positives;            // from cpos.txt, NaN rectangles skipped
  std::vector<DatasetGrasp> negatives;            // from cneg.txt when present and asked for
  int skipped_rectangles = 0;                     // NaN rectangles skipped (both files)
  Plane plane;                                    // the support plane, camera frame
  std::optional<CameraIntrinsics> fitted_camera;  // the pinhole fitted to the cloud, if any
  double camera_fit_rms_px = 0;
};

// The raw cloud of a Cornell PCD text file: metres, unorganised, in the file's frame, with the
// image pixel index of each point in `pixel_index`. Points with NaN coordinates are dropped.
// Throws xg::Error "load_cornell: 'path' line N: ..." for a malformed header or data line, a
// non-ASCII DATA section, missing x/y/z/index fields, a point count that disagrees with POINTS,
// an index outside [0, image_width * image_height), or no finite point at all.
PointCloud read_cornell_pcd(const std::string& path, int image_width, int image_height,
                            std::vector<int>* pixel_index);
// Rectangles of a cpos/cneg file in image pixels, NaN rectangles skipped (counted in `skipped`).
// Throws xg::Error "load_cornell: 'path' line N: expected 2 numbers" and the like, and when the
// number of non-empty lines is not a multiple of 4.
std::vector<std::array<Eigen::Vector2d, 4>> read_cornell_rectangles(const std::string& path,
                                                                    int* skipped = nullptr);
// Loads a scene from its pcdNNNN.txt path (the PNG and cpos/cneg paths are derived from it).
// Throws xg::Error naming the file for any missing or malformed input, or when no plane is found.
CornellScene load_cornell(const std::string& pcd_path, const CornellOptions& options = {});

}  // namespace xg
