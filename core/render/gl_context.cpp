#include "core/render/gl_context.h"

#include <GL/osmesa.h>

#include "core/common/error.h"

namespace xg::gl_impl {

OffscreenContext::OffscreenContext() {
  context_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (!context_) fail("OffscreenContext: OSMesaCreateContextExt failed (is libosmesa6 installed?)");
}

OffscreenContext::~OffscreenContext() {
  if (context_) OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
}

void OffscreenContext::resize(int width, int height) {
  if (width <= 0 || height <= 0 || width > 8192 || height > 8192)
    fail("OffscreenContext: bad size ", width, " x ", height);
  if (width != width_ || height != height_) {
    buffer_.assign(size_t(width) * height * 4, 0);
    width_ = width;
    height_ = height;
  }
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(context_), buffer_.data(), GL_UNSIGNED_BYTE,
                         width, height))
    fail("OffscreenContext: OSMesaMakeCurrent failed for ", width, " x ", height);
}

OffscreenContext& OffscreenContext::acquire(int width, int height) {
  thread_local OffscreenContext context;
  context.resize(width, height);
  return context;
}

}  // namespace xg::gl_impl
