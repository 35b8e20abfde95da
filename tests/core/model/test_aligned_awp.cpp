#include "core/model/aligned_awp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <tuple>
#include <vector>

#include "core/common/error.h"
#include "core/gripper/spec_gripper.h"
#include "core/label/rule.h"
#include "tests/core/gripper/grippers.h"

namespace xg::aligned {

namespace {

// Σ over the set pixels of b of map (n x n), with weights w(x, y) when given.
double dense_sum(const Bitmap& b, const torch::Tensor& map,
                 const std::function<double(int, int)>& w = {}) {
  auto m = map.accessor<float, 2>();
  double s = 0;
  for (int y = 0; y < b.height(); ++y)
    for (int x = 0; x < b.width(); ++x)
      if (b.get(x, y)) s += m[y][x] * (w ? w(x, y) : 1.0);
  return s;
}

void expect_exact_sums(const Atlas& atlas) {
  torch::manual_seed(3);
  const int n = atlas.size(), c = (n - 1) / 2;
  auto occ = torch::rand({n, n}), tgt = torch::rand({n, n});
  const GripperIndex g = gripper_index(atlas);
  ASSERT_EQ(g.size, n);
  ASSERT_EQ(g.fingers, atlas.finger_count());
  const ActionSums s = action_sums(occ, tgt, g);
  ASSERT_EQ(s.finger.sizes(), (std::vector<int64_t>{kNumActions, atlas.finger_count(), 2}));
  const double per_tol = atlas.m_per_px() * 1000 / kStabilityToleranceMm;
  auto near = [](double got, double want) { return std::abs(got - want) <= 1e-4 * (1 + want); };
  for (int i = 0; i < kNumAngles; i += 7)
    for (int j = 0; j < kNumWidths; ++j) {
      const int a = i * kNumWidths + j;
      ASSERT_TRUE(near(s.mask[a][0].item<double>(), dense_sum(atlas.mask(i, j), occ))) << a;
      ASSERT_TRUE(near(s.mask[a][1].item<double>(), dense_sum(atlas.mask(i, j), tgt))) << a;
      for (int k = 0; k < atlas.finger_count(); ++k) {
        ASSERT_TRUE(
            near(s.finger[a][k][0].item<double>(), dense_sum(atlas.finger_path(k, i, j), occ)))
            << a << " finger " << k;
        ASSERT_TRUE(
            near(s.finger[a][k][1].item<double>(), dense_sum(atlas.finger_path(k, i, j), tgt)))
            << a << " finger " << k;
      }
      const Bitmap& path = atlas.path(i, j);
      ASSERT_TRUE(near(s.path[a][0].item<double>(), dense_sum(path, tgt))) << a;
      const double mx = dense_sum(path, tgt, [&](int x, int) { return (x - c) * per_tol; });
      const double my = dense_sum(path, tgt, [&](int, int y) { return (c - y) * per_tol; });
      ASSERT_NEAR(s.path[a][1].item<double>(), mx, 1e-3 * (1 + std::abs(mx))) << a;
      ASSERT_NEAR(s.path[a][2].item<double>(), my, 1e-3 * (1 + std::abs(my))) << a;
    }
}

}  // namespace

TEST(AlignedAwp, SumsAreTheExactProductsWithEveryImageOfTheAtlas) {
  // Paths through their increments must still give each path's own sum: this holds only if
  // every path contains the narrower one, for every finger.
  expect_exact_sums(Atlas::compute(SpecGripper(test::parallel_jaw(6, 84))));
  expect_exact_sums(Atlas::compute(SpecGripper(test::asymmetric_3f())));
}

TEST(AlignedAwp, FeaturesReadCollisionContactAndCentring) {
  const Atlas atlas = Atlas::compute(SpecGripper(test::parallel_jaw(6, 84)));
  const GripperIndex g = gripper_index(atlas);
  const int n = atlas.size();
  // Nothing anywhere: no collision, no contact, centroid offset 0.
  auto zero = torch::zeros({n, n});
  auto f = action_features(action_sums(zero, zero, g), g.fingers);
  ASSERT_EQ(f.sizes(), (std::vector<int64_t>{kNumActions, kFeatureCount}));
  EXPECT_LT(f.slice(1, 0, 8).abs().max().item<float>(), 1e-3f);
  // Width and finger count columns.
  EXPECT_FLOAT_EQ(f[11][8].item<float>(), 1.f);
  EXPECT_FLOAT_EQ(f[12][8].item<float>(), 0.f);
  EXPECT_FLOAT_EQ(f[0][9].item<float>(), 0.5f);
  // Everything is the target: the widest action's path covers both fingers' travel, so the
  // weakest finger's contact is as large as the pad's whole sweep, and a symmetric jaw is
  // centred.
  auto one = torch::ones({n, n});
  f = action_features(action_sums(one, one, g), g.fingers);
  const int widest = 11;
  const double finger_px = double(atlas.finger_path(0, 0, widest).count());
  EXPECT_NEAR(f[widest][2].item<double>(),
              std::log1p(std::min<double>(finger_px, atlas.finger_path(1, 0, widest).count())),
              1e-4);
  EXPECT_LT(f[widest][7].item<float>(), 0.2f);
  EXPECT_NEAR(f[widest][0].item<double>(), std::log1p(double(atlas.mask(0, widest).count())), 1e-4);
  // Table 5's ablation: one channel of G(a) left out zeroes what comes from it, and only that.
  auto mask_only = action_features(action_sums(one, one, g), g.fingers, "mask");
  auto path_only = action_features(action_sums(one, one, g), g.fingers, "path");
  EXPECT_EQ(mask_only.slice(1, 2, 8).abs().max().item<float>(), 0.f);
  EXPECT_TRUE(torch::equal(mask_only.slice(1, 0, 2), f.slice(1, 0, 2)));
  EXPECT_EQ(path_only.slice(1, 0, 2).abs().max().item<float>(), 0.f);
  EXPECT_TRUE(torch::equal(path_only.slice(1, 2, 10), f.slice(1, 2, 10)));
  EXPECT_THROW(action_features(action_sums(one, one, g), g.fingers, "rgb"), Error);
  // Bad map sizes are an error naming the function.
  try {
    action_sums(torch::zeros({n - 2, n - 2}), torch::zeros({n - 2, n - 2}), g);
    ADD_FAILURE() << "took maps of the wrong size";
  } catch (const c10::Error& e) {
    EXPECT_NE(std::string(e.what()).find("aligned::action_sums"), std::string::npos);
  }
}

TEST(AlignedAwp, CropsTurnWithTheSceneAndTheTargetIsTheObjectUnderThePoint) {
  torch::manual_seed(11);
  AlignedAwp net;
  const int side = 31, n = 15;
  auto maps = torch::randn({1, 1 + kInstanceDim, side, side});
  // A quarter turn counter-clockwise (as seen in the image) takes pixel (u, v) to
  // (v, side - 1 - u): the crops around the turned point are the turned crops.
  auto turned = torch::rot90(maps, 1, {2, 3});
  for (auto [u, v] : {std::pair{15, 15}, {3, 20}, {0, 30}}) {
    auto [occ, tgt] = net->around(maps, u, v, n);
    auto [occ_t, tgt_t] = net->around(turned, v, side - 1 - u, n);
    EXPECT_TRUE(torch::allclose(torch::rot90(occ, 1, {0, 1}), occ_t)) << u << ", " << v;
    EXPECT_TRUE(torch::allclose(torch::rot90(tgt, 1, {0, 1}), tgt_t)) << u << ", " << v;
    // At the point itself the target is the object probability; beyond the scene both are 0.
    const int r = (n - 1) / 2;
    EXPECT_FLOAT_EQ(tgt[r][r].item<float>(), occ[r][r].item<float>());
    EXPECT_FLOAT_EQ(occ[r][r].item<float>(), torch::sigmoid(maps[0][0][v][u]).item<float>());
    EXPECT_LE(tgt.max().item<float>(), 1.f);
    if (u - r < 0) {
      EXPECT_EQ(occ.select(1, 0).abs().sum().item<float>(), 0.f);
    }
  }
  // Every crop pixel is the map's own pixel at its offset from the point, or 0 beyond the scene,
  // near every edge and for a crop wider than the scene.
  for (auto [u, v, size] : {std::tuple{30, 2, n}, {1, 29, n}, {15, 15, 41}, {0, 0, 3}}) {
    auto [occ, tgt] = net->around(maps, u, v, size);
    ASSERT_EQ(occ.sizes(), (std::vector<int64_t>{size, size}));
    ASSERT_EQ(tgt.sizes(), occ.sizes());
    const int r = (size - 1) / 2;
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const int sv = v - r + y, su = u - r + x;
        const bool in = sv >= 0 && su >= 0 && sv < side && su < side;
        const float expected = in ? torch::sigmoid(maps[0][0][sv][su]).item<float>() : 0.f;
        EXPECT_FLOAT_EQ(occ[y][x].item<float>(), expected)
            << u << ", " << v << ": " << x << ", " << y;
        if (in) {
          const auto dz = maps[0].slice(0, 1).select(1, sv).select(1, su) -
                          maps[0].slice(0, 1).select(1, v).select(1, u);
          EXPECT_NEAR(tgt[y][x].item<float>(), expected * std::exp(-dz.pow(2).sum().item<float>()),
                      1e-6);
        } else {
          EXPECT_EQ(tgt[y][x].item<float>(), 0.f);
        }
      }
  }
  // A point off the maps is an error naming the function.
  EXPECT_THROW(net->around(maps, side, 0, n), c10::Error);
}

}  // namespace xg::aligned
