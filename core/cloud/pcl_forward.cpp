// The public core/cloud functions that need PCL, forwarded to libxgrasp_pcl.so (pcl_api.h).
#include "core/cloud/pcl_api.h"
#include "core/common/plugin.h"

namespace xg {

namespace {
const PclApi& pcl() {
  static const PclApi& api = plugin_api<PclApi>("xgrasp_pcl", "xgrasp_pcl_api");
  return api;
}
}  // namespace

Plane fit_support_plane(const PointCloud& cloud, const PlaneFitOptions& options) {
  return pcl().fit_support_plane(cloud, options);
}
Eigen::Isometry3d world_from_plane(const Plane& plane_in_camera) {
  return pcl().world_from_plane(plane_in_camera);
}
cv::Mat segment_objects(const PointCloud& world_cloud, const SceneFromCloudOptions& scene,
                        const SegmentationOptions& options) {
  return pcl().segment_cloud(world_cloud, scene, options);
}
cv::Mat segment_objects(const RgbdFrame& frame, const SceneFromCloudOptions& scene,
                        const SegmentationOptions& options) {
  return pcl().segment_frame(frame, scene, options);
}
void save_cloud(const PointCloud& cloud, const std::string& path, const CloudFileOptions& options) {
  pcl().save_cloud(cloud, path, options);
}
PointCloud load_cloud(const std::string& path) {
  return pcl().load_cloud(path);
}
void check_cloud_text(const std::string& path, const std::string& text) {
  pcl().check_cloud_text(path, text);
}

}  // namespace xg
