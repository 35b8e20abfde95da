#include "core/objects/object.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/common/error.h"
#include "core/objects/hull.h"
#include "core/objects/mesh_ops.h"

namespace xg {

namespace {

using Eigen::Vector3d;

// A convex polyhedron as outward, counter-clockwise polygon faces.
using Face = std::vector<Vector3d>;
using Poly = std::vector<Face>;

constexpr double kPlaneEps = 1e-12;  // metres: a vertex this close to a plane lies on it

struct Plane {
  Vector3d n;
  double d;  // inside: n . x <= d
};

// One plane per distinct supporting plane of a convex part's triangles.
std::vector<Plane> planes_of(const TriangleSoup& soup) {
  std::vector<Plane> planes;
  const auto& v = soup.vertices;
  for (size_t i = 0; i + 2 < v.size(); i += 3) {
    Vector3d normal = (v[i + 1] - v[i]).cross(v[i + 2] - v[i]);
    const double len = normal.norm();
    if (!(len > 0)) continue;
    normal /= len;
    const double dist = normal.dot(v[i]);
    bool dup = false;
    for (const auto& p : planes)
      if (p.n.dot(normal) > 1 - 1e-12 && std::abs(p.d - dist) < kPlaneEps) {
        dup = true;
        break;
      }
    if (!dup) planes.push_back({normal, dist});
  }
  return planes;
}

Poly poly_of(const TriangleSoup& soup) {
  Poly poly;
  for (size_t i = 0; i + 2 < soup.vertices.size(); i += 3)
    poly.push_back({soup.vertices[i], soup.vertices[i + 1], soup.vertices[i + 2]});
  return poly;
}

Bounds bounds_of(const Poly& poly) {
  Bounds b;
  b.min = Vector3d::Constant(INFINITY);
  b.max = Vector3d::Constant(-INFINITY);
  for (const auto& f : poly)
    for (const auto& p : f) b.min = b.min.cwiseMin(p), b.max = b.max.cwiseMax(p);
  return b;
}

bool boxes_overlap(const Bounds& a, const Bounds& b) {
  return (a.min.array() < b.max.array() - kPlaneEps).all() &&
         (b.min.array() < a.max.array() - kPlaneEps).all();
}

// Clips a convex polyhedron to n . x <= d (Sutherland-Hodgman on each face plus a cap).
Poly clip(const Poly& poly, const Plane& plane) {
  bool any_out = false, any_in = false;
  for (const auto& f : poly)
    for (const auto& p : f) {
      const double s = plane.n.dot(p) - plane.d;
      any_out |= s > kPlaneEps;
      any_in |= s < -kPlaneEps;
    }
  if (!any_out) return poly;
  if (!any_in) return {};
  Poly out;
  std::vector<Vector3d> cap;
  for (const auto& f : poly) {
    Face g;
    for (size_t i = 0; i < f.size(); ++i) {
      const Vector3d& a = f[i];
      const Vector3d& b = f[(i + 1) % f.size()];
      const double da = plane.n.dot(a) - plane.d, db = plane.n.dot(b) - plane.d;
      if (da <= kPlaneEps) {
        g.push_back(a);
        if (da >= -kPlaneEps) cap.push_back(a);
      }
      if ((da < -kPlaneEps && db > kPlaneEps) || (da > kPlaneEps && db < -kPlaneEps)) {
        const Vector3d p = a + (b - a) * (da / (da - db));
        g.push_back(p);
        cap.push_back(p);
      }
    }
    if (g.size() >= 3) out.push_back(std::move(g));
  }
  // Cap: the distinct points on the plane, ordered counter-clockwise about +n.
  std::vector<Vector3d> pts;
  for (const auto& p : cap) {
    bool seen = false;
    for (const auto& q : pts) seen |= (p - q).squaredNorm() < kPlaneEps * kPlaneEps;
    if (!seen) pts.push_back(p);
  }
  if (pts.size() >= 3) {
    Vector3d c = Vector3d::Zero();
    for (const auto& p : pts) c += p;
    c /= static_cast<double>(pts.size());
    const Vector3d u = plane.n.unitOrthogonal(), w = plane.n.cross(u);
    std::sort(pts.begin(), pts.end(), [&](const Vector3d& a, const Vector3d& b) {
      return std::atan2((a - c).dot(w), (a - c).dot(u)) <
             std::atan2((b - c).dot(w), (b - c).dot(u));
    });
    out.push_back(std::move(pts));
  }
  return out;
}

// Volume (m^3) and first moment (m^4) of a closed outward polyhedron.
std::pair<double, Vector3d> volume_moment(const Poly& poly) {
  if (poly.empty()) return {0, Vector3d::Zero()};
  const Vector3d o = poly.front().front();
  double vol = 0;
  Vector3d m = Vector3d::Zero();
  for (const auto& f : poly)
    for (size_t i = 1; i + 1 < f.size(); ++i) {
      const Vector3d a = f[0] - o, b = f[i] - o, c = f[i + 1] - o;
      const double v = a.dot(b.cross(c)) / 6.0;
      vol += v;
      m += v * (a + b + c) / 4.0;
    }
  return {vol, vol * o + m};
}

struct ConvexPart {
  Poly poly;
  std::vector<Plane> planes;
  Bounds box;
};

// Inclusion-exclusion over the intersections that contain `cur` (the intersection of the parts
// up to index `last`), adding sign * (volume, moment) of each non-empty one.
void add_intersections(const std::vector<ConvexPart>& parts, const Poly& cur, const Bounds& box,
                       size_t last, double sign, double tiny, double& volume, Vector3d& moment) {
  for (size_t j = last + 1; j < parts.size(); ++j) {
    if (!boxes_overlap(box, parts[j].box)) continue;
    Poly p = cur;
    for (const auto& plane : parts[j].planes) {
      p = clip(p, plane);
      if (p.empty()) break;
    }
    const auto [v, m] = volume_moment(p);
    if (!(v > tiny)) continue;
    volume += sign * v;
    moment += sign * m;
    add_intersections(parts, p, bounds_of(p), j, -sign, tiny, volume, moment);
  }
}

}  // namespace

std::string complexity_name(Complexity c) {
  return c == Complexity::Simple ? "simple" : "complex";
}

TriangleSoup Object::mesh() const {
  TriangleSoup soup;
  soup.vertices.reserve(triangle_count() * 3);
  for (const auto& p : parts) append(soup, p.mesh);
  return soup;
}

size_t Object::triangle_count() const {
  size_t n = 0;
  for (const auto& p : parts) n += p.mesh.triangle_count();
  return n;
}

MassProperties mass_properties(const std::vector<Part>& parts) {
  if (parts.empty()) fail("mass_properties: no parts");
  double volume = 0;
  Vector3d moment = Vector3d::Zero();
  for (const auto& p : parts) {
    const double v = signed_volume(p.mesh);
    if (!(v > 0)) fail("mass_properties: a ", shape_name(p.shape), " part has volume ", v);
    volume += v;
    moment += v * volume_centroid(p.mesh);
  }
  if (parts.size() > 1) {
    std::vector<ConvexPart> convex;
    for (const auto& p : parts) {
      if (!p.convex) fail("mass_properties: a non-convex part in a union of ", parts.size());
      convex.push_back({poly_of(p.mesh), planes_of(p.mesh), bounds(p.mesh)});
    }
    const double tiny = 1e-12 * volume;
    for (size_t i = 0; i < convex.size(); ++i)
      add_intersections(convex, convex[i].poly, convex[i].box, i, -1.0, tiny, volume, moment);
  }
  MassProperties m;
  m.volume_m3 = volume;
  m.com = moment / volume;
  return m;
}

void finalize_object(Object& object) {
  if (object.parts.empty()) fail("finalize_object: '", object.name, "' has no parts");
  MassProperties m = mass_properties(object.parts);
  double zmin = INFINITY;
  for (const auto& p : object.parts)
    for (const auto& v : p.mesh.vertices) zmin = std::min(zmin, v.z());
  const Vector3d shift(-m.com.x(), -m.com.y(), -zmin);
  for (auto& p : object.parts) {
    p.pose.pretranslate(shift);
    for (auto& v : p.mesh.vertices) v += shift;
  }
  object.volume_m3 = m.volume_m3;
  object.com = m.com + shift;
}

Object object_from_mesh(TriangleSoup soup, const std::string& name, const std::string& what,
                        bool recentre) {
  if (soup.vertices.empty()) fail(what, " has no triangles");
  if (!all_finite(soup)) {
    for (size_t i = 0; i < soup.vertices.size(); ++i)
      if (!soup.vertices[i].allFinite())
        fail(what, " has a non-finite vertex (", soup.vertices[i].transpose(), ") in triangle ",
             i / 3);
  }
  double area2 = 0;
  for (size_t i = 0; i + 2 < soup.vertices.size(); i += 3)
    area2 += (soup.vertices[i + 1] - soup.vertices[i])
                 .cross(soup.vertices[i + 2] - soup.vertices[i])
                 .norm();
  if (!(area2 > 0)) fail(what, " has only zero-area triangles");
  ConvexHull hull;
  try {
    hull = convex_hull(soup);
  } catch (const Error& e) {
    std::string reason = e.what();
    const std::string prefix = "convex_hull: ";
    if (reason.rfind(prefix, 0) == 0) reason = reason.substr(prefix.size());
    fail(what, " encloses no volume: ", reason);
  }
  const Bounds b = bounds(soup);
  const double diag = b.extent().norm();
  if (!(hull.volume_m3 > 1e-12 * diag * diag * diag))
    fail(what, " encloses no volume (hull volume ", hull.volume_m3, " m^3)");

  Object object;
  object.name = name;
  object.family = "user_mesh";
  object.complexity = Complexity::Complex;
  Part part;
  part.shape = PartShape::Mesh;
  part.convex = false;
  part.size = 0.5 * b.extent();
  part.pose.translation() = 0.5 * (b.min + b.max);
  const bool closed = is_closed_oriented(soup);
  double volume = signed_volume(soup);
  if (closed && volume < 0) {
    soup = flipped(soup);
    volume = -volume;
  }
  MassProperties m;
  if (closed && volume > 1e-9 * hull.volume_m3) {
    m.volume_m3 = volume;
    m.com = volume_centroid(soup);
  } else {  // open or self-cancelling surface: fall back to the hull
    m.volume_m3 = hull.volume_m3;
    m.com = hull.centroid;
  }
  part.mesh = std::move(soup);
  object.parts.push_back(std::move(part));
  object.volume_m3 = m.volume_m3;
  object.com = m.com;
  if (recentre) {
    const Vector3d shift(-m.com.x(), -m.com.y(), -b.min.z());
    auto& p = object.parts.front();
    p.pose.pretranslate(shift);
    for (auto& v : p.mesh.vertices) v += shift;
    object.com += shift;
  }
  return object;
}

Object load_object_mesh(const std::string& path, const UserMeshOptions& options) {
  if (!(std::isfinite(options.scale) && options.scale > 0))
    fail("load_object_mesh: scale ", options.scale, " for '", path, "' is not finite and positive");
  TriangleSoup soup;
  try {
    soup = load_mesh(path, Eigen::Vector3d::Constant(options.scale));
  } catch (const Error& e) {
    const std::string msg = e.what();
    const std::string prefix = "load_mesh: ";
    fail("load_object_mesh: ", msg.rfind(prefix, 0) == 0 ? msg.substr(prefix.size()) : msg);
  }
  const std::string stem = std::filesystem::path(path).stem().string();
  return object_from_mesh(std::move(soup), stem, "load_object_mesh: '" + path + "'",
                          options.recentre);
}

}  // namespace xg
