#include "core/label/labeler.h"

#include <omp.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>

#include "core/common/error.h"

namespace xg {

namespace {

// For every pixel, the label of the nearest object pixel (and the distance in pixels).
void nearest_objects(const cv::Mat& labels, cv::Mat& nearest, cv::Mat& distance) {
  cv::Mat free = (labels == 0);
  cv::Mat voronoi;
  cv::distanceTransform(free, distance, voronoi, cv::DIST_L2, cv::DIST_MASK_5,
                        cv::DIST_LABEL_PIXEL);
  // voronoi holds the index of the nearest zero pixel of `free` (an object pixel); map the index
  // to that pixel's label.
  std::vector<uint16_t> label_of_index(1, 0);
  for (int v = 0; v < labels.rows; ++v)
    for (int u = 0; u < labels.cols; ++u)
      if (labels.at<uint16_t>(v, u)) label_of_index.push_back(labels.at<uint16_t>(v, u));
  nearest.create(labels.size(), CV_16U);
  for (int v = 0; v < labels.rows; ++v)
    for (int u = 0; u < labels.cols; ++u) {
      int idx = voronoi.at<int>(v, u);
      nearest.at<uint16_t>(v, u) =
          (idx > 0 && size_t(idx) < label_of_index.size()) ? label_of_index[size_t(idx)] : 0;
    }
}

void check_labels(const cv::Mat& labels, const char* fn) {
  if (labels.empty() || labels.type() != CV_16U)
    fail(fn, ": labels must be a non-empty CV_16U image");
}

}  // namespace

std::vector<GraspPoint> sample_grasp_points(const cv::Mat& labels, const PointSampling& o) {
  check_labels(labels, "sample_grasp_points");
  if (o.stride_px < 1 || o.margin_px < 0)
    fail("sample_grasp_points: stride ", o.stride_px, " and margin ", o.margin_px,
         " must be >= 1 / >= 0");
  std::vector<GraspPoint> points;
  if (cv::countNonZero(labels) == 0) return points;
  cv::Mat nearest, distance;
  nearest_objects(labels, nearest, distance);
  for (int v = 0; v < labels.rows; v += o.stride_px)
    for (int u = 0; u < labels.cols; u += o.stride_px)
      if (distance.at<float>(v, u) <= float(o.margin_px)) {
        uint16_t under = labels.at<uint16_t>(v, u);
        points.push_back({int16_t(u), int16_t(v), under ? under : nearest.at<uint16_t>(v, u)});
      }
  return points;
}

std::vector<GraspPoint> assign_targets(const cv::Mat& labels,
                                       const std::vector<std::array<int, 2>>& points_px) {
  check_labels(labels, "assign_targets");
  std::vector<GraspPoint> points;
  if (cv::countNonZero(labels) == 0) return points;
  cv::Mat nearest, distance;
  nearest_objects(labels, nearest, distance);
  for (const auto& p : points_px) {
    if (p[0] < 0 || p[1] < 0 || p[0] >= labels.cols || p[1] >= labels.rows) continue;
    uint16_t under = labels.at<uint16_t>(p[1], p[0]);
    points.push_back(
        {int16_t(p[0]), int16_t(p[1]), under ? under : nearest.at<uint16_t>(p[1], p[0])});
  }
  return points;
}

std::vector<ActionSet> label_points(const RuleAtlas& rule, const cv::Mat& labels,
                                    const std::vector<GraspPoint>& points, int threads) {
  check_labels(labels, "label_points");
  cv::Mat contiguous = labels.isContinuous() ? labels : labels.clone();
  ObjectPlanes planes(contiguous.ptr<uint16_t>(), labels.rows, labels.cols, rule.radius() + 2);
  std::vector<ActionSet> out(points.size());
  // Blocks of points, each evaluated angle-major by one thread.
  const size_t block = 128, blocks = (points.size() + block - 1) / block;
#pragma omp parallel for schedule(dynamic, 1) \
    num_threads(threads > 0 ? threads : omp_get_max_threads())
  for (size_t b = 0; b < blocks; ++b) {
    size_t first = b * block, n = std::min(block, points.size() - first);
    rule.evaluate_batch(planes, points.data() + first, n, out.data() + first);
  }
  return out;
}

}  // namespace xg
