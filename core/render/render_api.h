#pragma once
// Everything that draws with OpenGL lives in the plugin libxgrasp_render.so (core/common/plugin.h):
// OSMesa brings LLVM and costs about 40 ms to load, so it is loaded when something is first
// rendered. The public functions (scene_renderer.h, slab_renderer.h, flat_draw.h) forward to this
// table (render_forward.cpp); the implementations are in namespace xg::gl_impl.
#include "core/render/flat_draw.h"
#include "core/render/scene_renderer.h"
#include "core/render/slab_renderer.h"

namespace xg {

struct RenderApi {
  Scene (*render_top_down)(const std::vector<RenderItem>&, const TopDownOptions&);
  RgbdFrame (*render_camera)(const std::vector<RenderItem>&, const CameraRenderOptions&);
  void (*render_slab)(const std::vector<Eigen::Vector3f>&, const std::vector<uint8_t>&,
                      const FootprintGrid&, double, double, std::vector<Bitmap>&);
  cv::Mat (*draw_flat_batches)(int, int, const FlatBatch&, const FlatBatch&, const FlatBatch&,
                               float);
};

namespace gl_impl {
Scene render_top_down(const std::vector<RenderItem>& items, const TopDownOptions& options);
RgbdFrame render_camera(const std::vector<RenderItem>& items, const CameraRenderOptions& options);
void render_slab(const std::vector<Eigen::Vector3f>& triangles, const std::vector<uint8_t>& part,
                 const FootprintGrid& grid, double d_top, double d_bottom,
                 std::vector<Bitmap>& out);
cv::Mat draw_flat_batches(int width, int height, const FlatBatch& under, const FlatBatch& solid,
                          const FlatBatch& lines, float line_width);
}  // namespace gl_impl

}  // namespace xg
