#include "core/objects/families.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "core/common/error.h"
#include "core/objects/hull.h"
#include "core/objects/mesh_export.h"
#include "core/objects/mesh_ops.h"
#include "core/objects/random.h"
#include "tests/core/objects/objects_test_util.h"

namespace xg {

namespace {

constexpr int kSeedsPerFamily = 40;

void expect_error(const ObjectSpec& spec, const std::string& needle) {
  try {
    make_object(spec);
    ADD_FAILURE() << "no error, expected " << needle;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(ObjectsFamilies, ListHasSimpleAndComplexFamiliesWithUniqueNames) {
  std::set<std::string> names;
  int simple = 0, complex = 0;
  for (const auto& f : all_families()) {
    EXPECT_TRUE(names.insert(f.name).second) << f.name;
    (f.complexity == Complexity::Simple ? simple : complex)++;
    EXPECT_EQ(family_info(f.name).name, f.name);
  }
  EXPECT_EQ(simple, 7);
  EXPECT_EQ(complex, 11);
  for (const char* n : {"box", "cylinder", "sphere", "capsule", "ellipsoid", "triangular_prism",
                        "hexagonal_prism", "mug", "l_shape", "t_shape", "u_shape", "hammer",
                        "wrench", "spatula", "ring", "cross", "star", "bottle"})
    EXPECT_TRUE(names.count(n)) << n;
  EXPECT_THROW(family_info("teapot"), Error);
}

TEST(ObjectsFamilies, EveryFamilyBuildsClosedPartsWithinBoundsForManySeeds) {
  for (const auto& f : all_families()) {
    for (uint64_t seed = 0; seed < kSeedsPerFamily; ++seed) {
      SCOPED_TRACE(f.name + " seed " + std::to_string(seed));
      const Object o = make_object(f.name, seed);
      EXPECT_EQ(o.family, f.name);
      EXPECT_EQ(o.complexity, f.complexity);
      ASSERT_FALSE(o.parts.empty());
      if (f.complexity == Complexity::Simple)
        EXPECT_EQ(o.parts.size(), 1u);
      else
        EXPECT_GE(o.parts.size(), 2u);
      double part_volume_sum = 0;
      for (const auto& p : o.parts) {
        ASSERT_EQ(closed_surface_problem(p.mesh), "") << shape_name(p.shape);
        const double v = signed_volume(p.mesh);
        EXPECT_GT(v, 0);
        part_volume_sum += v;
        EXPECT_TRUE(p.convex);
        // Convex: the hull encloses no more than the part.
        EXPECT_NEAR(convex_hull(p.mesh).volume_m3, v, 1e-9 * v);
      }
      // Union volume: positive, at most the sum of the parts, not much less.
      EXPECT_GT(o.volume_m3, 0);
      EXPECT_LE(o.volume_m3, part_volume_sum * (1 + 1e-12));
      EXPECT_GT(o.volume_m3, 0.5 * part_volume_sum);
      const Bounds b = bounds(o.mesh());
      const Eigen::Vector3d e = b.extent();
      EXPECT_GE(e.minCoeff(), kMinThickness_m);
      EXPECT_LE(e.maxCoeff(), kMaxObjectSize_m);
      EXPECT_GE(e.maxCoeff(), kMinObjectSize_m);
      // Frame convention: base at z = 0, com over the origin.
      EXPECT_NEAR(b.min.z(), 0, 1e-12);
      EXPECT_NEAR(o.com.x(), 0, 1e-12);
      EXPECT_NEAR(o.com.y(), 0, 1e-12);
      EXPECT_GT(o.com.z(), 0);
      EXPECT_LT(o.com.z(), b.max.z());
    }
  }
}

TEST(ObjectsFamilies, NaturalBaseIsAStableSupport) {
  // Every family rests on its own z = 0 with the com inside the footprint of its lowest points.
  for (const auto& f : all_families())
    for (uint64_t seed = 0; seed < 10; ++seed) {
      SCOPED_TRACE(f.name + " seed " + std::to_string(seed));
      const Object o = make_object(f.name, seed);
      std::vector<Eigen::Vector2d> contact;
      for (const auto& v : o.mesh().vertices)
        if (v.z() < 1e-9) contact.emplace_back(v.x(), v.y());
      const auto poly = test::hull_2d(contact);
      ASSERT_GE(poly.size(), 3u);
      EXPECT_GT(test::inside_margin(poly, o.com.head<2>()), 5e-4);
    }
}

TEST(ObjectsFamilies, SameSeedGivesByteIdenticalObjAndSeedsDiffer) {
  for (const auto& f : all_families()) {
    const std::string a = to_obj(make_object(f.name, 7));
    const std::string b = to_obj(make_object(f.name, 7));
    EXPECT_EQ(a, b) << f.name;
    EXPECT_NE(a, to_obj(make_object(f.name, 8))) << f.name;
    EXPECT_EQ(random_spec(f.name, 7).dims, random_spec(f.name, 7).dims);
  }
}

TEST(ObjectsFamilies, DrawsUseOnlyTheRawGeneratorOutput) {
  // mt19937_64 is specified by the standard (its 10000th output from the default seed is fixed);
  // uniform() is a fixed function of one raw draw, so dimensions are the same on every platform.
  std::mt19937_64 standard;
  standard.discard(9999);
  EXPECT_EQ(standard(), 9981545732273789042ULL);
  std::mt19937_64 a(5), b(5);
  const uint64_t raw = a();
  EXPECT_EQ(uniform(b, 2.0, 3.0), 2.0 + static_cast<double>(raw >> 11) * 0x1.0p-53);
  std::mt19937_64 g(9);
  std::set<int64_t> seen;
  for (int i = 0; i < 200; ++i) {
    const int64_t k = uniform_int(g, -2, 2);
    EXPECT_GE(k, -2);
    EXPECT_LE(k, 2);
    seen.insert(k);
  }
  EXPECT_EQ(seen.size(), 5u);
  EXPECT_NE(mix64(0), mix64(1));
}

TEST(ObjectsFamilies, SpecsCanBeEditedAndAreChecked) {
  ObjectSpec spec = random_spec("cylinder", 3);
  spec.dims["radius_m"] = 0.02;
  spec.dims["height_m"] = 0.05;
  const Object o = make_object(spec);
  const Eigen::Vector3d e = bounds(o.mesh()).extent();
  EXPECT_NEAR(e.z(), 0.05, 1e-12);
  EXPECT_NEAR(e.x(), 0.04, 0.001);  // inscribed 32-gon

  ObjectSpec missing = spec;
  missing.dims.erase("height_m");
  expect_error(missing, "make_object: family 'cylinder' needs dimension 'height_m'");
  ObjectSpec negative = spec;
  negative.dims["radius_m"] = -0.01;
  expect_error(negative, "dimension 'radius_m' = -0.01 is not positive");
  ObjectSpec nan = spec;
  nan.dims["radius_m"] = std::nan("");
  expect_error(nan, "dimension 'radius_m'");
  ObjectSpec ring = random_spec("ring", 1);
  ring.dims["inner_radius_m"] = ring.dims["outer_radius_m"] * 2;
  expect_error(ring, "inner_radius_m < outer_radius_m");
  ObjectSpec unknown = spec;
  unknown.family = "teapot";
  expect_error(unknown, "make_object: unknown object family 'teapot'");
}

TEST(ObjectsFamilies, UnionVolumeAndComAccountForOverlaps) {
  // L shape: two boxes overlapping in a w x w x t corner.
  ObjectSpec spec;
  spec.family = "l_shape";
  spec.dims = {{"length_x_m", 0.1}, {"length_y_m", 0.06}, {"width_m", 0.02}, {"thickness_m", 0.01}};
  const Object o = make_object(spec);
  const double t = 0.01, w = 0.02;
  const double v1 = 0.1 * w * t, v2 = w * 0.06 * t, vo = w * w * t;
  EXPECT_NEAR(o.volume_m3, v1 + v2 - vo, 1e-12 * (v1 + v2));
  // com in the corner frame (before centring): arms along x and y from (0, 0).
  const double cx = (v1 * 0.05 + v2 * w / 2 - vo * w / 2) / (v1 + v2 - vo);
  const double cy = (v1 * w / 2 + v2 * 0.03 - vo * w / 2) / (v1 + v2 - vo);
  // The object is centred on its com, so the corner sits at (-cx, -cy).
  const Bounds b = bounds(o.mesh());
  EXPECT_NEAR(b.min.x(), -cx, 1e-12);
  EXPECT_NEAR(b.min.y(), -cy, 1e-12);
  EXPECT_NEAR(o.com.z(), t / 2, 1e-9);

  // Disjoint parts need no correction: the ring's volume is exact.
  ObjectSpec ring;
  ring.family = "ring";
  ring.dims = {{"outer_radius_m", 0.04}, {"inner_radius_m", 0.03}, {"thickness_m", 0.01}};
  const Object r = make_object(ring);
  const double a = std::numbers::pi / kRoundSegments;
  const double sector = 0.5 * (0.04 * 0.04 - 0.03 * 0.03) * std::sin(2 * a) * 0.01;
  EXPECT_NEAR(r.volume_m3, kRoundSegments * sector, 1e-12);
}

}  // namespace xg

namespace xg {

TEST(ObjectsFamilies, UnionVolumeAndComMatchGridSampling) {
  // Independent estimate: the fraction of a regular grid of points inside any part (a point is
  // inside a convex part when it is behind every triangle's plane).
  for (const char* family : {"mug", "wrench", "hammer", "u_shape", "cross", "bottle", "spatula"}) {
    SCOPED_TRACE(family);
    const Object o = make_object(family, 6);
    const Bounds b = bounds(o.mesh());
    const int n = 70;
    const Eigen::Vector3d step = b.extent() / n;
    struct Planes {
      std::vector<Eigen::Vector3d> normal;
      std::vector<double> offset;
      Bounds box;
    };
    std::vector<Planes> parts;
    for (const auto& p : o.parts) {
      Planes pl;
      pl.box = bounds(p.mesh);
      for (size_t i = 0; i < p.mesh.vertices.size(); i += 3) {
        const auto& v = p.mesh.vertices;
        pl.normal.push_back((v[i + 1] - v[i]).cross(v[i + 2] - v[i]).normalized());
        pl.offset.push_back(pl.normal.back().dot(v[i]));
      }
      parts.push_back(std::move(pl));
    }
    long inside = 0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k) {
          const Eigen::Vector3d q =
              b.min + step.cwiseProduct(Eigen::Vector3d(i, j, k) + Eigen::Vector3d::Constant(0.5));
          bool in = false;
          for (const auto& pl : parts) {
            if ((q.array() < pl.box.min.array()).any() || (q.array() > pl.box.max.array()).any())
              continue;
            bool all = true;
            for (size_t t = 0; t < pl.normal.size() && all; ++t)
              all = pl.normal[t].dot(q) <= pl.offset[t];
            if (all) {
              in = true;
              break;
            }
          }
          if (in) ++inside, sum += q;
        }
    const double cell = step.prod();
    EXPECT_NEAR(inside * cell, o.volume_m3, 0.03 * o.volume_m3);
    EXPECT_LT((sum / inside - o.com).norm(), 0.01 * b.extent().maxCoeff());
  }
}

}  // namespace xg
