// The scene's CPU-built triangles (render/scene_geometry.h): path ribbons, the ground, and the
// bent booms with their knuckle pin, rebuilt from the state of each frame.
#include "render/scene_geometry.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "render/scene_cylinders.h"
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

bool clamped_free(const sim::VehicleParameters& p) {
  return p.modes == sim::ModeFamily::clamped_free;
}

// Boom j (0 or 1) from `start` at the state x1, appended to `out`, its centre line into `line`.
// Returns where the next boom's root is drawn: the boom's far end on its undeflected line for
// pinned-pinned modes (they vanish there), its drawn, deflected tip for clamped-free ones.
Vector2d add_boom(std::vector<Vertex>& out, std::vector<Vector2d>& line,
                  const sim::VehicleParameters& p, const sim::Vector6& x1, double exaggeration,
                  int j, const Vector2d& start) {
  const double theta = x1[j], l = j == 0 ? p.l1 : p.l2;
  const Vector2d e(std::cos(theta), std::sin(theta)), n(-e.y(), e.x());
  const float a = kBoomHalfHeight[j], b = kBoomHalfWidth[j];
  std::vector<Vector3f> centre(kBoomSegments + 1), across(kBoomSegments + 1);
  line.clear();
  for (int i = 0; i <= kBoomSegments; ++i) {
    const double s = l * i / kBoomSegments;
    const double w = exaggeration * sim::boom_deflection(p, j + 1, x1, s);
    const double slope = exaggeration * sim::boom_slope(p, j + 1, x1, s);
    line.push_back(start + s * e + w * n);
    centre[i] = to3(line.back());
    const Vector2d tangent = (e + slope * n).normalized();
    across[i] = to3(Vector2d(-tangent.y(), tangent.x()));
  }
  const Vector3f z(0, 0, 1), color = kBoomColor[j];
  // In order along the boom (root cap, segments, tip cap), so that consecutive vertices lie
  // close together on the screen (moving_rects covers them in pieces).
  const auto cap = [&](int end) {
    const Vector3f c = centre[end], m = across[end];
    const Vector3f t = to3(end ? e : -e);
    add_quad(out, c - a * m - b * z, c + a * m - b * z, c + a * m + b * z, c - a * m + b * z, t, t,
             color);
  };
  cap(0);
  for (int i = 0; i < kBoomSegments; ++i) {
    const Vector3f &c0 = centre[i], &c1 = centre[i + 1], &m0 = across[i], &m1 = across[i + 1];
    // top (+m), bottom (-m), front (+z), back (-z), normals smooth along the boom
    add_quad(out, c0 + a * m0 - b * z, c1 + a * m1 - b * z, c1 + a * m1 + b * z,
             c0 + a * m0 + b * z, m0, m1, color);
    add_quad(out, c0 - a * m0 + b * z, c1 - a * m1 + b * z, c1 - a * m1 - b * z,
             c0 - a * m0 - b * z, -m0, -m1, color);
    add_quad(out, c0 + a * m0 + b * z, c1 + a * m1 + b * z, c1 - a * m1 + b * z,
             c0 - a * m0 + b * z, z, z, color);
    add_quad(out, c0 - a * m0 - b * z, c1 - a * m1 - b * z, c1 + a * m1 - b * z,
             c0 + a * m0 - b * z, -z, -z, color);
  }
  cap(kBoomSegments);
  return clamped_free(p) ? line.back() : start + l * e;
}

// The knuckle: a pin through both booms at `pin`, boom 1's tip.
void add_pin(std::vector<Vertex>& out, const Vector3f& pin) {
  const Vector3f dark(0.25f, 0.26f, 0.28f);
  const float radius = 0.17f, half_length = 0.3f;
  for (int k = 0; k < 16; ++k) {
    const double a0 = 2 * kPi * k / 16, a1 = 2 * kPi * (k + 1) / 16;
    const Vector3f r0(static_cast<float>(std::cos(a0)), static_cast<float>(std::sin(a0)), 0);
    const Vector3f r1(static_cast<float>(std::cos(a1)), static_cast<float>(std::sin(a1)), 0);
    const Vector3f zf(0, 0, half_length);
    add_quad(out, pin + radius * r0 - zf, pin + radius * r1 - zf, pin + radius * r1 + zf,
             pin + radius * r0 + zf, r0, r1, dark);
    add_quad(out, pin + zf, pin + radius * r0 + zf, pin + radius * r1 + zf, pin + zf,
             Vector3f(0, 0, 1), Vector3f(0, 0, 1), dark);
  }
}

}  // namespace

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

std::vector<Vertex> actual_path_vertices(const std::vector<Vector2d>& points) {
  return ribbon(points, kActualPathWidth, 0.01f, kActualPathColor);
}

std::vector<Vertex> reference_path_vertices(const std::vector<Vector2d>& points,
                                            const std::vector<Vector2d>& waypoints) {
  std::vector<Vertex> reference_vertices =
      ribbon(points, kReferencePathWidth, -0.01f, kReferencePathColor);
  for (const Vector2d& w : waypoints) {
    const Vector3f n(0, 0, 1);
    const float x = static_cast<float>(w.x()), y = static_cast<float>(w.y()), r = 0.18f;
    add_quad(reference_vertices, {x, y - r, -0.005f}, {x + r, y, -0.005f}, {x, y + r, -0.005f},
             {x - r, y, -0.005f}, n, n, kReferencePathColor);
  }
  return reference_vertices;
}

std::vector<Vertex> ground_vertices() {
  const float r = 120;
  const Vector3f up(0, 1, 0), color(0.8f, 0.8f, 0.8f);
  std::vector<Vertex> quad;
  add_quad(quad, {-r, kGround, -r}, {-r, kGround, r}, {r, kGround, r}, {r, kGround, -r}, up, up,
           color);
  return quad;
}

DrawnJoints drawn_joints(const sim::VehicleParameters& p, const sim::Vector6& x1,
                         double exaggeration) {
  const double theta1 = x1[sim::kTheta1], theta2 = x1[sim::kTheta2];
  if (!clamped_free(p)) {
    return {Vector2d(p.l1 * std::cos(theta1), p.l1 * std::sin(theta1)),
            sim::platform_position(p, theta1, theta2)};
  }
  // As add_boom draws the tips: start + l e + k w(l) n, boom 2 starting at boom 1's.
  const Vector2d e1(std::cos(theta1), std::sin(theta1)), n1(-e1.y(), e1.x());
  const Vector2d e2(std::cos(theta2), std::sin(theta2)), n2(-e2.y(), e2.x());
  const double w1 = exaggeration * sim::boom_deflection(p, 1, x1, p.l1);
  const double w2 = exaggeration * sim::boom_deflection(p, 2, x1, p.l2);
  DrawnJoints d;
  d.knuckle = p.l1 * e1 + w1 * n1;
  d.platform = d.knuckle + p.l2 * e2 + w2 * n2;
  return d;
}

void BoomMesh::reserve() {
  // Both booms (4 quads a segment, two caps) and the pin, with room to spare.
  vertices.reserve(2 * (4 * 6 * kBoomSegments + 12) + 6 * 4 * 16 + 2 * kCylinderVertices);
  for (std::vector<Vector2d>& line : centre_lines) line.reserve(kBoomSegments + 1);
}

void BoomMesh::build(const sim::VehicleParameters& p, const sim::Vector6& x1, double exaggeration,
                     const std::array<sim::Cylinder, 2>* cylinders) {
  vertices.clear();
  Vector2d start(0, 0);
  for (int j = 0; j < 2; ++j) {
    start = add_boom(vertices, centre_lines[j], p, x1, exaggeration, j, start);
    part_ends[j] = vertices.size();
  }
  // Boom 1's tip: where boom 2 starts for clamped-free modes; for pinned-pinned (boom 2 on the
  // undeflected line) back from boom 2's far end along boom 2.
  pin = clamped_free(p) ? centre_lines[1].front()
                        : Vector2d(start - p.l2 * Vector2d(std::cos(x1[1]), std::sin(x1[1])));
  add_pin(vertices, to3(pin));
  part_ends[2] = vertices.size();
  const auto pivots = cylinders ? drawn_cylinder_pivots(p, *cylinders, x1, exaggeration)
                                : std::array<CylinderPivots, 2>{};
  for (int j = 0; j < 2; ++j) {
    if (cylinders) add_cylinder(vertices, pivots[j], (*cylinders)[j]);
    part_ends[3 + j] = vertices.size();
  }
}

}  // namespace boomsim::render
