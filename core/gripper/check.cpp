#include "core/gripper/check.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "core/common/error.h"

namespace xg {

namespace {

constexpr double kOpposedWithinDeg = 35.0;

FootprintGrid measuring_grid(const Gripper& g, double cell_mm) {
  if (!(cell_mm > 0) || !(g.reach_m() > 0) || !std::isfinite(g.reach_m()))
    fail("check_gripper: '", g.name(), "': bad measuring grid (cell ", cell_mm, " mm, reach ",
         g.reach_m() * 1000, " mm)");
  // xgrasp's scenes are 336 mm across: a gripper reaching further is a unit or file mistake (a
  // finger a metre out), and measuring it would take minutes.
  if (g.reach_m() > kMaxReachM)
    fail("check_gripper: '", g.name(), "': its fingers reach ", g.reach_m() * 1000,
         " mm from the centre, more than ", kMaxReachM * 1000, " mm (check the units)");
  const double cells = g.reach_m() * 1000 / cell_mm;
  if (cells > 4000)
    fail("check_gripper: '", g.name(), "': reach ", g.reach_m() * 1000,
         " mm is too large to measure at ", cell_mm, " mm");
  return {2 * int(std::ceil(cells)) + 3, cell_mm / 1000};
}

// Each finger's pixels at opening s, as gripper-frame points in mm.
std::vector<std::vector<Eigen::Vector2d>> finger_points(const Gripper& g, double s,
                                                        const FootprintGrid& grid,
                                                        Bitmap* union_out = nullptr) {
  std::vector<Bitmap> bitmaps(size_t(g.finger_count()), Bitmap(grid.size, grid.size));
  g.rasterize_fingers(s, grid, bitmaps);
  const double c = grid.centre(), mm = grid.cell_m * 1000;
  std::vector<std::vector<Eigen::Vector2d>> out(bitmaps.size());
  for (size_t k = 0; k < bitmaps.size(); ++k) {
    for (int y = 0; y < grid.size; ++y)
      for (int x = 0; x < grid.size; ++x)
        if (bitmaps[k].get(x, y)) out[k].emplace_back((x - c) * mm, (c - y) * mm);
    if (union_out) {
      if (union_out->empty()) *union_out = Bitmap(grid.size, grid.size);
      *union_out |= bitmaps[k];
    }
  }
  return out;
}

Eigen::Vector2d centroid(const std::vector<Eigen::Vector2d>& pts) {
  Eigen::Vector2d sum(0, 0);
  for (const auto& p : pts) sum += p;
  return pts.empty() ? sum : Eigen::Vector2d(sum / double(pts.size()));
}

// Inner edge of a finger on side `side` (+1: +x, -1: -x), signed x, read on its centroid row.
double inner_edge_x(const std::vector<Eigen::Vector2d>& pts, int side, double cell_mm) {
  const double cy = centroid(pts).y();
  double best = side > 0 ? 1e18 : -1e18;
  bool found = false;
  for (int pass = 0; pass < 2 && !found; ++pass)
    for (const auto& p : pts)
      if (pass == 1 || std::abs(p.y() - cy) <= cell_mm) {
        best = side > 0 ? std::min(best, p.x()) : std::max(best, p.x());
        found = true;
      }
  // Pixel centres lie half a cell inside the edge.
  return best - side * cell_mm / 2;
}

// Nearest pixel of a finger to the centre, and its distance (edge-corrected).
std::pair<Eigen::Vector2d, double> nearest_point(const std::vector<Eigen::Vector2d>& pts,
                                                 double cell_mm) {
  Eigen::Vector2d best(0, 0);
  double d = 1e18;
  for (const auto& p : pts)
    if (p.norm() < d) {
      d = p.norm();
      best = p;
    }
  return {best, std::max(0.0, d - cell_mm / 2)};
}

std::vector<int> sides_at_open(const std::vector<std::vector<Eigen::Vector2d>>& open) {
  std::vector<int> sides;
  for (const auto& pts : open) sides.push_back(centroid(pts).x() >= 0 ? 1 : -1);
  return sides;
}

std::string mode_from(const std::vector<std::vector<Eigen::Vector2d>>& open) {
  bool plus = false, minus = false;
  for (const auto& pts : open) {
    if (pts.empty()) continue;
    Eigen::Vector2d c = centroid(pts);
    double off_axis = std::atan2(std::abs(c.y()), std::abs(c.x())) * 180 / std::numbers::pi;
    if (off_axis > kOpposedWithinDeg) return "radial";
    (c.x() >= 0 ? plus : minus) = true;
  }
  return plus && minus ? "opposed" : "radial";
}

struct Measured {
  double gap = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> inner;  // per finger
  Eigen::Vector2d centre{0, 0};
};

Measured measure(const std::vector<std::vector<Eigen::Vector2d>>& pts,
                 const std::vector<int>& sides, const std::string& mode, double cell_mm) {
  Measured m;
  for (const auto& p : pts)
    if (p.empty()) return m;
  if (mode == "opposed") {
    double plus = 0, minus = 0;
    int np = 0, nm = 0;
    double ymin = 1e18, ymax = -1e18;
    for (size_t k = 0; k < pts.size(); ++k) {
      double x = inner_edge_x(pts[k], sides[k], cell_mm);
      m.inner.push_back(sides[k] * x);
      (sides[k] > 0 ? plus : minus) += x;
      ++(sides[k] > 0 ? np : nm);
      for (const auto& p : pts[k]) {
        ymin = std::min(ymin, p.y());
        ymax = std::max(ymax, p.y());
      }
    }
    if (np == 0 || nm == 0) return m;
    plus /= np;
    minus /= nm;
    m.gap = plus - minus;
    m.centre = {(plus + minus) / 2, (ymin + ymax) / 2};
  } else {
    double sum = 0;
    Eigen::Vector2d contacts(0, 0);
    for (const auto& p : pts) {
      auto [point, r] = nearest_point(p, cell_mm);
      m.inner.push_back(r);
      sum += r;
      contacts += point;
    }
    m.gap = 2 * sum / double(pts.size());
    m.centre =
        pts.size() >= 2 ? Eigen::Vector2d(contacts / double(pts.size())) : Eigen::Vector2d(0, 0);
  }
  return m;
}

double mirror_iou(const Bitmap& b, bool mirror_x) {
  int64_t inter = 0, uni = 0;
  for (int y = 0; y < b.height(); ++y)
    for (int x = 0; x < b.width(); ++x) {
      bool a = b.get(x, y);
      bool m = mirror_x ? b.get(b.width() - 1 - x, y) : b.get(x, b.height() - 1 - y);
      inter += a && m;
      uni += a || m;
    }
  return uni ? double(inter) / double(uni) : 0.0;
}

std::string fmt(double v, int digits = 1) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

}  // namespace

int GripperCheck::errors() const {
  return int(std::count_if(findings.begin(), findings.end(),
                           [](const auto& f) { return f.severity == CheckSeverity::kError; }));
}

int GripperCheck::warnings() const {
  return int(findings.size()) - errors();
}

double GripperCheck::max_width_error_mm() const {
  double e = 0;
  for (int j = 0; j < kNumWidths; ++j)
    e = std::max(e, std::isfinite(gap_mm[size_t(j)])
                        ? std::abs(gap_mm[size_t(j)] - width_mm[size_t(j)])
                        : std::numeric_limits<double>::infinity());
  return e;
}

std::vector<double> measure_gaps_mm(const Gripper& gripper, const std::vector<double>& openings,
                                    std::string* mode, double cell_mm) {
  FootprintGrid grid = measuring_grid(gripper, cell_mm);
  auto open = finger_points(gripper, 1.0, grid);
  const auto sides = sides_at_open(open);
  const std::string m = mode_from(open);
  if (mode) *mode = m;
  std::vector<double> gaps;
  for (double s : openings) {
    auto pts = s == 1.0 ? open : finger_points(gripper, s, grid);
    gaps.push_back(measure(pts, sides, m, cell_mm).gap);
  }
  return gaps;
}

GripperCheck check_gripper(const Gripper& g, const GripperCheckOptions& o) {
  GripperCheck r;
  r.gripper = g.name();
  r.finger_count = g.finger_count();
  r.declared_fingers = o.declared_fingers;
  const bool urdf = g.kind() == "urdf";
  auto finger_field = [&](size_t k) {
    return urdf ? std::string("joints") : "fingers[" + std::to_string(k + 1) + "]";
  };
  auto add = [&](CheckSeverity sev, std::string field, std::string msg) {
    r.findings.push_back({sev, std::move(field), std::move(msg)});
  };

  FootprintGrid grid = measuring_grid(g, o.cell_mm);
  Bitmap open_union;
  auto open = finger_points(g, 1.0, grid, &open_union);
  auto closed = finger_points(g, 0.0, grid);
  const std::vector<int> sides = sides_at_open(open);
  r.gap_mode = mode_from(open);

  {
    cv::Mat img(grid.size, grid.size, CV_8U, cv::Scalar(0));
    for (int y = 0; y < grid.size; ++y)
      for (int x = 0; x < grid.size; ++x)
        if (open_union.get(x, y)) img.at<uchar>(y, x) = 255;
    cv::Mat labels, stats, centroids;
    int n = cv::connectedComponentsWithStats(img, labels, stats, centroids, 8);
    for (int c = 1; c < n; ++c) r.separate_pieces += stats.at<int>(c, cv::CC_STAT_AREA) >= 4;
  }
  r.mirror_iou_x = mirror_iou(open_union, true);
  r.mirror_iou_y = mirror_iou(open_union, false);

  for (int j = 0; j < kNumWidths; ++j) {
    r.width_mm[size_t(j)] = g.width_m(j) * 1000;
    const double s = Gripper::opening(j);
    auto pts = j == kNumWidths - 1 ? open : j == 0 ? closed : finger_points(g, s, grid);
    r.gap_mm[size_t(j)] = measure(pts, sides, r.gap_mode, o.cell_mm).gap;
    for (size_t k = 0; k < pts.size(); ++k)
      if (pts[k].empty())
        add(CheckSeverity::kError, finger_field(k),
            "finger " + std::to_string(k + 1) + " has no fingertip at W(" + std::to_string(j) +
                ") = " + fmt(r.width_mm[size_t(j)]) +
                " mm (nothing within the fingertip band: check approach and band_mm)");
  }
  r.stroke_mm = r.gap_mm.back() - r.gap_mm.front();

  Measured mo = measure(open, sides, r.gap_mode, o.cell_mm);
  Measured mc = measure(closed, sides, r.gap_mode, o.cell_mm);
  r.centre_offset_mm = mo.centre.norm() >= mc.centre.norm() ? mo.centre : mc.centre;
  for (size_t k = 0; k < open.size(); ++k) {
    FingerMeasure f;
    f.centroid_open_mm = centroid(open[k]);
    f.centroid_closed_mm = centroid(closed[k]);
    if (!open[k].empty()) {
      Eigen::Vector2d lo(1e18, 1e18), hi(-1e18, -1e18);
      for (const auto& p : open[k]) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      f.extent_open_mm = hi - lo + Eigen::Vector2d::Constant(o.cell_mm);
      f.area_open_mm2 = double(open[k].size()) * o.cell_mm * o.cell_mm;
    }
    if (k < mo.inner.size()) f.inner_open_mm = mo.inner[k];
    if (k < mc.inner.size()) f.inner_closed_mm = mc.inner[k];
    r.fingers.push_back(f);
    if (open[k].empty() || closed[k].empty()) continue;
    const double moved = (f.centroid_closed_mm - f.centroid_open_mm).norm();
    const double inward = f.inner_open_mm - f.inner_closed_mm;
    const std::string name = "finger " + std::to_string(k + 1);
    if (moved < o.pixel_mm && std::abs(inward) < o.pixel_mm)
      add(CheckSeverity::kError, finger_field(k),
          name + " does not move between open and closed (moved " + fmt(moved) +
              " mm; its path would be its mask alone): check its joint or the approach sign");
    else if (inward < -o.pixel_mm)
      add(CheckSeverity::kError, finger_field(k),
          name + " moves outward while closing (inner edge " + fmt(f.inner_open_mm) +
              " mm from the centre open, " + fmt(f.inner_closed_mm) +
              " mm closed): are open and closed swapped, or a joint's sign?");
    else if (inward < o.pixel_mm)
      add(CheckSeverity::kError, finger_field(k),
          name + " does not close toward the centre (its inner edge stays " + fmt(f.inner_open_mm) +
              " mm away; it moves " + fmt(moved) +
              " mm sideways): check its joint or the approach sign");
  }

  if (r.finger_count < 2)
    add(CheckSeverity::kError, urdf ? "joints" : "fingers",
        std::to_string(r.finger_count) +
            " finger measured; a gripper needs at least 2 (fingers that touch at full open count "
            "as one: are open and closed swapped?)");
  if (o.declared_fingers > 0 && o.declared_fingers != r.finger_count)
    add(CheckSeverity::kError, "fingers",
        "declares " + std::to_string(o.declared_fingers) + " fingers, measured " +
            std::to_string(r.finger_count));
  if (!urdf && r.separate_pieces != r.finger_count && r.separate_pieces > 0)
    add(CheckSeverity::kWarning, "fingers",
        std::to_string(r.finger_count) + " fingers form " + std::to_string(r.separate_pieces) +
            " separate pieces at full open (pads overlap or touch)");

  bool finite = true;
  for (double v : r.gap_mm) finite = finite && std::isfinite(v);
  if (finite && r.finger_count >= 2) {
    int worst = 0;
    for (int j = 0; j < kNumWidths; ++j)
      if (std::abs(r.gap_mm[size_t(j)] - r.width_mm[size_t(j)]) >
          std::abs(r.gap_mm[size_t(worst)] - r.width_mm[size_t(worst)]))
        worst = j;
    const double err = std::abs(r.gap_mm[size_t(worst)] - r.width_mm[size_t(worst)]);
    if (err > o.width_tolerance * r.width_mm.back())
      add(CheckSeverity::kWarning, "w_max_mm",
          "declares W = " + fmt(r.width_mm.front()) + "-" + fmt(r.width_mm.back()) +
              " mm, the measured " + r.gap_mode + " gap is " + fmt(r.gap_mm.front()) + "-" +
              fmt(r.gap_mm.back()) + " mm (off by " + fmt(err) + " mm at W(" +
              std::to_string(worst) + "), more than " + fmt(100 * o.width_tolerance, 0) +
              " % of w_max)");
    if (r.centre_offset_mm.norm() > o.centre_tolerance_mm)
      add(CheckSeverity::kWarning, urdf ? "centre_mm" : "fingers",
          "the fingers close on (" + fmt(r.centre_offset_mm.x()) + ", " +
              fmt(r.centre_offset_mm.y()) + ") mm, " + fmt(r.centre_offset_mm.norm()) +
              " mm off the grasp centre (more than " + fmt(o.centre_tolerance_mm) + " mm)");
  }
  return r;
}

std::string format_check(const GripperCheck& r) {
  std::ostringstream s;
  s << "gripper   " << r.gripper << "\n";
  s << "fingers   " << r.finger_count;
  if (r.declared_fingers > 0) s << " (declared " << r.declared_fingers << ")";
  s << ", " << r.separate_pieces << " separate at full open\n";
  s << "gap       " << r.gap_mode
    << (r.gap_mode == "opposed" ? " (x distance between the +x and -x fingers' inner edges)"
                                : " (diameter of the circle through the contacts)")
    << "\n";
  s << "  j    W(j) mm   gap mm   diff mm\n";
  for (int j = 0; j < kNumWidths; ++j) {
    double w = r.width_mm[size_t(j)], gap = r.gap_mm[size_t(j)];
    s << (j < 10 ? "  " : " ") << j << "  " << std::string(8 - fmt(w).size(), ' ') << fmt(w) << "  "
      << std::string(7 - std::min<size_t>(7, fmt(gap).size()), ' ') << fmt(gap) << "  "
      << std::string(8 - std::min<size_t>(8, fmt(gap - w).size()), ' ') << fmt(gap - w) << "\n";
  }
  s << "stroke    " << fmt(r.stroke_mm) << " mm measured, "
    << fmt(r.width_mm.back() - r.width_mm.front()) << " mm declared\n";
  s << "centre    (" << fmt(r.centre_offset_mm.x()) << ", " << fmt(r.centre_offset_mm.y())
    << ") mm from the grasp point\n";
  s << "symmetry  mirrored IoU " << fmt(r.mirror_iou_x, 2) << " left/right (x -> -x), "
    << fmt(r.mirror_iou_y, 2) << " top/bottom (y -> -y)\n";
  for (size_t k = 0; k < r.fingers.size(); ++k) {
    const auto& f = r.fingers[k];
    s << "finger " << k + 1 << "  pad " << fmt(f.extent_open_mm.x()) << " x "
      << fmt(f.extent_open_mm.y()) << " mm (" << fmt(f.area_open_mm2, 0) << " mm2), at ("
      << fmt(f.centroid_open_mm.x()) << ", " << fmt(f.centroid_open_mm.y()) << ") open -> ("
      << fmt(f.centroid_closed_mm.x()) << ", " << fmt(f.centroid_closed_mm.y())
      << ") closed, inner edge " << fmt(f.inner_open_mm) << " -> " << fmt(f.inner_closed_mm)
      << " mm\n";
  }
  for (const auto& f : r.findings)
    s << (f.severity == CheckSeverity::kError ? "error     " : "warning   ") << f.field << ": "
      << f.message << "\n";
  s << "result    " << r.errors() << " error(s), " << r.warnings() << " warning(s)\n";
  return s.str();
}

std::vector<std::string> enforce_check(const GripperCheck& r, const std::string& where,
                                       bool strict) {
  std::string refused;
  std::vector<std::string> warnings;
  for (const auto& f : r.findings) {
    std::string line = f.field + ": " + f.message;
    if (f.severity == CheckSeverity::kError || strict)
      refused += (refused.empty() ? "" : "; ") + line;
    else
      warnings.push_back(where + line);
  }
  if (!refused.empty())
    fail(where, refused,
         strict && r.errors() == 0 ? " (a warning; --strict makes it an error)" : "");
  return warnings;
}

}  // namespace xg
