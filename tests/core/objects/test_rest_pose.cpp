#include "core/objects/rest_pose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/common/error.h"
#include "core/objects/families.h"
#include "core/objects/mesh_ops.h"
#include "tests/core/objects/objects_test_util.h"

namespace xg {

namespace {

// Checks a pose rests `o` stably: lowest point at z = 0, com over the origin and inside the
// footprint of the points touching the table, with at least `margin` to spare.
void expect_resting(const Object& o, const Eigen::Isometry3d& pose, double margin) {
  EXPECT_NEAR((pose.linear().transpose() * pose.linear() - Eigen::Matrix3d::Identity()).norm(), 0,
              1e-12);
  EXPECT_NEAR(pose.linear().determinant(), 1, 1e-12);
  double zmin = INFINITY;
  std::vector<Eigen::Vector3d> world;
  for (const auto& v : o.mesh().vertices) {
    world.push_back(pose * v);
    zmin = std::min(zmin, world.back().z());
  }
  EXPECT_NEAR(zmin, 0, 1e-6);
  const Eigen::Vector3d com = pose * o.com;
  EXPECT_NEAR(com.x(), 0, 1e-12);
  EXPECT_NEAR(com.y(), 0, 1e-12);
  EXPECT_GT(com.z(), 0);
  std::vector<Eigen::Vector2d> contact;
  for (const auto& w : world)
    if (w.z() < 1e-6) contact.emplace_back(w.x(), w.y());
  const auto poly = test::hull_2d(contact);
  ASSERT_GE(poly.size(), 3u) << "rests on an edge or a point";
  EXPECT_GT(test::inside_margin(poly, com.head<2>()), margin - 1e-6);
}

}  // namespace

TEST(ObjectsRestPose, CubeHasSixEqualFaces) {
  ObjectSpec spec;
  spec.family = "box";
  spec.dims = {{"size_x_m", 0.05}, {"size_y_m", 0.05}, {"size_z_m", 0.05}};
  const RestPoses rp = compute_rest_poses(make_object(spec));
  EXPECT_FALSE(rp.used_fallback);
  ASSERT_EQ(rp.stable.size(), 6u);
  for (const auto& f : rp.stable) {
    EXPECT_NEAR(f.probability, 1.0 / 6, 1e-9);
    EXPECT_NEAR(f.solid_angle_sr, 4 * std::numbers::pi / 6, 1e-9);
    EXPECT_NEAR(f.edge_margin_m, 0.025, 1e-9);
  }
}

TEST(ObjectsRestPose, RandomPosesOfEveryFamilyAreStable) {
  const StabilityOptions options;
  std::mt19937_64 rng(11);
  for (const auto& f : all_families())
    for (uint64_t seed = 0; seed < 4; ++seed) {
      SCOPED_TRACE(f.name + " seed " + std::to_string(seed));
      const Object o = make_object(f.name, seed);
      const RestPoses rp = compute_rest_poses(o, options);
      ASSERT_FALSE(rp.stable.empty());
      double total = 0;
      for (const auto& s : rp.stable) {
        total += s.probability;
        EXPECT_GE(s.edge_margin_m, rp.used_fallback ? 0 : options.margin_m);
        EXPECT_GT(s.solid_angle_sr, 0);
      }
      EXPECT_NEAR(total, 1, 1e-9);
      EXPECT_LT((rp.com - o.com).norm(), 1e-15);
      for (int k = 0; k < 10; ++k) {
        const Eigen::Isometry3d pose = random_rest_pose(rp, rng);
        expect_resting(o, pose, rp.used_fallback ? 0 : options.margin_m);
        // Some stable hull face now faces straight down, at z = 0.
        bool down = false;
        for (const auto& s : rp.stable) {
          const HullFace& face = rp.hull.faces[static_cast<size_t>(s.hull_face)];
          if ((pose.linear() * face.normal - Eigen::Vector3d(0, 0, -1)).norm() < 1e-9) {
            down = true;
            for (const auto& p : face.polygon) EXPECT_NEAR((pose * p).z(), 0, 1e-6);
          }
        }
        EXPECT_TRUE(down);
      }
    }
}

TEST(ObjectsRestPose, EveryStableFaceGivesAStablePose) {
  const Object o = make_object("hammer", 3);
  const RestPoses rp = compute_rest_poses(o);
  EXPECT_GE(rp.stable.size(), 2u);
  for (const auto& s : rp.stable) {
    const auto pose = rest_pose_on_face(rp, s.hull_face, 0.3);
    const Eigen::Vector3d n =
        pose.linear() * rp.hull.faces[static_cast<size_t>(s.hull_face)].normal;
    EXPECT_LT((n - Eigen::Vector3d(0, 0, -1)).norm(), 1e-9);
    expect_resting(o, pose, StabilityOptions{}.margin_m);
  }
  EXPECT_THROW(rest_pose_on_face(rp, -1, 0), Error);
  EXPECT_THROW(rest_pose_on_face(rp, static_cast<int>(rp.hull.faces.size()), 0), Error);
}

TEST(ObjectsRestPose, FlatBoxMostlyLandsFlat) {
  ObjectSpec spec;
  spec.family = "box";
  spec.dims = {{"size_x_m", 0.10}, {"size_y_m", 0.08}, {"size_z_m", 0.02}};
  const Object o = make_object(spec);
  const RestPoses rp = compute_rest_poses(o);
  double p_flat = 0;
  for (const auto& s : rp.stable)
    if (std::abs(rp.hull.faces[static_cast<size_t>(s.hull_face)].normal.z()) > 0.999)
      p_flat += s.probability;
  EXPECT_GT(p_flat, 0.6);
  EXPECT_LT(p_flat, 0.95);
  std::mt19937_64 rng(5);
  int flat = 0;
  const int draws = 2000;
  for (int i = 0; i < draws; ++i)
    flat += std::abs((random_rest_pose(rp, rng).linear() * Eigen::Vector3d::UnitZ()).z()) > 0.999;
  EXPECT_NEAR(static_cast<double>(flat) / draws, p_flat, 0.04);
}

TEST(ObjectsRestPose, SameRngSeedGivesTheSamePose) {
  const Object o = make_object("mug", 2);
  std::mt19937_64 a(3), b(3);
  EXPECT_TRUE(random_rest_pose(o, a).isApprox(random_rest_pose(o, b), 0));
}

TEST(ObjectsRestPose, NaturalBaseOnlyTurnsAboutZ) {
  std::mt19937_64 rng(1);
  for (const auto& f : all_families()) {
    const Object o = make_object(f.name, 5);
    const auto pose = rest_on_natural_base(o, rng);
    EXPECT_LT((pose.linear() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
    expect_resting(o, pose, 5e-4);
    const auto turned = rest_on_natural_base(o, std::numbers::pi / 2);
    EXPECT_LT((turned.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(),
              1e-12);
  }
}

}  // namespace xg
