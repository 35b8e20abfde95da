#include "core/render/gl_functions.h"

#include <GL/osmesa.h>

#include "core/common/error.h"

namespace xg::gl_impl {

namespace {
template <typename Fn>
void resolve(Fn& fn, const char* name) {
  fn = reinterpret_cast<Fn>(OSMesaGetProcAddress(name));
  if (!fn) fail("gl_functions: OSMesa does not provide ", name);
}
}  // namespace

const GlFunctions& gl_functions() {
  static const GlFunctions table = [] {
    GlFunctions t{};
#undef glClear
#undef glClearColor
#undef glClearDepth
#undef glClearStencil
#undef glColor4ub
#undef glColorMask
#undef glColorPointer
#undef glDepthFunc
#undef glDepthMask
#undef glDisable
#undef glDisableClientState
#undef glDrawArrays
#undef glEnable
#undef glEnableClientState
#undef glFrustum
#undef glGetError
#undef glLineWidth
#undef glLoadIdentity
#undef glLoadMatrixd
#undef glLogicOp
#undef glMatrixMode
#undef glOrtho
#undef glPixelStorei
#undef glReadPixels
#undef glScalef
#undef glShadeModel
#undef glStencilFunc
#undef glStencilMask
#undef glStencilOp
#undef glTranslated
#undef glVertexPointer
#undef glViewport
    resolve(t.Clear, "glClear");
    resolve(t.ClearColor, "glClearColor");
    resolve(t.ClearDepth, "glClearDepth");
    resolve(t.ClearStencil, "glClearStencil");
    resolve(t.Color4ub, "glColor4ub");
    resolve(t.ColorMask, "glColorMask");
    resolve(t.ColorPointer, "glColorPointer");
    resolve(t.DepthFunc, "glDepthFunc");
    resolve(t.DepthMask, "glDepthMask");
    resolve(t.Disable, "glDisable");
    resolve(t.DisableClientState, "glDisableClientState");
    resolve(t.DrawArrays, "glDrawArrays");
    resolve(t.Enable, "glEnable");
    resolve(t.EnableClientState, "glEnableClientState");
    resolve(t.Frustum, "glFrustum");
    resolve(t.GetError, "glGetError");
    resolve(t.LineWidth, "glLineWidth");
    resolve(t.LoadIdentity, "glLoadIdentity");
    resolve(t.LoadMatrixd, "glLoadMatrixd");
    resolve(t.LogicOp, "glLogicOp");
    resolve(t.MatrixMode, "glMatrixMode");
    resolve(t.Ortho, "glOrtho");
    resolve(t.PixelStorei, "glPixelStorei");
    resolve(t.ReadPixels, "glReadPixels");
    resolve(t.Scalef, "glScalef");
    resolve(t.ShadeModel, "glShadeModel");
    resolve(t.StencilFunc, "glStencilFunc");
    resolve(t.StencilMask, "glStencilMask");
    resolve(t.StencilOp, "glStencilOp");
    resolve(t.Translated, "glTranslated");
    resolve(t.VertexPointer, "glVertexPointer");
    resolve(t.Viewport, "glViewport");
    return t;
  }();
  return table;
}

}  // namespace xg::gl_impl
