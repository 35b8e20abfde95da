#include "core/search/hold.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/common/error.h"

namespace xg {

namespace {

constexpr double kGravity = 9.81;

// Centroid of a bitmap's set pixels (x, y); false when it is empty.
bool centroid(const Bitmap& b, cv::Vec2d& out) {
  double sx = 0, sy = 0;
  int64_t n = 0;
  for (int y = 0; y < b.height(); ++y) {
    const uint64_t* row = b.row(y);
    for (int w = 0; w < b.words_per_row(); ++w) {
      uint64_t bits = row[w];
      while (bits) {
        const int x = w * 64 + __builtin_ctzll(bits);
        bits &= bits - 1;
        sx += x;
        sy += y;
        ++n;
      }
    }
  }
  if (n == 0) return false;
  out = {sx / double(n), sy / double(n)};
  return true;
}

double cross(const cv::Vec2d& a, const cv::Vec2d& b) {
  return a[0] * b[1] - a[1] * b[0];
}

// Distance from p to segment ab.
double segment_distance(const cv::Vec2d& p, const cv::Vec2d& a, const cv::Vec2d& b) {
  const cv::Vec2d ab = b - a;
  const double l2 = ab.dot(ab);
  double t = l2 > 0 ? (p - a).dot(ab) / l2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return cv::norm(p - (a + t * ab));
}

// The centroid's distance from the grasp axis: the line through two contacts, outside the
// contact polygon of more (0 inside), the point of one.
double axis_offset(const std::vector<cv::Vec2d>& r, const cv::Vec2d& c) {
  if (r.empty()) return 0;
  if (r.size() == 1) return cv::norm(c - r[0]);
  if (r.size() == 2) {
    const cv::Vec2d ab = r[1] - r[0];
    const double l = cv::norm(ab);
    return l > 0 ? std::abs(cross(ab, c - r[0])) / l : cv::norm(c - r[0]);
  }
  std::vector<cv::Point2f> pts, hull;
  for (const auto& p : r) pts.emplace_back(float(p[0]), float(p[1]));
  cv::convexHull(pts, hull);
  if (hull.size() < 3) {  // collinear: the line through the two farthest
    double best = -1;
    cv::Vec2d a = r[0], b = r[1];
    for (size_t i = 0; i < r.size(); ++i)
      for (size_t k = i + 1; k < r.size(); ++k)
        if (cv::norm(r[i] - r[k]) > best) best = cv::norm(r[i] - r[k]), a = r[i], b = r[k];
    return axis_offset({a, b}, c);
  }
  if (cv::pointPolygonTest(hull, cv::Point2f(float(c[0]), float(c[1])), false) >= 0) return 0;
  double d = 1e300;
  for (size_t i = 0; i < hull.size(); ++i) {
    const auto& p = hull[i];
    const auto& q = hull[(i + 1) % hull.size()];
    d = std::min(d, segment_distance(c, {p.x, p.y}, {q.x, q.y}));
  }
  return d;
}

}  // namespace

bool positively_spanning(const std::vector<cv::Vec3d>& w, double eps) {
  const size_t n = w.size();
  if (n < 4) return false;  // R^3 needs at least four to span positively
  // Rank 3: some triple is independent.
  bool rank3 = false;
  for (size_t a = 0; a < n && !rank3; ++a)
    for (size_t b = a + 1; b < n && !rank3; ++b)
      for (size_t c = b + 1; c < n && !rank3; ++c)
        rank3 = std::abs(w[a].dot(w[b].cross(w[c]))) > eps;
  if (!rank3) return false;
  // The cone is not all of R^3 exactly when some plane through the origin has every vector on
  // one closed side; such a plane can be turned until it contains two of them (or, for a cone
  // with a face spanned by a single vector pair, it is such a plane). So test c = ±(w_a x w_b).
  for (size_t a = 0; a < n; ++a)
    for (size_t b = a + 1; b < n; ++b) {
      cv::Vec3d c = w[a].cross(w[b]);
      const double l = cv::norm(c);
      if (l <= eps) continue;
      c /= l;
      bool all_le = true, all_ge = true;
      for (size_t k = 0; k < n; ++k) {
        const double s = c.dot(w[k]);
        if (s > eps) all_le = false;
        if (s < -eps) all_ge = false;
      }
      if (all_le || all_ge) return false;
    }
  return true;
}

HoldGeometry::HoldGeometry(const Atlas& atlas) : atlas_(atlas), fingers_(atlas.finger_count()) {
  closing_.assign(size_t(kNumAngles * fingers_), cv::Vec2d(0, 0));
  const double c = (atlas.size() - 1) / 2.0;
  for (int i = 0; i < kNumAngles; ++i)
    for (int k = 0; k < fingers_; ++k) {
      // From the finger's whole path at the widest width (its middle) to its footprint at the
      // narrowest: the way it moves as it closes. Degenerate (w_min = w_max): towards the centre.
      cv::Vec2d open, closed;
      cv::Vec2d d(0, 0);
      if (centroid(atlas.finger_path(k, i, kNumWidths - 1), open) &&
          centroid(atlas.finger_path(k, i, 0), closed))
        d = closed - open;
      if (cv::norm(d) < 0.25 && centroid(atlas.finger_path(k, i, 0), closed))
        d = cv::Vec2d(c, c) - closed;
      const double l = cv::norm(d);
      closing_[size_t(i * fingers_ + k)] = l > 0 ? d / l : cv::Vec2d(1, 0);
    }
}

HoldScene::HoldScene(const cv::Mat& instances, const cv::Mat& height, const HoldOptions& o)
    : instances_(instances), height_(height), options_(o) {
  if (instances.type() != CV_16U)
    fail("HoldScene: instances must be CV_16U, got type ", instances.type());
  if (!height.empty() && (height.type() != CV_32F || height.size() != instances.size()))
    fail("HoldScene: height must be CV_32F of the instances' size (", instances.cols, " x ",
         instances.rows, "), got type ", height.type(), " ", height.cols, " x ", height.rows);
  if (!(o.mu > 0)) fail("HoldScene: mu must be > 0, got ", o.mu);
  if (!(o.band_px >= 0)) fail("HoldScene: band_px must be >= 0, got ", o.band_px);
  if (!(o.normal_sigma_px > 0))
    fail("HoldScene: normal_sigma_px must be > 0, got ", o.normal_sigma_px);
  if (!(o.pad_full_m > 0)) fail("HoldScene: pad_full_m must be > 0, got ", o.pad_full_m);
  if (!(o.depth_full_m > 0)) fail("HoldScene: depth_full_m must be > 0, got ", o.depth_full_m);
}

const HoldScene::Target& HoldScene::target(uint16_t label) const {
  auto it = targets_.find(label);
  if (it != targets_.end()) return *it->second;
  auto t = std::make_unique<Target>();
  const cv::Mat mask = instances_ == label;
  cv::Rect bb = cv::boundingRect(mask);
  const int margin = int(std::ceil(3 * options_.normal_sigma_px)) + 2;
  bb.x -= margin;
  bb.y -= margin;
  bb.width += 2 * margin;
  bb.height += 2 * margin;
  bb &= cv::Rect(0, 0, instances_.cols, instances_.rows);
  t->box = bb;
  cv::Mat ind;
  mask(bb).convertTo(ind, CV_32F, 1.0 / 255);
  cv::GaussianBlur(ind, ind, cv::Size(0, 0), options_.normal_sigma_px, options_.normal_sigma_px,
                   cv::BORDER_CONSTANT);
  cv::Sobel(ind, t->gu, CV_32F, 1, 0, 3, 1, 0, cv::BORDER_CONSTANT);
  cv::Sobel(ind, t->gv, CV_32F, 0, 1, 3, 1, 0, cv::BORDER_CONSTANT);
  double su = 0, sv = 0, sw = 0, vol = 0;
  for (int y = bb.y; y < bb.y + bb.height; ++y)
    for (int x = bb.x; x < bb.x + bb.width; ++x) {
      if (instances_.at<uint16_t>(y, x) != label) continue;
      const double h = height_.empty() ? 0 : std::max(0.0f, height_.at<float>(y, x));
      vol += h;
      const double w = height_.empty() ? 1 : h + 1e-4;  // flat pixels still count a little
      su += w * x;
      sv += w * y;
      sw += w;
    }
  t->cu = sw > 0 ? su / sw : 0;
  t->cv_ = sw > 0 ? sv / sw : 0;
  t->volume_m3 = vol;  // metre-pixels; times the pixel area in features()
  return *targets_.emplace(label, std::move(t)).first->second;
}

HoldFeatures HoldScene::features(const HoldGeometry& g, int u, int v, uint16_t label, int i,
                                 int j) const {
  const Atlas& atlas = g.atlas();
  if (i < 0 || i >= kNumAngles || j < 0 || j >= kNumWidths)
    fail("HoldScene::features: action (", i, ", ", j, ") outside [0, ", kNumAngles, ") x [0, ",
         kNumWidths, ")");
  const HoldOptions& o = options_;
  const Target& t = target(label);
  const double m = atlas.m_per_px();
  const int c = (atlas.size() - 1) / 2;
  const cv::Vec2d centre(t.cu, t.cv_);
  HoldFeatures f;
  std::vector<cv::Vec2d> where, normals;
  std::vector<double> pads, depths;
  f.cone = 0;
  std::vector<cv::Point> px;
  std::vector<double> s;
  for (int k = 0; k < atlas.finger_count(); ++k) {
    const cv::Vec2d d = g.closing(k, i);
    const Bitmap& b = atlas.finger_path(k, i, j);
    px.clear();
    s.clear();
    double smin = 1e300;
    for (int y = 0; y < b.height(); ++y) {
      const int sy = v + y - c;
      if (sy < 0 || sy >= instances_.rows) continue;
      const uint64_t* row = b.row(y);
      const uint16_t* lab = instances_.ptr<uint16_t>(sy);
      for (int w = 0; w < b.words_per_row(); ++w) {
        uint64_t bits = row[w];
        while (bits) {
          const int x = w * 64 + __builtin_ctzll(bits);
          bits &= bits - 1;
          const int sx = u + x - c;
          if (sx < 0 || sx >= instances_.cols || lab[sx] != label) continue;
          const double proj = (sx - u) * d[0] + (sy - v) * d[1];
          px.emplace_back(sx, sy);
          s.push_back(proj);
          smin = std::min(smin, proj);
        }
      }
    }
    if (px.empty()) continue;
    ++f.contacts;
    // The contact band: the first pixels the closing finger meets.
    double gu = 0, gv = 0, mu_ = 0, mv = 0, lo = 1e300, hi = -1e300;
    std::vector<double> hs;
    int n = 0;
    for (size_t q = 0; q < px.size(); ++q) {
      if (s[q] > smin + o.band_px) continue;
      const cv::Point p = px[q];
      const int bx = p.x - t.box.x, by = p.y - t.box.y;
      if (bx >= 0 && by >= 0 && bx < t.box.width && by < t.box.height) {
        gu += t.gu.at<float>(by, bx);
        gv += t.gv.at<float>(by, bx);
      }
      mu_ += p.x;
      mv += p.y;
      const double across = -(p.x - u) * d[1] + (p.y - v) * d[0];
      lo = std::min(lo, across);
      hi = std::max(hi, across);
      if (!height_.empty()) hs.push_back(height_.at<float>(p.y, p.x));
      ++n;
    }
    where.emplace_back(mu_ / n, mv / n);
    const double gl = std::hypot(gu, gv);
    cv::Vec2d nrm = gl > 1e-9 ? cv::Vec2d(gu / gl, gv / gl) : d;
    normals.push_back(nrm);
    // A concave corner (the inside corner of a cross or an L) nests the finger: the share of
    // target pixels in a disc at the contact's edge (half a pixel outside the band) is above a
    // straight face's half. There the push is held by the corner's two faces, not by friction.
    const double ex = mu_ / n - 0.5 * d[0], ey = mv / n - 0.5 * d[1];
    const int r = int(std::ceil(o.nest_radius_px));
    int in = 0, all = 0;
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        if (dx * dx + dy * dy > o.nest_radius_px * o.nest_radius_px) continue;
        const int x = int(std::lround(ex + dx)), y = int(std::lround(ey + dy));
        ++all;
        if (x >= 0 && y >= 0 && x < instances_.cols && y < instances_.rows &&
            instances_.at<uint16_t>(y, x) == label)
          ++in;
      }
    const bool nested = all > 0 && double(in) / all > o.nest_share;
    if (nested) ++f.nested;
    const double cosa = std::clamp(nrm.dot(d), -1.0, 1.0);
    const double ratio = cosa <= 1e-6 ? 1e6 : std::tan(std::acos(cosa)) / o.mu;
    if (!nested) f.cone = std::max(f.cone, ratio);
    pads.push_back((hi - lo + 1) * m);
    if (!hs.empty()) {
      std::nth_element(hs.begin(), hs.begin() + long(hs.size() / 2), hs.end());
      depths.push_back(hs[hs.size() / 2]);
    }
  }
  if (f.contacts == 0) return f;
  f.pad_m = *std::min_element(pads.begin(), pads.end());
  f.depth_m = depths.empty() ? 0 : *std::min_element(depths.begin(), depths.end());

  // Force closure: each contact's two friction-cone edges as planar wrenches about the centroid.
  const double beta = std::atan(o.mu);
  double scale = 0;
  for (const auto& r : where) scale = std::max(scale, cv::norm(r - centre));
  scale = std::max(scale, 1.0);
  std::vector<cv::Vec3d> wr;
  for (size_t k = 0; k < where.size(); ++k) {
    const cv::Vec2d r = (where[k] - centre) / scale;
    for (const double sgn : {-1.0, 1.0}) {
      const double a = sgn * beta;
      const cv::Vec2d fk(normals[k][0] * std::cos(a) - normals[k][1] * std::sin(a),
                         normals[k][0] * std::sin(a) + normals[k][1] * std::cos(a));
      wr.emplace_back(fk[0], fk[1], cross(r, fk));
    }
  }
  f.force_closure = positively_spanning(wr, 1e-6);

  f.offset_m = axis_offset(where, centre) * m;
  const double weight = o.density_kg_m3 * t.volume_m3 * m * m * kGravity;
  f.torque_nm = weight * f.offset_m;

  const double cone_term = std::max(0.0, 1 - f.cone);
  const double closure_term = f.force_closure ? 1 : o.no_closure;
  const double pad_term = std::min(1.0, f.pad_m / o.pad_full_m);
  const double depth_term =
      height_.empty()
          ? 1
          : std::clamp((f.depth_m - o.finger_clearance_m) / o.depth_full_m, o.depth_floor, 1.0);
  const double capacity = f.contacts * o.force_n * (o.mu * f.pad_m / 2 + o.torsional_m);
  const double torque_term = 1 / (1 + f.torque_nm / capacity);
  f.score = std::clamp(cone_term * closure_term * pad_term * depth_term * torque_term, 0.0, 1.0);
  return f;
}

}  // namespace xg
