// The PNG module's entry point: the only symbol boomsim-png.so exports. boomsim-render.so starts
// loading it as its first figure is drawn (render/png.h).
#include "render/module.h"
#include "render/png.h"

extern "C" __attribute__((visibility("default"))) const boomsim::render::PngModule*
boomsim_png_module() {
  using namespace boomsim::render;
  static const PngModule module{kRenderModuleAbi, render_module_build(), encode_png};
  return &module;
}
