// libxgrasp_render.so: the entry point of the OpenGL renderers (render_api.h).
#include "core/render/render_api.h"

extern "C" __attribute__((visibility("default"))) const xg::RenderApi* xgrasp_render_api() {
  namespace impl = xg::gl_impl;
  static const xg::RenderApi api{&impl::render_top_down, &impl::render_camera, &impl::render_slab,
                                 &impl::draw_flat_batches};
  return &api;
}
