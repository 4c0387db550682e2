// The cylinders' triangles (render/scene_cylinders.h), rebuilt with the booms each frame.
#include "render/scene_cylinders.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "render/scene_geometry.h"
#include "sim/model.h"

namespace boomsim::render {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3f;

constexpr int kSides = 12;
constexpr double kBarrelWall = 0.02;     // [m] beyond the bore's radius
constexpr double kBarrelFraction = 0.9;  // of the stroke's shortest length
constexpr double kBoomsHalfWidth = 0.2;  // the wider boom's (scene_geometry.cc)
constexpr double kClearance = 0.02;      // [m] between a boom's side face and the barrel
constexpr float kPinRadius = 0.055f;
const Vector3f kBarrelColor = {0.30f, 0.34f, 0.40f};
const Vector3f kRodColor = {0.86f, 0.87f, 0.89f};
const Vector3f kPinColor = {0.25f, 0.26f, 0.28f};

// A point at (s, d) of boom j (1, 2) whose root is drawn at `root`, deflections scaled by k.
Vector2d drawn_boom_point(const sim::VehicleParameters& p, int boom, const sim::Vector6& x1,
                          double k, const Vector2d& root, double s, double d) {
  const double theta = x1[boom == 1 ? sim::kTheta1 : sim::kTheta2];
  const Vector2d e(std::cos(theta), std::sin(theta)), n(-e.y(), e.x());
  const double w = k * sim::boom_deflection(p, boom, x1, s);
  const double slope = k * sim::boom_slope(p, boom, x1, s);
  return root + s * e + w * n + d * (n - slope * e);
}

// A closed or open tube of `radius` from a to b of the motion plane, its axis in the plane `z`:
// the side's normals radial, each end a fan of quads when `caps`.
void add_tube(std::vector<Vertex>& out, const Vector2d& a, const Vector2d& b, double z,
              double radius, const Vector3f& color, bool caps) {
  const Vector2d axis = b - a;
  if (!(axis.norm() > 1e-9)) return;
  const Vector2d u = axis.normalized();
  const Vector3f across(static_cast<float>(-u.y()), static_cast<float>(u.x()), 0),
      out_of_plane(0, 0, 1);
  const Vector3f along = to3(u), pa = to3(a, z), pb = to3(b, z);
  const float r = static_cast<float>(radius);
  const auto radial = [&](int k) {
    const double phi = 2 * std::numbers::pi * k / kSides;
    return Vector3f(static_cast<float>(std::cos(phi)) * across +
                    static_cast<float>(std::sin(phi)) * out_of_plane);
  };
  for (int k = 0; k < kSides; ++k) {
    const Vector3f r0 = radial(k), r1 = radial(k + 1);
    add_quad(out, pa + r * r0, pa + r * r1, pb + r * r1, pb + r * r0, r0, r1, color);
    if (!caps) continue;
    add_quad(out, pa, pa + r * r1, pa + r * r0, pa, -along, -along, color);
    add_quad(out, pb, pb + r * r0, pb + r * r1, pb, along, along, color);
  }
}

// A pin through a pivot, across the motion plane from z = 0 to `reach`.
void add_pivot_pin(std::vector<Vertex>& out, const Vector2d& at, double reach) {
  const float half = static_cast<float>(0.5 * reach);
  const Vector3f c = to3(at, half), zf(0, 0, half);
  for (int k = 0; k < kSides; ++k) {
    const double a0 = 2 * std::numbers::pi * k / kSides,
                 a1 = 2 * std::numbers::pi * (k + 1) / kSides;
    const Vector3f r0(static_cast<float>(std::cos(a0)), static_cast<float>(std::sin(a0)), 0);
    const Vector3f r1(static_cast<float>(std::cos(a1)), static_cast<float>(std::sin(a1)), 0);
    add_quad(out, c + kPinRadius * r0 - zf, c + kPinRadius * r1 - zf, c + kPinRadius * r1 + zf,
             c + kPinRadius * r0 + zf, r0, r1, kPinColor);
    add_quad(out, c + zf, c + kPinRadius * r0 + zf, c + kPinRadius * r1 + zf, c + zf,
             Vector3f(0, 0, 1), Vector3f(0, 0, 1), kPinColor);
  }
}

}  // namespace

std::array<CylinderPivots, 2> drawn_cylinder_pivots(const sim::VehicleParameters& p,
                                                    const std::array<sim::Cylinder, 2>& cylinders,
                                                    const sim::Vector6& x1, double exaggeration) {
  const Vector2d knuckle = drawn_joints(p, x1, exaggeration).knuckle;
  const sim::Cylinder &c1 = cylinders[0], &c2 = cylinders[1];
  std::array<CylinderPivots, 2> out;
  out[0].base = {c1.base[0], c1.base[1]};
  out[0].rod_end =
      drawn_boom_point(p, 1, x1, exaggeration, Vector2d::Zero(), c1.rod_end[0], c1.rod_end[1]);
  out[1].base =
      drawn_boom_point(p, 1, x1, exaggeration, Vector2d::Zero(), p.l1 + c2.base[0], c2.base[1]);
  out[1].rod_end = drawn_boom_point(p, 2, x1, exaggeration, knuckle, c2.rod_end[0], c2.rod_end[1]);
  return out;
}

double barrel_radius(const sim::Cylinder& c) {
  return 0.5 * c.bore + kBarrelWall;
}

double cylinder_plane(const sim::Cylinder& c) {
  return kBoomsHalfWidth + kClearance + barrel_radius(c);
}

void add_cylinder(std::vector<Vertex>& out, const CylinderPivots& pivots, const sim::Cylinder& c) {
  const Vector2d span = pivots.rod_end - pivots.base;
  const double length = span.norm();
  if (!(length > 1e-9)) return;
  const double barrel = std::min(kBarrelFraction * c.stroke[0], length);
  const double z = cylinder_plane(c), radius = barrel_radius(c);
  add_tube(out, pivots.base, pivots.base + barrel / length * span, z, radius, kBarrelColor, true);
  add_tube(out, pivots.base, pivots.rod_end, z, 0.5 * c.rod, kRodColor, false);
  add_pivot_pin(out, pivots.base, z + radius);
  add_pivot_pin(out, pivots.rod_end, z + radius);
}

}  // namespace boomsim::render
