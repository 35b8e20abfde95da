#pragma once
// Predictor: the one interface every grasp method is used through (docs/design.md "Predictors"):
// `xgrasp predict`, `evaluate`, the tables and the Lua API take a scene, a gripper's atlas and
// options, and get ranked grasps with their scores, or the statement that no action passes.
// Work that does not depend on the gripper (the scene network) is done once per scene by
// analyse() and reused for every gripper. Torch-free: "search" takes its scene network as a
// function (the LibTorch SceneNet, core/model/predictor.h, or the OpenCV runtime,
// core/infer/scene_net_cv.h), "truth" needs none; "awp" is made in core/model/predictor.h.
//
// Methods:
//   "search" (default): SceneNet predicts the objects, then the exact decision rule with the
//            gripper's own atlas at candidate points on them (core/search/search.h).
//   "truth":  the same search on the scene's ground-truth masks: a reference (an oracle), and an
//            upper bound when run exhaustively (stride 1, no clearance).
//   "awp":    the paper's GPP + AWP (GraspModel::predict); it always proposes a grasp (unless
//            nothing in the scene was measured).
//
// Unseen space is never grasped, by construction (docs/design.md "Real cameras"). For "search" and
// "truth" the unmeasured pixels (scene.valid == 0) are split (split_unmeasured,
// core/search/search.h): the thick regions open to the canvas edge (what lay outside the camera's
// view once the scene was levelled) are unseen space, taken out of the instances and an obstacle
// for R1 in every pass of the search, as is everything off the canvas; the other unmeasured
// pixels, holes (dropouts, the shadows behind objects, thin gaps), are never a grasp centre and
// are kept clear of with the clearance (holes_are_unseen makes them unseen space too). So the grasp
// centre always lies on a measured object pixel, and no fingertip lands where the camera never
// looked. "awp" takes its GPP peaks, and so its grasp centres, only on measured pixels
// (GraspModel::predict).
//
// Geometry is the anchor. For "search" the scene network's instances are checked against the
// measured heights (geometry_agreement, core/search/search.h). When they agree less than
// min_agreement, the learned map is not trusted: the search runs on instances_from_height
// instead (R1 keeping clear of every measured pixel above segment_height_m, the candidates
// deepest inside first, fingers geometry_grow_px clear of them), the result says so
// (geometry_fallback, agreement) and every grasp's score is multiplied by the agreement.
#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

#include <functional>

#include "core/gripper/atlas.h"
#include "core/label/rule.h"
#include "core/scene/scene.h"
#include "core/search/awp_options.h"
#include "core/search/search.h"

namespace xg {

// The network's output at scene size (CV_32F, [0, 1]).
struct SceneMaps {
  cv::Mat occupancy, separation, prior;
  double ms = 0;  // forward pass, input preparation included
};

// What analyse() found in a scene, for every gripper after it.
struct SceneAnalysis {
  SceneMaps maps;     // the scene network's maps (empty for "truth" and "awp")
  cv::Mat instances;  // CV_16U instance labels the search runs on (empty for "awp")
  double ms = 0;      // the whole analysis: network, instances
};

// The agreement below which "search" falls back to the geometric segmentation. The shipped scene
// network reaches at least 0.988 on every one of 400 validation renders (seeds 9000-9199, both
// views), and each of the three training seeds at least 0.993 on 200 of them (seeds 9000-9099);
// on the real frames of ../shared/real/ the shipped one reaches at most 0.29, but training seeds
// 2 and 3 reach 0.83-0.96 there, and trusted, their grasps fail (docs/results/real/): anything
// below what a network reaches at home is a disagreement.
inline constexpr double kMinGeometryAgreement = 0.97;

struct PredictorOptions {
  int top_k = 5;         // grasps returned, best first, distinct
  SearchOptions search;  // "search" and "truth" (search.top_k is set from top_k)
  // search, truth: the holes in the measurement are unseen space too (obstacles in every pass,
  // never targets). Strict, and costly where the shadows behind objects are free table: the
  // renders' camera view drops from 94.0 % to 80.8 % (docs/search.md).
  bool holes_are_unseen = false;
  // search: check the scene network's instances against the measured heights, and below
  // min_agreement search on the geometric segmentation instead (see the top of this file).
  bool geometry_check = true;
  double min_agreement = kMinGeometryAgreement;  // in [0, 1]; 0: never fall back
  GeometryOptions geometry;                      // the thresholds of the check and segmentation
  // search, on a geometry fallback: R1's clearance in pixels, instead of search.grow_px. The
  // height segmentation cuts each object at the segmentation height, and a real camera's object
  // reaches further than what it measured above that: the sloped foot below it, mixed pixels at
  // its edges, colour registered a few pixels off depth. Neutral on the renders' noisy camera
  // views (83.6 / 83.6 / 83.1 / 83.8 % at 1 / 2 / 3 / 4 px, 60 realism scenes, seed 40000), it
  // keeps the fingers off what the real frames' own masks hold (docs/search.md). Negative: grow_px.
  int geometry_grow_px = 3;
  // search, on a geometry fallback: R3's margin (SearchOptions::stability_margin_mm) instead of
  // search.stability_margin_mm. Negative: search.stability_margin_mm. Neutral where measured
  // (realism camera views, fallback forced, seed 40000: 83.1 / 83.3 / 84.0 / 82.4 % at 0-3 mm),
  // so off.
  double geometry_stability_margin_mm = -1;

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
  float hold = -1;  // search: the hold score (core/search/hold.h), [0, 1]; -1: none (awp)
  // search, with SearchOptions::lift_head: the lift confidence (core/search/lift_head.h), [0, 1];
  // -1: none
  float lift = -1;
  HoldFeatures hold_features;  // search: what the hold score is made of (contacts 0: none)
};

struct PredictorResult {
  std::string method;
  // search: some action passes on the predicted objects; awp: always, unless nothing is measured
  bool feasible = false;
  std::vector<PredictedGrasp> grasps;  // best first; empty when !feasible
  // CV_32F [0, 1]: search the prior it ordered its candidates by (on a geometry fallback the
  // depth_prior of the geometric instances), awp the GPP heatmap
  cv::Mat heatmap;
  // search, truth: the instance labels (CV_16U) the search ran on: the analysis' or, on a
  // geometry fallback, instances_from_height's, without unseen space. What to check a grasp
  // against with the plain rule.
  cv::Mat labels;
  int instances = 0, points_checked = 0, feasible_points = 0;
  bool clearance_dropped = false;  // search: feasible only without the safety clearance
  // search: how far the scene network's instances agree with the measured heights
  // (GeometryAgreement::agreement, [0, 1]); -1 where not checked (truth, awp, geometry_check
  // off).
  double agreement = -1;
  // search: the agreement was below min_agreement, so the search ran on the geometric
  // segmentation and the scores are multiplied by the agreement.
  bool geometry_fallback = false;
  // With the fallback: the segmentation height it used (HeightLevels::segment_m, metres), raised
  // above the option's by the support's own unevenness; 0 otherwise.
  double segment_height_m = 0;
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

// The scene network as "search" runs it: the maps of a scene (throws xg::Error for a scene it
// does not take). Called from analyse(), so as thread-safe as the network behind it.
using SceneMapsFn = std::function<SceneMaps(const Scene&)>;

// "search" over a scene network at m_per_px.
std::shared_ptr<Predictor> make_search_predictor(SceneMapsFn maps, double m_per_px);
std::shared_ptr<Predictor> make_truth_predictor(double m_per_px = kDefaultMetresPerPixel);

// The compiled rule atlas of an atlas, from a process-wide cache (gripper hash, resolution,
// finger count), so each gripper is compiled once. Thread-safe.
std::shared_ptr<const RuleAtlas> cached_rule_atlas(const Atlas& atlas);

}  // namespace xg
