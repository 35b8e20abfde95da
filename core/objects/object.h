#pragma once
// An object to grasp: a union of parts (convex primitives for procedural families, one possibly
// non-convex part for a user mesh) in the object's own frame: z up, resting on its natural base
// at z = 0, the volume centroid's x and y at 0. Units: metres, m^3.
//
// The merged mesh is the concatenation of the part meshes: each part is closed, but parts may
// overlap, so it is not a boolean union (renderers and heightmaps do not mind; for volume and
// centre of mass use the fields below, which account for overlaps).
#include <Eigen/Core>

#include <string>
#include <vector>

#include "core/gripper/mesh.h"
#include "core/objects/primitives.h"

namespace xg {

enum class Complexity { Simple, Complex };

// "simple" / "complex".
std::string complexity_name(Complexity c);

struct Object {
  std::string name;    // e.g. "mug-3f2a...": family and generator seed, or the user file's stem
  std::string family;  // family name, or "user_mesh"
  Complexity complexity = Complexity::Simple;  // user meshes count as complex
  std::vector<Part> parts;
  double volume_m3 = 0;  // volume of the union of the parts, m^3
  Eigen::Vector3d com =
      Eigen::Vector3d::Zero();  // centre of mass (uniform density), object frame, m

  // All part meshes concatenated, in part order (object frame, metres).
  TriangleSoup mesh() const;
  // Number of triangles over all parts.
  size_t triangle_count() const;
};

struct MassProperties {
  double volume_m3 = 0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
};

// Volume and centre of mass of the union of the parts, uniform density, exact for the meshes:
// the sum over parts (divergence theorem) corrected by inclusion-exclusion over the non-empty
// intersections of overlapping parts (convex clipping). A single part may be non-convex (a user
// mesh); two or more must all be convex. Cost grows with how many parts overlap in one place.
MassProperties mass_properties(const std::vector<Part>& parts);

// Moves the parts so the lowest vertex is at z = 0 and the centre of mass at x = y = 0, and
// fills volume_m3 and com. make_object calls it after building the parts.
void finalize_object(Object& object);

struct UserMeshOptions {
  double scale = 1.0;    // file units -> metres (0.001 for a file in millimetres), > 0
  bool recentre = true;  // move to the object frame convention (lowest point z = 0, com xy = 0);
                         // the file's z axis is taken as up either way
};

// Loads any mesh file that load_mesh reads (STL, OBJ, PLY, DAE, OFF ...) as a one-part object.
// A closed mesh that is inside out is flipped; an open mesh keeps its triangles, and its volume
// and centre of mass are those of its convex hull. Throws xg::Error naming the file when it is
// missing or unreadable, has no triangles, has a non-finite vertex, or encloses no volume (flat,
// a line or a point), and naming the value for a scale that is not finite and positive.
Object load_object_mesh(const std::string& path, const UserMeshOptions& options = {});

// As load_object_mesh, for a soup already in memory; `what` names its source in messages.
Object object_from_mesh(TriangleSoup soup, const std::string& name, const std::string& what,
                        bool recentre = true);

}  // namespace xg
