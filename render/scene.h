// The 3D scene of one trajectory: truck, turntable and basket meshes, the two booms bent along
// their deflected centre lines, the platform's actual and reference paths, ground grid, lighting,
// camera; drawn off-screen with OpenGL 4.5 core and read back as BGR frames with the overlay.
#pragma once

#include <memory>
#include <string>

#include <Eigen/Dense>
#include <opencv2/core.hpp>
#include <tl/expected.hpp>

#include "render/video_spec.h"
#include "sim/trajectory.h"

namespace boomsim::render {

// What is shown at one instant, interpolated between samples: x1 by cubic Hermite (its rates x2
// are the derivatives), the reference linearly (it is at most a ramp between samples).
struct FrameState {
  double t = 0;
  sim::Vector6 x1 = sim::Vector6::Zero();
  sim::Vector6 r = sim::Vector6::Zero();
  Eigen::Vector2d platform = Eigen::Vector2d::Zero();  // true, with bending: platform_position(x1)
  Eigen::Vector2d platform_ref = Eigen::Vector2d::Zero();  // the reference's, rigid
  // Where the basket is drawn: at the drawn booms' tip, bending exaggerated as theirs is
  // (drawn_platform); `platform` itself for pinned-pinned modes.
  Eigen::Vector2d platform_drawn = Eigen::Vector2d::Zero();
  std::size_t sample = 0;  // last sample at or before t
  double speed = 0;        // the video clock's speed factor at this frame; 0: the spec's
};
// The state at t, its deflections drawn `exaggeration` times (platform_drawn).
FrameState state_at(const sim::Trajectory& trajectory, double t, double exaggeration = 1);

// Where the video draws the platform of the state x1 whose platform, as recorded or computed, is
// `platform`: the end of the drawn clamped-free booms (drawn_joints), or `platform` itself for
// pinned-pinned modes, which do not move it (so their drawing keeps the recorded numbers).
Eigen::Vector2d drawn_platform(const sim::VehicleParameters& p, const sim::Vector6& x1,
                               const Eigen::Vector2d& platform, double exaggeration);

// A pinhole camera; pixels have x to the right and y down, (0, 0) the top-left corner.
struct Camera {
  Eigen::Matrix4f view = Eigen::Matrix4f::Identity();
  Eigen::Matrix4f projection = Eigen::Matrix4f::Identity();
  Eigen::Vector3f eye = Eigen::Vector3f::Zero();
  int width = 0, height = 0;
  Eigen::Vector2d project(const Eigen::Vector3d& world) const;
};

// The deflection scale a spec gives for a trajectory: the number asked for, or "auto": the
// largest deflection of either boom drawn as kAutoDeflectionFraction of that boom's length
// (1 where nothing deflects).
double exaggeration_for(const sim::Trajectory& trajectory, const VideoSpec& spec);

class SceneRenderer {
 public:
  // Creates the GL context on the calling thread (render() must be called on it too) and loads
  // the meshes from `asset_folder`/meshes.
  static tl::expected<std::unique_ptr<SceneRenderer>, std::string> create(
      const sim::Trajectory& trajectory, const VideoSpec& spec, const std::string& title,
      const std::string& asset_folder);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // The frame at simulated time t, overlay included, as 8-bit BGR (width x height).
  // `speed`: the clock's speed factor the overlay shows (0: the spec's).
  void render(double t, cv::Mat& bgr, double speed = 0);
  // The same in two steps: the 3D picture (and what it shows), then the overlay onto it.
  FrameState render_scene(double t, cv::Mat& bgr, double speed = 0);
  void draw_overlay(cv::Mat& bgr, const FrameState& state);
  Camera camera_at(double t) const;
  double exaggeration() const;
  const std::string& gl_version() const;
  const std::string& gl_renderer() const;

  struct Impl;

 private:
  explicit SceneRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace boomsim::render
