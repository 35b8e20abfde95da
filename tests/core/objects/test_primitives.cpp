#include "core/objects/primitives.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/common/error.h"
#include "core/objects/hull.h"
#include "core/objects/mesh_ops.h"

namespace xg {

namespace {

Eigen::Isometry3d some_pose() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
  return t;
}

// Closed, outward, convex (its hull has the same volume), centroid at the part origin.
void expect_good_part(const Part& p, double analytic_volume, double rel_tol) {
  EXPECT_EQ(closed_surface_problem(p.mesh), "");
  const double v = signed_volume(p.mesh);
  EXPECT_GT(v, 0);
  EXPECT_NEAR(v, analytic_volume, rel_tol * analytic_volume);
  EXPECT_NEAR(convex_hull(p.mesh).volume_m3, v, 1e-9 * v);
  EXPECT_LT((volume_centroid(p.mesh) - p.pose.translation()).norm(), 1e-9);
}

}  // namespace

TEST(ObjectsPrimitives, EveryPrimitiveIsClosedOutwardAndConvex) {
  const double pi = std::numbers::pi;
  const auto pose = some_pose();
  expect_good_part(make_box({0.01, 0.02, 0.03}, pose), 8 * 0.01 * 0.02 * 0.03, 1e-12);
  // Polygonal round parts are inscribed: a few per cent under the analytic volume.
  expect_good_part(make_cylinder(0.02, 0.03, pose), pi * 0.02 * 0.02 * 0.06, 0.01);
  expect_good_part(make_sphere(0.02, pose), 4.0 / 3 * pi * 0.02 * 0.02 * 0.02, 0.02);
  expect_good_part(make_ellipsoid({0.03, 0.02, 0.01}, pose), 4.0 / 3 * pi * 0.03 * 0.02 * 0.01,
                   0.02);
  expect_good_part(make_capsule(0.01, 0.02, pose),
                   pi * 0.01 * 0.01 * 0.04 + 4.0 / 3 * pi * 0.01 * 0.01 * 0.01, 0.02);
  expect_good_part(
      make_prism({{-0.01, -0.01}, {0.01, -0.01}, {0.01, 0.01}, {-0.01, 0.01}}, 0.02, pose),
      0.02 * 0.02 * 0.04, 1e-12);
  const Part frustum = make_frustum(0.02, 0.01, 0.01, Eigen::Isometry3d::Identity());
  EXPECT_EQ(closed_surface_problem(frustum.mesh), "");
  EXPECT_NEAR(signed_volume(frustum.mesh), pi * 0.02 / 3 * (4e-4 + 2e-4 + 1e-4), 0.01 * 3e-5);
}

TEST(ObjectsPrimitives, RoundPartsHaveAFlatFacetOnTheirSide) {
  // A cylinder or capsule turned onto its side rests on a facet: its lowest vertices form a
  // face, not an edge.
  Eigen::Isometry3d side = Eigen::Isometry3d::Identity();
  side.linear() = quarter_turn_y();
  for (const Part& p : {make_cylinder(0.02, 0.05, side), make_capsule(0.02, 0.05, side),
                        make_sphere(0.02, Eigen::Isometry3d::Identity()),
                        make_ellipsoid({0.04, 0.03, 0.02}, Eigen::Isometry3d::Identity())}) {
    double zmin = 1e9;
    for (const auto& v : p.mesh.vertices) zmin = std::min(zmin, v.z());
    std::vector<Eigen::Vector3d> low;
    for (const auto& v : p.mesh.vertices)
      if (v.z() < zmin + 1e-12 && std::find(low.begin(), low.end(), v) == low.end())
        low.push_back(v);
    EXPECT_EQ(low.size(), 4u) << shape_name(p.shape);
  }
}

TEST(ObjectsPrimitives, QuarterTurnsAreExactRotations) {
  for (const auto& r : {quarter_turn_x(), quarter_turn_y()}) {
    EXPECT_EQ(r * r.transpose(), Eigen::Matrix3d::Identity());
    EXPECT_EQ(r.determinant(), 1.0);
  }
  EXPECT_EQ(quarter_turn_y() * Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX());
  EXPECT_EQ(quarter_turn_x() * Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ());
}

TEST(ObjectsPrimitives, BadArgumentsNameTheValue) {
  try {
    make_cylinder(-0.01, 0.02, Eigen::Isometry3d::Identity());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("make_cylinder: radius -0.01"), std::string::npos)
        << e.what();
  }
  // Clockwise polygon.
  EXPECT_THROW(make_prism({{0, 0}, {0, 0.01}, {0.01, 0}}, 0.01, Eigen::Isometry3d::Identity()),
               Error);
  EXPECT_THROW(make_prism({{0, 0}, {0.01, 0}}, 0.01, Eigen::Isometry3d::Identity()), Error);
}

TEST(ObjectsPrimitives, ClosedSurfaceCheckFindsHolesAndFlips) {
  const Part box = make_box({0.01, 0.01, 0.01}, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(is_closed_oriented(box.mesh));
  TriangleSoup hole = box.mesh;
  hole.vertices.resize(hole.vertices.size() - 3);
  EXPECT_NE(closed_surface_problem(hole), "");
  TriangleSoup flip = box.mesh;
  std::swap(flip.vertices[1], flip.vertices[2]);
  EXPECT_NE(closed_surface_problem(flip), "");
  EXPECT_TRUE(is_closed_oriented(flipped(box.mesh)));
  EXPECT_LT(signed_volume(flipped(box.mesh)), 0);
}

}  // namespace xg
