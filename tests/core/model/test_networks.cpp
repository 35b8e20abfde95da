#include "core/model/networks.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "core/model/model.h"

namespace xg::nets {

TEST(AwpOverlap, CellsAreElevenPixelWindowsSixApartCoveringTheCrop) {
  // One scene pixel lit, a gripper image of ones: the cells whose window holds the pixel get
  // 1/121 in channel (0, k), every other cell and channel 0.
  auto gripper = torch::ones({1, 2, kAwpCropPx, kAwpCropPx});
  auto cells_holding = [](int px) {
    std::vector<int> in;
    for (int c = 0; c < 6; ++c)
      if (px >= c * kOverlapCellStride && px < c * kOverlapCellStride + kOverlapCellPx)
        in.push_back(c);
    return in;
  };
  for (auto [row, col] : {std::pair{0, 0}, {20, 20}, {40, 3}, {11, 29}}) {
    auto scene = torch::zeros({1, 3, kAwpCropPx, kAwpCropPx});
    scene[0][0][row][col] = 1.0;
    auto o = overlap_pairs(scene, gripper);
    ASSERT_EQ(o.sizes(), (std::vector<int64_t>{1, 6, 6, 6}));
    auto rows = cells_holding(row), cols = cells_holding(col);
    for (int ch = 0; ch < 6; ++ch)
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) {
          const bool lit = ch < 2 && std::count(rows.begin(), rows.end(), r) &&
                           std::count(cols.begin(), cols.end(), c);
          EXPECT_NEAR(o[0][ch][r][c].item<float>(), lit ? 1.0 / 121 : 0.0, 1e-7)
              << "pixel (" << row << ", " << col << "), channel " << ch << ", cell (" << r << ", "
              << c << ")";
        }
  }
  // Every pixel is in some cell: the window grid covers the crop. One lit pixel per pair.
  const int64_t n = int64_t(kAwpCropPx) * kAwpCropPx;
  auto one_hot = torch::eye(n).reshape({n, 1, kAwpCropPx, kAwpCropPx});
  auto seen =
      overlap_pairs(one_hot, torch::ones({n, 1, kAwpCropPx, kAwpCropPx})).reshape({n, -1}).sum(1);
  EXPECT_GT(seen.min().item<float>(), 0.f);
  // Maps of another size are an error naming the function, not a silent crop.
  auto small = torch::zeros({1, 2, 40, 40});
  try {
    overlap_all(small, small);
    ADD_FAILURE() << "overlap_all took 40 x 40 maps";
  } catch (const c10::Error& e) {
    EXPECT_NE(std::string(e.what()).find("overlap_all"), std::string::npos);
  }
  EXPECT_THROW(overlap_pairs(small, small), c10::Error);
}

TEST(AwpOverlap, EveryPairAtOnceMatchesPairByPair) {
  torch::manual_seed(5);
  const int64_t A = 3, W = 4;
  auto scene = torch::rand({A, kOverlapSceneChannels, kAwpCropPx, kAwpCropPx});
  auto gripper = (torch::rand({W, 2, kAwpCropPx, kAwpCropPx}) > 0.6).to(torch::kFloat32);
  auto all = overlap_all(scene, gripper);
  ASSERT_EQ(all.sizes(), (std::vector<int64_t>{A * W, 2 * kOverlapSceneChannels, 6, 6}));
  auto si = torch::arange(A).repeat_interleave(W), gi = torch::arange(W).repeat({A});
  auto pairs = overlap_pairs(scene.index_select(0, si), gripper.index_select(0, gi));
  EXPECT_LT((all - pairs).abs().max().item<float>(), 1e-5);
  // A product, not a sum: no gripper, no overlap.
  EXPECT_EQ(overlap_all(scene, torch::zeros_like(gripper)).abs().max().item<float>(), 0.f);

  // The network: all_pairs and pair agree with the overlap term on, and the term changes the
  // embeddings (the weights it adds are trained, not inert).
  Awp with(true), without(false);
  with->eval();
  without->eval();
  auto crops = torch::rand({A, 4, kAwpCropPx, kAwpCropPx});
  torch::NoGradGuard no_grad;
  auto sf = with->scene_features(crops);
  auto gf = with->gripper_features(gripper);
  ASSERT_TRUE(sf.fine.defined());
  EXPECT_FALSE(without->scene_features(crops).fine.defined());
  auto e_all = with->all_pairs(sf, gf);
  auto e_pair = with->pair(sf, gf, si, gi);
  ASSERT_EQ(e_all.sizes(), (std::vector<int64_t>{A * W, 128}));
  EXPECT_LT((e_all - e_pair).abs().max().item<float>(), 1e-5);
  // Zero the overlap projection and the embeddings are the additive fusion's alone.
  auto e_on = e_all.clone();
  with->overlap_proj->weight.zero_();
  auto e_off = with->all_pairs(sf, gf);
  auto fused = (sf.map.unsqueeze(1) + gf.map.unsqueeze(0)).reshape({A * W, 32, 6, 6});
  EXPECT_LT((e_off - with->head(fused)).abs().max().item<float>(), 1e-6);
  EXPECT_GT((e_on - e_off).abs().max().item<float>(), 1e-3);
}

}  // namespace xg::nets
