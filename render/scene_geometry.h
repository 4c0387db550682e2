// The scene's triangles built on the CPU: quads, the platform's paths as ribbons, the ground, and
// the booms rebuilt each frame as box sections bent along w_j(s, t) with the knuckle pin.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Dense>

#include "render/meshes.h"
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

// The two booms as box sections bent along w_j(s) (exaggerated), and the knuckle pin.
struct BoomMesh {
  std::vector<Vertex> vertices;
  std::size_t part_ends[3] = {};  // where boom 1's, boom 2's and the pin's vertices end
  // Reserves room for the mesh (the same for every state: the GL buffer is made this large).
  void reserve();
  void build(const sim::VehicleParameters& p, const sim::Vector6& x1, double exaggeration);
};

}  // namespace boomsim::render
