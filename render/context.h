#pragma once
// RAII wrapper of one OSMesa (llvmpipe) off-screen OpenGL context. The only file besides
// the rasteriser that touches OSMesa. One context per thread: a context may be current on
// one thread at a time.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace alvinn::render {

// An OSMesa compatibility-profile context with an RGBA8 colour buffer of a fixed size and
// a depth buffer, rows stored top-down (row 0 = top of the image). Owns the buffer.
class GlContext {
 public:
  // Creates the context and its width_px × height_px buffer and makes it current on the
  // calling thread. Sets LP_NUM_THREADS=0 in the process (if unset) before the first
  // context, which is faster at our sizes. Throws alvinn::Error if OSMesa cannot make
  // the context or buffer (bad size, out of memory) or the GL renderer is not llvmpipe.
  GlContext(int width_px, int height_px);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  // Makes this context current on the calling thread (cheap when it already is). Throws
  // alvinn::Error if OSMesa refuses.
  void make_current();

  int width() const { return width_; }
  int height() const { return height_; }
  // The RGBA8 pixels of the last frame, top-down, width*height*4 bytes; valid after
  // glFinish. Owned by the context.
  const std::uint8_t* rgba() const { return buffer_.data(); }

  // GL_RENDERER and GL_VERSION strings, read at creation.
  const std::string& renderer_name() const { return renderer_; }
  const std::string& version() const { return version_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int width_ = 0, height_ = 0;
  std::vector<std::uint8_t> buffer_;
  std::string renderer_, version_;
};

}  // namespace alvinn::render
