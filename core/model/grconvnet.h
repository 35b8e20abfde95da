#pragma once
// GrConvNet: a generative residual convolutional network in the manner of GR-ConvNet, the
// 2-finger baseline that XGrasp is compared with. Torch-free header (pimpl); torch stays in
// grconvnet.cpp.
//
// Input: the canonical scene as the GPP sees it (scene_channels: B, G, R / 255 and height / 0.1 m,
// 0 where unknown), scene_px x scene_px at m_per_px (224 px at 1.5 mm/px by default).
// Network: conv 5x5 (16) -> conv 4x4 stride 2 (32) -> conv 4x4 stride 2 (64) -> 3 residual blocks
// (64, at a quarter of the scene size) -> transposed conv 4x4 stride 2 (32) -> transposed conv 4x4
// stride 2 (16) -> four 1-channel 3x3 heads at scene size, batch norm + ReLU between the layers:
//   quality  sigmoid, [0, 1]: how likely the pixel is a grasp centre with a feasible action;
//   cos2     cos 2θ and
//   sin2     sin 2θ of the grasp angle θ (the encoding is the same for θ and θ + 180°, so a
//            2-finger grasp, symmetric under a half turn, has one value);
//   width    the opening, normalised: 1 = w_max_mm of the training gripper.
// θ is the atlas's angle: the gripper frame's +x (the closing axis of a 2-finger gripper, its
// fingers opposed along x) turned counter-clockwise from image right as seen in the image
// (core/gripper/atlas.h), so angle index i stands for θ = 5° · i.
//
// Inference (as GR-ConvNet's post-processing does): the quality map is smoothed with a Gaussian
// (σ = 2 px) and its argmax is the grasp point; cos 2θ and sin 2θ (smoothed, σ = 2 px) give
// θ = atan2(sin 2θ, cos 2θ) / 2 in (-90°, 90°], mapped to the nearest of the 72 angle indices;
// the width (smoothed, σ = 1 px) times w_max_mm is mapped to the target gripper's nearest width
// index W(j). The network never sees the target gripper: any gripper gets the 2-finger answer.
#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/gripper/atlas.h"
#include "core/gripper/gripper.h"
#include "core/label/rule.h"
#include "core/scene/scene.h"

namespace xg {

inline constexpr int kGrConvFormatVersion = 1;
inline constexpr const char* kGrConvKind = "grconvnet";  // model.json "kind"

// What a GR-ConvNet model file records (model.json), checked on load.
struct GrConvMeta {
  int version = kGrConvFormatVersion;
  double m_per_px = kDefaultMetresPerPixel;
  int scene_px = kDefaultSceneSize;
  std::string training_gripper;  // the gripper whose labels it learnt, e.g. "2f-v1"
  double w_min_mm = 0;           // that gripper's range; the width map is in units of w_max_mm
  double w_max_mm = 70;
  uint64_t seed = 0;
  std::string notes;
};

// The network's maps at scene size (CV_32F, rows x cols of the scene).
struct GrConvMaps {
  cv::Mat quality;  // sigmoid output, [0, 1], not smoothed
  cv::Mat cos2;     // cos 2θ head
  cv::Mat sin2;     // sin 2θ head
  cv::Mat width;    // width head, in units of w_max_mm of the training gripper
};

struct GrConvPredictOptions {
  double quality_sigma_px = 2;  // Gaussian smoothing before the argmax (GR-ConvNet: 2)
  double angle_sigma_px = 2;    // smoothing of the cos 2θ and sin 2θ maps (GR-ConvNet: 2 on θ)
  double width_sigma_px = 1;    // smoothing of the width map (GR-ConvNet: 1)
  int width_margin = 0;         // width steps added to the nearest width index (capped at 11)
};

// One grasp from the network, for one target gripper.
struct GrConvGrasp {
  int u = 0, v = 0;      // scene pixel, the argmax of the smoothed quality
  double angle_rad = 0;  // θ = atan2(sin 2θ, cos 2θ) / 2, in (-π/2, π/2]
  int angle_index = 0;   // nearest of the 72 angle indices, [0, 72)
  double width_mm = 0;   // predicted opening (width map x w_max_mm of the training gripper)
  int width_index = 0;   // the target gripper's nearest W(j) (plus width_margin), [0, 12)
  float quality = 0;     // smoothed quality at the point, [0, 1]
  double net_ms = 0;     // forward pass
  double total_ms = 0;   // forward pass and post-processing
};

class GrConvNet {
 public:
  // A network with random weights (deterministic for meta.seed).
  static GrConvNet create(const GrConvMeta& meta);
  // Reads DIR/model.json and DIR/weights.pt. Throws xg::Error naming the file for a missing,
  // truncated or corrupt file, a kind other than "grconvnet" or a version other than
  // kGrConvFormatVersion.
  static GrConvNet load(const std::string& dir);
  // Writes DIR/model.json and DIR/weights.pt atomically (temp folder + rename).
  void save(const std::string& dir) const;

  const GrConvMeta& meta() const;
  GrConvMeta& meta();
  int64_t parameter_count() const;

  // The four maps for a scene. Throws when the scene's resolution or size differ from the
  // model's (the message names both values).
  GrConvMaps maps(const Scene& scene) const;
  // The grasp for a gripper: the atlas gives the width range W(j) (its resolution must be the
  // model's), or the gripper itself.
  GrConvGrasp predict(const Scene& scene, const Atlas& atlas,
                      const GrConvPredictOptions& options = {}) const;
  GrConvGrasp predict(const Scene& scene, const Gripper& gripper,
                      const GrConvPredictOptions& options = {}) const;

  struct Impl;
  std::shared_ptr<Impl> impl() const { return impl_; }

 private:
  GrConvGrasp predict_range(const Scene& scene, double w_min_m, double w_max_m,
                            const GrConvPredictOptions& options, const char* what) const;
  std::shared_ptr<Impl> impl_;
};

// ---- The encoding, torch-free (shared by training and inference; tested on its own) ----

// (cos 2θ, sin 2θ) of an angle θ in radians.
std::array<double, 2> grconv_encode_angle(double theta_rad);
// θ = atan2(sin2, cos2) / 2, radians in (-π/2, π/2].
double grconv_decode_angle(double cos2, double sin2);
// The nearest of the 72 angle indices (5° steps) to θ in radians, in [0, 72).
int grconv_angle_index(double theta_rad);
// (nearest_width_index, the predicted width's index: core/gripper/gripper.h)

// The training target at one labelled point of the training gripper (range w_min_mm..w_max_mm):
// positive when the point has a feasible action. The best action is the one of highest quality q,
// i.e. the smallest feasible width index j* (core/label/rule.h). θ is the middle of the longest
// circular run of angles feasible at j*, taken modulo 180° (angle i and i + 36 are one 2-finger
// grasp): 5° · (first + (length - 1) / 2), a half step when the run has an even length; 0 when
// every angle is feasible at j* (any angle does). width = W(j*) / w_max_mm.
struct GrConvTarget {
  bool positive = false;
  float cos2 = 1, sin2 = 0;  // of the best action's angle
  float width = 0;           // W(j*) / w_max_mm
  int best_width_index = -1;
};
GrConvTarget grconv_point_target(const ActionSet& feasible, double w_min_mm, double w_max_mm);

// ---- Training on an XG-Dataset ----

struct GrConvTrainProgress {
  int epoch = 0, epochs = 0;
  int step = 0, steps = 0;  // batches within this epoch's pass
  bool validation = false;
  double loss = 0;  // running mean of this pass
};

struct GrConvTrainOptions {
  std::string data_dir;
  std::string out_dir;            // model files; the checkpoint goes to out_dir + ".checkpoint"
  std::string gripper = "2f-v1";  // the dataset gripper whose labels are learnt (only these)
  int epochs = 10;
  int batch = 4;                 // scenes per step
  double learning_rate = 1e-3;   // Adam
  double val_fraction = 0.1;     // scenes held out (split by scene, as the XGrasp trainer)
  double free_distance_px = 30;  // pixels farther than this from every object count as 0...
  int free_stride_px = 4;        // ...on every 4th pixel
  uint64_t seed = 0;
  int threads = 1;      // torch threads (0 = hardware)
  bool resume = false;  // continue from the checkpoint when it exists
  int max_scenes = -1;  // < 0: all complete scenes
  std::function<void(const GrConvTrainProgress&)> on_step;  // optional
};

struct GrConvEpochStats {
  int epoch = 0;
  double train = 0, val = 0;                  // total loss: the sum of the four terms
  double quality_train = 0, quality_val = 0;  // smooth-L1 of the quality, labelled pixels
  double angle_train = 0, angle_val = 0;      // smooth-L1 of cos 2θ + sin 2θ, positive pixels
  double width_train = 0, width_val = 0;      // smooth-L1 of the width, positive pixels
  double seconds = 0;
};

// Trains a GrConvNet on the labels of options.gripper in the dataset; each training step turns
// every scene of its batch by a random multiple of 90° (pixels and angles turn with it). After
// every epoch the checkpoint (model, optimiser, losses.csv) is written atomically; the final model
// and its losses.csv go to out_dir. `log` is called after every epoch. Returns every epoch's
// statistics (of the resumed run too).
std::vector<GrConvEpochStats> train_grconvnet(
    const GrConvTrainOptions& options,
    const std::function<void(const GrConvEpochStats&)>& log = {});

}  // namespace xg
