// OpenGL objects of the scene: vertex buffers and off-screen framebuffers, created on the current
// context and released explicitly (SceneRenderer makes its context current first).
#pragma once

#include <string>
#include <vector>

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/gl.h>
#include <GL/glext.h>
#include <tl/expected.hpp>

#include "render/meshes.h"

namespace boomsim::render {

// A vertex array over one buffer of Vertex.
struct VertexBuffer {
  GLuint vao = 0, vbo = 0;
  GLsizei count = 0;
  void upload(const std::vector<Vertex>& vertices, GLenum usage);
  // Overwrites the buffer's first vertices (it was uploaded at least this large); they become
  // what draw() draws.
  void update(const std::vector<Vertex>& vertices);
  void draw(GLsizei n) const;
  void release();
};

// An off-screen framebuffer: colour (a texture, so that a later pass can read it, or a
// renderbuffer when multisampled) and 24-bit depth.
struct RenderTarget {
  GLuint fbo = 0, color = 0, depth = 0;
  bool texture = false;  // colour and depth are textures (single-sampled targets)
  tl::expected<void, std::string> create(int w, int h, int samples);
  void release();
};

// Copies colour and depth (or colour only) between framebuffers of the same size.
void blit(GLuint from, GLuint to, int w, int h, bool depth);

}  // namespace boomsim::render
