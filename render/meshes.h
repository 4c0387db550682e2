// The vehicle's fixed parts (truck, turntable, basket) loaded from assets/meshes with assimp.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <tl/expected.hpp>

namespace boomsim::render {

struct Vertex {
  Eigen::Vector3f position;
  Eigen::Vector3f normal;
  Eigen::Vector3f color;
};

// Triangles (three vertices each) with the material's diffuse colour baked in.
struct TriangleMesh {
  std::vector<Vertex> vertices;
  Eigen::AlignedBox3f bounds;
};

// Loads one OBJ or glTF file. A missing, unreadable or empty file is an error naming it.
tl::expected<TriangleMesh, std::string> load_mesh(const std::filesystem::path& file);

// Where the meshes are: $BOOMSIM_ASSETS if set, else the installed share/boomsim/assets beside
// the module, else the source tree's assets/ folder.
std::filesystem::path asset_folder();

}  // namespace boomsim::render
