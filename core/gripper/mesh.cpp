#include "core/gripper/mesh.h"

#include <assimp/DefaultIOSystem.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "core/common/error.h"
#include "core/common/jail.h"
#include "core/common/path_gate.h"
#include "core/io/atomic_file.h"

namespace xg {

namespace {

// Every node's triangles in world coordinates. Walks the node tree with a stack of its own, not
// by recursion: a hostile file nests nodes 10 000 deep.
void collect(const aiScene* scene, const aiNode* root, const Eigen::Vector3d& scale,
             TriangleSoup& out) {
  std::vector<std::pair<const aiNode*, aiMatrix4x4>> todo{{root, aiMatrix4x4()}};
  while (!todo.empty()) {
    auto [node, parent] = todo.back();
    todo.pop_back();
    const aiMatrix4x4 transform = parent * node->mTransformation;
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
    // Children pushed last to first: visited in their order, as the recursion did.
    for (unsigned c = node->mNumChildren; c-- > 0;)
      todo.emplace_back(node->mChildren[c], transform);
  }
}

// assimp opens the files a mesh names itself (OBJ materials, glTF buffers and the like):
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
  collect(scene, scene->mRootNode, scale, soup);
  return soup;
}

}  // namespace

// A PLY header with an unknown format or a count its file cannot hold (an entry takes at least
// one byte), and an ASCII PLY whose data stops before its header's counts do: assimp wraps the
// count around or fills the missing entries in and loads a different mesh, so each is refused
// here, before the parse.
void check_ascii_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) return;
  std::error_code ec;
  const auto size = static_cast<long long>(std::filesystem::file_size(path, ec));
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
      if (kind != "ascii" && kind != "binary_little_endian" && kind != "binary_big_endian")
        fail("load_mesh: '", path, "' is corrupt: unknown format '", kind, "'");
      ascii = kind == "ascii";
    } else if (key == "element") {
      std::string name;
      long long count = -1;
      words >> name >> count;
      if (count < 0) fail("load_mesh: '", path, "' is corrupt: bad element line '", line, "'");
      if (!ec && count > size)
        fail("load_mesh: '", path, "' is corrupt: it declares ", count, " ", name,
             " entries, more than its ", size, " bytes can hold");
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

namespace {

// A GLB whose header length is not the file's, and an STL whose size disagrees with its
// triangle count or whose ASCII text ends before 'endsolid': assimp reads what is there and
// loads part of a mesh.
void check_glb_stl(const std::string& path, const std::string& ext, long long size) {
  std::ifstream in(path, std::ios::binary);
  char head[84] = {};
  in.read(head, sizeof head);
  const long long got = in.gcount();
  if (ext == ".glb") {
    if (got < 12 || std::memcmp(head, "glTF", 4) != 0) return;
    uint32_t length = 0;
    std::memcpy(&length, head + 8, 4);
    if (length != size)
      fail("load_mesh: '", path, "' is corrupt: its GLB header says ", length,
           " bytes, the file has ", size);
    return;
  }
  uint32_t count = 0;
  if (got == 84) std::memcpy(&count, head + 80, 4);
  const bool binary_size = got == 84 && 84 + 50 * static_cast<long long>(count) <= size;
  if (got == 84 && 84 + 50 * static_cast<long long>(count) == size) return;
  const std::string start(head, static_cast<size_t>(got));
  const size_t first = start.find_first_not_of(" \t\r\n");
  if (first == std::string::npos || start.compare(first, 5, "solid") != 0) {
    if (!binary_size)
      fail("load_mesh: '", path, "' is truncated: a binary STL of ", count, " triangles needs ",
           84 + 50 * static_cast<long long>(count), " bytes, the file has ", size);
    return;
  }
  const long long tail = std::min<long long>(size, 1024);
  std::string end(static_cast<size_t>(tail), '\0');
  in.clear();
  in.seekg(size - tail);
  in.read(end.data(), tail);
  if (end.find("endsolid") == std::string::npos)
    fail("load_mesh: '", path, "' is truncated: its ASCII STL text ends without 'endsolid'");
}

// An OFF file: counts that fit the file, and face indices within the vertex list (assimp's OFF
// reader replaces a bad index instead of refusing the file).
void check_off(const std::string& path, long long size) {
  std::ifstream in(path, std::ios::binary);
  std::string word;
  auto next = [&](std::string& w) {
    while (in >> w) {
      if (w[0] != '#') return true;
      std::string rest;
      std::getline(in, rest);
    }
    return false;
  };
  if (!next(word) || word != "OFF") return;  // COFF, NOFF, ...: assimp alone
  long long nv = -1, nf = -1, ne = -1;
  std::string a, b, c;
  if (!next(a) || !next(b) || !next(c)) fail("load_mesh: '", path, "' is truncated: no counts");
  try {
    nv = std::stoll(a), nf = std::stoll(b), ne = std::stoll(c);
  } catch (const std::exception&) {
    fail("load_mesh: '", path, "' is corrupt: bad counts '", a, " ", b, " ", c, "'");
  }
  if (nv < 0 || nf < 0 || ne < 0 || nv > size || nf > size)
    fail("load_mesh: '", path, "' is corrupt: it declares ", nv, " vertices and ", nf,
         " faces, more than its ", size, " bytes can hold");
  for (long long k = 0; k < 3 * nv; ++k)
    if (!next(word)) fail("load_mesh: '", path, "' is truncated: ", nv, " vertices declared");
  for (long long f = 0; f < nf; ++f) {
    long long n = -1;
    if (!(in >> n) || n < 0 || n > size)
      fail("load_mesh: '", path, "' is truncated or corrupt at face ", f + 1, " of ", nf);
    for (long long k = 0; k < n; ++k) {
      long long idx = -1;
      if (!(in >> idx)) fail("load_mesh: '", path, "' is truncated at face ", f + 1, " of ", nf);
      if (idx < 0 || idx >= nv)
        fail("load_mesh: '", path, "' is corrupt: face ", f + 1, " uses vertex ", idx, " of ", nv);
    }
    std::string rest;
    std::getline(in, rest);  // optional colour
  }
}

}  // namespace

void check_mesh_file(const std::string& path, const std::string& ext) {
  if (ext == ".ply") return check_ascii_ply(path);
  std::error_code ec;
  const auto size = static_cast<long long>(std::filesystem::file_size(path, ec));
  if (ec) return;
  if (ext == ".glb" || ext == ".stl") check_glb_stl(path, ext, size);
  if (ext == ".off") check_off(path, size);
}

TriangleSoup load_mesh(const std::string& path, const Eigen::Vector3d& scale) {
  if (!std::filesystem::exists(path)) fail("load_mesh: mesh file '", path, "' does not exist");
  check_input_file(path, "load_mesh");
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  check_mesh_file(path, ext);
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
  // Empty first: memcpy from or to a null pointer is undefined even for 0 bytes (UBSan).
  if (soup.vertices.empty()) fail("load_mesh: '", path, "' has no triangles");
  std::memcpy(soup.vertices.data(), bytes.data(), bytes.size());
  for (const auto& v : soup.vertices)
    if (!v.allFinite()) fail("load_mesh: '", path, "' has a non-finite vertex");
  return soup;
}

}  // namespace xg
