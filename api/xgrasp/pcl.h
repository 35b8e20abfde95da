#pragma once
// A PCL cloud into the API's Cloud (header-only: xgrasp itself needs no PCL headers from you, and
// this header needs PCL only in the program that includes it).
//
//   pcl::PointCloud<pcl::PointXYZRGB> cloud = ...;   // camera frame, metres
//   xgrasp::Scene scene = xgrasp::Scene::from_cloud(xgrasp::from_pcl(cloud));
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <type_traits>

#include "xgrasp/xgrasp.h"

namespace xgrasp {

// Points (x, y, z) and, for point types with rgb, their colours; an organised cloud keeps its
// width and height (NaN points stay: the scene treats them as missing).
template <typename PointT>
Cloud from_pcl(const pcl::PointCloud<PointT>& in) {
  Cloud out;
  out.points.reserve(in.size());
  for (const PointT& p : in.points) out.points.push_back({p.x, p.y, p.z});
  if constexpr (std::is_base_of_v<pcl::_PointXYZRGB, PointT> ||
                std::is_base_of_v<pcl::_PointXYZRGBA, PointT>) {
    out.colors.reserve(in.size());
    for (const PointT& p : in.points) out.colors.push_back({p.r, p.g, p.b});
  }
  out.width = int(in.width);
  out.height = int(in.height);
  return out;
}

}  // namespace xgrasp
