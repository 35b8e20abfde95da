#pragma once
// The GPP and AWP networks (LibTorch). Private to core/model: include only from its .cpp files.
#include <torch/torch.h>

namespace xg::nets {

// conv 3x3 + batch norm + ReLU.
struct ConvBlockImpl : torch::nn::Module {
  ConvBlockImpl(int in, int out, int stride = 1);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Conv2d conv{nullptr};
  torch::nn::BatchNorm2d bn{nullptr};
};
TORCH_MODULE(ConvBlock);

// U-Net over (scene 4 ch, gripper 2 ch) at half the scene resolution; logits at scene size.
struct GppImpl : torch::nn::Module {
  GppImpl();
  torch::Tensor forward(const torch::Tensor& scene, const torch::Tensor& gripper);
  ConvBlock s1{nullptr}, s2{nullptr}, s3{nullptr}, s4{nullptr};  // scene branch
  ConvBlock g1{nullptr}, g2{nullptr}, g3{nullptr}, g4{nullptr};  // gripper branch
  ConvBlock bottleneck{nullptr}, d3{nullptr}, d2{nullptr}, d1{nullptr};
  torch::nn::Conv2d out{nullptr};
};
TORCH_MODULE(Gpp);

// Encoder of AWP crops: (N, in, 81, 81) -> (N, 32, 6, 6).
struct AwpEncoderImpl : torch::nn::Module {
  explicit AwpEncoderImpl(int in);
  torch::Tensor forward(const torch::Tensor& x);
  ConvBlock c1{nullptr}, c2{nullptr}, c3{nullptr}, c4{nullptr};
};
TORCH_MODULE(AwpEncoder);

// The AWP: scene and gripper encoders, projections fused by addition (a 1x1 conv of their
// concatenation) on a 5 x 5 grid, and a light head to a 128-d unit embedding per pair.
struct AwpImpl : torch::nn::Module {
  AwpImpl();
  // (1, 4, P, P) scene patch -> projected feature map (1, 32, h, w).
  torch::Tensor scene_map(const torch::Tensor& patch);
  // The map sampled on each angle's turned grid: grid (A, 5, 5, 2) in [-1, 1] -> (A, 32, 5, 5).
  torch::Tensor sample_angles(const torch::Tensor& map, const torch::Tensor& grid);
  torch::Tensor gripper_features(const torch::Tensor& images);  // (W, 2, c, c) -> (W, 32, 5, 5)
  // Embeddings of pairs (scene_index[k], gripper_index[k]) -> (K, 128).
  torch::Tensor pair(const torch::Tensor& scene_feats, const torch::Tensor& gripper_feats,
                     const torch::Tensor& scene_index, const torch::Tensor& gripper_index);
  // All A x W pairs, row a * W + w -> (A * W, 128).
  torch::Tensor all_pairs(const torch::Tensor& scene_feats, const torch::Tensor& gripper_feats);
  torch::Tensor head(const torch::Tensor& fused);
  AwpEncoder scene{nullptr}, gripper{nullptr};
  torch::nn::Conv2d scene_proj{nullptr}, gripper_proj{nullptr};
  // The head's two dense layers as convolutions (5x5 valid, then 1x1): the same maps as linear
  // layers, but on oneDNN; Debian's libtorch has only the generic BLAS, 4-5x slower here.
  torch::nn::Conv2d fc1{nullptr}, fc2{nullptr};
};
TORCH_MODULE(Awp);

}  // namespace xg::nets
