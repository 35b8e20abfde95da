#pragma once
// A reference grasp from the decision rule on the ground-truth masks (an oracle: it sees the
// objects' true masks, which a model does not), for physics experiments that compare a model
// with what the rule alone would pick.
#include <cstdint>

#include "core/label/rule.h"
#include "core/scene/scene.h"

namespace xg {

struct RuleReferenceOptions {
  int radius_px = 4;  // points within this distance of the target's mask centroid...
  int stride_px = 4;  // ...on a grid this fine, each evaluated for all 864 actions
  int threads = 0;    // label_points threads (0: all cores, 1: the caller parallelises)
};

struct RuleReferenceGrasp {
  int u = 0, v = 0;          // scene pixel
  int angle_index = 0;       // i (θ = 5° i)
  int width_index = 0;       // j (W_g(j))
  int feasible_actions = 0;  // actions passing R1-R3 at (u, v); 0 when nothing passed anywhere
                             // (then the centroid with i = 0, j = 11 is returned)
  int points = 0;            // points evaluated
};

// The point near the centroid of object `target_label` with the most feasible actions (ties:
// nearest the centroid), and there the smallest feasible width (quality 1) at the angle in the
// middle of the longest run of feasible angles at that width (robust to small turns). Throws
// xg::Error naming the scene when it has no masks, the label is absent, or the rule's resolution
// differs from the scene's.
RuleReferenceGrasp rule_reference_grasp(const RuleAtlas& rule, const Scene& scene, int target_label,
                                        const RuleReferenceOptions& options = {});

}  // namespace xg
