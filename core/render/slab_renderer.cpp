#include "core/render/slab_renderer.h"

#include "core/render/gl_functions.h"

#include <algorithm>

#include "core/common/error.h"
#include "core/render/gl_context.h"
#include "core/render/render_api.h"

namespace xg::gl_impl {

void render_slab(const std::vector<Eigen::Vector3f>& triangles, const std::vector<uint8_t>& part,
                 const FootprintGrid& grid, double d_top, double d_bottom,
                 std::vector<Bitmap>& out) {
  if (triangles.empty()) return;
  if (!(d_bottom > d_top)) fail("render_slab: empty slab [", d_top, ", ", d_bottom, "]");
  if (part.size() * 3 != triangles.size())
    fail("render_slab: ", part.size(), " part ids for ", triangles.size() / 3, " triangles");
  if (out.empty() || out.size() > 8) fail("render_slab: 1 to 8 parts, got ", out.size());
  // Runs of consecutive triangles with the same part, drawn with that part's bit.
  std::vector<std::pair<GLint, GLsizei>> runs;
  std::vector<uint8_t> run_part;
  for (size_t t = 0; t < part.size(); ++t) {
    if (part[t] >= out.size()) fail("render_slab: part id ", int(part[t]), " >= ", out.size());
    if (runs.empty() || run_part.back() != part[t]) {
      runs.push_back({GLint(t * 3), 0});
      run_part.push_back(part[t]);
    }
    runs.back().second += 3;
  }
  const int n = grid.size;
  OffscreenContext::acquire(n, n);
  float d_min = triangles[0].z();
  for (const auto& v : triangles) d_min = std::min(d_min, v.z());
  const double half = n / 2.0 * grid.cell_m;
  // CAD meshes have edges on the symmetry planes, exactly where cell centres fall; a tiny offset
  // keeps rays off those edges so the stencil parity stays right.
  const double jitter = 0.0137 * grid.cell_m;

  glViewport(0, 0, n, n);
  glDisable(GL_CULL_FACE);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_LIGHTING);
  glDisable(GL_BLEND);
  glClearColor(0, 0, 0, 0);
  glClearStencil(0);
  glClear(GL_COLOR_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glScalef(1, 1, -1);  // eye z = -d, so glOrtho's near/far are depths
  glEnableClientState(GL_VERTEX_ARRAY);
  glVertexPointer(3, GL_FLOAT, sizeof(Eigen::Vector3f), triangles.data());

  // Pass 1: parity of surfaces above the slab top -> stencil bit.
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(-half + jitter, half + jitter, -half + jitter, half + jitter, double(d_min) - 1.0, d_top);
  glEnable(GL_STENCIL_TEST);
  glStencilFunc(GL_ALWAYS, 0, 0xff);
  glStencilOp(GL_KEEP, GL_KEEP, GL_INVERT);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  for (size_t r = 0; r < runs.size(); ++r) {
    glStencilMask(1u << run_part[r]);
    glDrawArrays(GL_TRIANGLES, runs[r].first, runs[r].second);
  }
  glStencilMask(0xff);

  // Pass 2: surfaces inside the slab OR their part bit into the red channel.
  glDisable(GL_STENCIL_TEST);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glEnable(GL_COLOR_LOGIC_OP);
  glLogicOp(GL_OR);
  glLoadIdentity();
  glOrtho(-half + jitter, half + jitter, -half + jitter, half + jitter, d_top, d_bottom);
  for (size_t r = 0; r < runs.size(); ++r) {
    glColor4ub(GLubyte(1u << run_part[r]), 0, 0, 255);
    glDrawArrays(GL_TRIANGLES, runs[r].first, runs[r].second);
  }
  glDisable(GL_COLOR_LOGIC_OP);
  glDisableClientState(GL_VERTEX_ARRAY);

  std::vector<uint8_t> rgba(size_t(n) * n * 4), stencil(size_t(n) * n);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, n, n, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  glReadPixels(0, 0, n, n, GL_STENCIL_INDEX, GL_UNSIGNED_BYTE, stencil.data());
  if (GLenum err = glGetError(); err != GL_NO_ERROR) fail("render_slab: OpenGL error ", err);
  for (int r = 0; r < n; ++r) {
    int y = n - 1 - r;  // GL rows go up, grid rows go down
    for (int x = 0; x < n; ++x) {
      size_t k = size_t(r) * n + x;
      unsigned bits = rgba[k * 4] | stencil[k];
      if (!bits) continue;
      for (size_t p = 0; p < out.size(); ++p)
        if (bits & (1u << p)) out[p].set(x, y);
    }
  }
}

}  // namespace xg::gl_impl
