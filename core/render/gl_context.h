#pragma once
// OffscreenContext: the one place that creates an OpenGL context, here OSMesa (software,
// headless), RGBA8 with a depth and an 8-bit stencil buffer. One context per thread.
#include <cstdint>
#include <vector>

namespace xg::gl_impl {

class OffscreenContext {
 public:
  // The calling thread's context, created on first use, made current with at least
  // width x height pixels. Throws xg::Error when OSMesa cannot create a context.
  static OffscreenContext& acquire(int width, int height);

  int width() const { return width_; }
  int height() const { return height_; }
  ~OffscreenContext();

 private:
  OffscreenContext();
  void resize(int width, int height);
  void* context_ = nullptr;  // OSMesaContext
  std::vector<uint8_t> buffer_;
  int width_ = 0;
  int height_ = 0;
};

}  // namespace xg::gl_impl
