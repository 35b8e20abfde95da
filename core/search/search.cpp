#include "core/search/search.h"

#include <omp.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <optional>

#include "core/common/error.h"

namespace xg {

namespace {

void check_map(const cv::Mat& m, const char* fn, const char* name, const cv::Size& size) {
  if (m.type() != CV_32F) fail(fn, ": ", name, " must be CV_32F, got type ", m.type());
  if (m.size() != size)
    fail(fn, ": ", name, " is ", m.cols, " x ", m.rows, ", expected ", size.width, " x ",
         size.height);
}

cv::Mat square(int r) {
  return cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * r + 1, 2 * r + 1));
}

void check_geometry(const cv::Mat& height, const cv::Mat& valid, const GeometryOptions& o,
                    const char* fn) {
  if (height.empty() || height.type() != CV_32F)
    fail(fn, ": height must be a non-empty CV_32F image, got type ", height.type());
  if (!valid.empty() && (valid.type() != CV_8U || valid.size() != height.size()))
    fail(fn, ": valid must be CV_8U ", height.cols, " x ", height.rows, ", got type ", valid.type(),
         " ", valid.cols, " x ", valid.rows);
  if (!(o.flat_height_m >= 0) || !(o.object_height_m >= o.flat_height_m))
    fail(fn, ": need 0 <= flat_height_m <= object_height_m, got ", o.flat_height_m * 1000,
         " mm and ", o.object_height_m * 1000, " mm");
  if (!(o.segment_height_m >= 0))
    fail(fn, ": segment_height_m must be >= 0, got ", o.segment_height_m * 1000, " mm");
  if (!(o.step_m > 0)) fail(fn, ": step_m must be > 0, got ", o.step_m * 1000, " mm");
  if (o.min_pixels < 1) fail(fn, ": min_pixels must be >= 1, got ", o.min_pixels);
  if (o.edge_px < 0 || o.edge_px > 10) fail(fn, ": edge_px must be in [0, 10], got ", o.edge_px);
  if (!(o.support_quantile >= 0 && o.support_quantile <= 1))
    fail(fn, ": support_quantile must be in [0, 1], got ", o.support_quantile);
  if (!(o.support_margin_m >= 0 && o.support_margin_m <= 0.05))
    fail(fn, ": support_margin_m must be in [0, 50] mm, got ", o.support_margin_m * 1000, " mm");
  if (o.support_gap_px < 0 || o.support_gap_px > 32)
    fail(fn, ": support_gap_px must be in [0, 32], got ", o.support_gap_px);
}

// height_levels without the checks (its callers have made them).
HeightLevels levels_of(const cv::Mat& height, const cv::Mat& valid, const GeometryOptions& o) {
  HeightLevels l;
  l.segment_m = o.segment_height_m;
  l.object_m = o.object_height_m;
  if (o.support_quantile <= 0) return l;
  // The support: measured, lower than the object height, and clear of everything higher (an
  // object's rim slopes down through the band in between).
  cv::Mat raised = height >= o.object_height_m;
  if (!valid.empty()) raised &= valid != 0;
  if (o.support_gap_px > 0) cv::dilate(raised, raised, square(o.support_gap_px));
  std::vector<float> support;
  support.reserve(size_t(height.total()));
  for (int v = 0; v < height.rows; ++v) {
    const float* h = height.ptr<float>(v);
    const uint8_t* r = raised.ptr<uint8_t>(v);
    const uint8_t* m = valid.empty() ? nullptr : valid.ptr<uint8_t>(v);
    for (int u = 0; u < height.cols; ++u)
      if ((!m || m[u]) && !r[u] && h[u] < o.object_height_m) support.push_back(h[u]);
  }
  if (support.size() < size_t(std::max(o.min_pixels, 1))) return l;
  const size_t k =
      std::min(support.size() - 1, size_t(o.support_quantile * double(support.size() - 1) + 0.5));
  std::nth_element(support.begin(), support.begin() + ptrdiff_t(k), support.end());
  l.support_m = std::max(0.0, double(support[k]));
  l.segment_m = std::max(o.segment_height_m, l.support_m + o.support_margin_m);
  l.object_m = o.object_height_m + (l.segment_m - o.segment_height_m);
  return l;
}

}  // namespace

cv::Mat instances_from_maps(const cv::Mat& occupancy, const cv::Mat& separation,
                            const InstanceOptions& o) {
  if (occupancy.empty()) fail("instances_from_maps: empty occupancy map");
  check_map(occupancy, "instances_from_maps", "occupancy", occupancy.size());
  if (!separation.empty())
    check_map(separation, "instances_from_maps", "separation", occupancy.size());
  if (o.min_pixels < 1) fail("instances_from_maps: min_pixels must be >= 1, got ", o.min_pixels);
  cv::Mat object = occupancy > o.occupancy_threshold;
  cv::Mat core = object.clone();
  if (!separation.empty()) core &= separation < o.separation_threshold;
  cv::Mat cc, stats, centroids;
  const int n = cv::connectedComponentsWithStats(core, cc, stats, centroids, 8, CV_32S);
  // Components big enough get labels 1..k in the order connectedComponents found them (row order).
  std::vector<uint16_t> relabel(size_t(n), 0);
  uint16_t next = 0;
  for (int c = 1; c < n; ++c)
    if (stats.at<int>(c, cv::CC_STAT_AREA) >= o.min_pixels) relabel[size_t(c)] = ++next;
  cv::Mat labels(occupancy.size(), CV_16U, cv::Scalar(0));
  for (int v = 0; v < cc.rows; ++v)
    for (int u = 0; u < cc.cols; ++u) labels.at<uint16_t>(v, u) = relabel[size_t(cc.at<int>(v, u))];
  if (next > 0) {
    // Object pixels outside every core: the nearest core's label within 4 px.
    cv::Mat free = labels == 0, dist, nearest;
    cv::distanceTransform(free, dist, nearest, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
    std::vector<uint16_t> label_of_index(1, 0);
    for (int v = 0; v < labels.rows; ++v)
      for (int u = 0; u < labels.cols; ++u)
        if (labels.at<uint16_t>(v, u)) label_of_index.push_back(labels.at<uint16_t>(v, u));
    cv::Mat given = labels.clone();
    for (int v = 0; v < labels.rows; ++v)
      for (int u = 0; u < labels.cols; ++u) {
        if (!object.at<uint8_t>(v, u) || labels.at<uint16_t>(v, u)) continue;
        const int idx = nearest.at<int>(v, u);
        if (dist.at<float>(v, u) <= 4 && idx > 0 && size_t(idx) < label_of_index.size())
          given.at<uint16_t>(v, u) = label_of_index[size_t(idx)];
      }
    labels = given;
  }
  // Object pixels still unlabelled (a thin object that is all separation): their own components.
  cv::Mat rest = object & (labels == 0);
  if (cv::countNonZero(rest) > 0) {
    const int m = cv::connectedComponentsWithStats(rest, cc, stats, centroids, 8, CV_32S);
    std::vector<uint16_t> extra(size_t(m), 0);
    for (int c = 1; c < m; ++c)
      if (stats.at<int>(c, cv::CC_STAT_AREA) >= o.min_pixels) extra[size_t(c)] = ++next;
    for (int v = 0; v < cc.rows; ++v)
      for (int u = 0; u < cc.cols; ++u)
        if (const uint16_t l = extra[size_t(cc.at<int>(v, u))]) labels.at<uint16_t>(v, u) = l;
  }
  return labels;
}

GeometryAgreement geometry_agreement(const cv::Mat& learned, const cv::Mat& height,
                                     const cv::Mat& valid, const GeometryOptions& o) {
  const char* fn = "geometry_agreement";
  check_geometry(height, valid, o, fn);
  if (learned.size() != height.size() || (learned.type() != CV_8U && learned.type() != CV_16U))
    fail(fn, ": learned must be CV_8U or CV_16U ", height.cols, " x ", height.rows, ", got type ",
         learned.type(), " ", learned.cols, " x ", learned.rows);
  // Masks are a pixel or two off at their edges, and rims slope through the undecided band:
  // an object pixel counts as found when a learned pixel lies within edge_px of it, and a learned
  // pixel as phantom only when no measured pixel above flat_height_m lies within edge_px.
  cv::Mat measured = valid.empty() ? cv::Mat(height.size(), CV_8U, cv::Scalar(255)) : valid != 0;
  const HeightLevels levels = levels_of(height, valid, o);
  const cv::Mat object = measured & (height > levels.object_m);
  const cv::Mat flat = measured & (height < o.flat_height_m);
  cv::Mat near_learned = learned != 0, near_raised = measured & (height >= o.flat_height_m);
  if (o.edge_px > 0) {
    cv::dilate(near_learned, near_learned, square(o.edge_px));
    cv::dilate(near_raised, near_raised, square(o.edge_px));
  }
  GeometryAgreement a;
  a.both = cv::countNonZero(object & near_learned);
  a.missed = cv::countNonZero(object) - a.both;
  a.phantom = cv::countNonZero((learned != 0) & flat & (near_raised == 0));
  const int any = a.both + a.missed + a.phantom;
  a.agreement = any >= o.min_pixels ? double(a.both) / double(any) : 1.0;
  return a;
}

cv::Mat instances_from_height(const cv::Mat& height, const cv::Mat& valid,
                              const GeometryOptions& o) {
  const char* fn = "instances_from_height";
  check_geometry(height, valid, o, fn);
  const HeightLevels levels = levels_of(height, valid, o);
  cv::Mat measured_object = height > levels.segment_m, object;
  if (!valid.empty()) measured_object &= valid != 0;
  // Unmeasured gaps of up to 2 px between object pixels (a sparse cloud's sampling, dropouts) are
  // object too: a closing, kept to the unmeasured pixels. Their heights are unknown, so only the
  // measured ones count below.
  cv::morphologyEx(measured_object, object, cv::MORPH_CLOSE, square(1));
  if (!valid.empty())
    object = measured_object | (object & (valid == 0));
  else
    object = measured_object;
  // The height range over each object pixel's 3 x 3 measured object neighbours: a step between
  // two objects (one lying on or against another) is a separation; the drop to the table is not.
  const float inf = std::numeric_limits<float>::infinity();
  cv::Mat high(height.size(), CV_32F, cv::Scalar(-inf)),
      low(height.size(), CV_32F, cv::Scalar(inf));
  height.copyTo(high, measured_object);
  height.copyTo(low, measured_object);
  cv::dilate(high, high, square(1), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(-inf));
  cv::erode(low, low, square(1), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(inf));
  cv::Mat occupancy, separation(height.size(), CV_32F, cv::Scalar(0));
  object.convertTo(occupancy, CV_32F, 1.0 / 255);
  separation.setTo(1.0, object & ((high - low) > o.step_m));
  InstanceOptions io;
  io.min_pixels = o.min_pixels;
  cv::Mat labels = instances_from_maps(occupancy, separation, io);
  // A component that nowhere stands the object height above the plane is the support's
  // unevenness (a warped bin floor, a plane fitted a few millimetres off), not an object.
  double max_label = 0;
  cv::minMaxLoc(labels, nullptr, &max_label);
  std::vector<float> top(size_t(max_label) + 1, -inf);
  for (int v = 0; v < labels.rows; ++v)
    for (int u = 0; u < labels.cols; ++u) {
      const uint16_t l = labels.at<uint16_t>(v, u);
      if (l) top[l] = std::max(top[l], height.at<float>(v, u));
    }
  std::vector<uint16_t> relabel(top.size(), 0);
  uint16_t next = 0;
  for (size_t l = 1; l < top.size(); ++l)
    if (top[l] > levels.object_m) relabel[l] = ++next;
  for (int v = 0; v < labels.rows; ++v)
    for (int u = 0; u < labels.cols; ++u) {
      uint16_t& l = labels.at<uint16_t>(v, u);
      l = relabel[l];
    }
  return labels;
}

HeightLevels height_levels(const cv::Mat& height, const cv::Mat& valid, const GeometryOptions& o) {
  check_geometry(height, valid, o, "height_levels");
  return levels_of(height, valid, o);
}

cv::Mat depth_prior(const cv::Mat& instances) {
  if (instances.empty() || instances.type() != CV_16U)
    fail("depth_prior: instances must be a non-empty CV_16U image");
  cv::Mat depth;
  cv::distanceTransform(instances > 0, depth, cv::DIST_L2, 3);
  double max_label = 0;
  cv::minMaxLoc(instances, nullptr, &max_label);
  std::vector<float> deepest(size_t(max_label) + 1, 0.f);
  for (int v = 0; v < instances.rows; ++v)
    for (int u = 0; u < instances.cols; ++u) {
      float& d = deepest[instances.at<uint16_t>(v, u)];
      d = std::max(d, depth.at<float>(v, u));
    }
  for (int v = 0; v < instances.rows; ++v)
    for (int u = 0; u < instances.cols; ++u) {
      const uint16_t l = instances.at<uint16_t>(v, u);
      float& d = depth.at<float>(v, u);
      d = l && deepest[l] > 0 ? d / deepest[l] : 0.f;
    }
  return depth;
}

void split_unmeasured(const cv::Mat& valid, cv::Mat& unseen, cv::Mat& holes, int thin_px) {
  if (valid.empty() || valid.type() != CV_8U)
    fail("split_unmeasured: valid must be a non-empty CV_8U image, got type ", valid.type());
  if (thin_px < 0 || thin_px > 16)
    fail("split_unmeasured: thin_px must be in [0, 16], got ", thin_px);
  const cv::Mat unmeasured = valid == 0;
  unseen = cv::Mat(valid.size(), CV_8U, cv::Scalar(0));
  holes = unmeasured.clone();
  if (cv::countNonZero(unmeasured) == 0) return;
  // The cores: unmeasured pixels whose whole (2 r + 1)^2 square is unmeasured (beyond the canvas
  // counts as unmeasured). Thin gaps have none.
  cv::Mat core;
  if (thin_px > 0)
    cv::erode(unmeasured, core, square(thin_px), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
              cv::Scalar(255));
  else
    core = unmeasured.clone();
  cv::Mat cc;
  const int n = cv::connectedComponents(core, cc, 8, CV_32S);
  std::vector<char> open(size_t(n), 0);
  const int last_u = cc.cols - 1, last_v = cc.rows - 1;
  for (int v = 0; v < cc.rows; ++v)
    for (int u = 0; u < cc.cols; u += (v == 0 || v == last_v) ? 1 : std::max(1, last_u))
      open[size_t(cc.at<int>(v, u))] = 1;
  open[0] = 0;
  for (int v = 0; v < cc.rows; ++v)
    for (int u = 0; u < cc.cols; ++u)
      if (open[size_t(cc.at<int>(v, u))]) unseen.at<uint8_t>(v, u) = 255;
  // Back to the regions' full extent: the squares around the open cores.
  if (thin_px > 0) cv::dilate(unseen, unseen, square(thin_px));
  unseen &= unmeasured;
  holes.setTo(0, unseen);
}

cv::Mat grow_labels(const cv::Mat& labels, int r) {
  if (labels.type() != CV_16U) fail("grow_labels: labels must be CV_16U");
  if (r < 0) fail("grow_labels: radius must be >= 0, got ", r);
  if (r == 0) return labels.clone();
  cv::Mat grown;
  cv::dilate(labels, grown, square(r));
  cv::Mat out = labels.clone();
  grown.copyTo(out, labels == 0);
  return out;
}

cv::Mat shrink_labels(const cv::Mat& labels, int r) {
  if (labels.type() != CV_16U) fail("shrink_labels: labels must be CV_16U");
  if (r < 0) fail("shrink_labels: radius must be >= 0, got ", r);
  if (r == 0) return labels.clone();
  // A pixel keeps its label when the square's minimum and maximum both equal it (the border
  // counts as free, so objects at the image edge shrink too).
  cv::Mat lo, hi;
  cv::erode(labels, lo, square(r), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::dilate(labels, hi, square(r), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat out = labels.clone();
  out.setTo(0, (lo != labels) | (hi != labels));
  // Labels that vanished keep their pixels.
  double max_label = 0;
  cv::minMaxLoc(labels, nullptr, &max_label);
  std::vector<char> kept(size_t(max_label) + 1, 0);
  for (int v = 0; v < out.rows; ++v)
    for (int u = 0; u < out.cols; ++u) kept[out.at<uint16_t>(v, u)] = 1;
  for (int v = 0; v < out.rows; ++v)
    for (int u = 0; u < out.cols; ++u) {
      const uint16_t l = labels.at<uint16_t>(v, u);
      if (l && !kept[l]) out.at<uint16_t>(v, u) = l;
    }
  return out;
}

std::vector<float> action_robustness(const ActionSet& f, int aw, int ww) {
  if (aw < 0 || aw > 35) fail("action_robustness: angle_window must be in [0, 35], got ", aw);
  if (ww < 0 || ww > 11) fail("action_robustness: width_window must be in [0, 11], got ", ww);
  // Per width, the circular window sums over angles; then sums over the clamped width window.
  int angle_sum[kNumAngles][kNumWidths];
  for (int j = 0; j < kNumWidths; ++j)
    for (int i = 0; i < kNumAngles; ++i) {
      int s = 0;
      for (int d = -aw; d <= aw; ++d) s += f.test((i + d + kNumAngles) % kNumAngles, j);
      angle_sum[i][j] = s;
    }
  std::vector<float> out(kNumActions, 0.f);
  for (int i = 0; i < kNumAngles; ++i)
    for (int j = 0; j < kNumWidths; ++j) {
      if (!f.test(i, j)) continue;
      const int j0 = std::max(0, j - ww), j1 = std::min(kNumWidths - 1, j + ww);
      int s = 0;
      for (int jj = j0; jj <= j1; ++jj) s += angle_sum[i][jj];
      out[size_t(i * kNumWidths + j)] = float(s) / float((2 * aw + 1) * (j1 - j0 + 1));
    }
  return out;
}

namespace {

// Whether a ranks before b (the header's order).
bool better(const SearchGrasp& a, const SearchGrasp& b) {
  if (a.rank != b.rank) return a.rank > b.rank;
  if (a.score != b.score) return a.score > b.score;
  if (a.point_feasible != b.point_feasible) return a.point_feasible > b.point_feasible;
  if (a.prior != b.prior) return a.prior > b.prior;
  if (a.width_index != b.width_index) return a.width_index < b.width_index;
  if (a.v != b.v) return a.v < b.v;
  if (a.u != b.u) return a.u < b.u;
  return a.angle_index < b.angle_index;
}

bool distinct(const SearchGrasp& a, const SearchGrasp& b, const SearchOptions& o) {
  const double du = a.u - b.u, dv = a.v - b.v;
  if (du * du + dv * dv > o.min_distance_px * o.min_distance_px) return true;
  int d = std::abs(a.angle_index - b.angle_index) % kNumAngles;
  d = std::min(d, kNumAngles - d);
  return d * kAngleStepDeg >= o.min_angle_deg;
}

void evaluate_points(const RuleAtlas& rule, const ObjectPlanes& collision,
                     const ObjectPlanes& contact, const ObjectPlanes* contact_outer,
                     const std::vector<GraspPoint>& points, int threads, double tolerance_mm,
                     std::vector<ActionSet>& out) {
  out.assign(points.size(), ActionSet());
  if (points.empty()) return;
  const long block = 4;
  const long blocks = long((points.size() + size_t(block) - 1) / size_t(block));
  // OpenMP's team, not threads of our own: after the scene network's pass its workers are still
  // spinning, so they take the blocks at once instead of competing with new threads for a core.
  const int n = int(std::min<long>(blocks, threads > 0 ? threads : omp_get_max_threads()));
  if (n <= 1) {
    rule.evaluate_batch(collision, contact, points.data(), points.size(), out.data(), tolerance_mm,
                        contact_outer);
    return;
  }
#pragma omp parallel for num_threads(n) schedule(dynamic)
  for (long b = 0; b < blocks; ++b) {
    const size_t first = size_t(b * block), count = std::min(size_t(block), points.size() - first);
    rule.evaluate_batch(collision, contact, points.data() + first, count, out.data() + first,
                        tolerance_mm, contact_outer);
  }
}

}  // namespace

namespace {

void check_mask(const cv::Mat& m, const char* fn, const char* name, const cv::Size& size) {
  if (!m.empty() && (m.type() != CV_8U || m.size() != size))
    fail(fn, ": ", name, " must be CV_8U ", size.width, " x ", size.height, ", got type ", m.type(),
         " ", m.cols, " x ", m.rows);
}

// The candidates one pass checks, in their order (highest prior first): from `begin` (those
// before it were checked by an earlier pass with the same options) up to `end` (0: all).
struct CandidateRange {
  size_t begin = 0, end = 0;
};

// One pass of the search; `clearance` false: the no-clearance pass (holes are then free for R1).
// `candidates_total` (may be null) gets how many candidates there are in all.
SearchResult search_once(const RuleAtlas& rule, const HoldInput& hold, const cv::Mat& instances,
                         const cv::Mat& prior, const SearchOptions& o, const cv::Mat& occupancy,
                         const cv::Mat& obstacles, const cv::Mat& holes, bool clearance,
                         CandidateRange range = {}, size_t* candidates_total = nullptr) {
  const char* fn = "search_grasps";
  if (instances.empty() || instances.type() != CV_16U)
    fail(fn, ": instances must be a non-empty CV_16U image");
  if (!prior.empty()) check_map(prior, fn, "prior", instances.size());
  if (!occupancy.empty()) check_map(occupancy, fn, "occupancy", instances.size());
  check_mask(obstacles, fn, "obstacles", instances.size());
  check_mask(holes, fn, "holes", instances.size());
  if (!(o.collision_threshold >= 0))
    fail(fn, ": collision_threshold must be >= 0, got ", o.collision_threshold);
  if (o.grow_px < 0 || o.grow_px > 10) fail(fn, ": grow_px must be in [0, 10], got ", o.grow_px);
  if (o.shrink_px < 0 || o.shrink_px > 10)
    fail(fn, ": shrink_px must be in [0, 10], got ", o.shrink_px);
  if (!(o.stability_margin_mm >= 0 && o.stability_margin_mm <= 4))
    fail(fn, ": stability_margin_mm must be in [0, 4], got ", o.stability_margin_mm);
  const double tolerance_mm = kStabilityToleranceMm - o.stability_margin_mm;
  if (o.stride_px < 1 || o.stride_px > 64)
    fail(fn, ": stride_px must be in [1, 64], got ", o.stride_px);
  if (o.max_points < 0) fail(fn, ": max_points must be >= 0, got ", o.max_points);
  if (o.top_k < 1) fail(fn, ": top_k must be >= 1, got ", o.top_k);
  if (o.point_window < 0 || o.point_window > 4)
    fail(fn, ": point_window must be in [0, 4], got ", o.point_window);
  if (o.threads < 0) fail(fn, ": threads must be >= 0, got ", o.threads);
  if (!(o.hold_weight >= 0 && o.hold_weight <= 10))
    fail(fn, ": hold_weight must be in [0, 10], got ", o.hold_weight);
  if (o.hold_candidates < 1) fail(fn, ": hold_candidates must be >= 1, got ", o.hold_candidates);
  if (!(o.lift_weight >= 0 && o.lift_weight <= 10))
    fail(fn, ": lift_weight must be in [0, 10], got ", o.lift_weight);
  if (o.lift_candidates < 1) fail(fn, ": lift_candidates must be >= 1, got ", o.lift_candidates);
  if (!(o.min_distance_px >= 0) || !(o.min_angle_deg >= 0))
    fail(fn, ": min_distance_px and min_angle_deg must be >= 0");
  // action_robustness checks the windows; fail early, before any work.
  action_robustness(ActionSet(), o.angle_window, o.width_window);

  SearchResult result;
  cv::Mat labels = instances.isContinuous() ? instances : instances.clone();
  // What was not seen is never a target: no candidate there, no contact there.
  if (!obstacles.empty() && cv::countNonZero(obstacles) > 0) {
    labels = labels.clone();
    labels.setTo(0, obstacles);
  }
  {
    double max_label = 0;
    cv::minMaxLoc(labels, nullptr, &max_label);
    std::vector<char> seen(size_t(max_label) + 1, 0);
    for (int v = 0; v < labels.rows; ++v)
      for (int u = 0; u < labels.cols; ++u) seen[labels.at<uint16_t>(v, u)] = 1;
    for (size_t l = 1; l < seen.size(); ++l) result.instances += seen[l];
  }
  if (result.instances == 0) return result;

  // Candidates: grid pixels on an instance, highest prior first (then row order).
  struct Candidate {
    GraspPoint point;
    float prior;
  };
  std::vector<Candidate> candidates;
  std::vector<float> keys;
  cv::Mat inside;  // distance to the nearest free pixel: orders candidates without a prior
  if (o.max_points > 0) cv::distanceTransform(labels > 0, inside, cv::DIST_L2, 3);
  for (int v = 0; v < labels.rows; v += o.stride_px)
    for (int u = 0; u < labels.cols; u += o.stride_px)
      if (const uint16_t l = labels.at<uint16_t>(v, u)) {
        if (!holes.empty() && holes.at<uint8_t>(v, u)) continue;  // never a centre on a hole
        const float p = prior.empty() ? 0.f : prior.at<float>(v, u);
        candidates.push_back({{int16_t(u), int16_t(v), l}, p});
        if (o.max_points > 0) keys.push_back(p + 1e-3f * inside.at<float>(v, u));
      }
  if (o.max_points > 0 && int(candidates.size()) > o.max_points) {
    std::vector<size_t> order(candidates.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return keys[a] > keys[b]; });
    std::vector<Candidate> sorted;
    sorted.reserve(candidates.size());
    for (const size_t k : order) sorted.push_back(candidates[k]);
    candidates = std::move(sorted);
  }
  if (candidates_total) *candidates_total = candidates.size();
  // This pass's share of the candidates.
  const size_t end = range.end > 0 ? std::min(candidates.size(), range.end) : candidates.size();
  const size_t begin = std::min(range.begin, end);
  candidates.erase(candidates.begin() + long(end), candidates.end());
  candidates.erase(candidates.begin(), candidates.begin() + long(begin));
  std::vector<GraspPoint> points;
  points.reserve(candidates.size());
  for (const auto& c : candidates) points.push_back(c.point);

  const int pad = rule.radius() + 2;
  // R1 reads only the plane of all objects, so the collision image is binary: the instances
  // grown, what might be object, the obstacles and, with the clearance, the holes (grown too).
  cv::Mat blocked = grow_labels(labels, o.grow_px) > 0;
  if (!holes.empty() && clearance) {
    cv::Mat hole = holes != 0;
    if (o.grow_px > 0) cv::dilate(hole, hole, square(o.grow_px));
    blocked |= hole;
  }
  if (!occupancy.empty() && o.collision_threshold < 1) {
    cv::Mat maybe = occupancy > o.collision_threshold;
    if (o.grow_px > 0) cv::dilate(maybe, maybe, square(o.grow_px));
    blocked |= maybe;
  }
  if (!obstacles.empty()) {
    cv::Mat unseen = obstacles != 0;
    if (o.grow_px > 0) cv::dilate(unseen, unseen, square(o.grow_px));
    blocked |= unseen;
  }
  // Off the canvas nothing was seen either: both images get a border on each side as wide as a
  // mask reaches beyond it from the candidates (none when they all lie an atlas radius inside),
  // blocked for R1 and free for R2/R3, so a fingertip that leaves the canvas collides.
  // (ObjectPlanes' own padding reads as free; it stays for the chunk fetches beyond the border.)
  int left = 0, top = 0, right = 0, bottom = 0;
  const int reach = rule.radius();
  for (const auto& p : points) {
    left = std::max(left, reach - p.u);
    top = std::max(top, reach - p.v);
    right = std::max(right, p.u + reach - (labels.cols - 1));
    bottom = std::max(bottom, p.v + reach - (labels.rows - 1));
  }
  cv::Mat collision_labels, contact_labels;
  blocked.convertTo(collision_labels, CV_16U, 1.0 / 255);
  cv::copyMakeBorder(collision_labels, collision_labels, top, bottom, left, right,
                     cv::BORDER_CONSTANT, cv::Scalar(1));
  cv::copyMakeBorder(shrink_labels(labels, o.shrink_px), contact_labels, top, bottom, left, right,
                     cv::BORDER_CONSTANT, cv::Scalar(0));
  const bool grown_contact = o.grown_contact && o.grow_px > 0;
  cv::Mat grown_labels;
  if (grown_contact)
    cv::copyMakeBorder(grow_labels(labels, o.grow_px), grown_labels, top, bottom, left, right,
                       cv::BORDER_CONSTANT, cv::Scalar(0));
  for (auto& p : points) {
    p.u = int16_t(p.u + left);
    p.v = int16_t(p.v + top);
  }
  std::vector<ActionSet> sets;
  {
    ObjectPlanes collision(collision_labels.ptr<uint16_t>(), collision_labels.rows,
                           collision_labels.cols, pad);
    ObjectPlanes contact(contact_labels.ptr<uint16_t>(), contact_labels.rows, contact_labels.cols,
                         pad);
    std::optional<ObjectPlanes> grown;
    if (grown_contact)
      grown.emplace(grown_labels.ptr<uint16_t>(), grown_labels.rows, grown_labels.cols, pad);
    // R2/R3 on the target shrunk and, with grown_contact, R3 on it grown too: both must hold.
    auto evaluate = [&](const std::vector<GraspPoint>& at, std::vector<ActionSet>& out) {
      evaluate_points(rule, collision, contact, grown ? &*grown : nullptr, at, o.threads,
                      tolerance_mm, out);
    };
    // The max_points of highest prior first; only when none of them has a feasible action, the
    // rest (a small gripper's only fit can lie where the prior is low).
    const size_t first =
        o.max_points > 0 ? std::min(points.size(), size_t(o.max_points)) : points.size();
    std::vector<GraspPoint> head(points.begin(), points.begin() + long(first));
    evaluate(head, sets);
    const bool any =
        std::any_of(sets.begin(), sets.end(), [](const ActionSet& f) { return f.any(); });
    if (!any && o.fallback_all_points && first < points.size()) {
      const size_t batch = o.fallback_in_batches ? first : points.size() - first;
      for (size_t begin = first; begin < points.size();) {
        const size_t end = std::min(points.size(), begin + batch);
        std::vector<GraspPoint> rest(points.begin() + long(begin), points.begin() + long(end));
        std::vector<ActionSet> more;
        evaluate(rest, more);
        sets.insert(sets.end(), more.begin(), more.end());
        begin = end;
        if (std::any_of(more.begin(), more.end(), [](const ActionSet& f) { return f.any(); }))
          break;
      }
    }
    points.resize(sets.size());
  }
  for (auto& p : points) {
    p.u = int16_t(p.u - left);
    p.v = int16_t(p.v - top);
  }
  result.points_checked = int(points.size());

  // Every evaluated point's action-window shares (none for a point without feasible actions),
  // and where each grid point's entry is, for the point window.
  std::vector<std::vector<float>> shares(points.size());
  for (size_t k = 0; k < points.size(); ++k)
    if (sets[k].any()) shares[k] = action_robustness(sets[k], o.angle_window, o.width_window);
  const int grid_cols = (labels.cols + o.stride_px - 1) / o.stride_px;
  const int grid_rows = (labels.rows + o.stride_px - 1) / o.stride_px;
  std::vector<int> at_grid;
  if (o.point_window > 0) {
    at_grid.assign(size_t(grid_cols) * size_t(grid_rows), -1);
    for (size_t k = 0; k < points.size(); ++k)
      at_grid[size_t(points[k].v / o.stride_px) * size_t(grid_cols) +
              size_t(points[k].u / o.stride_px)] = int(k);
  }

  // Each point's best actions, then the distinct best of all. Within a point the order is the
  // score, then the smaller width, then the smaller angle (better()), packed in one key.
  std::vector<SearchGrasp> pool;
  std::vector<uint64_t> order;
  std::vector<int> neighbours;
  std::vector<float> score, plain, hold_of;
  std::vector<int> ranked;
  const bool have_hold = hold.geometry && hold.scene;
  const bool hold_on = have_hold && o.hold_weight > 0;
  const bool lift_on = have_hold && o.lift_head && o.lift_weight > 0;
  const int fingers = have_hold ? hold.geometry->atlas().finger_count() : 0;
  // With the lift ranking, the lift_candidates best distinct grasps are gathered first.
  const int wanted = lift_on ? std::max(o.top_k, o.lift_candidates) : o.top_k;
  const int per_point = std::min(wanted, 4);
  for (size_t k = 0; k < points.size(); ++k) {
    const ActionSet& f = sets[k];
    if (!f.any()) continue;
    ++result.feasible_points;
    const std::vector<float>& r = shares[k];
    const std::vector<float> q = action_qualities(f);
    const int n = f.count();
    // The score: the action-window share averaged over the point and the evaluated grid points
    // around it (the same action there; 0 where it is infeasible).
    score = r;
    if (o.point_window > 0) {
      neighbours.clear();
      const int gu = points[k].u / o.stride_px, gv = points[k].v / o.stride_px;
      for (int dv = -o.point_window; dv <= o.point_window; ++dv)
        for (int du = -o.point_window; du <= o.point_window; ++du) {
          const int x = gu + du, y = gv + dv;
          if ((du == 0 && dv == 0) || x < 0 || y < 0 || x >= grid_cols || y >= grid_rows) continue;
          const int m = at_grid[size_t(y) * size_t(grid_cols) + size_t(x)];
          if (m >= 0) neighbours.push_back(m);
        }
      if (!neighbours.empty()) {
        for (size_t a = 0; a < score.size(); ++a) {
          if (r[a] == 0) continue;
          float sum = r[a];
          for (const int m : neighbours)
            if (!shares[size_t(m)].empty()) sum += shares[size_t(m)][a];
          score[a] = sum / float(1 + neighbours.size());
        }
      }
    }
    // The hold score of the point's best-scored actions, and the ranking by score x hold.
    hold_of.clear();
    plain = score;
    if (hold_on) {
      hold_of.assign(score.size(), -1.0f);
      ranked.clear();
      for (int i = 0; i < kNumAngles; ++i)
        for (int j = 0; j < kNumWidths; ++j)
          if (f.test(i, j)) ranked.push_back(i * kNumWidths + j);
      const size_t m = std::min(ranked.size(), size_t(o.hold_candidates));
      std::partial_sort(ranked.begin(), ranked.begin() + long(m), ranked.end(), [&](int a, int b) {
        if (score[size_t(a)] != score[size_t(b)]) return score[size_t(a)] > score[size_t(b)];
        if (a % kNumWidths != b % kNumWidths) return a % kNumWidths < b % kNumWidths;
        return a < b;
      });
      for (size_t q = 0; q < m; ++q) {
        const int a = ranked[q];
        hold_of[size_t(a)] = float(hold.scene
                                       ->features(*hold.geometry, points[k].u, points[k].v,
                                                  points[k].target, a / kNumWidths, a % kNumWidths)
                                       .score);
      }
      // Unscored actions rank after every scored one (they were below them by score already).
      constexpr float kFloor = 1e-3f;
      for (const int a : ranked)
        score[size_t(a)] *=
            hold_of[size_t(a)] >= 0
                ? float(std::pow(std::max(hold_of[size_t(a)], kFloor), o.hold_weight))
                : float(std::pow(kFloor, 2 * o.hold_weight));
    }
    order.clear();
    for (int i = 0; i < kNumAngles; ++i)
      for (int j = 0; j < kNumWidths; ++j) {
        if (!f.test(i, j)) continue;
        uint32_t bits;  // score > 0: its float bits order like the values
        const float sv = score[size_t(i * kNumWidths + j)];
        std::memcpy(&bits, &sv, sizeof bits);
        order.push_back((uint64_t(~bits) << 32) | (uint64_t(j) << 8) | uint64_t(i));
      }
    std::sort(order.begin(), order.end());
    std::vector<SearchGrasp> kept;
    for (const uint64_t key : order) {
      SearchGrasp g;
      g.u = points[k].u;
      g.v = points[k].v;
      g.angle_index = int(key & 0xff);
      g.width_index = int((key >> 8) & 0xff);
      const size_t a = size_t(g.angle_index * kNumWidths + g.width_index);
      g.target = points[k].target;
      g.robustness = r[a];
      g.quality = q[a];
      g.prior = candidates[k].prior;
      g.point_feasible = n;
      g.score = plain[a];
      g.rank = score[a];
      if (!hold_of.empty()) g.hold = hold_of[a];
      bool ok = true;
      for (const auto& h : kept) ok = ok && distinct(g, h, o);
      if (ok) kept.push_back(g);
      if (int(kept.size()) >= per_point) break;
    }
    pool.insert(pool.end(), kept.begin(), kept.end());
  }
  std::sort(pool.begin(), pool.end(), better);
  for (const auto& g : pool) {
    bool ok = true;
    for (const auto& h : result.grasps) ok = ok && distinct(g, h, o);
    if (ok) result.grasps.push_back(g);
    if (int(result.grasps.size()) >= wanted) break;
  }
  // Report the hold score and the lift confidence of what is returned, ranked by them or not.
  if (have_hold)
    for (auto& g : result.grasps)
      if (g.hold < 0 || o.lift_head) {
        const HoldFeatures h =
            hold.scene->features(*hold.geometry, g.u, g.v, g.target, g.angle_index, g.width_index);
        g.hold = float(h.score);
        if (o.lift_head) g.lift = float(lift_confidence(*o.lift_head, h, fingers, g.width_index));
      }
  // The lift ranking: those best distinct grasps re-ordered by rank x lift^lift_weight (the first
  // of equals stays first), then cut to top_k.
  if (lift_on) {
    for (auto& g : result.grasps) g.rank *= float(std::pow(std::max(g.lift, 1e-3f), o.lift_weight));
    std::stable_sort(result.grasps.begin(), result.grasps.end(),
                     [](const SearchGrasp& a, const SearchGrasp& b) { return a.rank > b.rank; });
    if (int(result.grasps.size()) > o.top_k) result.grasps.resize(size_t(o.top_k));
  }
  result.feasible = !result.grasps.empty();
  return result;
}

}  // namespace

SearchResult search_grasps(const RuleAtlas& rule, const cv::Mat& instances, const cv::Mat& prior,
                           const SearchOptions& o, const cv::Mat& occupancy,
                           const cv::Mat& obstacles, const cv::Mat& holes, const HoldInput& hold) {
  if (o.fallback_budget_points < 0)
    fail("search_grasps: fallback_budget_points must be >= 0, got ", o.fallback_budget_points);
  // The budget applies to the batched fallback only; it is at least the first batch.
  const size_t budget = o.fallback_all_points && o.fallback_in_batches && o.max_points > 0 &&
                                o.fallback_budget_points > 0
                            ? size_t(std::max(o.fallback_budget_points, o.max_points))
                            : 0;
  size_t total = 0;
  SearchResult r = search_once(rule, hold, instances, prior, o, occupancy, obstacles, holes, true,
                               {0, budget}, &total);
  if (r.feasible || r.instances == 0) return r;
  const bool clearance = o.grow_px > 0 || o.shrink_px > 0 || o.stability_margin_mm > 0 ||
                         (!occupancy.empty() && o.collision_threshold < 1) ||
                         (!holes.empty() && cv::countNonZero(holes) > 0);
  const bool bare_too = o.fallback_no_clearance && clearance;
  // Without the clearance, but never without the obstacles: unseen space stays unseen.
  SearchOptions bare = o;
  bare.grow_px = bare.shrink_px = 0;
  bare.stability_margin_mm = 0;
  bare.collision_threshold = 1;
  int checked = r.points_checked;
  auto finish = [&](SearchResult s, bool dropped) {
    s.points_checked += checked;
    s.clearance_dropped = dropped;
    return s;
  };
  const bool rest = budget > 0 && total > budget;
  if (bare_too) {
    // The same candidates without the clearance.
    SearchResult again = search_once(rule, hold, instances, prior, bare, occupancy, obstacles,
                                     holes, false, {0, budget});
    if (again.feasible || !rest) return finish(again, true);
    checked += again.points_checked;
  }
  if (!rest) return r;
  // Neither found a point within the budget: the candidates beyond it, with the clearance and
  // then without (each pass skips what the same options already checked), so a feasible grasp
  // anywhere is still found.
  SearchResult beyond =
      search_once(rule, hold, instances, prior, o, occupancy, obstacles, holes, true, {budget, 0});
  if (beyond.feasible || !bare_too) return finish(beyond, false);
  checked += beyond.points_checked;
  return finish(search_once(rule, hold, instances, prior, bare, occupancy, obstacles, holes, false,
                            {budget, 0}),
                true);
}

}  // namespace xg
