#pragma once
// The PCL-backed half of core/cloud (plane fit, segmentation, PCD/PLY files) lives in the plugin
// libxgrasp_pcl.so (core/common/plugin.h): PCL's segmentation and io libraries cost about 80 ms
// to load, so they are loaded when a cloud is first fitted, segmented, read or written. The
// public functions (plane.h, segment.h, cloud_io.h) forward to this table (pcl_forward.cpp); the
// implementations are in namespace xg::pcl_impl (plane.cpp, segment.cpp, cloud_io.cpp).
#include "core/cloud/cloud_io.h"
#include "core/cloud/plane.h"
#include "core/cloud/segment.h"

namespace xg {

struct PclApi {
  Plane (*fit_support_plane)(const PointCloud&, const PlaneFitOptions&);
  Eigen::Isometry3d (*world_from_plane)(const Plane&);
  cv::Mat (*segment_cloud)(const PointCloud&, const SceneFromCloudOptions&,
                           const SegmentationOptions&);
  cv::Mat (*segment_frame)(const RgbdFrame&, const SceneFromCloudOptions&,
                           const SegmentationOptions&);
  void (*save_cloud)(const PointCloud&, const std::string&, const CloudFileOptions&);
  PointCloud (*load_cloud)(const std::string&);
  void (*check_cloud_text)(const std::string&, const std::string&);
};

namespace pcl_impl {
Plane fit_support_plane(const PointCloud& cloud, const PlaneFitOptions& options);
Eigen::Isometry3d world_from_plane(const Plane& plane_in_camera);
cv::Mat segment_objects(const PointCloud& world_cloud, const SceneFromCloudOptions& scene,
                        const SegmentationOptions& options);
cv::Mat segment_objects(const RgbdFrame& frame, const SceneFromCloudOptions& scene,
                        const SegmentationOptions& options);
void save_cloud(const PointCloud& cloud, const std::string& path, const CloudFileOptions& options);
PointCloud load_cloud(const std::string& path);
void check_cloud_text(const std::string& path, const std::string& text);
}  // namespace pcl_impl

}  // namespace xg
