#pragma once
// Object segmentation from geometry alone (what methods use instead of ground-truth masks):
// points above the support plane, Euclidean clustering (PCL EuclideanClusterExtraction), labels
// drawn into the scene frame.
#include <opencv2/core.hpp>

#include "core/cloud/reproject.h"

namespace xg {

struct SegmentationOptions {
  double min_height_m = 0.005;     // a point belongs to an object when z > this (world frame)
  double cluster_tolerance_m = 0;  // neighbour distance within a cluster; 0 = 2 x m_per_px
  int min_cluster_points = 30;     // smaller clusters are noise
  int min_cluster_pixels = 10;     // clusters showing fewer scene pixels are dropped
};

// CV_16U label image of the scene (rows x cols of `scene`, same pixel mapping and hole filling as
// scene_from_world_cloud): each pixel takes the cluster label of the point it shows (0 for table,
// nothing, or noise). Labels are 1..K, numbered by footprint in pixels, largest first (ties: the
// cluster holding the lower point index first). Only points that fall inside the scene are
// clustered. Throws xg::Error for bad options.
cv::Mat segment_objects(const PointCloud& world_cloud, const SceneFromCloudOptions& scene,
                        const SegmentationOptions& options = {});
// The same for a frame, through the world cloud that scene_from_rgbd uses (so the labels line up
// with that scene pixel for pixel).
cv::Mat segment_objects(const RgbdFrame& frame, const SceneFromCloudOptions& scene,
                        const SegmentationOptions& options = {});

}  // namespace xg
