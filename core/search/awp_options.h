#pragma once
// PredictOptions: how the paper's predictor (GPP + AWP, GraspModel::predict in core/model/model.h)
// picks its grasp. Declared here, without the model, because the predictor interface
// (core/search/predictor.h) carries them for its "awp" method.
#include <string>

namespace xg {

struct PredictOptions {
  // GPP peaks the AWP looks at, each one AWP pass (about 1 ms); the grasp is the best candidate
  // of all (see `rank`). With the aligned AWP and rank "distance", the chosen point admits a
  // grasp at 94.6, 98.8, 99.8 and 99.8 % of validation scenes with novel grippers for 1 to 4
  // peaks, and 86.1, 90.0, 90.9 and 91.2 % with the training grippers (docs/results/awp/).
  int points = 4;
  int top_k = 5;               // candidates returned, best first
  double peak_spacing_px = 8;  // peaks closer than this to a better one are skipped
  // Peaks are taken from the heatmap averaged over a (2 r + 1)^2 pixel box (zero outside the
  // scene), r = heat_blur_px: a point inside a graspable region rather than a lone hot pixel on
  // its edge. 0 = the heatmap itself. The candidates keep the heatmap's own value as `heat`.
  int heat_blur_px = 2;
  // How the points' candidates are ranked against each other:
  //   "distance": nearest the prototype first, the higher score breaking ties. The AWP's
  //     distance tells a point where some action passes from one where none does almost as well
  //     as the decision rule itself (docs/model.md), where the heat alone does not.
  //   "score": the higher score first (heat * (1 - distance / 4)).
  std::string rank = "distance";
  // Width steps added to the action nearest the prototype (capped at the widest). The prototype
  // is the best-quality action, the smallest width that passes, so the nearest action sits near
  // the collision boundary and a near miss collides. 0 = the nearest action's width. The default
  // is the shipped (aligned) AWP's, chosen on validation scenes: its figures are level from 0 to
  // 3 steps with the window pick, and 1 keeps a step of room (docs/model.md); the AWP on crops
  // was best with 3.
  int width_margin = 1;
  // How the action is picked from the AWP's distances to the prototype:
  //   "window": the width j0 of the action nearest the prototype, widened by width_margin, and
  //     the angle whose neighbourhood is nearest on average: angles i - angle_window .. i +
  //     angle_window, the width_margin + 1 widths up to the widened one (window_ranking). A grasp
  //     5° off or a width step away from the pick still passes there, where the single nearest
  //     action may sit on an edge of what passes. Candidates are the best angles at that width (at
  //     most 72 per point).
  //   "nearest": the action nearest the prototype (the paper's rule), widened by width_margin;
  //     candidates are the next nearest actions.
  // With the aligned AWP on validation scenes (novel grippers, both views) "window" and "nearest"
  // tie at margin 0 on the canonical view; "window" is 2 points better on the camera view, and
  // "nearest" loses 4 points per step of margin (docs/model.md).
  std::string pick = "window";
  int angle_window = 1;  // angle steps (5°) either side, for "window"
};

}  // namespace xg
