#include "core/cloud/point_cloud.h"

#include <cmath>

#include "core/common/error.h"
#include "core/scene/from_camera.h"

namespace xg {

namespace {

bool finite3(const Eigen::Vector3f& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

}  // namespace

size_t PointCloud::count_finite() const {
  size_t n = 0;
  for (const auto& p : points) n += finite3(p);
  return n;
}

void PointCloud::validate(const std::string& what) const {
  if (!colors.empty() && colors.size() != points.size())
    fail(what, ": cloud has ", points.size(), " points but ", colors.size(), " colours");
  if (width < 0 || height < 0 || size_t(width) * size_t(height) != points.size())
    fail(what, ": cloud grid ", width, " x ", height, " does not hold its ", points.size(),
         " points");
}

PointCloud cloud_from_depth(const cv::Mat& depth, const CameraIntrinsics& k, const cv::Mat& bgr) {
  k.validate("cloud_from_depth: intrinsics");
  if (depth.empty() || depth.type() != CV_32F)
    fail("cloud_from_depth: depth must be a non-empty CV_32F image in metres");
  if (depth.cols != k.width || depth.rows != k.height)
    fail("cloud_from_depth: depth is ", depth.cols, " x ", depth.rows, " but the intrinsics say ",
         k.width, " x ", k.height);
  if (!bgr.empty() && (bgr.size() != depth.size() || bgr.type() != CV_8UC3))
    fail("cloud_from_depth: colour image must be 8-bit BGR of size ", depth.cols, " x ", depth.rows,
         ", got ", bgr.cols, " x ", bgr.rows);
  PointCloud cloud;
  cloud.width = depth.cols;
  cloud.height = depth.rows;
  cloud.points.resize(size_t(depth.cols) * depth.rows);
  if (!bgr.empty()) cloud.colors.resize(cloud.points.size());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < depth.rows; ++v) {
    const float* d = depth.ptr<float>(v);
    for (int u = 0; u < depth.cols; ++u) {
      const size_t i = size_t(v) * depth.cols + u;
      const float z = d[u];
      if (std::isfinite(z) && z > 0)
        cloud.points[i] = deproject(k, u, v, z).cast<float>();
      else
        cloud.points[i] = {nan, nan, nan};
      if (!bgr.empty()) cloud.colors[i] = bgr.at<cv::Vec3b>(v, u);
    }
  }
  return cloud;
}

PointCloud cloud_from_rgbd(const RgbdFrame& frame) {
  return cloud_from_depth(frame.depth, frame.intrinsics, frame.rgb);
}

PointCloud transform_cloud(const PointCloud& cloud, const Eigen::Isometry3d& pose) {
  PointCloud out = cloud;
  const Eigen::Matrix3f r = pose.linear().cast<float>();
  const Eigen::Vector3f t = pose.translation().cast<float>();
  for (auto& p : out.points)
    if (finite3(p)) p = r * p + t;
  return out;
}

PointCloud remove_invalid(const PointCloud& cloud) {
  PointCloud out;
  out.points.reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!finite3(cloud.points[i])) continue;
    out.points.push_back(cloud.points[i]);
    if (cloud.has_color()) out.colors.push_back(cloud.colors[i]);
  }
  out.width = int(out.points.size());
  out.height = 1;
  return out;
}

}  // namespace xg
