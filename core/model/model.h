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
//   - One axis-aligned patch around the point (kAwpPatchPx at 2 scene px per pixel) is sampled
//     (bilinear) on a kAwpCropPx x kAwpCropPx grid turned by θ_i, 6 mm apart, for each of the 72
//     angles: the scene as the gripper at θ_i sees it, at full angular precision.
//   - The 72 turned crops go through the scene encoder (one batch); the canonical gripper images
//     G(0, j), j = 0..11 (mask, path; max-pooled to 6 mm), through the gripper encoder once per
//     gripper (cached). Both give 6 x 6 maps.
//   - Action (i, j): head(relu(scene_i + gripper_j + overlap_ij)) → 128-d, L2-normalised. The
//     sum of the two projected maps is a 1x1 convolution of their concatenation; overlap_ij
//     (ModelMeta::awp_overlap) is, per 6 x 6 cell, the mean of 8 scene stem channels of crop i
//     times the mask and times the path of G(0, j) at crop resolution, projected by a 1x1
//     convolution: where the fingers and their paths meet the scene, which is what the decision
//     rule asks. So each action's embedding comes from its own scene-action pair; the scene
//     turned by -θ_i paired with G(0, j) is the pair of the scene with G(i, j).
// AWP, aligned (ModelMeta::awp_aligned, format 3; core/model/aligned_awp.h): the scene becomes
// per-pixel maps (object, and an instance code that tells the object under the point) once per
// scene at 1.5 mm, and every action's embedding comes from the exact sums of those maps times
// its mask and each finger's path, over the atlas's own pixels: fused at the input, pixel by
// pixel, with no turn of the scene at all (the atlas is already turned).
// The chosen action is the one nearest the success prototype (the mean anchor embedding learnt
// with the triplet or the listwise loss, stored with the weights); the full ranking is returned.
#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/gripper/atlas.h"
#include "core/scene/scene.h"
#include "core/search/awp_options.h"

namespace xg {

// Format 3: the aligned AWP (awp_aligned, core/model/aligned_awp.h); format 2: the AWP with the
// overlap term (awp_overlap); format 1 files are the additive AWP. So a build from before a kind
// refuses a file it would misread.
inline constexpr int kModelFormatVersion = 3;
inline constexpr int kEmbeddingDim = 128;
inline constexpr int kAwpCropPx = 41;  // side of a turned scene crop and of a gripper image (odd)
inline constexpr int kAwpDownsample = 4;       // crop pixel = 4 scene px (6 mm at 1.5 mm/px)
inline constexpr int kAwpPatchPx = 121;        // axis-aligned scene patch the crops come from...
inline constexpr int kAwpPatchDownsample = 2;  // ...at 2 scene px per pixel (holds every turn)
inline constexpr int kAwpGrid = kAwpCropPx;    // the crop grid: 41 x 41 samples...
inline constexpr double kAwpCellPx = double(kAwpDownsample) / kAwpPatchDownsample;  // ...2 apart

// Everything a model file must agree with (docs/design.md "Model files").
struct ModelMeta {
  int version = kModelFormatVersion;  // as read; save writes 3 aligned, 2 overlap, else 1
  double m_per_px = kDefaultMetresPerPixel;
  int scene_px = kDefaultSceneSize;
  int crop_px = kAwpCropPx;
  int downsample = kAwpDownsample;
  int angles = kNumAngles, widths = kNumWidths, embedding = kEmbeddingDim;
  std::vector<std::string> training_grippers;
  std::vector<float> prototype;  // kEmbeddingDim values, empty before training
  uint64_t seed = 0;
  // Which gripper channels the networks see: "both", "mask" or "path" (the other one zeroed,
  // in training and in predict alike).
  std::string gripper_channels = "both";
  // The AWP's overlap term (docs/model.md): scene features times the mask and the path, averaged
  // over each cell of the crop (11 x 11 pixels of 6 mm). Format 1 files are models without it.
  bool awp_overlap = true;
  // The aligned AWP (docs/model.md, "The aligned AWP"): scene maps at 1.5 mm times every channel
  // of G(a), each finger's path apart, summed exactly per action; awp_overlap is then false.
  bool awp_aligned = false;
  std::string notes;
};

// The AWP's kind as model.json and the CLI name it: "aligned", "overlap" or "add".
inline const char* awp_fusion_name(const ModelMeta& m) {
  return m.awp_aligned ? "aligned" : m.awp_overlap ? "overlap" : "add";
}

struct AwpOutput {
  std::vector<float> embeddings;  // kNumActions x kEmbeddingDim, row a = i * 12 + j
  std::vector<float> distance;    // kNumActions: squared distance to the prototype
  std::vector<int> ranking;       // actions, nearest first
};

// A grasp the model proposes: a point, an action, and how the model rates it.
struct GraspCandidate {
  int u = 0, v = 0;                      // scene pixel
  int angle_index = 0, width_index = 0;  // θ = 5° * angle_index, W_g(width_index)
  int awp_width_index = 0;               // the width of the action nearest the prototype
  float heat = 0;                        // GPP heatmap at the point, [0, 1]
  float distance = 0;  // squared distance to the prototype, [0, 4] (pick "window": the window mean)
  float score = 0;     // heat * (1 - distance / 4), [0, 1]
  int action() const { return angle_index * kNumWidths + width_index; }
};

// One entry of window_ranking: an angle at the chosen AWP width and its neighbourhood's mean
// squared distance to the prototype.
struct WindowPick {
  int angle_index = 0;
  int awp_width_index = 0;  // j0, before the width margin
  float distance = 0;       // mean over the window
};
// The "window" pick over the 864 distances (row i * 12 + j): j0 the width of the nearest action,
// j1 = min(11, j0 + width_margin) the picked width, each angle i scored by the mean distance over
// angles i +- angle_window (wrapping around) and the width_margin + 1 widths j1 - width_margin ..
// j1 (j0 .. j1 unless the widest width caps j1); the `count` best angles, best first (ties: the
// lower angle). Throws for a wrong number of distances, an angle_window outside [0, 35] or a
// width_margin outside [0, 11].
std::vector<WindowPick> window_ranking(const std::vector<float>& distance, int width_margin,
                                       int angle_window, int count);

struct Prediction {
  cv::Mat heatmap;                         // CV_32F, scene size, [0, 1]
  std::vector<GraspCandidate> candidates;  // best first; candidates[0] is the grasp
  AwpOutput awp;                           // of the best candidate's point
  double gpp_ms = 0, awp_ms = 0, total_ms = 0;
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

  // The whole predictor: GPP heatmap, its best `points` peaks, the AWP at each, candidates ranked
  // by score (nearest the prototype at the hottest point first). Needs a trained prototype.
  Prediction predict(const Scene& scene, const Atlas& atlas, const PredictOptions& options) const;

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
// Where angle i's crop pixel (gx, gy) samples the patch, in patch pixels (x, y): the gripper-frame
// offset ((gx - g), (g - gy)) * cell_px turned by θ_i into the image (y down), g = (grid - 1) / 2.
// The same frame the atlas uses: at θ = 90° the gripper's +x is the patch's up.
std::array<double, 2> awp_grid_point(int i, int gx, int gy, int grid, double cell_px, int patch);
// The `count` hottest pixels of a heatmap, each at least `spacing_px` from the hotter ones kept
// before it, hottest first, as (u, v).
std::vector<std::array<int, 2>> heatmap_peaks(const cv::Mat& heat, int count, double spacing_px);
// G(0, j) for j = 0..11, max-pooled by `downsample` and centred on crop x crop: 12 x 2 x crop^2.
std::vector<float> awp_gripper_images(const Atlas& atlas, int crop, int downsample);
// Zeroes the channel `channels` leaves out ("mask": the path, "path": the mask, "both": none) in
// CHW images of 2 channels (mask, path), `count` images of `plane` pixels each. Throws for any
// other value, naming it.
void select_gripper_channels(std::vector<float>& images, int count, size_t plane,
                             const std::string& channels);

}  // namespace xg
