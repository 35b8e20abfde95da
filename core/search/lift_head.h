#pragma once
// The lift confidence (docs/results/table2/hold.md, "The lift confidence"): a logistic head over
// the hold score's exact features (core/search/hold.h), fitted on MuJoCo outcomes of rule-feasible
// actions (`xgrasp dataset --physics`, `xgrasp hold fit`, which writes the file), then mapped by an
// isotonic step function fitted on the search's own grasps (`hold fit --calibrate`). The head is
// gripper-agnostic: a gripper enters through its atlas (the features) and its finger count.
//
// The file (format "xgrasp-hold-head", version 1; a model folder's hold.json) holds
// `weights` (kLiftFeatures numbers, in the order of lift_features) and optionally
// `calibration = {x = [...], y = [...]}` (x non-decreasing, y in [0, 1]): a probability p maps to
// y[k] for the first x[k] >= p, and to the last y beyond. scripts/lib/hold_head.lua reads and
// writes the same file and computes the same features.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/search/hold.h"

namespace xg {

inline constexpr int kLiftFeatures = 12;

struct LiftHead {
  std::array<double, kLiftFeatures> weights{};
  std::vector<double> calibration_x, calibration_y;  // empty: the logistic output as it is
};

// The feature vector of an action: 1 (bias); the cone term max(0, 1 - cone) (1 when every
// touching finger is nested in a concave corner); force closure (0/1); pad length / 6 mm and
// (pressed depth - 2 mm) / 8 mm, both clamped to [0, 1]; log(1 + torque / 0.05 N m); offset /
// 20 mm clamped to [0, 3]; touching and nested fingers over the finger count; the hold score;
// width index / 11; whether the hand has two fingers.
std::array<double, kLiftFeatures> lift_features(const HoldFeatures& h, int fingers,
                                                int width_index);

// The head's probability for an action, through its calibration when it has one; in [0, 1].
double lift_confidence(const LiftHead& head, const HoldFeatures& h, int fingers, int width_index);

// Reads a head file. Throws xg::Error naming the file and what is wrong with it (not JSON, another
// format or version, weights not kLiftFeatures finite numbers, a calibration that is not a
// monotone map into [0, 1]).
LiftHead read_lift_head(const std::string& path);

// The head of a model folder (DIR/hold.json), or null when the folder has none; a bad file
// throws as read_lift_head does.
std::shared_ptr<const LiftHead> lift_head_of_model(const std::string& dir);

}  // namespace xg
