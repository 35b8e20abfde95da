// Plugin side (libxgrasp_render.so) of core/render/flat_draw.h.
#include "core/render/flat_draw.h"

#include "core/render/gl_functions.h"

#include "core/common/error.h"
#include "core/render/gl_context.h"
#include "core/render/render_api.h"

namespace xg::gl_impl {

namespace {
void draw(const FlatBatch& b, GLenum mode) {
  if (b.xyz.empty()) return;
  glVertexPointer(3, GL_FLOAT, 0, b.xyz.data());
  glColorPointer(3, GL_UNSIGNED_BYTE, 0, b.rgb.data());
  glDrawArrays(mode, 0, GLsizei(b.xyz.size() / 3));
}
}  // namespace

cv::Mat draw_flat_batches(int W, int H, const FlatBatch& under, const FlatBatch& solid,
                          const FlatBatch& lines, float line_width) {
  for (const FlatBatch* b : {&under, &solid, &lines})
    if (b->rgb.size() != b->xyz.size())
      fail("draw_flat_batches: ", b->xyz.size(), " coordinates but ", b->rgb.size(), " colours");
  OffscreenContext::acquire(W, H);
  glViewport(0, 0, W, H);
  glDisable(GL_STENCIL_TEST);
  glDisable(GL_COLOR_LOGIC_OP);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glDisable(GL_LIGHTING);
  glDisable(GL_TEXTURE_2D);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glClearColor(1, 1, 1, 1);
  glClearDepth(1);
  glDepthMask(GL_TRUE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(0, W, H, 0, -4, 4);  // pixel coordinates, y down; eye-space z = depth
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);
  glDisable(GL_DEPTH_TEST);  // panes and grid behind everything, in drawing order
  draw(under, GL_TRIANGLES);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glLineWidth(line_width);
  draw(solid, GL_TRIANGLES);
  glDepthMask(GL_FALSE);
  draw(lines, GL_LINES);
  glDepthMask(GL_TRUE);
  glDisableClientState(GL_COLOR_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
  cv::Mat rgba(H, W, CV_8UC4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, W, H, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
  if (GLenum err = glGetError(); err != GL_NO_ERROR) fail("draw_flat_batches: OpenGL error ", err);
  cv::flip(rgba, rgba, 0);  // GL rows go up
  return rgba;
}

}  // namespace xg::gl_impl
