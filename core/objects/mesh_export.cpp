#include "core/objects/mesh_export.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>

#include "core/common/error.h"
#include "core/io/atomic_file.h"

namespace xg {

namespace {

void put_double(std::string& out, double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round trip, locale-free
  out.append(buf, r.ptr);
}

void put_u32(std::string& out, uint32_t v) {
  for (int k = 0; k < 4; ++k) out.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
}

void put_f32(std::string& out, double v) {
  put_u32(out, std::bit_cast<uint32_t>(static_cast<float>(v)));
}

// Appends soup's vertices (welded) and faces, numbering vertices from `base` + 1.
void obj_body(std::string& out, const TriangleSoup& soup, size_t& base) {
  std::map<std::array<double, 3>, size_t> ids;
  std::vector<size_t> idx(soup.vertices.size());
  std::vector<const Eigen::Vector3d*> order;
  for (size_t i = 0; i < soup.vertices.size(); ++i) {
    const auto& p = soup.vertices[i];
    auto [it, fresh] = ids.emplace(std::array<double, 3>{p.x(), p.y(), p.z()}, order.size());
    if (fresh) order.push_back(&p);
    idx[i] = it->second;
  }
  for (const auto* p : order) {
    out += "v ";
    put_double(out, p->x());
    out += ' ';
    put_double(out, p->y());
    out += ' ';
    put_double(out, p->z());
    out += '\n';
  }
  for (size_t t = 0; t + 2 < idx.size(); t += 3) {
    out += 'f';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      out += std::to_string(base + idx[t + k] + 1);
    }
    out += '\n';
  }
  base += order.size();
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::string encode(MeshFormat format, const TriangleSoup& soup, const std::string& name) {
  return format == MeshFormat::Obj ? to_obj(soup, name) : to_stl_binary(soup, name);
}

void check_soup(const char* fn, const std::string& path, const TriangleSoup& soup) {
  if (soup.vertices.empty() || soup.vertices.size() % 3 != 0)
    fail(fn, ": '", path, "': mesh has ", soup.vertices.size(), " vertices, not 3 per triangle");
  for (const auto& p : soup.vertices)
    if (!p.allFinite()) fail(fn, ": '", path, "': mesh has a non-finite vertex");
}

}  // namespace

MeshFormat mesh_format_for(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".obj") return MeshFormat::Obj;
  if (ext == ".stl") return MeshFormat::StlBinary;
  fail("mesh_format_for: '", path, "' has extension '", ext, "', expected .obj or .stl");
}

std::string to_obj(const TriangleSoup& soup, const std::string& name) {
  std::string out = "# xgrasp object mesh, metres\n";
  if (!name.empty()) out += "o " + name + "\n";
  size_t base = 0;
  obj_body(out, soup, base);
  return out;
}

std::string to_obj(const Object& object) {
  std::string out = "# xgrasp object '" + object.name + "', metres, one object per part\n";
  size_t base = 0;
  for (size_t k = 0; k < object.parts.size(); ++k) {
    out += "o part" + std::to_string(k) + "_" + shape_name(object.parts[k].shape) + "\n";
    obj_body(out, object.parts[k].mesh, base);
  }
  return out;
}

std::string to_stl_binary(const TriangleSoup& soup, const std::string& header) {
  std::string out(80, '\0');
  std::memcpy(out.data(), header.data(), std::min<size_t>(header.size(), 80));
  if (out.compare(0, 5, "solid") == 0) out[0] = '_';  // readers take "solid..." for ASCII STL
  const size_t n = soup.triangle_count();
  out.reserve(84 + 50 * n);
  put_u32(out, static_cast<uint32_t>(n));
  for (size_t t = 0; t < n; ++t) {
    const auto& a = soup.vertices[3 * t];
    const auto& b = soup.vertices[3 * t + 1];
    const auto& c = soup.vertices[3 * t + 2];
    Eigen::Vector3d normal = (b - a).cross(c - a);
    const double len = normal.norm();
    normal = len > 0 ? Eigen::Vector3d(normal / len) : Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d* v : std::array<const Eigen::Vector3d*, 4>{&normal, &a, &b, &c})
      for (int k = 0; k < 3; ++k) put_f32(out, (*v)[k]);
    out.push_back('\0');
    out.push_back('\0');
  }
  return out;
}

void write_mesh(const std::string& path, const TriangleSoup& soup) {
  const MeshFormat format = mesh_format_for(path);
  check_soup("write_mesh", path, soup);
  write_file_atomic(path, encode(format, soup, std::filesystem::path(path).stem().string()));
}

void write_object_mesh(const std::string& path, const Object& object) {
  const MeshFormat format = mesh_format_for(path);
  const TriangleSoup soup = object.mesh();
  check_soup("write_object_mesh", path, soup);
  write_file_atomic(path,
                    format == MeshFormat::Obj ? to_obj(object) : to_stl_binary(soup, object.name));
}

std::vector<std::string> write_object_parts(const std::string& path, const Object& object) {
  const MeshFormat format = mesh_format_for(path);
  const std::filesystem::path p(path);
  std::vector<std::string> written;
  for (size_t k = 0; k < object.parts.size(); ++k) {
    const std::string name = p.stem().string() + "_part" + std::to_string(k);
    const std::string file = (p.parent_path() / (name + p.extension().string())).string();
    check_soup("write_object_parts", file, object.parts[k].mesh);
    write_file_atomic(file, encode(format, object.parts[k].mesh, name));
    written.push_back(file);
  }
  return written;
}

}  // namespace xg
