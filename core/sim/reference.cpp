// The rule-search reference grasp (an oracle on the ground-truth masks).
#include "core/sim/reference.h"

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "core/common/error.h"
#include "core/label/labeler.h"

namespace xg {

namespace {

// Middle of the longest circular run of feasible angles at width j; -1 when there is none.
int middle_of_longest_run(const ActionSet& s, int j) {
  int best_len = 0, best_mid = -1;
  bool all = true;
  for (int i = 0; i < kNumAngles; ++i) all = all && s.test(i, j);
  if (all) return 0;
  for (int start = 0; start < kNumAngles; ++start) {
    // Runs start where the previous angle is infeasible.
    if (!s.test(start, j) || s.test((start + kNumAngles - 1) % kNumAngles, j)) continue;
    int len = 0;
    while (len < kNumAngles && s.test((start + len) % kNumAngles, j)) ++len;
    if (len > best_len) best_len = len, best_mid = (start + (len - 1) / 2) % kNumAngles;
  }
  return best_mid;
}

}  // namespace

RuleReferenceGrasp rule_reference_grasp(const RuleAtlas& rule, const Scene& scene, int target_label,
                                        const RuleReferenceOptions& o) {
  const std::string what = "rule_reference_grasp: scene '" + scene.name + "'";
  if (!scene.has_ground_truth()) fail(what, " has no object masks");
  if (std::abs(scene.m_per_px - rule.m_per_px()) > 1e-12)
    fail(what, " is at ", scene.m_per_px * 1000, " mm/px, the rule's atlas at ",
         rule.m_per_px() * 1000, " mm/px");
  if (o.radius_px < 0 || o.stride_px < 1)
    fail("rule_reference_grasp: radius_px ", o.radius_px, " and stride_px ", o.stride_px,
         " must be >= 0 and >= 1");
  const cv::Mat mask = scene.objects == target_label;
  const cv::Moments mo = cv::moments(mask, true);
  if (mo.m00 <= 0) fail(what, " has no object labelled ", target_label);
  const double cu = mo.m10 / mo.m00, cv_ = mo.m01 / mo.m00;
  std::vector<std::array<int, 2>> pts;
  for (int dv = -o.radius_px; dv <= o.radius_px; dv += o.stride_px)
    for (int du = -o.radius_px; du <= o.radius_px; du += o.stride_px) {
      if (du * du + dv * dv > o.radius_px * o.radius_px) continue;
      const int u = int(std::lround(cu)) + du, v = int(std::lround(cv_)) + dv;
      if (u < 0 || v < 0 || u >= scene.cols() || v >= scene.rows()) continue;
      pts.push_back({u, v});
    }
  std::vector<GraspPoint> points = assign_targets(scene.objects, pts);
  for (GraspPoint& p : points) p.target = uint16_t(target_label);
  const std::vector<ActionSet> sets = label_points(rule, scene.objects, points, o.threads);
  RuleReferenceGrasp g;
  g.points = int(points.size());
  g.u = int(std::lround(cu));
  g.v = int(std::lround(cv_));
  g.angle_index = 0;
  g.width_index = kNumWidths - 1;
  double best_d = 1e30;
  for (size_t k = 0; k < points.size(); ++k) {
    const int n = sets[k].count();
    const double d = std::hypot(points[k].u - cu, points[k].v - cv_);
    if (n == 0 || n < g.feasible_actions || (n == g.feasible_actions && d >= best_d)) continue;
    for (int j = 0; j < kNumWidths; ++j) {
      const int i = middle_of_longest_run(sets[k], j);
      if (i < 0) continue;
      g = {points[k].u, points[k].v, i, j, n, g.points};
      best_d = d;
      break;
    }
  }
  return g;
}

}  // namespace xg
