#include "core/model/networks.h"

#include "core/common/cpu_load.h"
#include <malloc.h>
#include <algorithm>
#include <cstdlib>
#include <mutex>
#include <thread>

namespace xg::nets {

namespace F = torch::nn::functional;

ConvBlockImpl::ConvBlockImpl(int in, int out, int stride) {
  conv = register_module(
      "conv", torch::nn::Conv2d(
                  torch::nn::Conv2dOptions(in, out, 3).stride(stride).padding(1).bias(false)));
  bn = register_module("bn", torch::nn::BatchNorm2d(out));
}

torch::Tensor ConvBlockImpl::forward(const torch::Tensor& x) {
  return torch::relu(bn(conv(x)));
}

GppImpl::GppImpl() {
  s1 = register_module("s1", ConvBlock(4, 16, 2));
  s2 = register_module("s2", ConvBlock(16, 32, 2));
  s3 = register_module("s3", ConvBlock(32, 48, 2));
  s4 = register_module("s4", ConvBlock(48, 64, 2));
  g1 = register_module("g1", ConvBlock(2, 8, 2));
  g2 = register_module("g2", ConvBlock(8, 16, 2));
  g3 = register_module("g3", ConvBlock(16, 24, 2));
  g4 = register_module("g4", ConvBlock(24, 32, 2));
  bottleneck = register_module("bottleneck", ConvBlock(64 + 32 + 32, 64));
  d3 = register_module("d3", ConvBlock(64 + 48 + 24, 48));
  d2 = register_module("d2", ConvBlock(48 + 32 + 16, 32));
  d1 = register_module("d1", ConvBlock(32 + 16 + 8, 16));
  out = register_module("out", torch::nn::Conv2d(torch::nn::Conv2dOptions(16, 1, 1)));
}

namespace {

torch::Tensor half(const torch::Tensor& t) {
  return F::avg_pool2d(t, F::AvgPool2dFuncOptions(2));
}

torch::Tensor upsample(const torch::Tensor& t, int64_t rows, int64_t cols) {
  return F::interpolate(t, F::InterpolateFuncOptions()
                               .size(std::vector<int64_t>{rows, cols})
                               .mode(torch::kBilinear)
                               .align_corners(false));
}

}  // namespace

std::vector<torch::Tensor> GppImpl::gripper_features(const torch::Tensor& gripper_in) {
  auto b1 = g1(F::max_pool2d(gripper_in, F::MaxPool2dFuncOptions(2)));
  auto b2 = g2(b1);
  auto b3 = g3(b2);
  auto b4 = g4(b3);
  // The whole gripper at every bottleneck cell: where the fingers are relative to the point is
  // more than a 7 x 7 map's neighbourhood can tell.
  auto global = b4.mean({2, 3}, true).expand_as(b4);
  return {b1, b2, b3, b4, global};
}

torch::Tensor GppImpl::forward(const torch::Tensor& scene_in, const std::vector<torch::Tensor>& g) {
  auto a1 = s1(half(scene_in));
  auto a2 = s2(a1);
  auto a3 = s3(a2);
  auto a4 = s4(a3);
  auto x = bottleneck(torch::cat({a4, g[3], g[4]}, 1));
  auto up = [](const torch::Tensor& t, const torch::Tensor& like) {
    return upsample(t, like.size(2), like.size(3));
  };
  x = d3(torch::cat({up(x, a3), a3, g[2]}, 1));
  x = d2(torch::cat({up(x, a2), a2, g[1]}, 1));
  x = d1(torch::cat({up(x, a1), a1, g[0]}, 1));
  return upsample(out(x), scene_in.size(2), scene_in.size(3));
}

AwpEncoderImpl::AwpEncoderImpl(int in) {
  c1 = register_module("c1", ConvBlock(in, 16, 2));  // 41 -> 21
  c2 = register_module("c2", ConvBlock(16, 32, 2));  // 21 -> 11
  c3 = register_module("c3", ConvBlock(32, 32, 2));  // 11 -> 6
}

torch::Tensor AwpEncoderImpl::forward(const torch::Tensor& x) {
  return c3(c2(c1(x)));
}

AwpImpl::AwpImpl(bool with_overlap) : overlap(with_overlap) {
  scene = register_module("scene", AwpEncoder(4));
  gripper = register_module("gripper", AwpEncoder(2));
  scene_proj =
      register_module("scene_proj", torch::nn::Conv2d(torch::nn::Conv2dOptions(32, 32, 1)));
  gripper_proj = register_module(
      "gripper_proj", torch::nn::Conv2d(torch::nn::Conv2dOptions(32, 32, 1).bias(false)));
  if (overlap) {
    scene_stem = register_module("scene_stem", ConvBlock(4, kOverlapSceneChannels));
    overlap_proj = register_module(
        "overlap_proj",
        torch::nn::Conv2d(torch::nn::Conv2dOptions(2 * kOverlapSceneChannels, 32, 1).bias(false)));
  }
  fc1 = register_module("fc1", torch::nn::Conv2d(torch::nn::Conv2dOptions(32, 64, 6)));
  fc2 = register_module("fc2", torch::nn::Conv2d(torch::nn::Conv2dOptions(64, 128, 1)));
}

AwpFeatures AwpImpl::scene_features(const torch::Tensor& crops) {
  AwpFeatures f{scene_proj(scene(crops)), {}};
  if (overlap) f.fine = scene_stem(crops);
  return f;
}

torch::Tensor turn_crops(const torch::Tensor& patches, const torch::Tensor& grids,
                         const torch::Tensor& index) {
  return F::grid_sample(patches.index_select(0, index), grids,
                        F::GridSampleFuncOptions()
                            .mode(torch::kBilinear)
                            .padding_mode(torch::kZeros)
                            .align_corners(false));
}

AwpFeatures AwpImpl::gripper_features(const torch::Tensor& images) {
  AwpFeatures f{gripper_proj(gripper(images)), {}};
  if (overlap) f.fine = images;
  return f;
}

torch::Tensor AwpImpl::head(const torch::Tensor& fused) {
  auto x = torch::relu(fc1(torch::relu(fused)));
  return F::normalize(fc2(x).flatten(1), F::NormalizeFuncOptions().dim(1));
}

namespace {

constexpr int64_t kCellSide = 6, kCells = kCellSide * kCellSide;
// The windows cover the crop exactly: the last one ends on its last pixel.
constexpr int64_t kOverlapSide = (kCellSide - 1) * kOverlapCellStride + kOverlapCellPx;
static_assert(kOverlapSide == 41, "the overlap cells must tile the 41 x 41 AWP crop");
constexpr int64_t kCellPixels = kOverlapCellPx * kOverlapCellPx;

// The 6 x 6 cells of a 41 x 41 map, 11 x 11 windows 6 px apart (they cover it exactly and
// symmetrically), as a strided view (N, C, 6, 6, 11, 11) without a copy.
torch::Tensor cell_view(const torch::Tensor& fine) {
  auto c = fine.contiguous();
  const int64_t plane = kOverlapSide * kOverlapSide;
  return c.as_strided({c.size(0), c.size(1), kCellSide, kCellSide, kOverlapCellPx, kOverlapCellPx},
                      {c.size(1) * plane, plane, kOverlapCellStride * kOverlapSide,
                       kOverlapCellStride, kOverlapSide, 1});
}

// The same windows as (N, C, 121, 36): pixel dy * 11 + dx of cell ry * 6 + rx. Through unfold,
// which trains the pairs (its backward sums gradients in the order the shipped model was
// trained with; the strided view's backward agrees only to float rounding).
torch::Tensor cell_windows(const torch::Tensor& fine) {
  auto w = F::unfold(fine, F::UnfoldFuncOptions({kOverlapCellPx, kOverlapCellPx})
                               .stride({kOverlapCellStride, kOverlapCellStride}));
  return w.reshape({fine.size(0), fine.size(1), kCellPixels, w.size(2)});
}

void check_maps(const char* what, const torch::Tensor& scene, const torch::Tensor& gripper,
                bool paired) {
  auto fits = [](const torch::Tensor& t) {
    return t.dim() == 4 && t.size(2) == kOverlapSide && t.size(3) == kOverlapSide;
  };
  TORCH_CHECK(fits(scene) && fits(gripper) && (!paired || scene.size(0) == gripper.size(0)), what,
              ": needs ", paired ? "K pairs of " : "", "(N, C, ", kOverlapSide, ", ", kOverlapSide,
              ") maps, got ", scene.sizes(), " and ", gripper.sizes());
}

}  // namespace

torch::Tensor overlap_pairs(const torch::Tensor& scene_fine, const torch::Tensor& gripper_fine) {
  check_maps("overlap_pairs", scene_fine, gripper_fine, true);
  auto s = cell_windows(scene_fine);                   // (K, cs, 121, 36)
  auto g = cell_windows(gripper_fine);                 // (K, cg, 121, 36)
  auto o = (s.unsqueeze(2) * g.unsqueeze(1)).mean(3);  // (K, cs, cg, 36)
  return o.reshape({o.size(0), -1, kCellSide, kCellSide});
}

torch::Tensor overlap_all(const torch::Tensor& scene_fine, const torch::Tensor& gripper_fine) {
  // Per cell r, (A * cs scene rows) x (121 px) times (121 px) x (W * cg gripper columns): a
  // grouped 1x1 convolution with one group per cell runs it on oneDNN (see AwpImpl::fc1). The
  // scene windows are the weights, gathered in one copy in an order whose rows are contiguous
  // in the source (unfold and a permute cost three times the product here); the gripper
  // windows, 12 x 2 images, are the input.
  check_maps("overlap_all", scene_fine, gripper_fine, false);
  const int64_t a = scene_fine.size(0), w = gripper_fine.size(0);
  const int64_t cs = scene_fine.size(1), cg = gripper_fine.size(1);
  auto s = cell_view(scene_fine)
               .permute({2, 3, 0, 1, 4, 5})
               .reshape({kCells * a * cs, kCellPixels, 1, 1});
  auto g = cell_windows(gripper_fine)
               .permute({3, 2, 0, 1})
               .reshape({1, kCells * kCellPixels, w * cg, 1});
  auto o = F::conv2d(g, s, F::Conv2dFuncOptions().groups(kCells)) / double(kCellPixels);
  // (1, 36 * A * cs, W * cg, 1) -> (A, W, cs, cg, 36)
  o = o.reshape({kCells, a, cs, w, cg}).permute({1, 3, 2, 4, 0});
  return o.reshape({a * w, cs * cg, kCellSide, kCellSide});
}

torch::Tensor AwpImpl::pair(const AwpFeatures& sf, const AwpFeatures& gf, const torch::Tensor& si,
                            const torch::Tensor& gi) {
  auto fused = sf.map.index_select(0, si) + gf.map.index_select(0, gi);
  if (overlap)
    fused = fused +
            overlap_proj(overlap_pairs(sf.fine.index_select(0, si), gf.fine.index_select(0, gi)));
  return head(fused);
}

torch::Tensor AwpImpl::all_pairs(const AwpFeatures& sf, const AwpFeatures& gf) {
  const int64_t a = sf.map.size(0), w = gf.map.size(0);
  auto fused = (sf.map.unsqueeze(1) + gf.map.unsqueeze(0))
                   .reshape({a * w, sf.map.size(1), sf.map.size(2), sf.map.size(3)});
  if (overlap) fused = fused + overlap_proj(overlap_all(sf.fine, gf.fine));
  return head(fused);
}

void adapt_threads() {
  if (const char* env = std::getenv("XGRASP_THREADS"); env && std::atoi(env) > 0) return;
  const int want = CoreMonitor::shared().threads();
  if (want != torch::get_num_threads()) torch::set_num_threads(want);
}

void tune_process() {
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_MMAP_THRESHOLD, 256 << 20);
    mallopt(M_TRIM_THRESHOLD, 512 << 20);
    int threads = int(std::max(1u, std::thread::hardware_concurrency()));
    if (const char* env = std::getenv("XGRASP_THREADS"); env && std::atoi(env) > 0)
      threads = std::atoi(env);
    torch::set_num_threads(threads);
  });
}

}  // namespace xg::nets
