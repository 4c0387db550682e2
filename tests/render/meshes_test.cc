// Tests render/meshes.cc: the shipped meshes load with colours and normals; missing, corrupt and
// empty files are errors naming the file.
#include "render/meshes.h"

#include <fstream>

#include <gtest/gtest.h>

#include "tests/temp_folder.h"

namespace boomsim::render {
namespace {

TEST(Meshes, ShippedMeshesLoadWithUnitNormalsAndTheirColours) {
  for (const char* name : {"truck.obj", "turntable.obj", "basket.obj"}) {
    auto mesh = load_mesh(asset_folder() / "meshes" / name);
    ASSERT_TRUE(mesh) << mesh.error();
    EXPECT_EQ(mesh->vertices.size() % 3, 0u);
    EXPECT_GT(mesh->vertices.size(), 100u) << name;
    EXPECT_LT(mesh->vertices.size(), 6000u) << name << ": keep the meshes lean for llvmpipe";
    for (const Vertex& v : mesh->vertices) {
      ASSERT_NEAR(v.normal.norm(), 1.0f, 1e-4f) << name;
    }
  }
  auto basket = load_mesh(asset_folder() / "meshes" / "basket.obj");
  ASSERT_TRUE(basket);
  // The basket's material colour (Kd 1.000 0.450 0.000) reaches the vertices.
  bool orange = false;
  for (const Vertex& v : basket->vertices) {
    orange |= v.color.isApprox(Eigen::Vector3f(1.0f, 0.45f, 0.0f), 1e-3f);
  }
  EXPECT_TRUE(orange);
  // Its origin (the platform point) is inside the bracket.
  EXPECT_TRUE(basket->bounds.contains(Eigen::Vector3f::Zero()));
}

TEST(Meshes, MissingCorruptAndEmptyFilesAreErrorsNamingTheFile) {
  testing::TempFolder folder;
  auto missing = load_mesh(folder.path / "nope.obj");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().find("nope.obj is missing"), std::string::npos) << missing.error();

  const auto corrupt = folder.path / "corrupt.obj";
  std::ofstream(corrupt) << "v 0 0 0\nv 1 0 0\nf 1 2 7\n\x01\x02 garbage\n";
  auto bad = load_mesh(corrupt);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("corrupt.obj"), std::string::npos) << bad.error();

  const auto empty = folder.path / "empty.obj";
  std::ofstream(empty) << "# nothing here\n";
  auto none = load_mesh(empty);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().find("empty.obj"), std::string::npos) << none.error();
}

}  // namespace
}  // namespace boomsim::render
