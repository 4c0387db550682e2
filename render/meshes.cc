// Mesh loading through assimp 5.2: triangulated, normals kept from the file (generated only where
// the file has none), the material's diffuse colour per vertex.
#include "render/meshes.h"

#include <dlfcn.h>

#include <cstdlib>
#include <system_error>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

namespace boomsim::render {
namespace {

void append_node(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent,
                 TriangleMesh& out) {
  const aiMatrix4x4 transform = parent * node.mTransformation;
  aiMatrix3x3 normal_transform(transform);
  normal_transform.Inverse().Transpose();
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
    aiColor4D diffuse(0.7f, 0.7f, 0.7f, 1.0f);
    if (mesh.mMaterialIndex < scene.mNumMaterials) {
      scene.mMaterials[mesh.mMaterialIndex]->Get(AI_MATKEY_COLOR_DIFFUSE, diffuse);
    }
    const Eigen::Vector3f color(diffuse.r, diffuse.g, diffuse.b);
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines left by triangulation
      for (unsigned k = 0; k < 3; ++k) {
        const unsigned i = face.mIndices[k];
        const aiVector3D p = transform * mesh.mVertices[i];
        aiVector3D n =
            mesh.HasNormals() ? normal_transform * mesh.mNormals[i] : aiVector3D(0, 1, 0);
        n.Normalize();
        Vertex v{{p.x, p.y, p.z}, {n.x, n.y, n.z}, color};
        out.bounds.extend(v.position);
        out.vertices.push_back(v);
      }
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) {
    append_node(scene, *node.mChildren[c], transform, out);
  }
}

}  // namespace

tl::expected<TriangleMesh, std::string> load_mesh(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    return tl::unexpected("mesh " + file.string() +
                          " is missing (set BOOMSIM_ASSETS to the folder holding meshes/)");
  }
  Assimp::Importer importer;
  const unsigned flags = aiProcess_Triangulate | aiProcess_GenNormals |
                         aiProcess_JoinIdenticalVertices | aiProcess_SortByPType;
  if (!importer.ValidateFlags(flags)) {
    return tl::unexpected(std::string("assimp rejected the post-processing flags"));
  }
  const aiScene* scene = importer.ReadFile(file.string(), flags);
  if (!scene || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) || !scene->mRootNode) {
    return tl::unexpected("mesh " + file.string() +
                          " cannot be read: " + importer.GetErrorString());
  }
  TriangleMesh mesh;
  append_node(*scene, *scene->mRootNode, aiMatrix4x4(), mesh);
  if (mesh.vertices.empty()) {
    return tl::unexpected("mesh " + file.string() + " holds no triangles");
  }
  return mesh;
}

std::filesystem::path asset_folder() {
  if (const char* env = std::getenv("BOOMSIM_ASSETS"); env && *env) return env;
  // An installed tree: the assets relative to the file this code was loaded from (the module).
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&asset_folder), &info) && info.dli_fname) {
    std::error_code ec;
    const std::filesystem::path object = std::filesystem::canonical(info.dli_fname, ec);
    const std::filesystem::path installed =
        (object.parent_path() / BOOMSIM_ASSETS_RELATIVE).lexically_normal();
    if (!ec && std::filesystem::is_directory(installed / "meshes", ec)) return installed;
  }
  return BOOMSIM_ASSET_DIR;  // the source tree's, for the build tree
}

}  // namespace boomsim::render
