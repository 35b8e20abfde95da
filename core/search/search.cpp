#include "core/search/search.h"

#include <omp.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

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
                     const ObjectPlanes& contact, const std::vector<GraspPoint>& points,
                     int threads, std::vector<ActionSet>& out) {
  out.assign(points.size(), ActionSet());
  if (points.empty()) return;
  const long block = 4;
  const long blocks = long((points.size() + size_t(block) - 1) / size_t(block));
  // OpenMP's team, not threads of our own: after the scene network's pass its workers are still
  // spinning, so they take the blocks at once instead of competing with new threads for a core.
  const int n = int(std::min<long>(blocks, threads > 0 ? threads : omp_get_max_threads()));
  if (n <= 1) {
    rule.evaluate_batch(collision, contact, points.data(), points.size(), out.data());
    return;
  }
#pragma omp parallel for num_threads(n) schedule(dynamic)
  for (long b = 0; b < blocks; ++b) {
    const size_t first = size_t(b * block), count = std::min(size_t(block), points.size() - first);
    rule.evaluate_batch(collision, contact, points.data() + first, count, out.data() + first);
  }
}

}  // namespace

namespace {

SearchResult search_once(const RuleAtlas& rule, const cv::Mat& instances, const cv::Mat& prior,
                         const SearchOptions& o, const cv::Mat& occupancy) {
  const char* fn = "search_grasps";
  if (instances.empty() || instances.type() != CV_16U)
    fail(fn, ": instances must be a non-empty CV_16U image");
  if (!prior.empty()) check_map(prior, fn, "prior", instances.size());
  if (!occupancy.empty()) check_map(occupancy, fn, "occupancy", instances.size());
  if (!(o.collision_threshold >= 0))
    fail(fn, ": collision_threshold must be >= 0, got ", o.collision_threshold);
  if (o.grow_px < 0 || o.grow_px > 10) fail(fn, ": grow_px must be in [0, 10], got ", o.grow_px);
  if (o.shrink_px < 0 || o.shrink_px > 10)
    fail(fn, ": shrink_px must be in [0, 10], got ", o.shrink_px);
  if (o.stride_px < 1 || o.stride_px > 64)
    fail(fn, ": stride_px must be in [1, 64], got ", o.stride_px);
  if (o.max_points < 0) fail(fn, ": max_points must be >= 0, got ", o.max_points);
  if (o.top_k < 1) fail(fn, ": top_k must be >= 1, got ", o.top_k);
  if (o.point_window < 0 || o.point_window > 4)
    fail(fn, ": point_window must be in [0, 4], got ", o.point_window);
  if (o.threads < 0) fail(fn, ": threads must be >= 0, got ", o.threads);
  if (!(o.min_distance_px >= 0) || !(o.min_angle_deg >= 0))
    fail(fn, ": min_distance_px and min_angle_deg must be >= 0");
  // action_robustness checks the windows; fail early, before any work.
  action_robustness(ActionSet(), o.angle_window, o.width_window);

  SearchResult result;
  cv::Mat labels = instances.isContinuous() ? instances : instances.clone();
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
  std::vector<GraspPoint> points;
  points.reserve(candidates.size());
  for (const auto& c : candidates) points.push_back(c.point);

  const int pad = rule.radius() + 2;
  cv::Mat grown = grow_labels(labels, o.grow_px);
  if (!occupancy.empty() && o.collision_threshold < 1) {
    // R1 reads only the plane of all objects, so the extra pixels' label does not matter.
    cv::Mat maybe = occupancy > o.collision_threshold;
    if (o.grow_px > 0) cv::dilate(maybe, maybe, square(o.grow_px));
    grown.setTo(cv::Scalar(65535), maybe & (grown == 0));
  }
  const cv::Mat shrunk = shrink_labels(labels, o.shrink_px);
  std::vector<ActionSet> sets;
  {
    ObjectPlanes collision(grown.ptr<uint16_t>(), grown.rows, grown.cols, pad);
    ObjectPlanes contact(shrunk.ptr<uint16_t>(), shrunk.rows, shrunk.cols, pad);
    // The max_points of highest prior first; only when none of them has a feasible action, the
    // rest (a small gripper's only fit can lie where the prior is low).
    const size_t first =
        o.max_points > 0 ? std::min(points.size(), size_t(o.max_points)) : points.size();
    std::vector<GraspPoint> head(points.begin(), points.begin() + long(first));
    evaluate_points(rule, collision, contact, head, o.threads, sets);
    const bool any =
        std::any_of(sets.begin(), sets.end(), [](const ActionSet& f) { return f.any(); });
    if (!any && o.fallback_all_points && first < points.size()) {
      std::vector<GraspPoint> rest(points.begin() + long(first), points.end());
      std::vector<ActionSet> more;
      evaluate_points(rule, collision, contact, rest, o.threads, more);
      sets.insert(sets.end(), more.begin(), more.end());
    }
    points.resize(sets.size());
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
  std::vector<float> score;
  const int per_point = std::min(o.top_k, 4);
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
      g.score = score[a];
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
    if (int(result.grasps.size()) >= o.top_k) break;
  }
  result.feasible = !result.grasps.empty();
  return result;
}

}  // namespace

SearchResult search_grasps(const RuleAtlas& rule, const cv::Mat& instances, const cv::Mat& prior,
                           const SearchOptions& o, const cv::Mat& occupancy) {
  SearchResult r = search_once(rule, instances, prior, o, occupancy);
  const bool clearance =
      o.grow_px > 0 || o.shrink_px > 0 || (!occupancy.empty() && o.collision_threshold < 1);
  if (r.feasible || r.instances == 0 || !o.fallback_no_clearance || !clearance) return r;
  SearchOptions bare = o;
  bare.grow_px = bare.shrink_px = 0;
  bare.collision_threshold = 1;
  SearchResult again = search_once(rule, instances, prior, bare, occupancy);
  again.points_checked += r.points_checked;
  again.clearance_dropped = true;
  return again;
}

}  // namespace xg
