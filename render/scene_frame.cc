// Frame state and camera: state_at (cubic Hermite between a Trajectory's samples, the platform
// true and as drawn), the deflection scale of a run, and the cameras (render/scene.h,
// render/scene_frame.h).
#include "render/scene_frame.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "render/scene_geometry.h"
#include "sim/model.h"

namespace boomsim::render {
namespace {

using Eigen::Vector3f;

constexpr double kPi = std::numbers::pi;
// Three-quarter and follow cameras look from the cab side, front-left, above.
constexpr double kAzimuth = -35 * kPi / 180, kElevation = 18 * kPi / 180;
constexpr double kFollowDistance = 14.0;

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

}  // namespace

Eigen::Vector2d drawn_platform(const sim::VehicleParameters& p, const sim::Vector6& x1,
                               const Eigen::Vector2d& platform, double exaggeration) {
  if (p.modes != sim::ModeFamily::clamped_free) return platform;
  return drawn_joints(p, x1, exaggeration).platform;
}

FrameState state_at(const sim::Trajectory& trajectory, double t, double exaggeration) {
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
  // The true platform (the rigid one for pinned-pinned modes); the reference is rigid.
  f.platform = sim::platform_position(trajectory.vehicle, f.x1);
  f.platform_ref = sim::platform_position(trajectory.vehicle, f.r[sim::kTheta1], f.r[sim::kTheta2]);
  f.platform_drawn = drawn_platform(trajectory.vehicle, f.x1, f.platform, exaggeration);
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

Camera scene_camera(const VideoSpec& spec, const Eigen::AlignedBox3f& scene_bounds,
                    const Vector3f& scene_centre, const FrameState& f) {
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
        target = to3(f.platform_drawn);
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

}  // namespace boomsim::render
