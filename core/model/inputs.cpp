// Model inputs from scenes and atlases (no torch here).
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "core/common/error.h"
#include "core/model/model.h"

namespace xg {

std::vector<float> scene_channels(const Scene& scene) {
  const int rows = scene.rows(), cols = scene.cols();
  std::vector<float> out(size_t(4) * rows * cols);
  const size_t plane = size_t(rows) * cols;
  for (int v = 0; v < rows; ++v)
    for (int u = 0; u < cols; ++u) {
      const size_t k = size_t(v) * cols + u;
      const cv::Vec3b p = scene.rgb.at<cv::Vec3b>(v, u);
      for (int c = 0; c < 3; ++c) out[size_t(c) * plane + k] = p[c] / 255.f;
      out[3 * plane + k] =
          scene.valid.at<uint8_t>(v, u) ? scene.height.at<float>(v, u) / 0.1f : 0.f;
    }
  return out;
}

std::vector<float> gripper_canvas(const Atlas& atlas, int rows, int cols) {
  std::vector<float> out(size_t(2) * rows * cols, 0.f);
  const size_t plane = size_t(rows) * cols;
  const int c = (atlas.size() - 1) / 2;
  const Bitmap& mask = atlas.mask(0, kNumWidths - 1);
  const Bitmap& path = atlas.path(0, kNumWidths - 1);
  for (int y = 0; y < atlas.size(); ++y)
    for (int x = 0; x < atlas.size(); ++x) {
      int u = cols / 2 + x - c, v = rows / 2 + y - c;
      if (u < 0 || v < 0 || u >= cols || v >= rows) continue;
      const size_t k = size_t(v) * cols + u;
      if (mask.get(x, y)) out[k] = 1.f;
      if (path.get(x, y)) out[plane + k] = 1.f;
    }
  return out;
}

std::vector<float> awp_scene_crops(const Scene& scene, int u, int v, int crop, int ds) {
  if (crop < 3 || crop % 2 == 0) fail("awp_scene_crops: crop must be odd and >= 3, got ", crop);
  if (u < 0 || v < 0 || u >= scene.cols() || v >= scene.rows())
    fail("awp_scene_crops: grasp point (", u, ", ", v, ") is outside the ", scene.cols(), " x ",
         scene.rows(), " scene");
  // One 4-channel float image (B, G, R, height) to warp.
  std::vector<float> flat = scene_channels(scene);
  const int rows = scene.rows(), cols = scene.cols();
  const size_t plane = size_t(rows) * cols;
  cv::Mat src(rows, cols, CV_32FC4);
  for (int r = 0; r < rows; ++r)
    for (int q = 0; q < cols; ++q) {
      const size_t k = size_t(r) * cols + q;
      src.at<cv::Vec4f>(r, q) = {flat[k], flat[plane + k], flat[2 * plane + k],
                                 flat[3 * plane + k]};
    }
  const double c = (crop - 1) / 2.0;
  const size_t crop_plane = size_t(crop) * crop;
  std::vector<float> out(size_t(kNumAngles) * 4 * crop_plane);
  cv::Mat dst;
  for (int i = 0; i < kNumAngles; ++i) {
    const double t = Atlas::angle_deg(i) * M_PI / 180, cs = std::cos(t), sn = std::sin(t);
    // dst(x, y) = src(M (x, y, 1)): gripper-frame offset ((x - c), (c - y)) * ds turned by θ.
    cv::Mat m = (cv::Mat_<double>(2, 3) << ds * cs, ds * sn, u - ds * c * (cs + sn), -ds * sn,
                 ds * cs, v + ds * c * (sn - cs));
    cv::warpAffine(src, dst, m, {crop, crop}, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0, 0));
    float* o = out.data() + size_t(i) * 4 * crop_plane;
    for (int y = 0; y < crop; ++y)
      for (int x = 0; x < crop; ++x) {
        const cv::Vec4f p = dst.at<cv::Vec4f>(y, x);
        for (int ch = 0; ch < 4; ++ch) o[size_t(ch) * crop_plane + size_t(y) * crop + x] = p[ch];
      }
  }
  return out;
}

std::vector<float> awp_gripper_images(const Atlas& atlas, int crop, int ds) {
  if (crop < 3 || crop % 2 == 0) fail("awp_gripper_images: crop must be odd and >= 3, got ", crop);
  const size_t crop_plane = size_t(crop) * crop;
  std::vector<float> out(size_t(kNumWidths) * 2 * crop_plane, 0.f);
  const int c = (crop - 1) / 2, ca = (atlas.size() - 1) / 2, half = ds / 2;
  for (int j = 0; j < kNumWidths; ++j) {
    const Bitmap& mask = atlas.mask(0, j);
    const Bitmap& path = atlas.path(0, j);
    float* o = out.data() + size_t(j) * 2 * crop_plane;
    for (int y = 0; y < crop; ++y)
      for (int x = 0; x < crop; ++x) {
        // Max-pool the atlas pixels around this crop pixel's centre.
        bool m = false, p = false;
        for (int dy = -half; dy <= half; ++dy)
          for (int dx = -half; dx <= half; ++dx) {
            int ax = ca + (x - c) * ds + dx, ay = ca + (y - c) * ds + dy;
            m = m || mask.get(ax, ay);
            p = p || path.get(ax, ay);
          }
        o[size_t(y) * crop + x] = m ? 1.f : 0.f;
        o[crop_plane + size_t(y) * crop + x] = p ? 1.f : 0.f;
      }
  }
  return out;
}

}  // namespace xg
