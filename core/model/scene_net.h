#pragma once
// SceneNet: the scene network of the `search` predictor (docs/design.md "Predictors"). It learns
// only what cannot be computed: which pixels are object, where two objects meet, and where grasps
// are likely. The gripper never enters it, so it runs once per scene, whatever the grippers.
// Torch-free header (pimpl); torch stays in scene_net.cpp.
//
// Input (5 channels at scene size): B, G, R / 255, height / 0.1 m (0 where unknown) and the
// validity mask (1 where the height is measured). A camera view rebuilt through the cloud pipeline
// has holes (valid 0) and noisy heights; the canonical render has neither.
// Without colour (a depth-only frame: `predict --depth` with no `--rgb`, a cloud without colours)
// the scene's rgb is grey 128 on every measured pixel and 0 on the others (scene_from_world_cloud);
// colour dropout in training (SceneNetTrainOptions::colour_dropout) gives exactly that input, so
// the network works on depth alone.
// Network: the input average-pooled to half size (3 mm/px), a U-Net there (16-32-48-64-64
// channels, four stride-2 levels, skip connections), its 16-channel output upsampled to scene size
// and refined with the full-resolution input by two convolutions. Output maps at scene size:
//   occupancy   sigmoid: the pixel is on an object (trained on the true instance masks);
//   separation  sigmoid: an object pixel within 2 px of another object's pixel (where touching
//               objects must be split; instances_from_maps in core/search/search.h);
//   prior       sigmoid: the share of the training grippers with a feasible action at the point
//               (trained on the dataset's labelled points, 0 far from every object).
#include <opencv2/core.hpp>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/common/launch_env.h"
#include "core/scene/scene.h"
#include "core/search/predictor.h"
#include "core/search/scene_net_io.h"

namespace xg {

inline constexpr int kSceneNetFormatVersion = 1;
inline constexpr const char* kSceneNetKind = "scene_net";  // model.json "kind"
inline constexpr int kSeparationRadiusPx = 2;              // the separation target's reach

struct SceneNetMeta {
  int version = kSceneNetFormatVersion;
  double m_per_px = kDefaultMetresPerPixel;
  int scene_px = kDefaultSceneSize;
  std::vector<std::string> training_grippers;    // whose labels the prior learnt
  double camera_views = 0;                       // share of training steps on camera views
  double colour_dropout = 0, colour_jitter = 0;  // the training's colour augmentation
  uint64_t seed = 0;
  std::string notes;
};

class SceneNet {
 public:
  // A network with random weights (deterministic for meta.seed).
  static SceneNet create(const SceneNetMeta& meta);
  // Reads DIR/model.json (kind "scene_net") and DIR/weights.pt; throws xg::Error naming the file
  // for a missing, truncated or corrupt file, another kind or version.
  static SceneNet load(const std::string& dir);
  // Writes DIR/model.json, DIR/weights.pt and DIR/inference.bin (the folded weights the OpenCV
  // runtime reads, core/search/scene_net_io.h) atomically.
  void save(const std::string& dir) const;
  // The network as inference runs it: each convolution with its batch norm folded in, in the
  // order of kSceneNetLayers.
  std::vector<FoldedTensor> folded() const;
  // Adds DIR/inference.bin and its entry in DIR/model.json to a scene network folder saved
  // without them (each file replaced atomically, inference.bin first, so a reader sees the old
  // model.json or one whose entry matches). Throws xg::Error naming the file.
  static void write_inference(const std::string& dir);

  const SceneNetMeta& meta() const;
  SceneNetMeta& meta();
  int64_t parameter_count() const;

  // The three maps, for a scene of any size from kMinScenePx to kMaxScenePx a side (the network
  // is convolutional; sides that are not multiples of 32 run padded with unmeasured pixels and
  // are cropped back; a 224 px scene runs exactly as the network was trained). Throws when the
  // scene's resolution differs from the model's or its size is out of that range (the message
  // names both values). Thread-safe for concurrent calls.
  // Runs the network with its batch norms folded into the convolutions (built on the first call).
  SceneMaps maps(const Scene& scene) const;
  // The same through the training graph (the module's forward): what maps() must match, up to
  // float rounding.
  SceneMaps maps_unfused(const Scene& scene) const;

  struct Impl;
  std::shared_ptr<Impl> impl() const { return impl_; }

 private:
  void check_scene(const Scene& scene, const char* fn) const;
  std::shared_ptr<Impl> impl_;
};

// Training targets from true instance labels (CV_16U): occupancy (labels > 0) and separation (an
// object pixel with a pixel of another object within kSeparationRadiusPx), both CV_8U 0/1.
void scene_net_targets(const cv::Mat& labels, cv::Mat& occupancy, cv::Mat& separation);

// ---- Training on an XG-Dataset ----

struct SceneNetTrainProgress {
  int epoch = 0, epochs = 0;
  int step = 0, steps = 0;
  bool validation = false;
  double loss = 0;  // running mean of this pass
};

struct SceneNetTrainOptions {
  std::string data_dir;
  std::string out_dir;  // the checkpoint goes to out_dir + ".checkpoint"
  int epochs = 8;
  int batch = 4;                // scenes per step
  double learning_rate = 2e-3;  // Adam, halved for the last third of the epochs
  double val_fraction = 0.1;    // scenes held out, split by scene
  // Share of training scenes seen as their camera view (the perspective frame through the cloud
  // pipeline) in each epoch, drawn per step; validation measures both views. Needs camera views.
  double camera_views = 0.5;
  // Colour augmentation of the training samples (the view drawn, before the quarter turn):
  // - colour_dropout: the share whose colour is replaced by what a depth-only frame gives (grey
  //   128 on every measured pixel, 0 on the others), so the network does not need colour;
  // - colour_jitter J: the others get a contrast and per-channel gain in 1 +- J, a brightness
  //   offset in +- J / 2 (of 255), and with probability J a random permutation of B, G, R.
  // 0 turns either off.
  double colour_dropout = 0.25;
  double colour_jitter = 0.3;
  uint64_t seed = 0;
  int threads = 1;      // torch threads (0 = hardware)
  bool resume = false;  // continue from the checkpoint when it exists
  int max_scenes = -1;  // < 0: all complete scenes
  // Scenes per micro-batch (0: the whole batch). A step's batch is then batch / micro_batch
  // micro-batches, each its own forward and backward pass with its own batch-norm statistics;
  // their gradients are averaged. Training scene j belongs to data shard j % (batch /
  // micro_batch), each shard with its own shuffle and augmentation draws.
  int micro_batch = 0;
  // Data-parallel training (docs/cluster.md): this process's rank and the rendezvous. Rank r
  // loads and runs the data shards s with s % world_size == r; gradients and batch-norm
  // statistics are all-reduced after every step; rank 0 alone writes the checkpoint, the model
  // and calls `log`. The same (batch, micro_batch, seed) gives the same steps for any world size
  // up to batch / micro_batch. nullopt or world_size 1: one process.
  std::optional<RankEnvironment> ranks;
  double rank_timeout_s = 30;  // a collective that waits longer fails, naming the ranks gone
  std::function<void(const SceneNetTrainProgress&)> on_step;  // optional; rank 0 only
};

struct SceneNetEpochStats {
  int epoch = 0;
  double train = 0, val = 0;  // total loss (the three terms' sum)
  // Validation intersection over union of the occupancy (threshold 0.5), per view.
  double iou_canonical = -1, iou_camera = -1;
  double seconds = 0;
  int steps = 0;                  // optimiser steps in the epoch
  double all_reduce_seconds = 0;  // of `seconds`, spent all-reducing (0 for one process)
  int rank = 0, world_size = 1;   // who computed this (every rank gets the same statistics)
};

// Trains a SceneNet: binary cross-entropy on occupancy (every pixel), separation (every pixel,
// positives weighted 4x: they are rare) and prior (labelled points and pixels 30 px from every
// object). Each step turns its scenes by random quarter turns (exact for all three maps). A
// checkpoint is written atomically after every epoch; the final model and losses.csv go to
// out_dir. Deterministic for the seed with one thread.
std::vector<SceneNetEpochStats> train_scene_net(
    const SceneNetTrainOptions& options,
    const std::function<void(const SceneNetEpochStats&)>& log = {});

}  // namespace xg
