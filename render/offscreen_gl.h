// An off-screen OpenGL 4.5 core context on OSMesa (llvmpipe): no window, no X server, no GPU.
// The context renders into a buffer we own, row 0 at the top, RGBA.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <tl/expected.hpp>

namespace boomsim::render {

class OffscreenGl {
 public:
  // Creates the context and makes it current on the calling thread.
  static tl::expected<std::unique_ptr<OffscreenGl>, std::string> create(int width, int height);
  ~OffscreenGl();
  OffscreenGl(const OffscreenGl&) = delete;
  OffscreenGl& operator=(const OffscreenGl&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  const std::string& version() const { return version_; }    // GL_VERSION
  const std::string& renderer() const { return renderer_; }  // GL_RENDERER
  // Makes this context current on the calling thread (several may exist; GL calls go to the
  // current one).
  void make_current();
  // Waits for GL (glFinish) and returns the default framebuffer: RGBA, row 0 at the top.
  const std::uint8_t* finish();

 private:
  OffscreenGl() = default;
  void* context_ = nullptr;
  int width_ = 0, height_ = 0;
  std::vector<std::uint8_t> buffer_;
  std::string version_, renderer_;
};

// glibc's default malloc thresholds make llvmpipe page-fault on every frame; raising them made
// rendering 2-3x faster here (see docs/DEPENDENCIES.md). Called once before the first context.
void tune_allocator_for_rendering();

// Unless LP_NUM_THREADS is set, gives llvmpipe one rasterizer thread fewer than the cores this
// process may run on (at least one): the video's encoder runs beside it, and on 2 cores a second
// rasterizer thread only contends with it (measured: no faster end to end, see README Speed).
// Call at start-up, before other threads and the first context.
void default_llvmpipe_threads();

}  // namespace boomsim::render
