#include "core/model/networks.h"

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
  s1 = register_module("s1", ConvBlock(4, 16));
  s2 = register_module("s2", ConvBlock(16, 32, 2));
  s3 = register_module("s3", ConvBlock(32, 48, 2));
  s4 = register_module("s4", ConvBlock(48, 64, 2));
  g1 = register_module("g1", ConvBlock(2, 8));
  g2 = register_module("g2", ConvBlock(8, 16, 2));
  g3 = register_module("g3", ConvBlock(16, 24, 2));
  g4 = register_module("g4", ConvBlock(24, 32, 2));
  bottleneck = register_module("bottleneck", ConvBlock(64 + 32, 64));
  d3 = register_module("d3", ConvBlock(64 + 48 + 24, 48));
  d2 = register_module("d2", ConvBlock(48 + 32 + 16, 32));
  d1 = register_module("d1", ConvBlock(32 + 16 + 8, 16));
  out = register_module("out", torch::nn::Conv2d(torch::nn::Conv2dOptions(16, 1, 1)));
}

torch::Tensor GppImpl::forward(const torch::Tensor& scene_in, const torch::Tensor& gripper_in) {
  // Work at half resolution (the scene is 1.5 mm/px; grasp points need no finer grid).
  auto half = [](const torch::Tensor& t) { return F::avg_pool2d(t, F::AvgPool2dFuncOptions(2)); };
  auto scene = half(scene_in), gripper = F::max_pool2d(gripper_in, F::MaxPool2dFuncOptions(2));
  auto a1 = s1(scene), b1 = g1(gripper);
  auto a2 = s2(a1), b2 = g2(b1);
  auto a3 = s3(a2), b3 = g3(b2);
  auto a4 = s4(a3), b4 = g4(b3);
  auto x = bottleneck(torch::cat({a4, b4}, 1));
  auto up = [](const torch::Tensor& t, const torch::Tensor& like) {
    return F::interpolate(t, F::InterpolateFuncOptions()
                                 .size(std::vector<int64_t>{like.size(2), like.size(3)})
                                 .mode(torch::kBilinear)
                                 .align_corners(false));
  };
  x = d3(torch::cat({up(x, a3), a3, b3}, 1));
  x = d2(torch::cat({up(x, a2), a2, b2}, 1));
  x = d1(torch::cat({up(x, a1), a1, b1}, 1));
  return up(out(x), scene_in);
}

AwpEncoderImpl::AwpEncoderImpl(int in) {
  c1 = register_module("c1", ConvBlock(in, 16, 2));  // 81 -> 41
  c2 = register_module("c2", ConvBlock(16, 32, 2));  // 41 -> 21
  c3 = register_module("c3", ConvBlock(32, 32, 2));  // 21 -> 11
  c4 = register_module("c4", ConvBlock(32, 32, 2));  // 11 -> 6
}

torch::Tensor AwpEncoderImpl::forward(const torch::Tensor& x) {
  return c4(c3(c2(c1(x))));
}

AwpImpl::AwpImpl() {
  scene = register_module("scene", AwpEncoder(4));
  gripper = register_module("gripper", AwpEncoder(2));
  scene_proj =
      register_module("scene_proj", torch::nn::Conv2d(torch::nn::Conv2dOptions(32, 32, 1)));
  gripper_proj = register_module(
      "gripper_proj", torch::nn::Conv2d(torch::nn::Conv2dOptions(32, 32, 1).bias(false)));
  fc1 = register_module("fc1", torch::nn::Conv2d(torch::nn::Conv2dOptions(32, 64, 5)));
  fc2 = register_module("fc2", torch::nn::Conv2d(torch::nn::Conv2dOptions(64, 128, 1)));
}

torch::Tensor AwpImpl::scene_map(const torch::Tensor& patch) {
  return scene_proj(scene(patch));
}

torch::Tensor AwpImpl::sample_angles(const torch::Tensor& map, const torch::Tensor& grid) {
  return F::grid_sample(map.expand({grid.size(0), map.size(1), map.size(2), map.size(3)}), grid,
                        F::GridSampleFuncOptions()
                            .mode(torch::kBilinear)
                            .padding_mode(torch::kZeros)
                            .align_corners(false));
}

torch::Tensor AwpImpl::gripper_features(const torch::Tensor& images) {
  return gripper_proj(
      F::adaptive_avg_pool2d(gripper(images), F::AdaptiveAvgPool2dFuncOptions({5, 5})));
}

torch::Tensor AwpImpl::head(const torch::Tensor& fused) {
  auto x = torch::relu(fc1(torch::relu(fused)));
  return F::normalize(fc2(x).flatten(1), F::NormalizeFuncOptions().dim(1));
}

torch::Tensor AwpImpl::pair(const torch::Tensor& sf, const torch::Tensor& gf,
                            const torch::Tensor& si, const torch::Tensor& gi) {
  return head(sf.index_select(0, si) + gf.index_select(0, gi));
}

torch::Tensor AwpImpl::all_pairs(const torch::Tensor& sf, const torch::Tensor& gf) {
  const int64_t a = sf.size(0), w = gf.size(0);
  auto fused = sf.unsqueeze(1) + gf.unsqueeze(0);  // (A, W, C, h, w)
  return head(fused.reshape({a * w, sf.size(1), sf.size(2), sf.size(3)}));
}

}  // namespace xg::nets
