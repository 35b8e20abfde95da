#include "core/gripper/mesh.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <cstring>
#include <filesystem>

#include "core/common/error.h"
#include "core/common/jail.h"

namespace xg {

namespace {

void collect(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent,
             const Eigen::Vector3d& scale, TriangleSoup& out) {
  aiMatrix4x4 transform = parent * node->mTransformation;
  for (unsigned m = 0; m < node->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      for (int k = 0; k < 3; ++k) {
        aiVector3D v = transform * mesh->mVertices[face.mIndices[k]];
        out.vertices.emplace_back(v.x * scale.x(), v.y * scale.y(), v.z * scale.z());
      }
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c)
    collect(scene, node->mChildren[c], transform, scale, out);
}

// The parse itself, in whatever process runs it.
TriangleSoup parse_mesh(const std::string& path, const Eigen::Vector3d& scale) {
  Assimp::Importer importer;
  // URDF meshes are in their own frame: keep COLLADA's axes as written.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // ValidateDataStructure rejects face indices outside the vertex list and similar damage.
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                  aiProcess_SortByPType | aiProcess_ValidateDataStructure);
  if (!scene || !scene->mRootNode)
    fail("load_mesh: cannot read '", path, "': ", importer.GetErrorString());
  TriangleSoup soup;
  collect(scene, scene->mRootNode, aiMatrix4x4(), scale, soup);
  return soup;
}

}  // namespace

TriangleSoup load_mesh(const std::string& path, const Eigen::Vector3d& scale) {
  if (!std::filesystem::exists(path)) fail("load_mesh: mesh file '", path, "' does not exist");
  // assimp is not hardened against hostile files: it parses in a child process (core/common/
  // jail.h) and the vertices come back as raw doubles.
  const std::string bytes = run_jailed("load_mesh: '" + path + "'", [&] {
    TriangleSoup soup = parse_mesh(path, scale);
    return std::string(reinterpret_cast<const char*>(soup.vertices.data()),
                       soup.vertices.size() * sizeof(Eigen::Vector3d));
  });
  if (bytes.size() % sizeof(Eigen::Vector3d) != 0)
    fail("load_mesh: '", path, "': the parser returned a partial answer");
  TriangleSoup soup;
  soup.vertices.resize(bytes.size() / sizeof(Eigen::Vector3d));
  std::memcpy(soup.vertices.data(), bytes.data(), bytes.size());
  if (soup.vertices.empty()) fail("load_mesh: '", path, "' has no triangles");
  for (const auto& v : soup.vertices)
    if (!v.allFinite()) fail("load_mesh: '", path, "' has a non-finite vertex");
  return soup;
}

}  // namespace xg
