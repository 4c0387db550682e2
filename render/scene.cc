// SceneRenderer: shaders, buffers and per-frame geometry of the boom scene.
#include "render/scene.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <opencv2/imgproc.hpp>

#include "render/meshes.h"
#include "render/offscreen_gl.h"
#include "render/overlay.h"
#include "sim/model.h"

namespace boomsim::render {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3f;

constexpr double kPi = std::numbers::pi;
constexpr float kGround = -2.4f;  // ground level below boom 1's pin [m], as in make_meshes.py
// Box sections of the booms: in-plane half height, out-of-plane half width [m].
constexpr float kBoomHalfHeight[2] = {0.26f, 0.21f};
constexpr float kBoomHalfWidth[2] = {0.2f, 0.16f};
constexpr int kBoomSegments = 48;
const Vector3f kBoomColor[2] = {{0.88f, 0.89f, 0.91f}, {0.99f, 0.80f, 0.20f}};
const Vector3f kActualPathColor = {0.85f, 0.10f, 0.35f};
const Vector3f kReferencePathColor = {0.20f, 0.50f, 0.95f};
constexpr float kActualPathWidth = 0.06f, kReferencePathWidth = 0.16f;
// One even backdrop colour, which the ground fades into: no seam at the horizon, and an even
// area costs the H.264 encoder almost nothing (a gradient here cost it about 10 %).
const Vector3f kBackdrop = {0.89f, 0.91f, 0.94f};
// Three-quarter and follow cameras look from the cab side, front-left, above.
constexpr double kAzimuth = -35 * kPi / 180, kElevation = 18 * kPi / 180;
constexpr double kFollowDistance = 14.0;

const char* kLitVertex = R"(#version 330 core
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
const char* kLitFragment = R"(#version 330 core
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

const char* kGroundVertex = R"(#version 330 core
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
const char* kGroundFragment = R"(#version 330 core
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

const char* kScreenVertex = R"(#version 330 core
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0);
})";

// FXAA in the spirit of Lottes' FXAA 3.11 "console" variant: find the edge direction from the
// luma of the four diagonal neighbours, blend along it, reject blends that leave the local range.
// Rectangles given in normalized device coordinates (where FXAA runs on part of the frame).
const char* kRectVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
void main() { gl_Position = vec4(position.xy, 0.0, 1.0); })";

// Copies colour and depth texel for texel (restoring the background under what moved).
const char* kCopyFragment = R"(#version 330 core
uniform sampler2D image;
uniform sampler2D depth;
out vec4 frag;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  frag = texelFetch(image, p, 0);
  gl_FragDepth = texelFetch(depth, p, 0).r;
})";

const char* kFxaaFragment = R"(#version 330 core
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

tl::expected<GLuint, std::string> program(const char* vertex, const char* fragment) {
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

// A vertex array over one buffer of Vertex.
struct Buffer {
  GLuint vao = 0, vbo = 0;
  GLsizei count = 0;
  void upload(const std::vector<Vertex>& vertices, GLenum usage) {
    if (!vao) {
      glGenVertexArrays(1, &vao);
      glGenBuffers(1, &vbo);
      glBindVertexArray(vao);
      glBindBuffer(GL_ARRAY_BUFFER, vbo);
      for (GLuint i = 0; i < 3; ++i) {
        glEnableVertexAttribArray(i);
        glVertexAttribPointer(i, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                              reinterpret_cast<void*>(i * sizeof(Vector3f)));
      }
    }
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(Vertex)),
                 vertices.data(), usage);
    count = static_cast<GLsizei>(vertices.size());
  }
  void draw(GLsizei n) const {
    glBindVertexArray(vao);
    glDrawArrays(GL_TRIANGLES, 0, std::min(n, count));
  }
  void release() {
    if (vao) glDeleteVertexArrays(1, &vao);
    if (vbo) glDeleteBuffers(1, &vbo);
  }
};

// An off-screen framebuffer: colour (a texture, so that a later pass can read it, or a
// renderbuffer when multisampled) and 24-bit depth.
struct Target {
  GLuint fbo = 0, color = 0, depth = 0;
  bool texture = false;  // colour and depth are textures (single-sampled targets)
  tl::expected<void, std::string> create(int w, int h, int samples) {
    texture = samples == 0;
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    if (texture) {
      glGenTextures(1, &depth);
      glBindTexture(GL_TEXTURE_2D, depth);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, w, h, 0, GL_DEPTH_COMPONENT,
                   GL_UNSIGNED_INT, nullptr);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth, 0);
      glGenTextures(1, &color);
      glBindTexture(GL_TEXTURE_2D, color);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color, 0);
    } else {
      glGenRenderbuffers(1, &depth);
      glBindRenderbuffer(GL_RENDERBUFFER, depth);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, w, h);
      glGenRenderbuffers(1, &color);
      glBindRenderbuffer(GL_RENDERBUFFER, color);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, w, h);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    }
    const bool complete = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (!complete) {
      return tl::unexpected("an off-screen framebuffer (" + std::to_string(samples) +
                            " samples) is incomplete");
    }
    return {};
  }
  void release() {
    if (fbo) glDeleteFramebuffers(1, &fbo);
    if (texture) {
      if (color) glDeleteTextures(1, &color);
      if (depth) glDeleteTextures(1, &depth);
    } else {
      if (color) glDeleteRenderbuffers(1, &color);
      if (depth) glDeleteRenderbuffers(1, &depth);
    }
  }
};

// Copies colour and depth (or colour only) between framebuffers of the same size.
void blit(GLuint from, GLuint to, int w, int h, bool depth) {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, from);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, to);
  glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT | (depth ? GL_DEPTH_BUFFER_BIT : 0),
                    GL_NEAREST);
}

void add_quad(std::vector<Vertex>& out, const Vector3f& a, const Vector3f& b, const Vector3f& c,
              const Vector3f& d, const Vector3f& na, const Vector3f& nb, const Vector3f& color) {
  // a-b along the first edge, d-c along the second; normals na at a/d's side, nb at b/c's.
  out.push_back({a, na, color});
  out.push_back({b, nb, color});
  out.push_back({c, nb, color});
  out.push_back({a, na, color});
  out.push_back({c, nb, color});
  out.push_back({d, na, color});
}

// A ribbon of `width` along a polyline in the plane z = `z`, as triangles (6 per segment), so a
// prefix of 6k vertices draws the first k segments.
std::vector<Vertex> ribbon(const std::vector<Vector2d>& points, float width, float z,
                           const Vector3f& color) {
  std::vector<Vertex> out;
  if (points.size() < 2) return out;
  out.reserve(6 * (points.size() - 1));
  const Vector3f n(0, 0, 1);
  Vector2d last_side(0, 1);
  std::vector<Vector2d> side(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vector2d d = points[std::min(i + 1, points.size() - 1)] - points[i > 0 ? i - 1 : 0];
    if (d.norm() > 1e-9) last_side = Vector2d(-d.y(), d.x()).normalized();
    side[i] = last_side * (0.5 * width);
  }
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    auto at = [&](std::size_t k, double sign) {
      const Vector2d p = points[k] + sign * side[k];
      return Vector3f(static_cast<float>(p.x()), static_cast<float>(p.y()), z);
    };
    add_quad(out, at(i, -1), at(i + 1, -1), at(i + 1, 1), at(i, 1), n, n, color);
  }
  return out;
}

Eigen::Matrix4f look_at(const Vector3f& eye, const Vector3f& target, const Vector3f& up) {
  const Vector3f f = (target - eye).normalized();
  const Vector3f s = f.cross(up).normalized();
  const Vector3f u = s.cross(f);
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Eigen::Matrix4f perspective(double fovy, double aspect, double near, double far) {
  const double f = 1 / std::tan(fovy / 2);
  Eigen::Matrix4f m = Eigen::Matrix4f::Zero();
  m(0, 0) = static_cast<float>(f / aspect);
  m(1, 1) = static_cast<float>(f);
  m(2, 2) = static_cast<float>((far + near) / (near - far));
  m(2, 3) = static_cast<float>(2 * far * near / (near - far));
  m(3, 2) = -1;
  return m;
}

Vector3f to3(const Vector2d& p, double z = 0) {
  return Vector3f(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(z));
}

}  // namespace

FrameState state_at(const sim::Trajectory& trajectory, double t) {
  const std::vector<sim::Sample>& s = trajectory.samples;
  FrameState f;
  f.t = t;
  if (s.empty()) return f;
  const auto after = std::upper_bound(
      s.begin(), s.end(), t, [](double value, const sim::Sample& x) { return value < x.t; });
  std::size_t i = after == s.begin() ? 0 : static_cast<std::size_t>(after - s.begin()) - 1;
  f.sample = i;
  if (i + 1 >= s.size() || t <= s[i].t) {
    f.x1 = s[i].x1;
    f.r = s[i].r;
  } else {
    const sim::Sample &a = s[i], &b = s[i + 1];
    const double h = b.t - a.t, u = (t - a.t) / h;
    const double u2 = u * u, u3 = u2 * u;
    const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2,
                 h11 = u3 - u2;
    f.x1 = h00 * a.x1 + h10 * h * a.x2 + h01 * b.x1 + h11 * h * b.x2;
    f.r = (1 - u) * a.r + u * b.r;
  }
  f.platform = sim::platform_position(trajectory.vehicle, f.x1[sim::kTheta1], f.x1[sim::kTheta2]);
  f.platform_ref = sim::platform_position(trajectory.vehicle, f.r[sim::kTheta1], f.r[sim::kTheta2]);
  return f;
}

Eigen::Vector2d Camera::project(const Eigen::Vector3d& world) const {
  const Eigen::Vector4f clip =
      projection * view * Eigen::Vector4f(world.cast<float>().homogeneous());
  const double x = clip.x() / clip.w(), y = clip.y() / clip.w();
  return {(x + 1) / 2 * width, (1 - y) / 2 * height};
}

double exaggeration_for(const sim::Trajectory& trajectory, const VideoSpec& spec) {
  if (spec.exaggeration) return *spec.exaggeration;
  const sim::VehicleParameters& p = trajectory.vehicle;
  double ratio = 0, peak = 0;  // the largest deflection over boom length, and in metres
  for (const sim::Sample& s : trajectory.samples) {
    for (int boom = 1; boom <= 2; ++boom) {
      const double l = boom == 1 ? p.l1 : p.l2;
      const double w = sim::peak_boom_deflection(p, boom, s.x1).value;
      ratio = std::max(ratio, w / l);
      peak = std::max(peak, w);
    }
  }
  if (!std::isfinite(ratio)) return 1;
  if (peak < spec.deflection_floor) return 0;  // solver noise, not a deflection: drawn straight
  return std::clamp(kAutoDeflectionFraction / ratio, 1.0, kMaxAutoExaggeration);
}

struct SceneRenderer::Impl {
  const sim::Trajectory& trajectory;
  VideoSpec spec;
  std::unique_ptr<OffscreenGl> gl;
  double exaggeration = 1;
  GLuint lit = 0, ground = 0, fxaa = 0, fxaa_rects = 0, copy_rects = 0;
  GLuint empty_vao = 0;
  Buffer vehicle, basket, booms, reference_path, actual_path, ground_quad, rect_buffer;
  std::vector<Vertex> rect_vertices;
  // The frame is drawn into `frame`, then anti-aliased (FXAA) or resolved (MSAA) into the
  // default framebuffer. With a fixed camera, what never moves (backdrop, ground, truck, reference
  // path) is drawn once, 4x multisampled, into `background` and copied under every frame, and the
  // finished picture goes to `picture`, which is read back only where it changed into `canvas`.
  Target frame, background, background_samples, picture;
  bool cache_background = false, background_ready = false;
  std::vector<cv::Rect> last_rects;  // where the previous frame's moving parts were
  std::size_t trail_drawn = 0;       // the path in `frame` ends at this sample
  std::size_t trail_window = 1;      // the most samples one frame adds to the path, plus one
  std::vector<cv::Rect> changed;     // where the last draw wrote into `picture`
  cv::Mat canvas, readback;          // BGR picture as last read back; RGBA rows of one rect
  Eigen::AlignedBox3f scene_bounds;
  Vector3f scene_centre;
  std::vector<Vertex> boom_vertices;
  std::size_t boom_part_ends[3] = {};  // where boom 1's, boom 2's and the pin's vertices end
  std::vector<Vertex> actual_ribbon;   // the platform's path as drawn: 6 vertices per segment
  Eigen::AlignedBox3f basket_bounds;
  std::unique_ptr<Overlay> overlay;

  Impl(const sim::Trajectory& t, const VideoSpec& s) : trajectory(t), spec(s) {}

  ~Impl() {
    if (gl) gl->make_current();
    for (Buffer* b :
         {&vehicle, &basket, &booms, &reference_path, &actual_path, &ground_quad, &rect_buffer}) {
      b->release();
    }
    for (GLuint p : {lit, ground, fxaa, fxaa_rects, copy_rects}) {
      if (p) glDeleteProgram(p);
    }
    if (empty_vao) glDeleteVertexArrays(1, &empty_vao);
    for (Target* t : {&frame, &background, &background_samples, &picture}) t->release();
  }

  tl::expected<void, std::string> setup(const std::string& assets) {
    for (auto [target, vs, fs] : {std::tuple{&lit, kLitVertex, kLitFragment},
                                  std::tuple{&ground, kGroundVertex, kGroundFragment},
                                  std::tuple{&fxaa, kScreenVertex, kFxaaFragment},
                                  std::tuple{&fxaa_rects, kRectVertex, kFxaaFragment},
                                  std::tuple{&copy_rects, kRectVertex, kCopyFragment}}) {
      auto p = program(vs, fs);
      if (!p) return tl::unexpected(p.error());
      *target = *p;
    }
    glGenVertexArrays(1, &empty_vao);

    std::vector<Vertex> fixed;
    for (const char* name : {"truck.obj", "turntable.obj"}) {
      auto mesh = load_mesh(std::filesystem::path(assets) / "meshes" / name);
      if (!mesh) return tl::unexpected(mesh.error());
      fixed.insert(fixed.end(), mesh->vertices.begin(), mesh->vertices.end());
      scene_bounds.extend(mesh->bounds);
    }
    vehicle.upload(fixed, GL_STATIC_DRAW);
    auto basket_mesh = load_mesh(std::filesystem::path(assets) / "meshes" / "basket.obj");
    if (!basket_mesh) return tl::unexpected(basket_mesh.error());
    basket.upload(basket_mesh->vertices, GL_STATIC_DRAW);
    basket_bounds = basket_mesh->bounds;

    std::vector<Vector2d> actual, reference;  // one point per sample
    const sim::VehicleParameters& p = trajectory.vehicle;
    for (const sim::Sample& s : trajectory.samples) {
      actual.push_back(s.platform);
      reference.push_back(s.platform_ref);
      const Vector2d elbow(p.l1 * std::cos(s.x1[sim::kTheta1]),
                           p.l1 * std::sin(s.x1[sim::kTheta1]));
      for (const Vector2d& q : {s.platform, s.platform_ref, elbow}) {
        scene_bounds.extend(to3(q) + basket_mesh->bounds.min());
        scene_bounds.extend(to3(q) + basket_mesh->bounds.max());
      }
    }
    actual_ribbon = ribbon(actual, kActualPathWidth, 0.01f, kActualPathColor);
    double shortest = INFINITY;  // sample interval
    for (std::size_t i = 1; i < trajectory.samples.size(); ++i) {
      shortest = std::min(shortest, trajectory.samples[i].t - trajectory.samples[i - 1].t);
    }
    const double per_frame = spec.speed / spec.fps / std::max(shortest, 1e-12);
    trail_window = static_cast<std::size_t>(std::min(std::ceil(per_frame), 1e9)) + 1;
    actual_path.upload(actual_ribbon, GL_STATIC_DRAW);
    // The reference ribbon, and a diamond at each waypoint of a platform path.
    std::vector<Vertex> reference_vertices =
        ribbon(reference, kReferencePathWidth, -0.01f, kReferencePathColor);
    for (const Vector2d& w : trajectory.waypoints) {
      const Vector3f n(0, 0, 1);
      const float x = static_cast<float>(w.x()), y = static_cast<float>(w.y()), r = 0.18f;
      add_quad(reference_vertices, {x, y - r, -0.005f}, {x + r, y, -0.005f}, {x, y + r, -0.005f},
               {x - r, y, -0.005f}, n, n, kReferencePathColor);
    }
    reference_path.upload(reference_vertices, GL_STATIC_DRAW);
    scene_centre = scene_bounds.center();

    const float r = 120;
    const Vector3f up(0, 1, 0), color(0.8f, 0.8f, 0.8f);
    std::vector<Vertex> quad;
    add_quad(quad, {-r, kGround, -r}, {-r, kGround, r}, {r, kGround, r}, {r, kGround, -r}, up, up,
             color);
    ground_quad.upload(quad, GL_STATIC_DRAW);
    boom_vertices.reserve(2 * (4 * 6 * kBoomSegments + 12) + 6 * 4 * 16);
    booms.upload(std::vector<Vertex>(boom_vertices.capacity()), GL_DYNAMIC_DRAW);
    return framebuffer();
  }

  tl::expected<void, std::string> framebuffer() {
    const int w = spec.width, h = spec.height;
    const int samples = spec.antialias == Antialias::msaa2   ? 2
                        : spec.antialias == Antialias::msaa4 ? 4
                                                             : 0;
    if (auto t = frame.create(w, h, samples); !t) return t;
    cache_background = samples == 0 && spec.camera != CameraKind::follow;
    if (!cache_background) return {};
    if (auto t = background.create(w, h, 0); !t) return t;
    if (auto t = picture.create(w, h, 0); !t) return t;
    canvas.create(h, w, CV_8UC3);
    return background_samples.create(w, h, 4);
  }

  Camera camera(const FrameState& f) const {
    Camera c;
    c.width = spec.width;
    c.height = spec.height;
    const double fovy = spec.fov * kPi / 180;
    const double aspect = static_cast<double>(spec.width) / spec.height;
    const double tan_y = std::tan(fovy / 2), tan_x = tan_y * aspect;
    const Vector3f half = 0.5f * scene_bounds.sizes();
    Vector3f target = scene_centre, direction(0, 0, 1);
    double distance = 0;
    switch (spec.camera) {
      case CameraKind::side:
        direction = Vector3f(0, 0, 1);
        distance = 1.08 * std::max(half.y() / tan_y, half.x() / tan_x) + half.z();
        break;
      case CameraKind::three_quarter:
      case CameraKind::follow:
        direction = Vector3f(static_cast<float>(std::sin(kAzimuth) * std::cos(kElevation)),
                             static_cast<float>(std::sin(kElevation)),
                             static_cast<float>(std::cos(kAzimuth) * std::cos(kElevation)));
        distance = 1.05 * half.norm() / std::sin(std::atan(std::min(tan_x, tan_y)));
        if (spec.camera == CameraKind::follow) {
          target = to3(f.platform);
          distance = kFollowDistance;
        }
        break;
    }
    if (spec.distance) distance = *spec.distance;
    c.eye = target + static_cast<float>(distance) * direction;
    c.view = look_at(c.eye, target, Vector3f(0, 1, 0));
    c.projection = perspective(fovy, aspect, std::max(0.05, distance / 200), distance * 20 + 200);
    return c;
  }

  // The two booms as box sections bent along w_j(s) (exaggerated), and the knuckle pin.
  void build_booms(const FrameState& f) {
    boom_vertices.clear();
    const sim::VehicleParameters& p = trajectory.vehicle;
    Vector2d start(0, 0);
    for (int j = 0; j < 2; ++j) {
      const double theta = f.x1[j], l = j == 0 ? p.l1 : p.l2;
      const Vector2d e(std::cos(theta), std::sin(theta)), n(-e.y(), e.x());
      const float a = kBoomHalfHeight[j], b = kBoomHalfWidth[j];
      std::vector<Vector3f> centre(kBoomSegments + 1), across(kBoomSegments + 1);
      for (int i = 0; i <= kBoomSegments; ++i) {
        const double s = l * i / kBoomSegments;
        const double w = exaggeration * sim::boom_deflection(p, j + 1, f.x1, s);
        const double slope = exaggeration * sim::boom_slope(p, j + 1, f.x1, s);
        centre[i] = to3(start + s * e + w * n);
        const Vector2d tangent = (e + slope * n).normalized();
        across[i] = to3(Vector2d(-tangent.y(), tangent.x()));
      }
      const Vector3f z(0, 0, 1), color = kBoomColor[j];
      // In order along the boom (root cap, segments, tip cap), so that consecutive vertices lie
      // close together on the screen (moving_rects covers them in pieces).
      const auto cap = [&](int end) {
        const Vector3f c = centre[end], m = across[end];
        const Vector3f t = to3(end ? e : -e);
        add_quad(boom_vertices, c - a * m - b * z, c + a * m - b * z, c + a * m + b * z,
                 c - a * m + b * z, t, t, color);
      };
      cap(0);
      for (int i = 0; i < kBoomSegments; ++i) {
        const Vector3f &c0 = centre[i], &c1 = centre[i + 1], &m0 = across[i], &m1 = across[i + 1];
        // top (+m), bottom (-m), front (+z), back (-z), normals smooth along the boom
        add_quad(boom_vertices, c0 + a * m0 - b * z, c1 + a * m1 - b * z, c1 + a * m1 + b * z,
                 c0 + a * m0 + b * z, m0, m1, color);
        add_quad(boom_vertices, c0 - a * m0 + b * z, c1 - a * m1 + b * z, c1 - a * m1 - b * z,
                 c0 - a * m0 - b * z, -m0, -m1, color);
        add_quad(boom_vertices, c0 + a * m0 + b * z, c1 + a * m1 + b * z, c1 - a * m1 + b * z,
                 c0 - a * m0 + b * z, z, z, color);
        add_quad(boom_vertices, c0 - a * m0 - b * z, c1 - a * m1 - b * z, c1 + a * m1 - b * z,
                 c0 + a * m0 - b * z, -z, -z, color);
      }
      cap(kBoomSegments);
      boom_part_ends[j] = boom_vertices.size();
      start += l * e;
    }
    // The knuckle: a pin through both booms at boom 1's tip.
    const Vector3f pin = to3(start - p.l2 * Vector2d(std::cos(f.x1[1]), std::sin(f.x1[1])));
    const Vector3f dark(0.25f, 0.26f, 0.28f);
    const float radius = 0.17f, half_length = 0.3f;
    for (int k = 0; k < 16; ++k) {
      const double a0 = 2 * kPi * k / 16, a1 = 2 * kPi * (k + 1) / 16;
      const Vector3f r0(static_cast<float>(std::cos(a0)), static_cast<float>(std::sin(a0)), 0);
      const Vector3f r1(static_cast<float>(std::cos(a1)), static_cast<float>(std::sin(a1)), 0);
      const Vector3f zf(0, 0, half_length);
      add_quad(boom_vertices, pin + radius * r0 - zf, pin + radius * r1 - zf,
               pin + radius * r1 + zf, pin + radius * r0 + zf, r0, r1, dark);
      add_quad(boom_vertices, pin + zf, pin + radius * r0 + zf, pin + radius * r1 + zf, pin + zf,
               Vector3f(0, 0, 1), Vector3f(0, 0, 1), dark);
    }
    boom_part_ends[2] = boom_vertices.size();
    glBindBuffer(GL_ARRAY_BUFFER, booms.vbo);
    glBufferSubData(GL_ARRAY_BUFFER, 0,
                    static_cast<GLsizeiptr>(boom_vertices.size() * sizeof(Vertex)),
                    boom_vertices.data());
    booms.count = static_cast<GLsizei>(boom_vertices.size());
  }

  // Backdrop, ground, truck and turntable, and the whole reference path.
  void draw_static(const Camera& cam, const Eigen::Matrix4f& vp) {
    glViewport(0, 0, spec.width, spec.height);
    glClearColor(kBackdrop.x(), kBackdrop.y(), kBackdrop.z(), 1.0f);
    glDepthMask(GL_TRUE);
    glEnable(GL_DEPTH_TEST);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

    glUseProgram(ground);
    glUniformMatrix4fv(glGetUniformLocation(ground, "view_projection"), 1, GL_FALSE, vp.data());
    glUniform3fv(glGetUniformLocation(ground, "horizon"), 1, kBackdrop.data());
    const float centre[2] = {scene_centre.x(), 0.0f};
    glUniform2fv(glGetUniformLocation(ground, "centre"), 1, centre);
    ground_quad.draw(ground_quad.count);

    use_lit(cam, vp, false);
    vehicle.draw(vehicle.count);
    use_lit(cam, vp, true);
    reference_path.draw(reference_path.count);
  }

  void use_lit(const Camera& cam, const Eigen::Matrix4f& vp, bool unlit) {
    glUseProgram(lit);
    glUniformMatrix4fv(glGetUniformLocation(lit, "view_projection"), 1, GL_FALSE, vp.data());
    glUniform3fv(glGetUniformLocation(lit, "eye"), 1, cam.eye.data());
    const Vector3f light = Vector3f(-0.35f, 0.8f, 0.55f).normalized();
    glUniform3fv(glGetUniformLocation(lit, "light"), 1, light.data());
    glUniform1f(glGetUniformLocation(lit, "unlit"), unlit ? 1.0f : 0.0f);
    glUniform1f(glGetUniformLocation(lit, "opacity"), 1.0f);
    glUniform3f(glGetUniformLocation(lit, "offset"), 0, 0, 0);
  }

  // The booms, the basket at the platform and the platform's path so far.
  void draw_moving(const Camera& cam, const Eigen::Matrix4f& vp, const FrameState& f) {
    glEnable(GL_DEPTH_TEST);
    use_lit(cam, vp, false);
    build_booms(f);
    booms.draw(booms.count);
    // The path before the basket, then the basket faded ([video] basket_opacity, one layer of
    // it: back faces culled), so that the paths it covers (the reference behind it, the trail
    // that ends in its bracket) show through.
    use_lit(cam, vp, true);
    actual_path.draw(static_cast<GLsizei>(6 * f.sample));
    use_lit(cam, vp, false);
    const GLint offset = glGetUniformLocation(lit, "offset");
    glUniform3f(offset, static_cast<float>(f.platform.x()), static_cast<float>(f.platform.y()), 0);
    const bool faded = spec.basket_opacity < 1;
    if (faded) {
      glUniform1f(glGetUniformLocation(lit, "opacity"), static_cast<float>(spec.basket_opacity));
      glEnable(GL_BLEND);
      glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
      glEnable(GL_CULL_FACE);
    }
    basket.draw(basket.count);
    if (faded) {
      glDisable(GL_CULL_FACE);
      glDisable(GL_BLEND);
      glUniform1f(glGetUniformLocation(lit, "opacity"), 1.0f);
    }
  }

  // Screen rectangles (row 0 at the top) that cover what moves: the booms in pieces of eight
  // segments, the basket, the path's newest trail_window segments (all a frame can add); padded
  // by two pixels, so that every pixel FXAA may change beside an edge is inside. They depend on
  // f alone, so that a frame drawn after others is the frame drawn from scratch.
  std::vector<cv::Rect> moving_rects(const Camera& cam, const FrameState& f) const {
    std::vector<cv::Rect> rects;
    const cv::Rect frame_rect(0, 0, spec.width, spec.height);
    auto add = [&](auto begin, auto end, auto point) {
      double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
      for (auto it = begin; it != end; ++it) {
        const Eigen::Vector2d p = cam.project(point(*it));
        x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x());
        y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
      }
      if (!(x1 >= x0) || !(y1 >= y0)) return;
      const cv::Rect r(
          cv::Point(static_cast<int>(std::floor(x0)) - 2, static_cast<int>(std::floor(y0)) - 2),
          cv::Point(static_cast<int>(std::floor(x1)) + 3, static_cast<int>(std::floor(y1)) + 3));
      if (const cv::Rect clipped = r & frame_rect; !clipped.empty()) rects.push_back(clipped);
    };
    const auto vertex = [](const Vertex& v) { return Eigen::Vector3d(v.position.cast<double>()); };
    const std::size_t piece = 8 * 24;
    std::size_t part_begin = 0;
    for (const std::size_t part_end : boom_part_ends) {
      for (std::size_t i = part_begin; i < part_end; i += piece) {
        add(boom_vertices.begin() + i, boom_vertices.begin() + std::min(i + piece, part_end),
            vertex);
      }
      part_begin = part_end;
    }
    std::vector<Eigen::Vector3d> corners;
    for (int k = 0; k < 8; ++k) {
      const Vector3f c = basket_bounds.corner(static_cast<Eigen::AlignedBox3f::CornerType>(k));
      corners.push_back(c.cast<double>() + Eigen::Vector3d(f.platform.x(), f.platform.y(), 0));
    }
    add(corners.begin(), corners.end(), [](const Eigen::Vector3d& p) { return p; });
    // The path so far stays drawn in the frame target; only its newest segments change.
    const std::size_t from = f.sample > trail_window ? f.sample - trail_window : 0;
    if (f.sample > from) {
      add(actual_ribbon.begin() + 6 * from, actual_ribbon.begin() + 6 * f.sample, vertex);
    }
    return rects;
  }

  // Runs `program` (reading `from`'s colour and depth as textures) on the rectangles, in one
  // draw, into the bound framebuffer.
  void run_on_rects(GLuint program, const Target& from, const std::vector<cv::Rect>& rects) {
    const int w = spec.width, h = spec.height;
    rect_vertices.clear();
    const Vector3f none = Vector3f::Zero();
    for (const cv::Rect& r : rects) {
      const float x0 = 2.0f * r.x / w - 1, x1 = 2.0f * (r.x + r.width) / w - 1;
      const float y0 = 1 - 2.0f * r.y / h, y1 = 1 - 2.0f * (r.y + r.height) / h;
      add_quad(rect_vertices, {x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}, none, none, none);
    }
    glUseProgram(program);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, from.color);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, from.depth);
    glActiveTexture(GL_TEXTURE0);
    glUniform1i(glGetUniformLocation(program, "image"), 0);
    glUniform1i(glGetUniformLocation(program, "depth"), 1);
    glUniform2f(glGetUniformLocation(program, "texel"), 1.0f / w, 1.0f / h);
    rect_buffer.upload(rect_vertices, GL_STREAM_DRAW);
    rect_buffer.draw(rect_buffer.count);
  }

  // With a fixed camera only what moves is redrawn: the frame target keeps the background, the
  // previous frame's moving parts are painted over with it, the new ones drawn, and only those
  // rectangles are copied (or anti-aliased) into `picture`, which keeps the rest.
  void draw_incremental(const Camera& cam, const Eigen::Matrix4f& vp, const FrameState& f) {
    const int w = spec.width, h = spec.height;
    const std::vector<cv::Rect> everything = {cv::Rect(0, 0, w, h)};
    if (!background_ready) {
      glBindFramebuffer(GL_FRAMEBUFFER, background_samples.fbo);
      draw_static(cam, vp);
      blit(background_samples.fbo, background.fbo, w, h, true);
      background_ready = true;
      last_rects = everything;
    }
    // Back in time (a still after the frames) the frame target holds path beyond f, and a jump
    // ahead adds more path than the newest segments: start over.
    if (f.sample < trail_drawn || f.sample > trail_drawn + trail_window) last_rects = everything;
    glBindFramebuffer(GL_FRAMEBUFFER, frame.fbo);
    glViewport(0, 0, w, h);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_ALWAYS);
    run_on_rects(copy_rects, background, last_rects);
    glDepthFunc(GL_LESS);
    draw_moving(cam, vp, f);
    const std::vector<cv::Rect> moved = moving_rects(cam, f);
    trail_drawn = f.sample;

    glBindFramebuffer(GL_FRAMEBUFFER, picture.fbo);
    glDisable(GL_DEPTH_TEST);
    run_on_rects(copy_rects, frame, last_rects);
    run_on_rects(spec.antialias == Antialias::fxaa ? fxaa_rects : copy_rects, frame, moved);
    changed = last_rects;
    changed.insert(changed.end(), moved.begin(), moved.end());
    last_rects = moved;
  }

  // The picture just drawn as 8-bit BGR: with a cached background only the rectangles that
  // changed are read back (into `canvas`), otherwise the whole default framebuffer.
  void read_picture(cv::Mat& bgr) {
    if (!cache_background) {
      const cv::Mat view(spec.height, spec.width, CV_8UC4, const_cast<std::uint8_t*>(gl->finish()));
      cv::cvtColor(view, bgr, cv::COLOR_RGBA2BGR);
      return;
    }
    glBindFramebuffer(GL_READ_FRAMEBUFFER, picture.fbo);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    for (const cv::Rect& r : changed) {
      readback.create(r.height, r.width, CV_8UC4);
      // GL rows count from the bottom.
      glReadPixels(r.x, spec.height - r.y - r.height, r.width, r.height, GL_RGBA, GL_UNSIGNED_BYTE,
                   readback.data);
      cv::Mat into = canvas(r);
      cv::cvtColor(readback, into, cv::COLOR_RGBA2BGR);
      cv::flip(into, into, 0);
    }
    canvas.copyTo(bgr);
  }

  void draw(const FrameState& f) {
    const Camera cam = camera(f);
    const Eigen::Matrix4f vp = cam.projection * cam.view;
    const int w = spec.width, h = spec.height;
    if (cache_background) {
      draw_incremental(cam, vp, f);
      return;
    }
    glBindFramebuffer(GL_FRAMEBUFFER, frame.fbo);
    draw_static(cam, vp);
    draw_moving(cam, vp, f);
    if (spec.antialias != Antialias::fxaa) {
      blit(frame.fbo, 0, w, h, false);
      return;
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDisable(GL_DEPTH_TEST);
    glUseProgram(fxaa);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, frame.color);
    glUniform1i(glGetUniformLocation(fxaa, "image"), 0);
    glUniform2f(glGetUniformLocation(fxaa, "texel"), 1.0f / w, 1.0f / h);
    glBindVertexArray(empty_vao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }
};

tl::expected<std::unique_ptr<SceneRenderer>, std::string> SceneRenderer::create(
    const sim::Trajectory& trajectory, const VideoSpec& spec, const std::string& title,
    const std::string& asset_folder) {
  if (trajectory.samples.empty()) {
    return tl::unexpected(std::string("the trajectory has no samples to render"));
  }
  tune_allocator_for_rendering();
  auto impl = std::make_unique<Impl>(trajectory, spec);
  auto gl = OffscreenGl::create(spec.width, spec.height);
  if (!gl) return tl::unexpected(gl.error());
  impl->gl = std::move(*gl);
  impl->exaggeration = exaggeration_for(trajectory, spec);
  if (auto s = impl->setup(asset_folder); !s) return tl::unexpected(s.error());
  if (const GLenum e = glGetError(); e != GL_NO_ERROR) {
    return tl::unexpected("OpenGL error " + std::to_string(e) + " while setting up the scene");
  }
  impl->overlay = std::make_unique<Overlay>(trajectory, spec, title, impl->exaggeration);
  return std::unique_ptr<SceneRenderer>(new SceneRenderer(std::move(impl)));
}

SceneRenderer::SceneRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SceneRenderer::~SceneRenderer() = default;

FrameState SceneRenderer::render_scene(double t, cv::Mat& bgr, double speed) {
  impl_->gl->make_current();
  FrameState f = state_at(impl_->trajectory, t);
  f.speed = speed;
  impl_->draw(f);
  impl_->read_picture(bgr);
  return f;
}

void SceneRenderer::draw_overlay(cv::Mat& bgr, const FrameState& state) {
  impl_->overlay->draw(bgr, state);
}

void SceneRenderer::render(double t, cv::Mat& bgr, double speed) {
  draw_overlay(bgr, render_scene(t, bgr, speed));
}

Camera SceneRenderer::camera_at(double t) const {
  return impl_->camera(state_at(impl_->trajectory, t));
}
double SceneRenderer::exaggeration() const {
  return impl_->exaggeration;
}
const std::string& SceneRenderer::gl_version() const {
  return impl_->gl->version();
}
const std::string& SceneRenderer::gl_renderer() const {
  return impl_->gl->renderer();
}

}  // namespace boomsim::render
