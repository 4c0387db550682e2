// The scene's GLSL sources (lit meshes, ground grid, FXAA, rectangle copies) and the compiling
// and linking of them into ScenePrograms (render/scene_shaders.h).
#include "render/scene_shaders.h"

#include <string>
#include <tuple>

namespace boomsim::render {
namespace {

const char* const kLitVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 color;
uniform mat4 view_projection;
uniform vec3 offset;
out vec3 v_world;
out vec3 v_normal;
out vec3 v_color;
void main() {
  v_world = position + offset;
  v_normal = normal;
  v_color = color;
  gl_Position = view_projection * vec4(v_world, 1.0);
})";

// Blinn-Phong: one directional light, a sky/ground hemisphere ambient, two-sided.
const char* const kLitFragment = R"(#version 330 core
in vec3 v_world;
in vec3 v_normal;
in vec3 v_color;
uniform vec3 eye;
uniform vec3 light;
uniform float unlit;
uniform float opacity;
out vec4 frag;
void main() {
  vec3 n = normalize(v_normal);
  vec3 v = normalize(eye - v_world);
  if (dot(n, v) < 0.0) n = -n;
  float diffuse = max(dot(n, light), 0.0);
  float specular = pow(max(dot(n, normalize(light + v)), 0.0), 48.0) * 0.22;
  vec3 ambient = mix(vec3(0.30, 0.29, 0.28), vec3(0.45, 0.47, 0.50), 0.5 + 0.5 * n.y);
  vec3 lit = v_color * (ambient + 0.72 * diffuse) + vec3(specular);
  frag = vec4(mix(lit, v_color, unlit), opacity);
})";

const char* const kGroundVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
uniform mat4 view_projection;
out vec3 v_world;
void main() {
  v_world = position;
  gl_Position = view_projection * vec4(position, 1.0);
})";

// A 1 m grid with a 5 m major grid, anti-aliased by the screen-space derivative, fading out
// with distance; lines of either direction fade where they come closer than about 6 pixels, so
// that the far ground is calm instead of a moire.
const char* const kGroundFragment = R"(#version 330 core
in vec3 v_world;
uniform vec3 horizon;
uniform vec2 centre;
out vec4 frag;
float line(float spacing, float width) {
  vec2 c = v_world.xz / spacing;
  vec2 w = fwidth(c);
  vec2 d = abs(fract(c - 0.5) - 0.5) / w;
  vec2 l = (1.0 - min(d / width, 1.0)) * (1.0 - smoothstep(0.07, 0.17, w));
  return max(l.x, l.y);
}
void main() {
  vec3 c = vec3(0.80, 0.81, 0.78);
  c = mix(c, vec3(0.60, 0.61, 0.59), 0.7 * line(1.0, 1.0));
  c = mix(c, vec3(0.42, 0.43, 0.42), 0.9 * line(5.0, 1.4));
  float fade = smoothstep(22.0, 60.0, length(v_world.xz - centre));
  frag = vec4(mix(c, horizon, fade), 1.0);
})";

const char* const kScreenVertex = R"(#version 330 core
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0);
})";

// Rectangles given in normalized device coordinates (where FXAA runs on part of the frame).
const char* const kRectVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
void main() { gl_Position = vec4(position.xy, 0.0, 1.0); })";

// Copies colour and depth texel for texel (restoring the background under what moved).
const char* const kCopyFragment = R"(#version 330 core
uniform sampler2D image;
uniform sampler2D depth;
out vec4 frag;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  frag = texelFetch(image, p, 0);
  gl_FragDepth = texelFetch(depth, p, 0).r;
})";

// FXAA in the spirit of Lottes' FXAA 3.11 "console" variant: find the edge direction from the
// luma of the four diagonal neighbours, blend along it, reject blends that leave the local range.
const char* const kFxaaFragment = R"(#version 330 core
uniform sampler2D image;
uniform vec2 texel;
out vec4 frag;
float luma(vec3 c) { return dot(c, vec3(0.299, 0.587, 0.114)); }
float tap(ivec2 p) { return luma(texelFetch(image, p, 0).rgb); }
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec3 m = texelFetch(image, p, 0).rgb;
  float lm = luma(m);
  float nw = tap(p + ivec2(-1, 1)), ne = tap(p + ivec2(1, 1));
  float sw = tap(p + ivec2(-1, -1)), se = tap(p + ivec2(1, -1));
  float lo = min(lm, min(min(nw, ne), min(sw, se)));
  float hi = max(lm, max(max(nw, ne), max(sw, se)));
  if (hi - lo < max(0.0625, hi * 0.166)) { frag = vec4(m, 1.0); return; }
  vec2 dir = vec2(-((nw + ne) - (sw + se)), (nw + sw) - (ne + se));
  float reduce = max((nw + ne + sw + se) * 0.03125, 1.0 / 128.0);
  float scale = 1.0 / (min(abs(dir.x), abs(dir.y)) + reduce);
  dir = clamp(dir * scale, vec2(-8.0), vec2(8.0)) * texel;
  vec2 uv = (vec2(p) + 0.5) * texel;
  vec3 a = 0.5 * (texture(image, uv + dir * (1.0 / 3.0 - 0.5)).rgb +
                  texture(image, uv + dir * (2.0 / 3.0 - 0.5)).rgb);
  vec3 b = a * 0.5 + 0.25 * (texture(image, uv - dir * 0.5).rgb +
                             texture(image, uv + dir * 0.5).rgb);
  float lb = luma(b);
  frag = vec4((lb < lo || lb > hi) ? a : b, 1.0);
})";

GLuint compile(GLenum type, const char* source, std::string& error) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    error = std::string("shader did not compile: ") + log;
  }
  return shader;
}

tl::expected<GLuint, std::string> link_program(const char* vertex, const char* fragment) {
  std::string error;
  const GLuint vs = compile(GL_VERTEX_SHADER, vertex, error);
  const GLuint fs = compile(GL_FRAGMENT_SHADER, fragment, error);
  const GLuint p = glCreateProgram();
  glAttachShader(p, vs);
  glAttachShader(p, fs);
  glLinkProgram(p);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok && error.empty()) {
    char log[2048];
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    error = std::string("shader program did not link: ") + log;
  }
  if (!error.empty()) return tl::unexpected(error);
  return p;
}

}  // namespace

tl::expected<void, std::string> ScenePrograms::create() {
  for (auto [target, vs, fs] : {std::tuple{&lit, kLitVertex, kLitFragment},
                                std::tuple{&ground, kGroundVertex, kGroundFragment},
                                std::tuple{&fxaa, kScreenVertex, kFxaaFragment},
                                std::tuple{&fxaa_rects, kRectVertex, kFxaaFragment},
                                std::tuple{&copy_rects, kRectVertex, kCopyFragment}}) {
    auto p = link_program(vs, fs);
    if (!p) return tl::unexpected(p.error());
    *target = *p;
  }
  return {};
}

void ScenePrograms::release() {
  for (GLuint p : {lit, ground, fxaa, fxaa_rects, copy_rects}) {
    if (p) glDeleteProgram(p);
  }
}

}  // namespace boomsim::render
