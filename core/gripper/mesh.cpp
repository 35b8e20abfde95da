#include "core/gripper/mesh.h"

#include <assimp/DefaultIOSystem.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/common/error.h"
#include "core/common/jail.h"
#include "core/common/path_gate.h"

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

// assimp opens the files a mesh names itself (OBJ materials, glTF buffers, COLLADA images):
// each one passes the path gate, and the first refusal is kept to be reported.
class GatedIOSystem : public Assimp::DefaultIOSystem {
 public:
  Assimp::IOStream* Open(const char* file, const char* mode) override {
    const PathPolicy* policy = path_policy();
    const bool write = mode && std::strpbrk(mode, "wa+");
    std::string why =
        policy ? policy->denial(file ? file : "", write ? FileAccess::kWrite : FileAccess::kRead)
               : std::string();
    if (!why.empty()) {
      if (denial.empty()) denial = why;
      return nullptr;
    }
    return DefaultIOSystem::Open(file, mode);
  }
  std::string denial;
};

// The parse itself, in whatever process runs it.
TriangleSoup parse_mesh(const std::string& path, const Eigen::Vector3d& scale) {
  Assimp::Importer importer;
  auto* io = new GatedIOSystem;  // the importer owns it
  importer.SetIOHandler(io);
  // URDF meshes are in their own frame: keep COLLADA's axes as written.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // ValidateDataStructure rejects face indices outside the vertex list and similar damage.
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                  aiProcess_SortByPType | aiProcess_ValidateDataStructure);
  if (!io->denial.empty()) fail("load_mesh: '", path, "': ", io->denial);
  if (!scene || !scene->mRootNode)
    fail("load_mesh: cannot read '", path, "': ", importer.GetErrorString());
  TriangleSoup soup;
  collect(scene, scene->mRootNode, aiMatrix4x4(), scale, soup);
  return soup;
}

}  // namespace

// An ASCII PLY whose data stops before its header's counts do: assimp fills the missing entries
// in and loads a different mesh, so it is refused here, before the parse.
void check_ascii_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) return;
  long long need = 0;
  bool ascii = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "format") {
      std::string kind;
      words >> kind;
      ascii = kind == "ascii";
    } else if (key == "element") {
      std::string name;
      long long count = -1;
      words >> name >> count;
      if (count < 0) fail("load_mesh: '", path, "' is corrupt: bad element line '", line, "'");
      need += count;
    } else if (key == "end_header") {
      break;
    }
  }
  if (!ascii) return;
  long long lines = 0;
  while (lines < need && std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) ++lines;
  if (lines < need)
    fail("load_mesh: '", path, "' is truncated: its header declares ", need, " data lines, it has ",
         lines);
}

TriangleSoup load_mesh(const std::string& path, const Eigen::Vector3d& scale) {
  gate_read(path, "load_mesh");
  if (!std::filesystem::exists(path)) fail("load_mesh: mesh file '", path, "' does not exist");
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".ply") check_ascii_ply(path);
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
