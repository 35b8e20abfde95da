#include "core/objects/hull.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/common/error.h"
#include "core/objects/mesh_ops.h"
#include "core/objects/primitives.h"

namespace xg {

TEST(ObjectsHull, CubeWithInteriorAndDuplicatePointsHasSixSquareFaces) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 8; ++i) pts.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  pts.emplace_back(0.5, 0.5, 0.5);
  pts.emplace_back(0.5, 0.5, 1.0);  // on a face
  pts.push_back(pts[3]);            // duplicate
  const ConvexHull h = convex_hull(pts);
  EXPECT_EQ(h.vertices.size(), 8u);
  ASSERT_EQ(h.faces.size(), 6u);
  for (const auto& f : h.faces) {
    EXPECT_EQ(f.polygon.size(), 4u);
    EXPECT_NEAR(f.area_m2, 1.0, 1e-12);
    EXPECT_NEAR(f.normal.norm(), 1.0, 1e-12);
    for (const auto& p : f.polygon) EXPECT_NEAR(f.normal.dot(p) + f.offset, 0, 1e-12);
    // Counter-clockwise seen from outside.
    const Eigen::Vector3d n =
        (f.polygon[1] - f.polygon[0]).cross(f.polygon[2] - f.polygon[0]).normalized();
    EXPECT_NEAR(n.dot(f.normal), 1.0, 1e-12);
  }
  EXPECT_NEAR(h.volume_m3, 1.0, 1e-12);
  EXPECT_LT((h.centroid - Eigen::Vector3d::Constant(0.5)).norm(), 1e-12);
  EXPECT_LT(h.signed_distance({0.5, 0.5, 0.5}), 0);
  EXPECT_GT(h.signed_distance({2, 0.5, 0.5}), 0);
  const TriangleSoup m = h.mesh();
  EXPECT_EQ(closed_surface_problem(m), "");
  EXPECT_NEAR(signed_volume(m), 1.0, 1e-12);
}

TEST(ObjectsHull, SphereHullEnclosesTheSphereMesh) {
  const Part s = make_sphere(0.03, Eigen::Isometry3d::Identity());
  const ConvexHull h = convex_hull(s.mesh);
  EXPECT_NEAR(h.volume_m3, signed_volume(s.mesh), 1e-12);
  EXPECT_EQ(closed_surface_problem(h.mesh()), "");
  for (const auto& v : s.mesh.vertices) EXPECT_LT(h.signed_distance(v), 1e-12);
}

TEST(ObjectsHull, DegenerateInputIsAClearError) {
  auto expect_error = [](const std::vector<Eigen::Vector3d>& pts, const std::string& needle) {
    try {
      convex_hull(pts);
      ADD_FAILURE() << "no error, expected " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, "convex_hull: 3 distinct points");
  expect_error({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0.5, 0.2, 0}}, "coplanar");
  expect_error({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, NAN}}, "not finite");
}

}  // namespace xg
