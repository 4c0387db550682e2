// The video module's entry point: the only symbol boomsim-video.so exports. boomsim-render.so
// loads it for the first video (render/module.h).
#include "render/module.h"
#include "render/offscreen_gl.h"
#include "render/video.h"

extern "C" __attribute__((visibility("default"))) const boomsim::render::VideoModule*
boomsim_video_module() {
  using namespace boomsim::render;
  // Loaded by load_video before the caller starts any thread of its own (setenv is not
  // thread-safe), and before the first GL context reads LP_NUM_THREADS.
  default_llvmpipe_threads();
  static const VideoModule module{kRenderModuleAbi, render_module_build(), write_video};
  return &module;
}
