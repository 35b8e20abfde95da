// libxgrasp_pcl.so: the entry point of the PCL-backed cloud functions (pcl_api.h).
#include "core/cloud/pcl_api.h"

extern "C" __attribute__((visibility("default"))) const xg::PclApi* xgrasp_pcl_api() {
  namespace impl = xg::pcl_impl;
  using CloudSeg = cv::Mat (*)(const xg::PointCloud&, const xg::SceneFromCloudOptions&,
                               const xg::SegmentationOptions&);
  using FrameSeg = cv::Mat (*)(const xg::RgbdFrame&, const xg::SceneFromCloudOptions&,
                               const xg::SegmentationOptions&);
  static const xg::PclApi api{&impl::fit_support_plane,
                              &impl::world_from_plane,
                              static_cast<CloudSeg>(&impl::segment_objects),
                              static_cast<FrameSeg>(&impl::segment_objects),
                              &impl::save_cloud,
                              &impl::load_cloud,
                              &impl::check_cloud_text};
  return &api;
}
