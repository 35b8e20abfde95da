#include "core/cloud/segment.h"
#include "core/cloud/pcl_api.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/cloud/pcl_seg_headers.h"
#include "core/common/error.h"

namespace xg::pcl_impl {

cv::Mat segment_objects(const PointCloud& cloud, const SceneFromCloudOptions& scene,
                        const SegmentationOptions& options) {
  const std::string what = "segment_objects";
  scene.validate(what);
  cloud.validate(what);
  if (!std::isfinite(options.min_height_m))
    fail(what, ": min_height_m must be finite, got ", options.min_height_m);
  const double tolerance =
      options.cluster_tolerance_m > 0 ? options.cluster_tolerance_m : 2 * scene.m_per_px;
  if (!std::isfinite(tolerance)) fail(what, ": cluster_tolerance_m must be finite");
  if (options.min_cluster_points < 1 || options.min_cluster_pixels < 1)
    fail(what, ": min_cluster_points and min_cluster_pixels must be >= 1, got ",
         options.min_cluster_points, " and ", options.min_cluster_pixels);

  // Candidates: finite points above the plane that fall inside the scene (one pixel margin).
  const double half_w = (scene.cols / 2.0 + 1) * scene.m_per_px;
  const double half_h = (scene.rows / 2.0 + 1) * scene.m_per_px;
  std::vector<int> candidate;
  auto pcl_cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!(p.z() > options.min_height_m) || !std::isfinite(p.z()) || !std::isfinite(p.x()) ||
        !std::isfinite(p.y()))
      continue;
    if (std::abs(p.x() - scene.centre_xy.x()) > half_w ||
        std::abs(p.y() - scene.centre_xy.y()) > half_h)
      continue;
    candidate.push_back(int(i));
    pcl_cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }

  std::vector<int> label(cloud.size(), 0);  // cluster id + 1 per point
  int clusters = 0;
  if (!candidate.empty()) {
    auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
    tree->setInputCloud(pcl_cloud);
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    ec.setClusterTolerance(tolerance);
    ec.setMinClusterSize(options.min_cluster_points);
    ec.setMaxClusterSize(std::numeric_limits<int>::max());
    ec.setSearchMethod(tree);
    ec.setInputCloud(pcl_cloud);
    std::vector<pcl::PointIndices> found;
    ec.extract(found);
    for (const auto& c : found) {
      ++clusters;
      for (int k : c.indices) label[size_t(candidate[size_t(k)])] = clusters;
    }
  }

  const cv::Mat index = scene_point_index(cloud, scene);
  cv::Mat raw(scene.rows, scene.cols, CV_32S, cv::Scalar(0));
  std::vector<int64_t> pixels(size_t(clusters) + 1, 0);
  std::vector<int> first_point(size_t(clusters) + 1, std::numeric_limits<int>::max());
  for (int v = 0; v < scene.rows; ++v)
    for (int u = 0; u < scene.cols; ++u) {
      const int w = index.at<int>(v, u);
      if (w < 0) continue;
      const int l = label[size_t(w)];
      raw.at<int>(v, u) = l;
      ++pixels[size_t(l)];
    }
  for (size_t i = 0; i < cloud.size(); ++i)
    if (label[i]) first_point[size_t(label[i])] = std::min(first_point[size_t(label[i])], int(i));

  std::vector<int> order;
  for (int l = 1; l <= clusters; ++l)
    if (pixels[size_t(l)] >= options.min_cluster_pixels) order.push_back(l);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (pixels[size_t(a)] != pixels[size_t(b)]) return pixels[size_t(a)] > pixels[size_t(b)];
    return first_point[size_t(a)] < first_point[size_t(b)];
  });
  if (order.size() > 65535) order.resize(65535);
  std::vector<uint16_t> relabel(size_t(clusters) + 1, 0);
  for (size_t k = 0; k < order.size(); ++k) relabel[size_t(order[k])] = uint16_t(k + 1);

  cv::Mat out(scene.rows, scene.cols, CV_16U, cv::Scalar(0));
  for (int v = 0; v < scene.rows; ++v)
    for (int u = 0; u < scene.cols; ++u)
      out.at<uint16_t>(v, u) = relabel[size_t(raw.at<int>(v, u))];
  return out;
}

cv::Mat segment_objects(const RgbdFrame& frame, const SceneFromCloudOptions& scene,
                        const SegmentationOptions& options) {
  scene.validate("segment_objects");
  return pcl_impl::segment_objects(world_cloud_from_rgbd(frame, scene).cloud, scene, options);
}

}  // namespace xg::pcl_impl
