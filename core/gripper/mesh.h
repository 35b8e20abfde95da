#pragma once
// Triangle meshes from files (STL, DAE, OBJ, PLY, OFF ... through assimp) as a triangle soup in
// the file's own frame, scaled, with the file's node transforms applied.
#include <Eigen/Core>

#include <string>
#include <vector>

namespace xg {

struct TriangleSoup {
  std::vector<Eigen::Vector3d> vertices;  // 3 per triangle
  size_t triangle_count() const { return vertices.size() / 3; }
};

// Throws xg::Error naming the file when it is missing, unreadable or has no triangles.
TriangleSoup load_mesh(const std::string& path, const Eigen::Vector3d& scale = {1, 1, 1});
// The check load_mesh runs on a .ply before assimp: an unknown format, a count the file cannot
// hold, or ASCII data that stops before its header's counts is refused (assimp would wrap the
// count or fill the missing entries in). Other files pass.
void check_ascii_ply(const std::string& path);
// All the checks load_mesh runs before assimp, by lower-case extension (".ply", ".glb", ".stl",
// ".off"): the one above, a GLB length that is not the file's, an STL whose size or text is cut
// short, an OFF face index outside its vertices.
void check_mesh_file(const std::string& path, const std::string& ext);

}  // namespace xg
