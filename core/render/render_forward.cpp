// The public rendering functions, forwarded to libxgrasp_render.so (render_api.h), and look_at,
// which needs no OpenGL.
#include <cmath>

#include "core/common/plugin.h"
#include "core/render/render_api.h"

namespace xg {

namespace {
const RenderApi& gl() {
  static const RenderApi& api = plugin_api<RenderApi>("xgrasp_render", "xgrasp_render_api");
  return api;
}
}  // namespace

Scene render_top_down(const std::vector<RenderItem>& items, const TopDownOptions& options) {
  return gl().render_top_down(items, options);
}
RgbdFrame render_camera(const std::vector<RenderItem>& items, const CameraRenderOptions& options) {
  return gl().render_camera(items, options);
}
void render_slab(const std::vector<Eigen::Vector3f>& triangles, const std::vector<uint8_t>& part,
                 const FootprintGrid& grid, double d_top, double d_bottom,
                 std::vector<Bitmap>& out) {
  gl().render_slab(triangles, part, grid, d_top, d_bottom, out);
}
cv::Mat draw_flat_batches(int width, int height, const FlatBatch& under, const FlatBatch& solid,
                          const FlatBatch& lines, float line_width) {
  return gl().draw_flat_batches(width, height, under, solid, lines, line_width);
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d up(0, 0, 1);
  if (std::abs(z.dot(up)) > 0.999) up = Eigen::Vector3d(0, 1, 0);
  // Image "up" is world up as far as possible: camera y (down in the image) is -up's part.
  Eigen::Vector3d x = z.cross(up).normalized();
  Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = x;
  t.linear().col(1) = y;
  t.linear().col(2) = z;
  t.translation() = eye;
  return t;
}

}  // namespace xg
