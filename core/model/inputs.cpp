// Model inputs from scenes and atlases (no torch here).
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "core/common/error.h"
#include "core/model/model.h"

namespace xg {

namespace {

// Writes scene pixel (su, sv) as the four model channels at index k of planes `plane` apart.
void put_scene_pixel(const Scene& scene, int su, int sv, float* out, size_t plane, size_t k) {
  const cv::Vec3b p = scene.rgb.at<cv::Vec3b>(sv, su);
  for (int ch = 0; ch < 3; ++ch) out[size_t(ch) * plane + k] = p[ch] / 255.f;
  out[3 * plane + k] =
      scene.valid.at<uint8_t>(sv, su) ? scene.height.at<float>(sv, su) / 0.1f : 0.f;
}

}  // namespace

std::vector<float> scene_channels(const Scene& scene) {
  const int rows = scene.rows(), cols = scene.cols();
  std::vector<float> out(size_t(4) * rows * cols);
  const size_t plane = size_t(rows) * cols;
  for (int v = 0; v < rows; ++v)
    for (int u = 0; u < cols; ++u) {
      put_scene_pixel(scene, u, v, out.data(), plane, size_t(v) * cols + u);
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

void select_gripper_channels(std::vector<float>& images, int count, size_t plane,
                             const std::string& channels) {
  int drop = -1;
  if (channels == "mask")
    drop = 1;
  else if (channels == "path")
    drop = 0;
  else if (channels != "both")
    fail("select_gripper_channels: channels must be both, mask or path, got '", channels, "'");
  if (images.size() != size_t(count) * 2 * plane)
    fail("select_gripper_channels: ", images.size(), " values are not ", count, " x 2 x ", plane);
  if (drop < 0) return;
  for (int n = 0; n < count; ++n)
    std::fill_n(images.begin() + std::ptrdiff_t((size_t(n) * 2 + size_t(drop)) * plane), plane,
                0.f);
}

std::vector<float> awp_scene_patch(const Scene& scene, int u, int v, int patch, int ds) {
  if (patch < 3 || patch % 2 == 0) fail("awp_scene_patch: patch must be odd and >= 3, got ", patch);
  if (u < 0 || v < 0 || u >= scene.cols() || v >= scene.rows())
    fail("awp_scene_patch: grasp point (", u, ", ", v, ") is outside the ", scene.cols(), " x ",
         scene.rows(), " scene");
  const int c = (patch - 1) / 2;
  const size_t plane = size_t(patch) * patch;
  std::vector<float> out(4 * plane, 0.f);
  for (int y = 0; y < patch; ++y) {
    const int sv = v + (y - c) * ds;
    if (sv < 0 || sv >= scene.rows()) continue;
    for (int x = 0; x < patch; ++x) {
      const int su = u + (x - c) * ds;
      if (su < 0 || su >= scene.cols()) continue;
      put_scene_pixel(scene, su, sv, out.data(), plane, size_t(y) * patch + x);
    }
  }
  return out;
}

std::array<double, 2> awp_grid_point(int i, int gx, int gy, int grid, double cell_px, int patch) {
  const double t = Atlas::angle_deg(i) * M_PI / 180, cs = std::cos(t), sn = std::sin(t);
  const double g = (grid - 1) / 2.0, c = (patch - 1) / 2.0;
  const double ox = (gx - g) * cell_px, oy = (g - gy) * cell_px;  // gripper frame, y up
  const double X = cs * ox - sn * oy, Y = sn * ox + cs * oy;      // image frame, y up
  return {c + X, c - Y};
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

std::vector<WindowPick> window_ranking(const std::vector<float>& distance, int width_margin,
                                       int angle_window, int count) {
  if (distance.size() != size_t(kNumActions))
    fail("window_ranking: ", distance.size(), " distances, expected ", kNumActions);
  if (angle_window < 0 || angle_window > kNumAngles / 2 - 1)
    fail("window_ranking: angle_window must be in [0, ", kNumAngles / 2 - 1, "], got ",
         angle_window);
  if (width_margin < 0 || width_margin >= kNumWidths)
    fail("window_ranking: width_margin must be in [0, ", kNumWidths - 1, "], got ", width_margin);
  const int nearest = int(std::min_element(distance.begin(), distance.end()) - distance.begin());
  const int j0 = nearest % kNumWidths, j1 = std::min(kNumWidths - 1, j0 + width_margin);
  // Always width_margin + 1 widths ending at the picked one: near the widest opening the window
  // reaches down rather than shrinking to the one or two widths left, which would judge an angle
  // by too few actions.
  const int first_width = j1 - width_margin;
  std::vector<WindowPick> picks(kNumAngles);
  for (int i = 0; i < kNumAngles; ++i) {
    double sum = 0;
    int n = 0;
    for (int di = -angle_window; di <= angle_window; ++di) {
      const int a = ((i + di) % kNumAngles + kNumAngles) % kNumAngles;
      for (int j = first_width; j <= j1; ++j, ++n) sum += distance[size_t(a * kNumWidths + j)];
    }
    picks[size_t(i)] = {i, j0, float(sum / n)};
  }
  std::stable_sort(picks.begin(), picks.end(), [](const WindowPick& a, const WindowPick& b) {
    return a.distance < b.distance;
  });
  picks.resize(size_t(std::clamp(count, 0, kNumAngles)));
  return picks;
}

}  // namespace xg
