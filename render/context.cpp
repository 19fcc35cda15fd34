#include "render/context.h"

#include <GL/osmesa.h>

#include <cstdlib>
#include <mutex>

#include "common/error.h"

namespace alvinn::render {

struct GlContext::Impl {
  OSMesaContext ctx = nullptr;
};

namespace {

// llvmpipe's worker threads cost more than they give at a few thousand pixels, and they
// stop per-thread contexts from scaling. Set once, before Mesa reads it at context creation.
void default_llvmpipe_threads() {
  static std::once_flag once;
  std::call_once(once, [] { setenv("LP_NUM_THREADS", "0", /*overwrite=*/0); });
}

std::string gl_string(GLenum name) {
  const GLubyte* s = glGetString(name);
  return s ? reinterpret_cast<const char*>(s) : "";
}

}  // namespace

GlContext::GlContext(int width_px, int height_px)
    : impl_(std::make_unique<Impl>()), width_(width_px), height_(height_px) {
  const std::string what =
      "OSMesa context " + std::to_string(width_px) + "x" + std::to_string(height_px);
  if (width_px <= 0 || height_px <= 0) throw Error(what, "size must be positive");
  default_llvmpipe_threads();

  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_COMPAT_PROFILE,
                         0};
  impl_->ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!impl_->ctx) throw Error(what, "OSMesaCreateContextAttribs failed (is Mesa installed?)");

  // OSMesa's limits are only known with a current context, so check the size against
  // them after binding a 1x1 scratch buffer: a too-large buffer must fail loudly, never
  // render black.
  std::uint8_t scratch[4] = {};
  if (!OSMesaMakeCurrent(impl_->ctx, scratch, GL_UNSIGNED_BYTE, 1, 1)) {
    OSMesaDestroyContext(impl_->ctx);
    impl_->ctx = nullptr;
    throw Error(what, "OSMesaMakeCurrent failed");
  }
  GLint max_w = 0, max_h = 0;
  OSMesaGetIntegerv(OSMESA_MAX_WIDTH, &max_w);
  OSMesaGetIntegerv(OSMESA_MAX_HEIGHT, &max_h);
  if (width_px > max_w || height_px > max_h) {
    OSMesaDestroyContext(impl_->ctx);
    impl_->ctx = nullptr;
    throw Error(what, "larger than OSMesa's maximum " + std::to_string(max_w) + "x" +
                          std::to_string(max_h));
  }
  buffer_.assign(static_cast<std::size_t>(width_px) * height_px * 4, 0);
  if (!OSMesaMakeCurrent(impl_->ctx, buffer_.data(), GL_UNSIGNED_BYTE, width_, height_)) {
    OSMesaDestroyContext(impl_->ctx);
    impl_->ctx = nullptr;
    throw Error(what, "OSMesaMakeCurrent failed for the frame buffer");
  }
  OSMesaPixelStore(OSMESA_Y_UP, 0);

  renderer_ = gl_string(GL_RENDERER);
  version_ = gl_string(GL_VERSION);
  // A NULL renderer means some other libGL answered our gl* calls: every frame would be
  // silently black (see FACTS.md). Only Mesa's llvmpipe is what we measured and expect.
  if (renderer_.find("llvmpipe") == std::string::npos) {
    OSMesaDestroyContext(impl_->ctx);
    impl_->ctx = nullptr;
    throw Error(what, "GL_RENDERER is '" + renderer_ +
                          "', expected Mesa llvmpipe (is a system libGL linked before "
                          "libOSMesa, or GALLIUM_DRIVER set?)");
  }
}

GlContext::~GlContext() {
  if (impl_ && impl_->ctx) {
    if (OSMesaGetCurrentContext() == impl_->ctx) {
      OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
    }
    OSMesaDestroyContext(impl_->ctx);
  }
}

void GlContext::make_current() {
  if (OSMesaGetCurrentContext() == impl_->ctx) return;
  if (!OSMesaMakeCurrent(impl_->ctx, buffer_.data(), GL_UNSIGNED_BYTE, width_, height_)) {
    throw Error("OSMesa context " + std::to_string(width_) + "x" + std::to_string(height_),
                "OSMesaMakeCurrent failed");
  }
  // Rows top-down so the buffer wraps directly as an image.
  OSMesaPixelStore(OSMESA_Y_UP, 0);
}

}  // namespace alvinn::render
