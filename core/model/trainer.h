#pragma once
// Training of the GPP and the AWP on an XG-Dataset (torch-free header).
//   GPP: binary cross-entropy on the labelled grasp points (1 where the gripper has a feasible
//        action, 0 where it has none) and on pixels far from every object (0).
//   AWP: triplet loss with the quality-aware anchor: anchor = the best feasible action at a point
//        (smallest feasible width), positive = another feasible action, negative = an infeasible
//        one (every other one a hard negative near the anchor in angle and width);
//        loss = max(0, |a - p|^2 - |a - n|^2 + margin) + max(0, |a - c|^2 - |n - c|^2 + margin)
//        with c the prototype (a running mean of the anchors). The success prototype stored is
//        the mean anchor embedding after the last epoch, in inference mode.
//   Augmentation: each training step turns the scene by a random multiple of 90° (exact: the
//        actions turn with it, i -> i + 18 per turn).
// Scenes are split into train and validation by scene index (every scene holds its own object
// instances, so the split is by object). After every epoch a checkpoint is written atomically;
// with `resume`, training continues from it.
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/dataset/label_file.h"
#include "core/gripper/atlas.h"
#include "core/model/model.h"

namespace xg {

// Where training is, reported after every (scene, gripper) step.
struct TrainProgress {
  int epoch = 0, epochs = 0;
  int step = 0, steps = 0;  // within this epoch's pass (training or validation)
  bool validation = false;
  double gpp_loss = 0, awp_loss = 0;  // running means of this pass
};

struct TrainOptions {
  std::string data_dir;
  std::string out_dir;  // model files; checkpoint in out_dir + ".checkpoint"
  int epochs = 10;
  double learning_rate = 1e-3;
  double margin = 0.5;  // triplet margin
  // AWP training points per (scene, gripper) step: one triplet at each (all 864 actions at each
  // for "triplet-all").
  int points_per_scene = 8;
  double val_fraction = 0.1;
  uint64_t seed = 0;
  int threads = 0;  // 0 = hardware
  bool resume = false;
  int max_scenes = -1;  // < 0: all complete scenes
  // Ablations (the evaluation's Tables 4-6); the defaults are the shipped model's recipe.
  //   grippers: the dataset grippers trained on (empty: all of them).
  //   labels: "relabelled" (every feasible action of the decision rule) or "base" (what one
  //     annotated grasp per point gives, as a base dataset without relabelling would: the best
  //     action at one angle, the middle of its widest feasible run, and wider openings at that
  //     angle (and at the opposite angle for a 2-finger gripper); every other action counts as
  //     a failure).
  //   gripper_channels: "both", "mask" (fingertip masks only) or "path" (closing paths only);
  //     recorded in the model, which feeds predict the same channels.
  //   awp_loss: "triplet" (quality-aware anchor, margin), "triplet-all" (the same two terms over
  //     every action at a point: all 864 embedded, every (positive, negative) pair a triplet,
  //     each term averaged over its violated triplets; see docs/model.md), "contrastive" (pairwise:
  //     feasible pairs pulled together, infeasible pushed beyond the margin in distance) or
  //     "regression" (MSE of q against 1 - |e - c|^2 / 4, c the prototype); "listwise" for the
  //     aligned AWP (awp_aligned), and only for it. The aligned AWP takes listwise, triplet,
  //     contrastive and regression (from the 864 embeddings at each point), not triplet-all.
  std::vector<std::string> grippers;
  std::string labels = "relabelled";
  std::string gripper_channels = "both";
  std::string awp_loss = "triplet";
  // Share of training steps that see the scene rebuilt from its noisy perspective camera frame
  // (what predict gets from RGB-D) instead of the canonical render, in [0, 1]. Needs a dataset
  // made with camera views; validation always uses the canonical scenes.
  double camera_views = 0;
  // The AWP's overlap term (AwpImpl, docs/model.md): the scene times the mask and the path, pixel
  // by pixel at 6 mm and averaged over 6 x 6 cells of the crop, added to the fused map. false
  // trains the additive fusion alone (the models of the committed ablation tables).
  bool awp_overlap = true;
  // The aligned AWP instead (core/model/aligned_awp.h, docs/model.md "The aligned AWP"; then
  // awp_overlap is ignored). Its loss is awp_loss "listwise" (xgrasp train's default for it;
  // the others are Table 6's ablation): at each sampled point all 864
  // actions are embedded as predict does, and the loss is the softmax over their distances to
  // the prototype (temperature listwise_temperature): minus the log of the probability on the
  // feasible actions, plus half the cross-entropy with the feasible actions weighted by quality,
  // plus the scene maps' own losses against the object masks (objects, and the object under the
  // point).
  bool awp_aligned = false;
  double listwise_temperature = 0.05;
  std::function<void(const TrainProgress&)> on_step;  // optional
};

struct EpochStats {
  int epoch = 0;
  double gpp_train = 0, gpp_val = 0;  // mean BCE
  double awp_train = 0, awp_val = 0;  // mean AWP loss
  // Validation points (2 per scene and gripper, each with a feasible and an infeasible action)
  // whose action nearest the prototype is feasible, in [0, 1]: the AWP's own success rate, without
  // the width margin (-1 without a validation split).
  double awp_val_hit = -1;
  double seconds = 0;
};

// The base annotation of each point (TrainOptions::labels = "base"): one grasp, as a base dataset
// without relabelling has it. At the best width (the smallest feasible one), the angle in the
// middle of the longest circular run of feasible angles at that width; that angle's wider
// feasible openings stay feasible (an annotated grasp also holds when opened wider), and for a
// 2-finger gripper the opposite angle's too (the same rectangle). Everything else is dropped;
// points without a feasible action keep their empty set.
void reduce_to_base_annotation(LabelFile& labels);

// `atlases` maps each dataset gripper name to its atlas (at the dataset's resolution). `log` is
// called after every epoch. Returns all epochs' statistics (also written to out_dir/losses.csv).
std::vector<EpochStats> train_model(const TrainOptions& options,
                                    const std::map<std::string, const Atlas*>& atlases,
                                    const std::function<void(const EpochStats&)>& log = {});

}  // namespace xg
