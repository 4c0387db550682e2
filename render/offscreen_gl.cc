// OffscreenGl: OSMesa core-profile context (Mesa 22.3: asking for 3.3 core gives 4.5).
#include "render/offscreen_gl.h"

#include <malloc.h>
#include <sched.h>

#include <algorithm>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/osmesa.h>

namespace boomsim::render {

tl::expected<std::unique_ptr<OffscreenGl>, std::string> OffscreenGl::create(int width, int height) {
  const int attributes[] = {OSMESA_FORMAT,
                            OSMESA_RGBA,
                            OSMESA_DEPTH_BITS,
                            24,
                            OSMESA_STENCIL_BITS,
                            0,
                            OSMESA_PROFILE,
                            OSMESA_CORE_PROFILE,
                            OSMESA_CONTEXT_MAJOR_VERSION,
                            3,
                            OSMESA_CONTEXT_MINOR_VERSION,
                            3,
                            0};
  std::unique_ptr<OffscreenGl> gl(new OffscreenGl);
  gl->context_ = OSMesaCreateContextAttribs(attributes, nullptr);
  if (!gl->context_) {
    return tl::unexpected(std::string(
        "OSMesa could not create an OpenGL 3.3 core context (is Mesa's libosmesa6 installed?)"));
  }
  gl->width_ = width;
  gl->height_ = height;
  gl->buffer_.assign(static_cast<std::size_t>(width) * height * 4, 0);
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(gl->context_), gl->buffer_.data(),
                         GL_UNSIGNED_BYTE, width, height)) {
    OSMesaDestroyContext(static_cast<OSMesaContext>(gl->context_));
    gl->context_ = nullptr;
    return tl::unexpected("OSMesa could not make a " + std::to_string(width) + "x" +
                          std::to_string(height) + " context current");
  }
  OSMesaPixelStore(OSMESA_Y_UP, 0);
  auto text = [](GLenum name) {
    const GLubyte* s = glGetString(name);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("unknown");
  };
  gl->version_ = text(GL_VERSION);
  gl->renderer_ = text(GL_RENDERER);
  return gl;
}

OffscreenGl::~OffscreenGl() {
  if (!context_) return;
  if (OSMesaGetCurrentContext() == context_) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
  OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
}

void OffscreenGl::make_current() {
  if (OSMesaGetCurrentContext() != context_) {
    OSMesaMakeCurrent(static_cast<OSMesaContext>(context_), buffer_.data(), GL_UNSIGNED_BYTE,
                      width_, height_);
    OSMesaPixelStore(OSMESA_Y_UP, 0);
  }
}

const std::uint8_t* OffscreenGl::finish() {
  glFinish();
  return buffer_.data();
}

void default_llvmpipe_threads() {
  if (std::getenv("LP_NUM_THREADS")) return;
  cpu_set_t allowed;
  const int cores = sched_getaffinity(0, sizeof allowed, &allowed) == 0
                        ? CPU_COUNT(&allowed)
                        : static_cast<int>(std::thread::hardware_concurrency());
  setenv("LP_NUM_THREADS", std::to_string(std::max(1, cores - 1)).c_str(), 0);
}

void tune_allocator_for_rendering() {
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_MMAP_THRESHOLD, 256 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
  });
}

}  // namespace boomsim::render
