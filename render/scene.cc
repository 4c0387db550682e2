// SceneRenderer: the scene's GL state (programs, buffers, off-screen targets) and its passes: the
// still background once, what moves each frame, anti-aliasing, the read-back of what changed.
#include "render/scene.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "render/meshes.h"
#include "render/offscreen_gl.h"
#include "render/overlay.h"
#include "render/scene_frame.h"
#include "render/scene_geometry.h"
#include "render/scene_gl.h"
#include "render/scene_shaders.h"

namespace boomsim::render {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3f;

// One even backdrop colour, which the ground fades into: no seam at the horizon, and an even
// area costs the H.264 encoder almost nothing (a gradient here cost it about 10 %).
const Vector3f kBackdrop = {0.89f, 0.91f, 0.94f};

}  // namespace

struct SceneRenderer::Impl {
  const sim::Trajectory& trajectory;
  VideoSpec spec;
  std::unique_ptr<OffscreenGl> gl;
  double exaggeration = 1;
  ScenePrograms programs;
  GLuint empty_vao = 0;  // the full-screen FXAA pass draws one triangle without vertices
  VertexBuffer vehicle, basket, booms, reference_path, actual_path, ground_quad, rect_buffer;
  std::vector<Vertex> rect_vertices;
  // The frame is drawn into `frame`, then anti-aliased (FXAA) or resolved (MSAA) into the
  // default framebuffer. With a fixed camera, what never moves (backdrop, ground, truck, reference
  // path) is drawn once, 4x multisampled, into `background` and copied under every frame, and the
  // finished picture goes to `picture`, which is read back only where it changed into `canvas`.
  RenderTarget frame, background, background_samples, picture;
  bool cache_background = false, background_ready = false;
  std::vector<cv::Rect> last_rects;  // where the previous frame's moving parts were
  std::size_t trail_drawn = 0;       // the path in `frame` ends at this sample
  std::size_t trail_window = 1;      // the most samples one frame adds to the path, plus one
  std::vector<cv::Rect> changed;     // where the last draw wrote into `picture`
  cv::Mat canvas, readback;          // BGR picture as last read back; RGBA rows of one rect
  Eigen::AlignedBox3f scene_bounds;
  Vector3f scene_centre;
  BoomMesh boom_mesh;                 // the booms as last built, in `booms`
  std::vector<Vertex> actual_ribbon;  // the platform's path as drawn: 6 vertices per segment
  Eigen::AlignedBox3f basket_bounds;
  std::unique_ptr<Overlay> overlay;

  Impl(const sim::Trajectory& t, const VideoSpec& s) : trajectory(t), spec(s) {}

  ~Impl() {
    if (gl) gl->make_current();
    for (VertexBuffer* b :
         {&vehicle, &basket, &booms, &reference_path, &actual_path, &ground_quad, &rect_buffer}) {
      b->release();
    }
    programs.release();
    if (empty_vao) glDeleteVertexArrays(1, &empty_vao);
    for (RenderTarget* t : {&frame, &background, &background_samples, &picture}) t->release();
  }

  tl::expected<void, std::string> setup(const std::string& assets) {
    if (auto p = programs.create(); !p) return p;
    glGenVertexArrays(1, &empty_vao);
    if (auto m = load_meshes(assets); !m) return m;
    build_paths();
    ground_quad.upload(ground_vertices(), GL_STATIC_DRAW);
    boom_mesh.reserve();
    booms.upload(std::vector<Vertex>(boom_mesh.vertices.capacity()), GL_DYNAMIC_DRAW);
    return framebuffer();
  }

  // The truck and turntable into `vehicle`, the basket into `basket`; the scene's bounds so far.
  tl::expected<void, std::string> load_meshes(const std::string& assets) {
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
    return {};
  }

  // The actual and reference paths, the scene's bounds (the basket wherever the platform, its
  // reference or the elbow goes) and the most samples one frame adds to the path. The actual
  // path is where the basket is drawn (clamped-free: bending exaggerated as the booms' is, so the
  // path ends at the basket); the reference path is rigid.
  void build_paths() {
    std::vector<Vector2d> actual, reference;  // one point per sample
    const sim::VehicleParameters& p = trajectory.vehicle;
    for (const sim::Sample& s : trajectory.samples) {
      const Vector2d platform = drawn_platform(p, s.x1, s.platform, exaggeration);
      actual.push_back(platform);
      reference.push_back(s.platform_ref);
      const Vector2d elbow = drawn_joints(p, s.x1, exaggeration).knuckle;
      for (const Vector2d& q : {platform, s.platform_ref, elbow}) {
        scene_bounds.extend(to3(q) + basket_bounds.min());
        scene_bounds.extend(to3(q) + basket_bounds.max());
      }
    }
    actual_ribbon = actual_path_vertices(actual);
    double shortest = INFINITY;  // sample interval
    for (std::size_t i = 1; i < trajectory.samples.size(); ++i) {
      shortest = std::min(shortest, trajectory.samples[i].t - trajectory.samples[i - 1].t);
    }
    const double per_frame = spec.speed / spec.fps / std::max(shortest, 1e-12);
    trail_window = static_cast<std::size_t>(std::min(std::ceil(per_frame), 1e9)) + 1;
    actual_path.upload(actual_ribbon, GL_STATIC_DRAW);
    // The reference ribbon, and a diamond at each waypoint of a platform path.
    reference_path.upload(reference_path_vertices(reference, trajectory.waypoints), GL_STATIC_DRAW);
    scene_centre = scene_bounds.center();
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
    return scene_camera(spec, scene_bounds, scene_centre, f);
  }

  // The two booms as box sections bent along w_j(s) (exaggerated), the knuckle pin and the
  // cylinders of a hydraulic run.
  void build_booms(const FrameState& f) {
    boom_mesh.build(trajectory.vehicle, f.x1, exaggeration,
                    trajectory.hydraulic ? &trajectory.cylinders : nullptr);
    booms.update(boom_mesh.vertices);
  }

  // Backdrop, ground, truck and turntable, and the whole reference path.
  void draw_static(const Camera& cam, const Eigen::Matrix4f& vp) {
    glViewport(0, 0, spec.width, spec.height);
    glClearColor(kBackdrop.x(), kBackdrop.y(), kBackdrop.z(), 1.0f);
    glDepthMask(GL_TRUE);
    glEnable(GL_DEPTH_TEST);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

    const GLuint ground = programs.ground;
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
    const GLuint lit = programs.lit;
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
    const GLuint lit = programs.lit;
    const GLint offset = glGetUniformLocation(lit, "offset");
    glUniform3f(offset, static_cast<float>(f.platform_drawn.x()),
                static_cast<float>(f.platform_drawn.y()), 0);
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
    const std::vector<Vertex>& boom_vertices = boom_mesh.vertices;
    for (const std::size_t part_end : boom_mesh.part_ends) {
      for (std::size_t i = part_begin; i < part_end; i += piece) {
        add(boom_vertices.begin() + i, boom_vertices.begin() + std::min(i + piece, part_end),
            vertex);
      }
      part_begin = part_end;
    }
    std::vector<Eigen::Vector3d> corners;
    for (int k = 0; k < 8; ++k) {
      const Vector3f c = basket_bounds.corner(static_cast<Eigen::AlignedBox3f::CornerType>(k));
      corners.push_back(c.cast<double>() +
                        Eigen::Vector3d(f.platform_drawn.x(), f.platform_drawn.y(), 0));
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
  void run_on_rects(GLuint program, const RenderTarget& from, const std::vector<cv::Rect>& rects) {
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
    run_on_rects(programs.copy_rects, background, last_rects);
    glDepthFunc(GL_LESS);
    draw_moving(cam, vp, f);
    const std::vector<cv::Rect> moved = moving_rects(cam, f);
    trail_drawn = f.sample;

    glBindFramebuffer(GL_FRAMEBUFFER, picture.fbo);
    glDisable(GL_DEPTH_TEST);
    run_on_rects(programs.copy_rects, frame, last_rects);
    run_on_rects(spec.antialias == Antialias::fxaa ? programs.fxaa_rects : programs.copy_rects,
                 frame, moved);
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
    glUseProgram(programs.fxaa);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, frame.color);
    glUniform1i(glGetUniformLocation(programs.fxaa, "image"), 0);
    glUniform2f(glGetUniformLocation(programs.fxaa, "texel"), 1.0f / w, 1.0f / h);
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
  FrameState f = state_at(impl_->trajectory, t, impl_->exaggeration);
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
  return impl_->camera(state_at(impl_->trajectory, t, impl_->exaggeration));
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
