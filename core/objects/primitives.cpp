#include "core/objects/primitives.h"

#include <array>
#include <cmath>
#include <numbers>

#include "core/common/error.h"
#include "core/objects/mesh_ops.h"

namespace xg {

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

// An indexed mesh under construction, in the part frame.
struct Builder {
  std::vector<Vector3d> v;
  std::vector<std::array<int, 3>> t;

  int add(const Vector3d& p) {
    v.push_back(p);
    return static_cast<int>(v.size()) - 1;
  }
  void tri(int a, int b, int c) { t.push_back({a, b, c}); }
  void quad(int a, int b, int c, int d) {
    tri(a, b, c);
    tri(a, c, d);
  }

  // Adds rings of equal size (each counter-clockwise about the stack axis, stacked along it)
  // joined by quads; `bottom` / `top` close the ends with a fan from that point.
  void stack(const std::vector<std::vector<Vector3d>>& rings, const Vector3d& bottom,
             const Vector3d& top) {
    const int n = static_cast<int>(rings.front().size());
    std::vector<int> first;
    for (const auto& ring : rings) {
      first.push_back(static_cast<int>(v.size()));
      for (const auto& p : ring) add(p);
    }
    for (size_t r = 0; r + 1 < rings.size(); ++r)
      for (int j = 0; j < n; ++j) {
        int jn = (j + 1) % n;
        quad(first[r] + j, first[r] + jn, first[r + 1] + jn, first[r + 1] + j);
      }
    const int b = add(bottom), tp = add(top);
    for (int j = 0; j < n; ++j) {
      int jn = (j + 1) % n;
      tri(b, first.front() + jn, first.front() + j);
      tri(tp, first.back() + j, first.back() + jn);
    }
  }

  // The soup in the object frame, outward (all windings reversed if the volume came out
  // negative; construction is consistent, so only the global sign can be wrong).
  TriangleSoup finish(const Eigen::Isometry3d& pose) const {
    TriangleSoup soup;
    soup.vertices.reserve(t.size() * 3);
    for (const auto& f : t)
      for (int k = 0; k < 3; ++k) soup.vertices.push_back(pose * v[f[k]]);
    if (signed_volume(soup) < 0) soup = flipped(soup);
    return soup;
  }
};

// Angles of kRoundSegments vertices around an axis, symmetric about 0 (alpha[n-1-j] = -alpha[j]
// exactly) and at odd multiples of half a segment, so facets are centred on 0, pi/2, pi, -pi/2.
std::vector<double> ring_angles() {
  const int n = kRoundSegments;
  std::vector<double> a(n);
  for (int j = 0; j < n; ++j) a[j] = (2 * j + 1 - n) * std::numbers::pi / n;
  return a;
}

// A circle of `radius` at height z about the z axis.
std::vector<Vector3d> circle(double radius, double z) {
  std::vector<Vector3d> ring;
  for (double a : ring_angles()) ring.emplace_back(radius * std::cos(a), radius * std::sin(a), z);
  return ring;
}

Part make_part(PartShape shape, const Vector3d& size, const Eigen::Isometry3d& pose,
               const Builder& b) {
  Part p;
  p.shape = shape;
  p.pose = pose;
  p.size = size;
  p.mesh = b.finish(pose);
  return p;
}

void check_positive(const char* fn, const char* what, double value) {
  if (!(std::isfinite(value) && value > 0)) fail(fn, ": ", what, " ", value, " is not positive");
}

}  // namespace

std::string shape_name(PartShape shape) {
  switch (shape) {
    case PartShape::Box:
      return "box";
    case PartShape::Cylinder:
      return "cylinder";
    case PartShape::Sphere:
      return "sphere";
    case PartShape::Capsule:
      return "capsule";
    case PartShape::Ellipsoid:
      return "ellipsoid";
    case PartShape::ConvexMesh:
      return "convex_mesh";
    case PartShape::Mesh:
      return "mesh";
  }
  return "unknown";
}

Eigen::Matrix3d quarter_turn_y() {
  Eigen::Matrix3d r;
  r << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  return r;
}

Eigen::Matrix3d quarter_turn_x() {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  return r;
}

Part make_box(const Vector3d& half, const Eigen::Isometry3d& pose) {
  for (int k = 0; k < 3; ++k) check_positive("make_box", "half extent", half[k]);
  Builder b;
  // Corners: bit 0 = x, bit 1 = y, bit 2 = z.
  for (int i = 0; i < 8; ++i)
    b.add({(i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(),
           (i & 4) ? half.z() : -half.z()});
  b.quad(0, 2, 3, 1);  // -z
  b.quad(4, 5, 7, 6);  // +z
  b.quad(0, 1, 5, 4);  // -y
  b.quad(2, 6, 7, 3);  // +y
  b.quad(0, 4, 6, 2);  // -x
  b.quad(1, 3, 7, 5);  // +x
  return make_part(PartShape::Box, half, pose, b);
}

Part make_box_between(const Vector3d& lo, const Vector3d& hi) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = 0.5 * (lo + hi);
  return make_box(0.5 * (hi - lo), pose);
}

Part make_frustum(double r_bottom, double r_top, double half_height,
                  const Eigen::Isometry3d& pose) {
  check_positive("make_frustum", "bottom radius", r_bottom);
  check_positive("make_frustum", "top radius", r_top);
  check_positive("make_frustum", "half height", half_height);
  Builder b;
  b.stack({circle(r_bottom, -half_height), circle(r_top, half_height)}, {0, 0, -half_height},
          {0, 0, half_height});
  const double r = std::max(r_bottom, r_top);
  return make_part(PartShape::ConvexMesh, {r, r, half_height}, pose, b);
}

Part make_cylinder(double radius, double half_height, const Eigen::Isometry3d& pose) {
  check_positive("make_cylinder", "radius", radius);
  check_positive("make_cylinder", "half height", half_height);
  Part p = make_frustum(radius, radius, half_height, pose);
  p.shape = PartShape::Cylinder;
  p.size = {radius, half_height, 0};
  return p;
}

Part make_ellipsoid(const Vector3d& semi_axes, const Eigen::Isometry3d& pose) {
  for (int k = 0; k < 3; ++k) check_positive("make_ellipsoid", "semi-axis", semi_axes[k]);
  // Unit sphere with poles on x; latitude theta_k symmetric about 0 (odd band count, so the
  // middle band straddles the equator); longitude measured from -z about x.
  const int bands = kSphereBands;
  std::vector<std::vector<Vector3d>> rings;
  const auto alpha = ring_angles();
  for (int k = 1; k < bands; ++k) {
    const double theta = (2 * k - bands) * std::numbers::pi / (2 * bands);
    const double x = std::sin(theta), rho = std::cos(theta);
    std::vector<Vector3d> ring;
    for (double a : alpha)
      ring.push_back(Vector3d(x, rho * std::sin(a), -rho * std::cos(a)).cwiseProduct(semi_axes));
    rings.push_back(ring);
  }
  Builder b;
  b.stack(rings, {-semi_axes.x(), 0, 0}, {semi_axes.x(), 0, 0});
  return make_part(PartShape::Ellipsoid, semi_axes, pose, b);
}

Part make_sphere(double radius, const Eigen::Isometry3d& pose) {
  check_positive("make_sphere", "radius", radius);
  Part p = make_ellipsoid(Vector3d::Constant(radius), pose);
  p.shape = PartShape::Sphere;
  p.size = {radius, 0, 0};
  return p;
}

Part make_capsule(double radius, double half_length, const Eigen::Isometry3d& pose) {
  check_positive("make_capsule", "radius", radius);
  check_positive("make_capsule", "half length", half_length);
  const int bands = kCapsuleCapBands;
  std::vector<std::vector<Vector3d>> rings;
  for (int k = 1; k <= bands; ++k) {  // lower hemisphere, up to its equator
    const double theta = -std::numbers::pi / 2 + k * std::numbers::pi / (2 * bands);
    const double rho = k == bands ? radius : radius * std::cos(theta);
    const double z = k == bands ? -half_length : -half_length + radius * std::sin(theta);
    rings.push_back(circle(rho, z));
  }
  for (int k = 0; k < bands; ++k) {  // upper hemisphere, from its equator
    const double theta = k * std::numbers::pi / (2 * bands);
    const double rho = k == 0 ? radius : radius * std::cos(theta);
    const double z = k == 0 ? half_length : half_length + radius * std::sin(theta);
    rings.push_back(circle(rho, z));
  }
  Builder b;
  b.stack(rings, {0, 0, -half_length - radius}, {0, 0, half_length + radius});
  return make_part(PartShape::Capsule, {radius, half_length, 0}, pose, b);
}

Part make_prism(const std::vector<Vector2d>& polygon, double half_height,
                const Eigen::Isometry3d& pose) {
  check_positive("make_prism", "half height", half_height);
  const size_t n = polygon.size();
  if (n < 3) fail("make_prism: polygon has ", n, " vertices, needs at least 3");
  for (size_t i = 0; i < n; ++i) {
    const Vector2d e0 = polygon[(i + 1) % n] - polygon[i];
    const Vector2d e1 = polygon[(i + 2) % n] - polygon[(i + 1) % n];
    const double cross = e0.x() * e1.y() - e0.y() * e1.x();
    if (!(cross > 1e-12 * e0.squaredNorm() + 1e-300))
      fail("make_prism: polygon is not strictly convex and counter-clockwise at vertex ",
           (i + 1) % n);
  }
  Builder b;
  std::vector<int> lo, hi;
  for (const auto& p : polygon) lo.push_back(b.add({p.x(), p.y(), -half_height}));
  for (const auto& p : polygon) hi.push_back(b.add({p.x(), p.y(), half_height}));
  const int m = static_cast<int>(n);
  for (int i = 0; i < m; ++i) b.quad(lo[i], lo[(i + 1) % m], hi[(i + 1) % m], hi[i]);
  for (int i = 1; i + 1 < m; ++i) {
    b.tri(lo[0], lo[i + 1], lo[i]);
    b.tri(hi[0], hi[i], hi[i + 1]);
  }
  Vector2d mn = polygon[0], mx = polygon[0];
  for (const auto& p : polygon) mn = mn.cwiseMin(p), mx = mx.cwiseMax(p);
  const Vector2d half = 0.5 * (mx - mn);
  return make_part(PartShape::ConvexMesh, {half.x(), half.y(), half_height}, pose, b);
}

}  // namespace xg
