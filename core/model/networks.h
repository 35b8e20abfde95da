#pragma once
// The GPP and AWP networks (LibTorch). Private to core/model: include only from its .cpp files
// (and its tests).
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

// The AWP overlap term (see AwpImpl): scene stem channels, and its cells on the 41 x 41 crop.
inline constexpr int kOverlapSceneChannels = 8;
inline constexpr int kOverlapCellPx = 11, kOverlapCellStride = 6;

// Encoder of AWP crops: (N, in, 41, 41) -> (N, 32, 6, 6).
struct AwpEncoderImpl : torch::nn::Module {
  explicit AwpEncoderImpl(int in);
  torch::Tensor forward(const torch::Tensor& x);
  ConvBlock c1{nullptr}, c2{nullptr}, c3{nullptr};
};
TORCH_MODULE(AwpEncoder);

// What the AWP computes once per side of a pair: the projected encoder map (N, 32, 6, 6) and,
// with the overlap term, the fine map it is multiplied with at crop resolution (scene: stem
// features (N, 8, 41, 41); gripper: the mask and path images (N, 2, 41, 41)).
struct AwpFeatures {
  torch::Tensor map;
  torch::Tensor fine;  // undefined without the overlap term
};

// The AWP: scene and gripper encoders, projections fused by addition (a 1x1 conv of their
// concatenation) on their 6 x 6 maps, and a light head to a 128-d unit embedding per pair.
// With `overlap`, the fused map also gets, per 6 x 6 cell, the mean over the cell's 11 x 11
// crop pixels of each scene stem channel times the mask and times the path (projected by a 1x1
// conv): where the fingers and their paths meet the scene, multiplied pixel by pixel at 6 mm
// before any pooling, where the encoders meet only after three stride-2 blocks. The decision
// rule is a statement about exactly these overlaps.
struct AwpImpl : torch::nn::Module {
  explicit AwpImpl(bool overlap);
  // Turned crops (A, 4, 41, 41) -> scene features (map (A, 32, 6, 6)).
  AwpFeatures scene_features(const torch::Tensor& crops);
  AwpFeatures gripper_features(const torch::Tensor& images);  // (W, 2, 41, 41)
  // Embeddings of pairs (scene_index[k], gripper_index[k]) -> (K, 128).
  torch::Tensor pair(const AwpFeatures& scene_feats, const AwpFeatures& gripper_feats,
                     const torch::Tensor& scene_index, const torch::Tensor& gripper_index);
  // All A x W pairs, row a * W + w -> (A * W, 128).
  torch::Tensor all_pairs(const AwpFeatures& scene_feats, const AwpFeatures& gripper_feats);
  torch::Tensor head(const torch::Tensor& fused);
  bool overlap = false;
  AwpEncoder scene{nullptr}, gripper{nullptr};
  torch::nn::Conv2d scene_proj{nullptr}, gripper_proj{nullptr};
  ConvBlock scene_stem{nullptr};            // overlap only: 4 -> 8 channels at 41 x 41
  torch::nn::Conv2d overlap_proj{nullptr};  // overlap only: 16 -> 32, 1x1
  // The head's two dense layers as convolutions (6x6 valid, then 1x1): the same maps as linear
  // layers, but on oneDNN; Debian's libtorch has only the generic BLAS, 4-5x slower here.
  torch::nn::Conv2d fc1{nullptr}, fc2{nullptr};
};
// The overlap term's inputs, per 6 x 6 cell (11 x 11 crop pixels, 6 apart: rows and columns
// 0-10, 6-16, ..., 30-40) and channel pair (c, k) -> channel c * cg + k: the mean over the cell
// of scene channel c times gripper channel k.
// Pairs k: scene (K, cs, 41, 41) with gripper (K, cg, 41, 41) -> (K, cs * cg, 6, 6).
torch::Tensor overlap_pairs(const torch::Tensor& scene_fine, const torch::Tensor& gripper_fine);
// Every pair: scene (A, cs, 41, 41) x gripper (W, cg, 41, 41) -> (A * W, cs * cg, 6, 6), row a * W
// + w.
torch::Tensor overlap_all(const torch::Tensor& scene_fine, const torch::Tensor& gripper_fine);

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
// Before an inference pass: torch threads = the cores other processes leave free now
// (core/common/cpu_load.h), unless $XGRASP_THREADS fixes the count.
void adapt_threads();

}  // namespace xg::nets
