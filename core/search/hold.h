#pragma once
// The exact part of a hold score (issue 34, "Grasps that hold"): what the decision rule does not
// ask but physics does. The rule (R1-R3) accepts any action whose fingers reach the object with a
// centred contact; a lift also needs the fingers to push into the object's sides within the
// friction cone, a grip that resists every planar push (force closure), pads that touch a face
// rather than a corner, and a grip that is not dwarfed by the object's weight acting off the
// grasp. Each is computed from the scene's height map and target mask and the atlas's finger
// paths, for one action at one point:
//
//   contact   each finger's first touch as it closes: the target pixels of the finger's own path
//             P_k(a) within band_px of the furthest-open one along the finger's closing direction
//             d_k (from its footprint at the widest to the narrowest width of the atlas);
//   normal    the target's inward normal there: the gradient of its indicator blurred with
//             normal_sigma_px, summed over the contact pixels (a face gives one direction, a
//             corner the diagonal);
//   cone      tan(angle between d_k and the inward normal) / mu, worst finger (< 1: the push
//             lies inside the friction cone); a finger nested in a concave corner (more than
//             nest_share of a nest_radius_px disc at its contact is target: the inside corner of
//             a cross or an L) is held by the corner's faces and does not count;
//   closure   planar force closure: the friction cone edges of every contact as wrenches
//             (fx, fy, torque about the visible centroid over the contacts' largest distance from
//             it) positively span the plane's wrench space (origin strictly inside their hull);
//   pad       the shortest contact's extent across its closing direction (metres);
//   depth     the median height of the contact pixels: how far down the object's side the pad
//             presses (the fingers stop 2 mm above the table in the trials, docs/sim.md);
//   torque    the weight of the visible volume (sum of target heights, at density_kg_m3) times
//             the distance of its height-weighted centroid from the grasp axis (two contacts: the
//             line through them; more: the contact polygon, 0 inside).
//
// score = cone term x closure term x pad term x depth term x torque term, in [0, 1]:
//   cone    max(0, 1 - cone)                        (0 at the cone's edge: a corner under a face-on
//                                                    push is at 45 degrees, the edge for mu = 1)
//   closure 1 with force closure, else no_closure
//   pad     min(1, pad / pad_full_m)
//   depth   clamp((depth - finger_clearance_m) / depth_full_m, depth_floor, 1)
//   torque  1 / (1 + torque / capacity), capacity = force_n (mu pad / 2 + torsional_m) per
//           contact: the friction torque that pads of that length and the torsional friction
//           of docs/sim.md resist
// The constants are the MuJoCo trial's (mu, force, density, torsional friction) or lengths a
// pad needs to hold a face (pad_full_m, depth_full_m); none was fitted.
#include <opencv2/core.hpp>

#include <cstdint>
#include <map>
#include <memory>

#include "core/gripper/atlas.h"

namespace xg {

struct HoldOptions {
  double mu = 1.0;                    // pad-object friction (docs/sim.md: pads 1)
  double torsional_m = 0.01;          // pads' torsional friction (docs/sim.md, condim 4)
  double force_n = 40;                // each finger's closing force (the trials' default)
  double density_kg_m3 = 500;         // the trials' object density
  double band_px = 1.5;               // contact band depth along the closing direction
  double normal_sigma_px = 1.5;       // blur of the target indicator for its normals
  double pad_full_m = 0.006;          // contact length at which the pad term is 1
  double depth_full_m = 0.008;        // pressed depth at which the depth term is 1
  double finger_clearance_m = 0.002;  // the fingers stop this far above the table
  double depth_floor = 0.1;           // the depth term's floor (thin objects keep a ranking)
  double no_closure = 0.5;            // the closure term without force closure
  double nest_radius_px = 4;          // the disc that tells a concave corner...
  double nest_share = 0.62;           // ...by more than this share of target pixels in it
};

struct HoldFeatures {
  int contacts = 0;            // fingers whose path reaches the target
  int nested = 0;              // of them, in a concave corner (the cone does not apply there)
  double cone = 0;             // worst tan(angle to the inward normal) / mu (< 1: in the cone)
  bool force_closure = false;  // the planar friction cones' wrenches span the plane's wrenches
  double pad_m = 0;            // shortest contact length across its closing direction
  double depth_m = 0;          // median target height at the contacts, lowest finger
  double offset_m = 0;         // visible centroid from the grasp axis / contact polygon
  double torque_nm = 0;        // visible weight x offset
  double score = 0;            // the product above, [0, 1]
};

// The gripper side: the atlas and each finger's closing direction per angle (image pixels,
// unit). Built once per atlas (cheap); keeps a reference to the atlas, which must outlive it.
class HoldGeometry {
 public:
  explicit HoldGeometry(const Atlas& atlas);
  const Atlas& atlas() const { return atlas_; }
  // Finger k's closing direction at angle index i, image (u, v), unit.
  cv::Vec2d closing(int k, int i) const { return closing_[size_t(i * fingers_ + k)]; }

 private:
  const Atlas& atlas_;
  int fingers_ = 0;
  std::vector<cv::Vec2d> closing_;
};

// The scene side: `instances` (CV_16U labels) and `height` (CV_32F metres, same size, may be
// empty: depth and torque then read 0). Per target label, its normal field, visible volume and
// centroid are computed on first use and kept.
class HoldScene {
 public:
  HoldScene(const cv::Mat& instances, const cv::Mat& height, const HoldOptions& options = {});
  // The features of action (i, j) at pixel (u, v) on `target`. Throws xg::Error for a bad index.
  HoldFeatures features(const HoldGeometry& geometry, int u, int v, uint16_t target, int i,
                        int j) const;
  const HoldOptions& options() const { return options_; }

 private:
  struct Target {
    cv::Rect box;            // the field's extent (target bbox + margin)
    cv::Mat gu, gv;          // inward gradient of the blurred indicator, CV_32F, over box
    double cu = 0, cv_ = 0;  // height-weighted centroid (pixels)
    double volume_m3 = 0;
  };
  const Target& target(uint16_t label) const;
  cv::Mat instances_, height_;
  HoldOptions options_;
  mutable std::map<uint16_t, std::unique_ptr<Target>> targets_;
};

// Whether planar wrenches w (fx, fy, torque) positively span R^3: the origin lies strictly
// inside their convex hull (by more than eps). The force-closure test of HoldScene::features.
bool positively_spanning(const std::vector<cv::Vec3d>& w, double eps = 1e-9);

}  // namespace xg
