// The scene's triangles built on the CPU: quads, the platform's paths as ribbons, the ground, and
// the booms rebuilt each frame as box sections bent along w_j(s, t) with the knuckle pin.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include <Eigen/Dense>

#include "render/meshes.h"
#include "sim/hydraulics.h"
#include "sim/parameters.h"

namespace boomsim::render {

// A point of the motion plane (z = 0 is the booms' middle plane) in the scene's coordinates.
inline Eigen::Vector3f to3(const Eigen::Vector2d& p, double z = 0) {
  return Eigen::Vector3f(static_cast<float>(p.x()), static_cast<float>(p.y()),
                         static_cast<float>(z));
}

// Two triangles a-b-c and a-c-d.
void add_quad(std::vector<Vertex>& out, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
              const Eigen::Vector3f& c, const Eigen::Vector3f& d, const Eigen::Vector3f& na,
              const Eigen::Vector3f& nb, const Eigen::Vector3f& color);

// The platform's actual path (one point per sample) as a ribbon: 6 vertices per segment, so a
// prefix of 6k vertices draws the first k segments.
std::vector<Vertex> actual_path_vertices(const std::vector<Eigen::Vector2d>& points);
// The reference path as a wider ribbon behind it, and a diamond at each waypoint.
std::vector<Vertex> reference_path_vertices(const std::vector<Eigen::Vector2d>& points,
                                            const std::vector<Eigen::Vector2d>& waypoints);
// The ground: one large square at the ground's level, for the grid shader.
std::vector<Vertex> ground_vertices();

// Where the drawing puts the knuckle (boom 1's drawn tip, boom 2's root) and the platform (boom
// 2's drawn tip) at x1 with the deflections drawn `exaggeration` (k) times. Clamped-free booms
// carry boom 2 on boom 1's deflected tip: knuckle P = l1 e1 + k W1 n1, platform P + l2 e2 + k W2 n2
// (W_j boom j's tip deflection; k = 1 gives the true sim::platform_position(p, x1)). Pinned-pinned
// modes vanish at the ends: the rigid l1 e1 and sim::platform_position(p, θ1, θ2), whatever k.
struct DrawnJoints {
  Eigen::Vector2d knuckle = Eigen::Vector2d::Zero();
  Eigen::Vector2d platform = Eigen::Vector2d::Zero();
};
DrawnJoints drawn_joints(const sim::VehicleParameters& p, const sim::Vector6& x1,
                         double exaggeration);

// The two booms as box sections bent along w_j(s) (exaggerated), the knuckle pin and, for a
// hydraulic run, the two cylinders (render/scene_cylinders.h). Clamped-free booms are drawn as
// drawn_joints says: boom 2 from boom 1's drawn tip.
struct BoomMesh {
  std::vector<Vertex> vertices;
  // Where boom 1's, boom 2's, the pin's, cylinder 1's and cylinder 2's vertices end (without
  // cylinders their parts are empty: they end where the pin's do).
  std::size_t part_ends[5] = {};
  // Boom j's drawn centre line in the motion plane, root to tip, and the pin's centre [m].
  std::vector<Eigen::Vector2d> centre_lines[2];
  Eigen::Vector2d pin = Eigen::Vector2d::Zero();
  // Reserves room for the mesh (the same for every state: the GL buffer is made this large).
  void reserve();
  // `cylinders`: a hydraulic run's (sim::Trajectory::cylinders); none: no cylinders drawn.
  void build(const sim::VehicleParameters& p, const sim::Vector6& x1, double exaggeration,
             const std::array<sim::Cylinder, 2>* cylinders = nullptr);
};

}  // namespace boomsim::render
