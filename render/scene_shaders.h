// The shader programs the scene draws with, compiled and linked on the current GL context (the
// GLSL text is in scene_shaders.cc).
#pragma once

#include <string>

#include <tl/expected.hpp>

#include "render/scene_gl.h"

namespace boomsim::render {

// 0 where not linked (yet).
struct ScenePrograms {
  GLuint lit = 0;         // meshes, paths and booms: Blinn-Phong, or their colour unlit
  GLuint ground = 0;      // the ground grid, fading into the backdrop
  GLuint fxaa = 0;        // FXAA over the whole frame: one triangle, no vertex buffer
  GLuint fxaa_rects = 0;  // FXAA on rectangles
  GLuint copy_rects = 0;  // colour and depth copied on rectangles
  // Links them in this order; the first failure is the error (those before it stay, to release).
  tl::expected<void, std::string> create();
  void release();
};

}  // namespace boomsim::render
