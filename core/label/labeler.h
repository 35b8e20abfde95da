#pragma once
// Labels for a scene: grasp points sampled on and around the objects, each with its target
// object and the feasible set of the 864 actions under the decision rule (core/label/rule.h).
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

#include "core/label/rule.h"

namespace xg {

struct PointSampling {
  int stride_px = 3;   // grid spacing of the sampled points
  int margin_px = 12;  // how far around the objects points are taken (18 mm at 1.5 mm/px)
};

// Grid points (every stride, aligned to the image origin) within margin of an object, in row
// order, each with its target: the object under the point, else the nearest object.
// `labels` is CV_16U. Deterministic.
std::vector<GraspPoint> sample_grasp_points(const cv::Mat& labels, const PointSampling& options);

// Points given by a source (e.g. Jacquard grasp centres), with targets assigned as above;
// points outside the image are dropped.
std::vector<GraspPoint> assign_targets(const cv::Mat& labels,
                                       const std::vector<std::array<int, 2>>& points_px);

// Evaluates every point (threads: 0 = OpenMP default, 1 = this thread only). Result i belongs
// to points[i].
std::vector<ActionSet> label_points(const RuleAtlas& rule, const cv::Mat& labels,
                                    const std::vector<GraspPoint>& points, int threads = 0);

}  // namespace xg
