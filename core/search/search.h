#pragma once
// The `search` predictor's exact half (docs/design.md "Predictors"): given where the objects are
// (an instance label image, predicted by the scene network or the ground truth), the decision rule
// R1-R3 is run with the gripper's own compiled atlas for all 864 actions at candidate points,
// exactly as the labeller runs it, and the most robust feasible action is picked. A gripper the
// scene network never saw is handled exactly like one it did: it enters only through its atlas.
//
// Safety clearance. Predicted masks are off by a pixel or two at their edges (more on a noisy
// camera view), and the rule flips on single pixels. So an action counts as feasible only when
//   R1 holds against the instances grown by grow_px (the fingertips keep that clearance), and
//   R2 and R3 hold against the target shrunk by shrink_px (contact on what is surely object),
// in one pass (RuleAtlas::evaluate_batch with collision and contact planes). An instance that
// shrinking would erase keeps its own pixels.
//
// Robustness. Among the feasible actions of all candidate points, the pick maximises the share of
// feasible actions in its neighbourhood (angles i ± angle_window, widths j ± width_window, the
// window clamped at the widest and narrowest width), averaged over the point and the evaluated
// candidate points point_window grid steps around it: a grasp in the middle of a run of feasible
// angles, widths and points survives what the clearance does not cover. Ties: more feasible
// actions at the point, then the higher prior, then the smaller width (the quality rule's
// preference). With a HoldInput, each point's best actions are ranked by the score times their
// hold score (SearchOptions::hold_weight, core/search/hold.h). R1 can also keep clear of what only
// might be object (collision_threshold on the occupancy map), and before "none" the search falls
// back to every candidate, then to no clearance (fallback_all_points, fallback_no_clearance).
//
// Unseen space (thick unmeasured regions open to the canvas edge, split_unmeasured, and
// everything off the canvas) is an obstacle for R1 and never a target for R2/R3, in every pass;
// no grasp centre lies on an unmeasured pixel: see search_grasps.
#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <vector>

#include "core/label/rule.h"
#include "core/search/hold.h"
#include "core/search/lift_head.h"

namespace xg {

struct InstanceOptions {
  double occupancy_threshold = 0.5;   // a pixel is object when occupancy > this
  double separation_threshold = 0.5;  // ...and a core pixel when separation < this as well
  int min_pixels = 8;                 // components smaller than this are dropped (noise)
};

// Instance labels (CV_16U, 1..n in row order of first pixel) from the scene network's maps:
// connected components (8-neighbours) of the core pixels (object, not separation), every other
// object pixel given to the nearest core within 4 px; object pixels no core reaches form
// components of their own. `separation` may be empty (no separation: components of occupancy).
// Both maps CV_32F, same size; throws xg::Error otherwise.
cv::Mat instances_from_maps(const cv::Mat& occupancy, const cv::Mat& separation,
                            const InstanceOptions& options = {});

// ---- Geometry: the measured heights as a check on the learned objects, and a stand-in ----
//
// The heights above the support plane are measured; the scene network's objects are learned.
// Where the two disagree the geometry wins (docs/design.md "Real cameras"): the predictor compares
// them (geometry_agreement) and, below a threshold, searches on instances_from_height instead
// (core/model/predictor.h).
struct GeometryOptions {
  // A measured pixel higher than this above the plane is object by the geometry (clearly above
  // it: well over a depth camera's noise and a fitted plane's error)...
  double object_height_m = 0.010;
  // ...and one lower than this is the flat support. Pixels in between (object rims, thin flat
  // things, noise) count for neither side.
  double flat_height_m = 0.003;
  // instances_from_height: object pixels are measured pixels higher than this...
  double segment_height_m = 0.005;
  // ...split into instances where neighbouring object pixels differ in height by more than this
  // (one object lying on or against another)...
  double step_m = 0.020;
  // ...and components of fewer pixels, or nowhere higher than object_height_m, are dropped.
  // geometry_agreement: with fewer decided pixels than this there is nothing to disagree about.
  int min_pixels = 30;
  // geometry_agreement's tolerance at object edges, in pixels (see GeometryAgreement).
  int edge_px = 2;
  // The support's own unevenness, measured (height_levels): the measured pixels lower than
  // object_height_m and more than support_gap_px from any pixel higher than that are the
  // support, and the support_quantile of their heights plus support_margin_m is the least
  // segmentation height; object_height_m keeps its distance above it. A bin floor that curves up
  // to its walls, a sensor's low-frequency error or its noise at range stand that high, and
  // would otherwise join objects and each other. support_quantile 0: the fixed heights.
  double support_quantile = 0.9;
  double support_margin_m = 0.002;
  int support_gap_px = 3;
};

// The heights the geometry decides with, for one scene (height_levels).
struct HeightLevels {
  double support_m = 0;  // the support's heights at support_quantile (0: no support measured)
  double segment_m = 0;  // instances_from_height: object above this...
  double object_m = 0;   // ...where it rises above this somewhere; geometry_agreement's object
};

// The levels for `height` (CV_32F metres above the plane) on the pixels where `valid` (CV_8U,
// may be empty: all) is nonzero: segment_m = max(segment_height_m, support_m +
// support_margin_m), object_m = object_height_m raised by as much as segment_m was. On a clean
// render (a flat support at 0) they are the options' own heights. Throws xg::Error as
// geometry_agreement does.
HeightLevels height_levels(const cv::Mat& height, const cv::Mat& valid,
                           const GeometryOptions& options = {});

struct GeometryAgreement {
  // Intersection over union of the learned objects and the geometry's, over the decided
  // measured pixels: both / (both + missed + phantom); 1 when the three add up to fewer than
  // min_pixels (nothing on the table and nothing learned there, or only objects thinner than
  // object_height_m: nothing to disagree about).
  double agreement = 1;
  // Measured and higher than object_height_m, with a learned pixel within edge_px (masks are a
  // pixel or two off at their edges)...
  int both = 0;
  int missed = 0;  // ...or without one
  // Learned object on a measured pixel lower than flat_height_m, with no measured pixel higher
  // than that within edge_px (an object's rim slopes down through the undecided band).
  int phantom = 0;
};

// How far the learned objects `learned` (CV_8U or CV_16U, nonzero = object, e.g. the instance
// labels) agree with the measured `height` (CV_32F metres above the plane) on the pixels where
// `valid` (CV_8U, may be empty: all) is nonzero. Throws xg::Error for sizes, types or options
// that do not fit, naming them.
GeometryAgreement geometry_agreement(const cv::Mat& learned, const cv::Mat& height,
                                     const cv::Mat& valid, const GeometryOptions& options = {});

// Instance labels (CV_16U, 1..n) from the measured heights alone: measured pixels higher than
// the segmentation height of height_levels (and unmeasured gaps of up to 2 px between them), split
// at height steps over step_m (instances_from_maps with the steps as the separation), components of
// fewer than min_pixels or nowhere higher than its object height dropped. No learning, no torch:
// under a millisecond at 224 x 224.
cv::Mat instances_from_height(const cv::Mat& height, const cv::Mat& valid,
                              const GeometryOptions& options = {});

// A prior for instances without a learned one (CV_32F, [0, 1]): each instance pixel's distance
// to the instance's edge over the instance's largest, so every instance's deepest pixel gets 1
// and the capped candidates (SearchOptions::max_points) are spread over all instances. 0 off
// the instances.
cv::Mat depth_prior(const cv::Mat& instances);

struct SearchOptions {
  int grow_px = 1;    // R1 clearance: instances dilated by this many pixels (0: none)
  int shrink_px = 1;  // R2/R3: target eroded by this many pixels (0: none)
  // R3 with a margin: the centre of (path ∩ target) within kStabilityToleranceMm minus this
  // (mm, [0, 4]). A contact centre at the tolerance's edge flips with a few pixels of the
  // target's outline, which is where a segmentation and the object's true outline differ.
  // Part of the clearance: the no-clearance pass drops it too.
  double stability_margin_mm = 0;
  // R3 also against the target grown by grow_px, as well as R2/R3 against it shrunk by shrink_px
  // (R2 on the grown target follows): the contact centre holds whether the object ends a little
  // inside or a little beyond its outline (R1's clearance assumes it may reach that far). Part
  // of the clearance. R3 is what the
  // search's wrong answers break (35 of 39 on 40 realism camera views with the height
  // segmentation). Validation seeds, 700 grasps per view (docs/search.md "Contact both ways"):
  // canonical 98.9 -> 99.3 % and 98.1 -> 98.6 %, camera 95.4 -> 96.4 % and 92.4 -> 93.7 %
  // (seeds 40000, 41000); realism camera views on the height segmentation, 420 grasps: 83.1 ->
  // 85.2 % and 81.9 -> 83.8 %.
  bool grown_contact = true;
  int stride_px = 2;  // candidate grid: every stride_px-th pixel of every instance
  // Candidates checked, highest prior first (ties and no prior: deepest inside the object first);
  // 0: all of them.
  int max_points = 48;
  // When none of the max_points has a feasible action, check every other candidate too (in
  // prior order) before saying that no grasp is feasible.
  bool fallback_all_points = true;
  // ...in batches of max_points, in prior order, stopping after the first batch that has a
  // feasible point (false: all of them at once, the most robust of all). Where the first
  // candidates fail (real frames: the learned prior on a noisy view) this bounds the search
  // at a few batches instead of every point of every object.
  bool fallback_in_batches = true;
  // When no candidate has a feasible action with the clearance, search once more on the
  // instances as predicted (no grow, shrink or collision threshold; the obstacles and the
  // canvas edge stay): a grasp with less margin rather than none (SearchResult::clearance_dropped
  // says so).
  bool fallback_no_clearance = true;
  // The batched fallback with the clearance stops after this many candidates in all (at least
  // max_points; 0: no limit); the same candidates are then tried without the clearance
  // (fallback_no_clearance), and only when neither pass finds a feasible point are the
  // candidates beyond it checked, with the clearance and then without. Where nothing fits with
  // the clearance (a packed shelf for a large hand) this bounds the search at ten batches
  // instead of every point of every object (docs/search.md).
  int fallback_budget_points = 480;
  int angle_window = 2;  // robustness window half-widths (angle steps of 5°, width steps)
  int width_window = 2;
  // Grid steps either side over which the score averages the window share of the same action
  // at the neighbouring candidate points that were evaluated (0: the point alone): a grasp that
  // still passes a few pixels away survives a mask that is off by as much.
  int point_window = 1;
  int top_k = 5;               // grasps returned, best first
  double min_distance_px = 6;  // distinct grasps: points farther apart than this...
  double min_angle_deg = 30;   // ...or angles differing by at least this much
  // Rule evaluation threads: 0 = OpenMP's current count (the predictor sets it to the cores
  // other processes leave free, core/common/cpu_load.h), 1 = this thread only.
  int threads = 0;
  // R1 also against every pixel whose occupancy (the scene network's map, when search_grasps
  // gets one) exceeds this, grown by grow_px too: what might be object is kept clear of, while
  // R2/R3 still need what surely is. >= 1, or no map: R1 against the instances alone.
  double collision_threshold = 0.1;
  // Rank each point's feasible actions by score x hold^hold_weight (core/search/hold.h: friction
  // cone, force closure, pad length, pressed depth, gravity torque) instead of the score alone,
  // when search_grasps gets a HoldInput (the predictor always gives one); 0: the score alone.
  // Only the hold_candidates best-scored actions of each point get a hold score (the others rank
  // after them). Off by default: with 1, on validation renders the physics rises 92.3 -> 93.0 %
  // over 3780 paired trials and the rule's camera view 95.4 -> 97.4 %, but on the real frames of
  // ../shared/real the search falls from 42.9 to 23.8 % (docs/results/table2/hold.md).
  double hold_weight = 0;
  int hold_candidates = 8;
  // The lift confidence (core/search/lift_head.h), when set: every returned grasp reports it, and
  // with lift_weight > 0 the lift_candidates best distinct grasps (by rank) are re-ordered by
  // rank x lift^lift_weight before the top_k are returned (needs the HoldInput, as hold_weight
  // does). Only the best few: ranking every point's actions by it picks grasps the head was not
  // calibrated on (validation, MuJoCo, Table 2 seeds 14 and 15: 87.7 / 90.9 % against 89.2 /
  // 90.8 % unranked; re-ordering the 5 best: 89.5 / 92.0 %, and by the rule on validation renders
  // and the real frames no lower; docs/results/table2/hold.md). 0: the rank alone.
  std::shared_ptr<const LiftHead> lift_head;
  double lift_weight = 1;
  int lift_candidates = 5;
};

// What the hold score needs (both set, or the score is not computed): the gripper's finger
// geometry and the scene's labels and heights (the labels search_grasps gets).
struct HoldInput {
  const HoldGeometry* geometry = nullptr;
  const HoldScene* scene = nullptr;
};

struct SearchGrasp {
  int u = 0, v = 0;                      // scene pixel
  int angle_index = 0, width_index = 0;  // θ = 5° · i, W(j)
  uint16_t target = 0;                   // the instance label R2/R3 used
  float robustness = 0;    // share of feasible actions in the window around the action, (0, 1]
  float quality = 0;       // q of the action among the point's feasible set (core/label/rule.h)
  float prior = 0;         // the scene network's grasp-point prior at the point, [0, 1]
  int point_feasible = 0;  // feasible actions at the point, with clearance
  float score = 0;         // the robustness score (the window share averaged over the points)
  float hold = -1;         // the action's hold score, [0, 1] (-1: no HoldInput given)
  float lift = -1;         // its lift confidence, [0, 1] (-1: no lift_head or no HoldInput)
  // What grasps are ranked by (ties as the header says): score, times hold^hold_weight with
  // SearchOptions::hold_weight (score stays the robustness, which the calibration maps).
  float rank = 0;
};

struct SearchResult {
  bool feasible = false;            // false: no candidate point has a feasible action
  std::vector<SearchGrasp> grasps;  // best first, at most top_k, distinct; empty when !feasible
  int instances = 0;                // instances in the label image
  int points_checked = 0;
  int feasible_points = 0;         // candidate points with at least one feasible action
  bool clearance_dropped = false;  // found only without the clearance (fallback_no_clearance)
};

// The search over `instances` (CV_16U labels, 0 = free) at the atlas's resolution. `prior`
// (CV_32F, same size, may be empty) orders the candidates when max_points caps them, and breaks
// ties. `occupancy` (CV_32F, same size, may be empty) is what collision_threshold reads.
//
// Unseen space is never grasped. `obstacles` (CV_8U, same size, may be empty) marks what the
// camera did not see: those pixels are taken out of the instances (no candidate point, no
// target pixel for R2/R3) and R1 keeps the fingertips off them in every pass, the no-clearance
// fallback included (grown by grow_px with the clearance). Everything off the canvas is an
// obstacle too, always: no fingertip may leave the image, where nothing was seen.
// `holes` (CV_8U, same size, may be empty) marks unmeasured pixels inside the view (a depth
// camera's dropouts and the shadows beside objects, split_unmeasured): never a candidate point,
// so a grasp centre always lies on a measured instance pixel; R1 keeps clear of them with the
// clearance (grown by grow_px), the no-clearance fallback does not; they may be the target's.
// Throws xg::Error for bad options or image types, naming the value.
SearchResult search_grasps(const RuleAtlas& rule, const cv::Mat& instances, const cv::Mat& prior,
                           const SearchOptions& options = {}, const cv::Mat& occupancy = {},
                           const cv::Mat& obstacles = {}, const cv::Mat& holes = {},
                           const HoldInput& hold = {});

// The unmeasured pixels of a scene (`valid` CV_8U, 0 = unmeasured) split in two, both CV_8U 255.
// `unseen`: the unmeasured regions at least 2 thin_px + 1 pixels thick that reach the canvas edge
// (the (2 thin_px + 1)^2 squares of unmeasured pixels that chain to beyond the canvas): what lay
// outside the camera's view once the scene was levelled, a tilted camera's corners, open to the
// unknown off the canvas. `holes`: every other unmeasured pixel: dropouts, a sparse cloud's
// sampling gaps, the shadows behind objects, thin cracks, the seen-around.
void split_unmeasured(const cv::Mat& valid, cv::Mat& unseen, cv::Mat& holes, int thin_px = 2);

// The robustness of every feasible action of one point's set: out[i * 12 + j] = share of
// feasible actions among angles i ± angle_window (wrapping) and widths j ± width_window (clamped
// to [0, 11]); 0 for infeasible actions.
std::vector<float> action_robustness(const ActionSet& feasible, int angle_window, int width_window);

// Labels grown by r pixels (a free pixel within the (2r+1)² square of an object takes the
// largest label there) and shrunk by r (a pixel stays only when the whole square holds its
// label; a label that would vanish keeps its pixels). r = 0 returns a copy.
cv::Mat grow_labels(const cv::Mat& labels, int r);
cv::Mat shrink_labels(const cv::Mat& labels, int r);

}  // namespace xg
