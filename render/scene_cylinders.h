// The hydraulic cylinders in the scene: each between its pivots on the drawn (bent, exaggerated)
// booms, as a barrel from its base and a rod to its rod end, with a pin through each pivot.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Dense>

#include "render/meshes.h"
#include "sim/hydraulics.h"
#include "sim/parameters.h"

namespace boomsim::render {

struct CylinderPivots {
  Eigen::Vector2d base = Eigen::Vector2d::Zero();
  Eigen::Vector2d rod_end = Eigen::Vector2d::Zero();
};

// Where the drawing puts each cylinder's pivots at x1 with the deflections drawn `exaggeration`
// (k) times. A pivot at (s, d) on boom j is root_j + s e_j + k w_j(s) n_j + d (n_j − k w_j'(s) e_j)
// (sim/hydraulics.h's R(θ_j) (s − d w', w + d) with the deflection scaled as the booms are
// drawn), boom 2's root at the drawn knuckle (drawn_joints); cylinder 1's base is fixed on the
// turntable, cylinder 2's on boom 1 at s = l1 + base[0]. With k = 1 the distance between them is
// sim::cylinder_geometry's length.
std::array<CylinderPivots, 2> drawn_cylinder_pivots(const sim::VehicleParameters& p,
                                                    const std::array<sim::Cylinder, 2>& cylinders,
                                                    const sim::Vector6& x1, double exaggeration);

// The most vertices add_cylinder appends (the booms' GL buffer is made this much larger).
inline constexpr std::size_t kCylinderVertices = 2 * 12 * 12 + 2 * 12 * 12;

// The barrel's radius: the bore's plus a wall.
double barrel_radius(const sim::Cylinder& c);
// The plane (z) the cylinder's axis is drawn in: in front of the booms' side faces, toward the
// side camera, clear of them (the model's cylinder acts in the booms' middle plane, z = 0, where
// the box sections would hide it).
double cylinder_plane(const sim::Cylinder& c);

// Appends one cylinder: the barrel (barrel_radius, 0.9 of the shortest length long, closed at both
// ends) from the base, the rod (its diameter) over the whole length to the rod end, both in the
// plane cylinder_plane, and a pin through each pivot from the booms' middle plane through the
// cylinder's eye.
void add_cylinder(std::vector<Vertex>& out, const CylinderPivots& pivots, const sim::Cylinder& c);

}  // namespace boomsim::render
