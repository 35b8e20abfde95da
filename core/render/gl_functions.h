#pragma once
// The OpenGL functions the renderers call, taken from OSMesa itself (OSMesaGetProcAddress) rather
// than bound by name: a process that also loads GLVND's libGL.so / libOpenGL.so (LibTorch's
// OpenCV and Qt dependencies do) would otherwise bind glReadPixels and the rest to GLVND's
// dispatch, which has no current context there and draws nothing. Include this instead of
// <GL/gl.h> in the render plugin's sources; the gl* names below become calls through the table.
#include <GL/gl.h>

namespace xg::gl_impl {

struct GlFunctions {
  decltype(&::glClear) Clear;
  decltype(&::glClearColor) ClearColor;
  decltype(&::glClearDepth) ClearDepth;
  decltype(&::glClearStencil) ClearStencil;
  decltype(&::glColor4ub) Color4ub;
  decltype(&::glColorMask) ColorMask;
  decltype(&::glColorPointer) ColorPointer;
  decltype(&::glDepthFunc) DepthFunc;
  decltype(&::glDepthMask) DepthMask;
  decltype(&::glDisable) Disable;
  decltype(&::glDisableClientState) DisableClientState;
  decltype(&::glDrawArrays) DrawArrays;
  decltype(&::glEnable) Enable;
  decltype(&::glEnableClientState) EnableClientState;
  decltype(&::glFrustum) Frustum;
  decltype(&::glGetError) GetError;
  decltype(&::glLineWidth) LineWidth;
  decltype(&::glLoadIdentity) LoadIdentity;
  decltype(&::glLoadMatrixd) LoadMatrixd;
  decltype(&::glLogicOp) LogicOp;
  decltype(&::glMatrixMode) MatrixMode;
  decltype(&::glOrtho) Ortho;
  decltype(&::glPixelStorei) PixelStorei;
  decltype(&::glReadPixels) ReadPixels;
  decltype(&::glScalef) Scalef;
  decltype(&::glShadeModel) ShadeModel;
  decltype(&::glStencilFunc) StencilFunc;
  decltype(&::glStencilMask) StencilMask;
  decltype(&::glStencilOp) StencilOp;
  decltype(&::glTranslated) Translated;
  decltype(&::glVertexPointer) VertexPointer;
  decltype(&::glViewport) Viewport;
};

// The table, resolved on first use (the calling thread needs no current context for that).
// Throws xg::Error naming a function OSMesa does not provide.
const GlFunctions& gl_functions();

}  // namespace xg::gl_impl

#define glClear (::xg::gl_impl::gl_functions().Clear)
#define glClearColor (::xg::gl_impl::gl_functions().ClearColor)
#define glClearDepth (::xg::gl_impl::gl_functions().ClearDepth)
#define glClearStencil (::xg::gl_impl::gl_functions().ClearStencil)
#define glColor4ub (::xg::gl_impl::gl_functions().Color4ub)
#define glColorMask (::xg::gl_impl::gl_functions().ColorMask)
#define glColorPointer (::xg::gl_impl::gl_functions().ColorPointer)
#define glDepthFunc (::xg::gl_impl::gl_functions().DepthFunc)
#define glDepthMask (::xg::gl_impl::gl_functions().DepthMask)
#define glDisable (::xg::gl_impl::gl_functions().Disable)
#define glDisableClientState (::xg::gl_impl::gl_functions().DisableClientState)
#define glDrawArrays (::xg::gl_impl::gl_functions().DrawArrays)
#define glEnable (::xg::gl_impl::gl_functions().Enable)
#define glEnableClientState (::xg::gl_impl::gl_functions().EnableClientState)
#define glFrustum (::xg::gl_impl::gl_functions().Frustum)
#define glGetError (::xg::gl_impl::gl_functions().GetError)
#define glLineWidth (::xg::gl_impl::gl_functions().LineWidth)
#define glLoadIdentity (::xg::gl_impl::gl_functions().LoadIdentity)
#define glLoadMatrixd (::xg::gl_impl::gl_functions().LoadMatrixd)
#define glLogicOp (::xg::gl_impl::gl_functions().LogicOp)
#define glMatrixMode (::xg::gl_impl::gl_functions().MatrixMode)
#define glOrtho (::xg::gl_impl::gl_functions().Ortho)
#define glPixelStorei (::xg::gl_impl::gl_functions().PixelStorei)
#define glReadPixels (::xg::gl_impl::gl_functions().ReadPixels)
#define glScalef (::xg::gl_impl::gl_functions().Scalef)
#define glShadeModel (::xg::gl_impl::gl_functions().ShadeModel)
#define glStencilFunc (::xg::gl_impl::gl_functions().StencilFunc)
#define glStencilMask (::xg::gl_impl::gl_functions().StencilMask)
#define glStencilOp (::xg::gl_impl::gl_functions().StencilOp)
#define glTranslated (::xg::gl_impl::gl_functions().Translated)
#define glVertexPointer (::xg::gl_impl::gl_functions().VertexPointer)
#define glViewport (::xg::gl_impl::gl_functions().Viewport)
