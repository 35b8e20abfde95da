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

// U-Net over (scene 4 ch, gripper 2 ch): the input is pooled to half the scene resolution, the
// first block has stride 2, so features start at a quarter (6 mm at 1.5 mm/px) and the logits are
// upsampled to scene size. The gripper branch depends on the gripper alone: its features (one
// tensor per scale, plus their global mean at the bottleneck) are computed once per gripper.
struct GppImpl : torch::nn::Module {
  GppImpl();
  std::vector<torch::Tensor> gripper_features(const torch::Tensor& gripper);
  torch::Tensor forward(const torch::Tensor& scene, const std::vector<torch::Tensor>& gripper);
  torch::Tensor forward(const torch::Tensor& scene, const torch::Tensor& gripper) {
    return forward(scene, gripper_features(gripper));
  }
  ConvBlock s1{nullptr}, s2{nullptr}, s3{nullptr}, s4{nullptr};  // scene branch
  ConvBlock g1{nullptr}, g2{nullptr}, g3{nullptr}, g4{nullptr};  // gripper branch
  ConvBlock bottleneck{nullptr}, d3{nullptr}, d2{nullptr}, d1{nullptr};
  torch::nn::Conv2d out{nullptr};
};
TORCH_MODULE(Gpp);

// Encoder of AWP crops: (N, in, 41, 41) -> (N, 32, 6, 6).
struct AwpEncoderImpl : torch::nn::Module {
  explicit AwpEncoderImpl(int in);
  torch::Tensor forward(const torch::Tensor& x);
  ConvBlock c1{nullptr}, c2{nullptr}, c3{nullptr};
};
TORCH_MODULE(AwpEncoder);

// The AWP: scene and gripper encoders, projections fused by addition (a 1x1 conv of their
// concatenation) on their 6 x 6 maps, and a light head to a 128-d unit embedding per pair.
struct AwpImpl : torch::nn::Module {
  AwpImpl();
  // Turned crops (A, 4, 41, 41) -> projected scene features (A, 32, 6, 6).
  torch::Tensor scene_features(const torch::Tensor& crops);
  torch::Tensor gripper_features(const torch::Tensor& images);  // (W, 2, 41, 41) -> (W, 32, 6, 6)
  // Embeddings of pairs (scene_index[k], gripper_index[k]) -> (K, 128).
  torch::Tensor pair(const torch::Tensor& scene_feats, const torch::Tensor& gripper_feats,
                     const torch::Tensor& scene_index, const torch::Tensor& gripper_index);
  // All A x W pairs, row a * W + w -> (A * W, 128).
  torch::Tensor all_pairs(const torch::Tensor& scene_feats, const torch::Tensor& gripper_feats);
  torch::Tensor head(const torch::Tensor& fused);
  AwpEncoder scene{nullptr}, gripper{nullptr};
  torch::nn::Conv2d scene_proj{nullptr}, gripper_proj{nullptr};
  // The head's two dense layers as convolutions (6x6 valid, then 1x1): the same maps as linear
  // layers, but on oneDNN; Debian's libtorch has only the generic BLAS, 4-5x slower here.
  torch::nn::Conv2d fc1{nullptr}, fc2{nullptr};
};
// Patches (N, C, P, P) sampled (bilinear, zero outside) on grids (M, G, G, 2) in grid_sample
// coordinates, grid m on patch index[m] -> (M, C, G, G).
torch::Tensor turn_crops(const torch::Tensor& patches, const torch::Tensor& grids,
                         const torch::Tensor& index);
TORCH_MODULE(Awp);

// Once per process (GraspModel::create, GrConvNet::create): every core for torch (or
// $XGRASP_THREADS: on a machine whose cores are busy with other work, spinning torch threads wait
// for each other, and one thread is faster), and freed tensor memory kept in the heap. glibc gives
// blocks over its mmap threshold back to the kernel on free, so each AWP call (a few MB of
// intermediates) page-faulted all of it again: measured 14 ms against 4 ms per call here.
void tune_process();

}  // namespace xg::nets
