#pragma once
// Writing objects and soups as mesh files, atomically (temp file + rename). Coordinates are
// written in metres as they are (OBJ: shortest round-trip decimal; binary STL: float32, little
// endian). Output is a pure function of the mesh, so the same object gives identical bytes.
#include <string>
#include <vector>

#include "core/gripper/mesh.h"
#include "core/objects/object.h"

namespace xg {

enum class MeshFormat { Obj, StlBinary };

// Format from a path's extension: ".obj" or ".stl" (case-insensitive); throws xg::Error naming
// the path otherwise.
MeshFormat mesh_format_for(const std::string& path);

// Wavefront OBJ text: shared vertices (exactly coincident vertices welded, first-seen order)
// and 1-based triangle faces; `name` (if not empty) becomes an "o" line.
std::string to_obj(const TriangleSoup& soup, const std::string& name = "");
// The parts as one OBJ with one "o part<k>_<shape>" object each (vertices not shared between
// parts).
std::string to_obj(const Object& object);
// Binary STL bytes: 80-byte header (`header`, truncated or zero-padded; a leading "solid",
// which readers take for ASCII STL, becomes "_olid"), triangle count, and per triangle its unit
// normal, three vertices and a zero attribute word.
std::string to_stl_binary(const TriangleSoup& soup, const std::string& header = "xgrasp");

// Writes a soup to `path` in the format its extension names.
void write_mesh(const std::string& path, const TriangleSoup& soup);
// Writes the merged object mesh to `path` (OBJ: one "o" per part; STL: all triangles).
void write_object_mesh(const std::string& path, const Object& object);
// Writes each part to its own file "<stem>_part<k>.<ext>" next to `path` (k from 0) and returns
// the paths written.
std::vector<std::string> write_object_parts(const std::string& path, const Object& object);

}  // namespace xg
