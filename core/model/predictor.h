#pragma once
// Predictor: the one interface every grasp method is used through (DESIGN.md "Predictors"):
// `xgrasp predict`, `evaluate`, the tables and the Lua API take a scene, a gripper's atlas and
// options, and get ranked grasps with their scores, or the statement that no action passes.
// Work that does not depend on the gripper (the scene network) is done once per scene by
// analyse() and reused for every gripper. Torch-free header.
//
// Methods:
//   "search" (default): SceneNet predicts the objects, then the exact decision rule with the
//            gripper's own atlas at candidate points on them (core/search/search.h).
//   "truth":  the same search on the scene's ground-truth masks: a reference (an oracle), and an
//            upper bound when run exhaustively (stride 1, no clearance).
//   "awp":    the paper's GPP + AWP (GraspModel::predict); it always proposes a grasp.
#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

#include "core/gripper/atlas.h"
#include "core/label/rule.h"
#include "core/model/model.h"
#include "core/model/scene_net.h"
#include "core/scene/scene.h"
#include "core/search/search.h"

namespace xg {

// What analyse() found in a scene, for every gripper after it.
struct SceneAnalysis {
  SceneMaps maps;     // the scene network's maps (empty for "truth" and "awp")
  cv::Mat instances;  // CV_16U instance labels the search runs on (empty for "awp")
  double ms = 0;      // the whole analysis: network, instances
};

struct PredictorOptions {
  int top_k = 5;         // grasps returned, best first, distinct
  SearchOptions search;  // "search" and "truth" (search.top_k is set from top_k)
  // search: R1 also keeps clear of every pixel without a height measurement (a camera's
  // shadows behind objects and its dropouts): unseen space is not free space. Acts through
  // search.collision_threshold (< 1); the canonical view has no such pixels.
  bool unseen_is_object = true;
  PredictOptions awp;  // "awp" (awp.top_k is set from top_k)
};

struct PredictedGrasp {
  int u = 0, v = 0;                      // scene pixel
  int angle_index = 0, width_index = 0;  // θ = 5° · i, W(j)
  float score = 0;  // search: robustness (core/search/search.h); awp: the candidate's score
  // search only (0 for awp):
  uint16_t target = 0;
  float robustness = 0, quality = 0, prior = 0;
  int point_feasible = 0;
};

struct PredictorResult {
  std::string method;
  bool feasible = false;  // search: some action passes on the predicted objects; awp: always
  std::vector<PredictedGrasp> grasps;  // best first; empty when !feasible
  cv::Mat heatmap;                     // CV_32F [0, 1]: search the prior, awp the GPP heatmap
  int instances = 0, points_checked = 0, feasible_points = 0;
  bool clearance_dropped = false;  // search: feasible only without the safety clearance
  double scene_ms = 0;    // analyse() (counted in full for each gripper, as if it ran alone)
  double gripper_ms = 0;  // the per-gripper part
  double total_ms = 0;    // scene_ms + gripper_ms
};

class Predictor {
 public:
  virtual ~Predictor() = default;
  virtual const std::string& method() const = 0;
  virtual double m_per_px() const = 0;
  // The per-scene work. Throws xg::Error when the scene does not fit the model (resolution,
  // size) or, for "truth", has no ground-truth masks.
  virtual std::shared_ptr<const SceneAnalysis> analyse(const Scene& scene) const = 0;
  // The per-gripper work on an analysis of the same scene. Throws xg::Error for an atlas at
  // another resolution than the scene's, or bad options.
  virtual PredictorResult predict(const Scene& scene, const SceneAnalysis& analysis,
                                  const Atlas& atlas, const PredictorOptions& options) const = 0;
  // analyse() then predict().
  PredictorResult predict(const Scene& scene, const Atlas& atlas,
                          const PredictorOptions& options) const;
};

std::shared_ptr<Predictor> make_search_predictor(SceneNet net);
std::shared_ptr<Predictor> make_truth_predictor(double m_per_px = kDefaultMetresPerPixel);
std::shared_ptr<Predictor> make_awp_predictor(GraspModel model);

// The compiled rule atlas of an atlas, from a process-wide cache (gripper hash, resolution,
// finger count), so each gripper is compiled once. Thread-safe.
std::shared_ptr<const RuleAtlas> cached_rule_atlas(const Atlas& atlas);

}  // namespace xg
