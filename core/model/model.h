#pragma once
// GraspModel: the Grasp Point Predictor (GPP) and the Angle-Width Predictor (AWP) of the paper
// (Section IV) in LibTorch, behind a header that includes no torch (pimpl), so the rest of the
// build stays fast.
//
// GPP: a U-Net over the scene (RGB/255 and height/0.1 m: 4 channels) and the gripper (mask and
// path of its widest action G(0, 11), centred on a scene-sized canvas: 2 channels), through two
// encoder branches fused channel-wise at every scale; output: grasp-point logits at scene size.
//
// AWP, factored: the 864 scene-action pairs share work without sharing embeddings.
//   - One axis-aligned patch around the point (kAwpPatchPx at m_per_px * kAwpDownsample) goes
//     through the scene encoder once; for each of the 72 angles its feature map is sampled on a
//     kAwpGrid x kAwpGrid grid turned by θ_i (bilinear), i.e. the scene as the gripper at θ_i
//     sees it.
//   - The canonical gripper images G(0, j), j = 0..11 (mask, path; pooled to the AWP grid), go
//     through a gripper encoder once per gripper (cached).
//   - Action (i, j): head(relu(scene_i + gripper_j)) → 128-d, L2-normalised. The sum of the two
//     projected maps is a 1x1 convolution of their concatenation, so each action's embedding
//     comes from its own scene-action pair; turning the scene by -θ_i and pairing it with G(0, j)
//     is the pair of the scene with G(i, j).
// The chosen action is the one nearest the success prototype (the mean anchor embedding learnt
// with the triplet loss, stored with the weights); the full ranking is returned.
#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/gripper/atlas.h"
#include "core/scene/scene.h"

namespace xg {

inline constexpr int kModelFormatVersion = 1;
inline constexpr int kEmbeddingDim = 128;
inline constexpr int kAwpCropPx = 81;     // gripper image side, in AWP pixels (odd: a centre)
inline constexpr int kAwpPatchPx = 121;   // scene patch side, AWP pixels (holds the turned grid)
inline constexpr int kAwpDownsample = 2;  // AWP pixel = this many scene pixels (3 mm at 1.5)
inline constexpr int kAwpGrid = 5;        // pair features: kAwpGrid^2 cells...
inline constexpr double kAwpCellPx = 16;  // ...this many AWP pixels apart (5 x 16 x 3 mm = 240 mm)

// Everything a model file must agree with (DESIGN.md "Model files").
struct ModelMeta {
  int version = kModelFormatVersion;
  double m_per_px = kDefaultMetresPerPixel;
  int scene_px = kDefaultSceneSize;
  int crop_px = kAwpCropPx;
  int downsample = kAwpDownsample;
  int angles = kNumAngles, widths = kNumWidths, embedding = kEmbeddingDim;
  std::vector<std::string> training_grippers;
  std::vector<float> prototype;  // kEmbeddingDim values, empty before training
  uint64_t seed = 0;
  std::string notes;
};

struct AwpOutput {
  std::vector<float> embeddings;  // kNumActions x kEmbeddingDim, row a = i * 12 + j
  std::vector<float> distance;    // kNumActions: squared distance to the prototype
  std::vector<int> ranking;       // actions, nearest first
};

class GraspModel {
 public:
  // A new model with random weights (deterministic for `seed`).
  static GraspModel create(const ModelMeta& meta);
  // Reads DIR/model.json and DIR/weights.pt; throws xg::Error naming the file for a missing or
  // truncated file, a wrong version, resolution or shape.
  static GraspModel load(const std::string& dir);
  // Writes DIR/model.json and DIR/weights.pt atomically (temp folder + rename).
  void save(const std::string& dir) const;

  const ModelMeta& meta() const;
  ModelMeta& meta();

  // GPP heatmap in [0, 1] (CV_32F, scene size). Throws when the scene or atlas resolution or the
  // scene size differ from the model's (the message names both values).
  cv::Mat heatmap(const Scene& scene, const Atlas& atlas) const;
  // AWP for one grasp point (scene pixel); needs a trained prototype for `distance`/`ranking`.
  AwpOutput awp(const Scene& scene, int u, int v, const Atlas& atlas) const;

  // Number of trainable parameters (GPP, AWP).
  std::pair<int64_t, int64_t> parameter_counts() const;

  struct Impl;
  std::shared_ptr<Impl> impl() const { return impl_; }

 private:
  std::shared_ptr<Impl> impl_;
};

// Input preparation, torch-free (shared by inference and training; tested on its own).
// Scene channels: B, G, R / 255 and height / 0.1 m (0 where invalid), each rows x cols, CHW.
std::vector<float> scene_channels(const Scene& scene);
// The gripper's widest action (mask, path) centred on a rows x cols canvas, CHW.
std::vector<float> gripper_canvas(const Atlas& atlas, int rows, int cols);
// The axis-aligned AWP scene patch around (u, v): 4 x patch x patch (CHW), patch pixel (x, y)
// showing scene pixel (u + (x - c) * downsample, v + (y - c) * downsample), c = (patch - 1) / 2,
// zero outside the scene.
std::vector<float> awp_scene_patch(const Scene& scene, int u, int v, int patch, int downsample);
// Where angle i's grid cell (gx, gy) samples the patch, in patch pixels (x, y): the gripper-frame
// offset ((gx - g), (g - gy)) * cell_px turned by θ_i into the image (y down), g = (grid - 1) / 2.
// The same frame the atlas uses: at θ = 90° the gripper's +x is the patch's up.
std::array<double, 2> awp_grid_point(int i, int gx, int gy, int grid, double cell_px, int patch);
// G(0, j) for j = 0..11, max-pooled by `downsample` and centred on crop x crop: 12 x 2 x crop^2.
std::vector<float> awp_gripper_images(const Atlas& atlas, int crop, int downsample);

}  // namespace xg
