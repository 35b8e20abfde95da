#include "viz/scatter.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/render/flat_draw.h"

namespace xg::viz {

namespace {

const auto kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kInk(0, 0, 0), kTickInk(60, 60, 60), kGrid(225, 225, 225);
constexpr int kTop = 36;  // title band
// A square as two triangles, corners in units of its half sides.
constexpr int kQuad[6][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, -1}, {1, 1}, {-1, 1}};

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

// About `target` round tick values (1, 2 or 5 times a power of ten apart) within [lo, hi].
std::vector<double> nice_ticks(double lo, double hi, int target = 5) {
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10, std::floor(std::log10(raw)));
  const double f = raw / mag;
  const double step = (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * mag;
  std::vector<double> out;
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step) out.push_back(t);
  return out;
}

void put_text(cv::Mat& img, const std::string& s, cv::Point at, double scale, cv::Scalar ink = kInk,
              int thickness = 1) {
  cv::putText(img, s, at, kFont, scale, ink, thickness, cv::LINE_AA);
}

cv::Size text_size(const std::string& s, double scale, int thickness = 1) {
  int base = 0;
  return cv::getTextSize(s, kFont, scale, thickness, &base);
}

// Text centred on `centre` (both ways).
void put_text_centred(cv::Mat& img, const std::string& s, cv::Point2d centre, double scale,
                      cv::Scalar ink = kInk) {
  const cv::Size sz = text_size(s, scale);
  put_text(
      img, s,
      {int(std::lround(centre.x - sz.width / 2.0)), int(std::lround(centre.y + sz.height / 2.0))},
      scale, ink);
}

// Text turned a quarter counter-clockwise (reading upwards), centred on `centre`.
void put_text_vertical(cv::Mat& img, const std::string& s, cv::Point centre, double scale) {
  if (s.empty()) return;
  const cv::Size sz = text_size(s, scale);
  cv::Mat strip(sz.height + 8, sz.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
  put_text(strip, s, {2, sz.height + 2}, scale);
  cv::Mat turned;
  cv::rotate(strip, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Rect r(centre.x - turned.cols / 2, centre.y - turned.rows / 2, turned.cols, turned.rows);
  r &= cv::Rect(0, 0, img.cols, img.rows);
  if (r.area() == 0) return;
  cv::Mat dst = img(r);
  cv::Mat src = turned(cv::Rect(r.x - (centre.x - turned.cols / 2),
                                r.y - (centre.y - turned.rows / 2), r.width, r.height));
  cv::min(dst, src, dst);  // dark ink over the background
}

// ---- colouring, shared by 2D and 3D ----

struct Colouring {
  std::vector<cv::Scalar> colour;  // per point, BGR
  std::vector<int> order;          // drawing order (last on top)
  enum { kNone, kClasses, kValues } kind = kNone;
  int class_count = 0;
  double vmin = 0, vmax = 1;
};

Colouring colouring(const ScatterOptions& o, int n) {
  Colouring c;
  c.order.resize(size_t(n));
  std::iota(c.order.begin(), c.order.end(), 0);
  const auto& palette = o.class_colours.empty() ? scatter_palette() : o.class_colours;
  if (!o.classes.empty() && !o.values.empty())
    fail("viz::scatter: give classes or values, not both");
  if (!o.classes.empty()) {
    if (int(o.classes.size()) != n)
      fail("viz::scatter: ", o.classes.size(), " classes for ", n, " points");
    c.kind = Colouring::kClasses;
    for (size_t k = 0; k < o.classes.size(); ++k) {
      const int id = o.classes[k];
      if (id < 0 || id >= int(palette.size()))
        fail("viz::scatter: class ", id, " of point ", k, " has no colour (", palette.size(),
             o.class_colours.empty() ? " palette" : " given", " colours, ids from 0)");
      c.class_count = std::max(c.class_count, id + 1);
    }
    if (!o.class_names.empty() && int(o.class_names.size()) < c.class_count)
      fail("viz::scatter: ", o.class_names.size(), " class names for class ids up to ",
           c.class_count - 1);
    for (int id : o.classes) c.colour.push_back(palette[size_t(id)]);
    std::stable_sort(c.order.begin(), c.order.end(),
                     [&](int a, int b) { return o.classes[size_t(a)] < o.classes[size_t(b)]; });
  } else if (!o.values.empty()) {
    if (int(o.values.size()) != n)
      fail("viz::scatter: ", o.values.size(), " values for ", n, " points");
    c.kind = Colouring::kValues;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (size_t k = 0; k < o.values.size(); ++k) {
      if (!std::isfinite(o.values[k]))
        fail("viz::scatter: value ", k, " is ", o.values[k], " (values must be finite)");
      lo = std::min(lo, o.values[k]);
      hi = std::max(hi, o.values[k]);
    }
    if (std::isfinite(o.value_min)) lo = o.value_min;
    if (std::isfinite(o.value_max)) hi = o.value_max;
    if (!(lo < hi)) {
      if (std::isfinite(o.value_min) && std::isfinite(o.value_max))
        fail("viz::scatter: value_min ", o.value_min, " must be below value_max ", o.value_max);
      lo -= 0.5, hi += 0.5;  // one value: a range around it
    }
    c.vmin = lo, c.vmax = hi;
    for (double v : o.values) c.colour.push_back(viridis((v - lo) / (hi - lo)));
    std::stable_sort(c.order.begin(), c.order.end(),
                     [&](int a, int b) { return o.values[size_t(a)] < o.values[size_t(b)]; });
  } else {
    c.colour.assign(size_t(n), palette[0]);
  }
  return c;
}

// Legend (classes) or colour bar (values) in the panel `r` at the right.
void draw_key(cv::Mat& img, const cv::Rect& r, const ScatterOptions& o, const Colouring& c) {
  const auto& palette = o.class_colours.empty() ? scatter_palette() : o.class_colours;
  if (c.kind == Colouring::kClasses) {
    const int row = 22;
    const cv::Rect box(r.x + 6, r.y + 4, r.width - 12, 12 + row * c.class_count);
    cv::rectangle(img, box, cv::Scalar(160, 160, 160));
    for (int k = 0; k < c.class_count; ++k) {
      const int y = box.y + 6 + row * k + row / 2;
      cv::circle(img, {box.x + 14, y}, 6, palette[size_t(k)], cv::FILLED, cv::LINE_AA);
      const std::string name =
          o.class_names.empty() ? "class " + std::to_string(k) : o.class_names[size_t(k)];
      put_text(img, name, {box.x + 28, y + 5}, 0.45);
    }
  } else if (c.kind == Colouring::kValues) {
    const int bar_w = 16;
    const int y0 = r.y + 28, y1 = r.y + r.height - 10;
    const int x0 = r.x + 10;
    put_text(img, o.value_label, {x0, r.y + 14}, 0.45);
    for (int y = y0; y <= y1; ++y)
      cv::line(img, {x0, y}, {x0 + bar_w, y}, viridis(double(y1 - y) / std::max(1, y1 - y0)));
    cv::rectangle(img, cv::Rect(x0, y0, bar_w + 1, y1 - y0 + 1), kTickInk);
    for (double t : nice_ticks(c.vmin, c.vmax, 5)) {
      const int y = int(std::lround(y1 - (t - c.vmin) / (c.vmax - c.vmin) * (y1 - y0)));
      cv::line(img, {x0 + bar_w, y}, {x0 + bar_w + 4, y}, kTickInk);
      put_text(img, number_text(t), {x0 + bar_w + 7, y + 4}, 0.4, kTickInk);
    }
  }
}

void check_common(const Eigen::MatrixXd& coords, const ScatterOptions& o) {
  if (o.width < 240 || o.height < 180)
    fail("viz::scatter: the image must be at least 240 x 180, got ", o.width, " x ", o.height);
  if (o.width > 8192 || o.height > 8192)
    fail("viz::scatter: the image must be at most 8192 x 8192, got ", o.width, " x ", o.height);
  if (coords.rows() == 0) fail("viz::scatter: no points");
  if (coords.cols() != 2 && coords.cols() != 3)
    fail("viz::scatter: coordinates must have 2 or 3 columns, got ", coords.cols());
  if (o.point_px < 1 || o.point_px > 20)
    fail("viz::scatter: point_px must be in [1, 20], got ", o.point_px);
  for (Eigen::Index r = 0; r < coords.rows(); ++r)
    for (Eigen::Index k = 0; k < coords.cols(); ++k)
      if (!std::isfinite(coords(r, k)))
        fail("viz::scatter: coordinate (row ", r, ", column ", k, ") is ", coords(r, k));
  if (!std::isfinite(o.azimuth_deg))
    fail("viz::scatter: azimuth_deg must be finite, got ", o.azimuth_deg);
  if (!(o.elevation_deg >= -90 && o.elevation_deg <= 90))
    fail("viz::scatter: elevation_deg must be in [-90, 90], got ", o.elevation_deg);
}

int key_width(const ScatterOptions& o, const Colouring& c) {
  if (c.kind == Colouring::kNone) return 16;
  int w = 90;
  if (c.kind == Colouring::kClasses)
    for (int k = 0; k < c.class_count; ++k) {
      const std::string name =
          o.class_names.empty() ? "class " + std::to_string(k) : o.class_names[size_t(k)];
      w = std::max(w, 46 + text_size(name, 0.45).width);
    }
  else
    w = std::max(w, 20 + text_size(o.value_label, 0.45).width);
  return std::min(w, o.width / 3);
}

// ---- 2D ----

cv::Mat scatter_2d(const Eigen::MatrixXd& xy, const ScatterOptions& o, const Colouring& c,
                   std::vector<cv::Point2f>* pixels) {
  cv::Mat img(o.height, o.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 62, bottom = 46, right = key_width(o, c) + 10;
  const cv::Rect area(left, kTop, o.width - left - right, o.height - kTop - bottom);
  // Data range with a margin, then widened on one axis so both have the same scale.
  double x0 = xy.col(0).minCoeff(), x1 = xy.col(0).maxCoeff();
  double y0 = xy.col(1).minCoeff(), y1 = xy.col(1).maxCoeff();
  double span = std::max({x1 - x0, y1 - y0, 1e-9});
  const double pad =
      0.04 * span + double(o.point_px + 1) * span / std::min(area.width, area.height);
  x0 -= pad, x1 += pad, y0 -= pad, y1 += pad;
  const double scale = std::min(area.width / (x1 - x0), area.height / (y1 - y0));  // px per unit
  const double cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  x0 = cx - area.width / scale / 2, x1 = cx + area.width / scale / 2;
  y0 = cy - area.height / scale / 2, y1 = cy + area.height / scale / 2;
  auto px = [&](double x) { return area.x + (x - x0) * scale; };
  auto py = [&](double y) { return area.y + area.height - (y - y0) * scale; };

  for (double t : nice_ticks(x0, x1, std::max(2, area.width / 90))) {
    const int X = int(std::lround(px(t)));
    cv::line(img, {X, area.y}, {X, area.y + area.height}, kGrid);
    cv::line(img, {X, area.y + area.height}, {X, area.y + area.height + 4}, kTickInk);
    put_text_centred(img, number_text(t), {double(X), area.y + area.height + 14.0}, 0.4, kTickInk);
  }
  for (double t : nice_ticks(y0, y1, std::max(2, area.height / 70))) {
    const int Y = int(std::lround(py(t)));
    cv::line(img, {area.x, Y}, {area.x + area.width, Y}, kGrid);
    cv::line(img, {area.x - 4, Y}, {area.x, Y}, kTickInk);
    const std::string s = number_text(t);
    put_text(img, s, {area.x - 7 - text_size(s, 0.4).width, Y + 4}, 0.4, kTickInk);
  }
  if (pixels) pixels->assign(size_t(xy.rows()), {});
  const int r = o.point_px;
  for (int k : c.order) {
    const cv::Point2d p(px(xy(k, 0)), py(xy(k, 1)));
    if (pixels) (*pixels)[size_t(k)] = cv::Point2f(float(p.x), float(p.y));
    // Sub-pixel centre (4 fractional bits) so the marker sits where the coordinate says.
    cv::circle(img, cv::Point(int(std::lround(p.x * 16)), int(std::lround(p.y * 16))), r * 16,
               c.colour[size_t(k)], cv::FILLED, cv::LINE_AA, 4);
  }
  cv::rectangle(img, area, kInk);
  put_text(img, o.title, {left, 24}, 0.6);
  put_text_centred(img, o.x_label, {area.x + area.width / 2.0, o.height - 12.0}, 0.5);
  put_text_vertical(img, o.y_label, {12, area.y + area.height / 2}, 0.5);
  draw_key(img, cv::Rect(area.x + area.width + 4, kTop, right - 4, area.height), o, c);
  return img;
}

// ---- 3D ----

// Orthographic camera: world point -> image pixel (x right, y down) and depth (towards the eye).
struct View {
  Eigen::Vector3d right, up, eye;  // eye: unit vector from the origin towards the viewer
  double scale = 1;                // pixels per world unit
  Eigen::Vector2d centre_px{0, 0}, centre_world{0, 0};
  Eigen::Vector2d pixel(const Eigen::Vector3d& p) const {
    return {centre_px.x() + scale * (right.dot(p) - centre_world.x()),
            centre_px.y() - scale * (up.dot(p) - centre_world.y())};
  }
  double depth(const Eigen::Vector3d& p) const { return eye.dot(p); }
};

struct GlBatch : FlatBatch {
  void vertex(const View& v, const Eigen::Vector3d& p, cv::Scalar bgr, double ss) {
    const Eigen::Vector2d q = v.pixel(p) * ss;
    xyz.insert(xyz.end(), {float(q.x()), float(q.y()), float(v.depth(p))});
    rgb.insert(rgb.end(),
               {uint8_t(std::clamp(bgr[2], 0.0, 255.0)), uint8_t(std::clamp(bgr[1], 0.0, 255.0)),
                uint8_t(std::clamp(bgr[0], 0.0, 255.0))});
  }
};

cv::Scalar mix(cv::Scalar a, cv::Scalar b, double t) {  // (1 - t) a + t b
  return a * (1 - t) + b * t;
}

cv::Mat scatter_3d(const Eigen::MatrixXd& xyz, const ScatterOptions& o, const Colouring& c,
                   std::vector<cv::Point2f>* pixels) {
  const int n = int(xyz.rows());
  // World: the data centred and scaled by its largest half extent, so the box is at most
  // [-1, 1] on each axis and the three axes share one scale.
  const Eigen::Vector3d lo = xyz.colwise().minCoeff().transpose();
  const Eigen::Vector3d hi = xyz.colwise().maxCoeff().transpose();
  const Eigen::Vector3d mid = (lo + hi) / 2;
  double half = ((hi - lo) / 2).maxCoeff();
  if (!(half > 0)) half = 1;
  Eigen::Vector3d box = ((hi - lo) / 2 / half).cwiseMax(0.15) * 1.08;  // half extents, world
  auto world = [&](const Eigen::Vector3d& data) -> Eigen::Vector3d { return (data - mid) / half; };
  auto data_of = [&](int axis, double w) { return mid[axis] + w * half; };

  const double az = o.azimuth_deg * M_PI / 180, el = o.elevation_deg * M_PI / 180;
  View v;
  v.eye = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
  v.right = {-std::sin(az), std::cos(az), 0};
  v.up = v.eye.cross(v.right);

  const int right_panel = key_width(o, c) + 10;
  const cv::Rect area(10, kTop, o.width - 10 - right_panel, o.height - kTop - 10);
  const int margin = 40;  // room for tick and axis labels around the box
  std::array<Eigen::Vector3d, 8> corners;
  for (int k = 0; k < 8; ++k)
    corners[size_t(k)] = {(k & 1 ? 1 : -1) * box.x(), (k & 2 ? 1 : -1) * box.y(),
                          (k & 4 ? 1 : -1) * box.z()};
  double u0 = 1e9, u1 = -1e9, w0 = 1e9, w1 = -1e9;
  for (const auto& p : corners) {
    u0 = std::min(u0, v.right.dot(p)), u1 = std::max(u1, v.right.dot(p));
    w0 = std::min(w0, v.up.dot(p)), w1 = std::max(w1, v.up.dot(p));
  }
  v.scale = std::max(1.0, std::min((area.width - 2.0 * margin) / std::max(u1 - u0, 1e-6),
                                   (area.height - 2.0 * margin) / std::max(w1 - w0, 1e-6)));
  v.centre_world = {(u0 + u1) / 2, (w0 + w1) / 2};
  v.centre_px = {area.x + area.width / 2.0, area.y + area.height / 2.0};

  // Back panes: on each axis the side facing away from the eye.
  Eigen::Vector3d back;
  for (int a = 0; a < 3; ++a) back[a] = v.eye[a] >= 0 ? -box[a] : box[a];
  // Supersampling: rendered at twice the size and reduced, for images up to 2048 x 2048.
  const double ss = o.width <= 2048 && o.height <= 2048 ? 2 : 1;
  const int W = int(o.width * ss), H = int(o.height * ss);
  GlBatch panes, lines, cubes;
  std::array<std::vector<double>, 3> ticks;  // world coordinates of each axis's ticks
  for (int a = 0; a < 3; ++a) {
    const auto t = nice_ticks(data_of(a, -box[a]), data_of(a, box[a]), 4);
    for (double d : t) ticks[size_t(a)].push_back((d - mid[a]) / half);
  }
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, e = (a + 2) % 3;  // the pane's two in-plane axes
    auto at = [&](double sb, double se) {
      Eigen::Vector3d p;
      p[a] = back[a], p[b] = sb, p[e] = se;
      return p;
    };
    const cv::Scalar pane_colour(242, 242, 242);
    for (const auto& corner : kQuad)
      panes.vertex(v, at(corner[0] * box[b], corner[1] * box[e]), pane_colour, ss);
    for (double t : ticks[size_t(b)]) {
      lines.vertex(v, at(t, -box[e]), kGrid, ss);
      lines.vertex(v, at(t, box[e]), kGrid, ss);
    }
    for (double t : ticks[size_t(e)]) {
      lines.vertex(v, at(-box[b], t), kGrid, ss);
      lines.vertex(v, at(box[b], t), kGrid, ss);
    }
  }
  // Axes: x and y along the front edges of the floor pane, z along the leftmost vertical edge.
  std::array<Eigen::Vector3d, 3> axis_from, axis_to;
  {
    const double front_x = -back.x(), front_y = -back.y(), floor = back.z();
    axis_from[0] = {-box.x(), front_y, floor}, axis_to[0] = {box.x(), front_y, floor};
    axis_from[1] = {front_x, -box.y(), floor}, axis_to[1] = {front_x, box.y(), floor};
    double best = 1e18;
    for (int sx : {-1, 1})
      for (int sy : {-1, 1}) {
        const Eigen::Vector3d p(sx * box.x(), sy * box.y(), -box.z());
        const double x = v.pixel(p).x() + 1e-6 * (sx + 2 * sy);  // ties: a fixed choice
        if (x < best) best = x, axis_from[2] = p, axis_to[2] = {p.x(), p.y(), box.z()};
      }
  }
  for (int a = 0; a < 3; ++a) {
    lines.vertex(v, axis_from[size_t(a)], kTickInk, ss);
    lines.vertex(v, axis_to[size_t(a)], kTickInk, ss);
  }

  // Cubes: under an orthographic view the same three faces of every cube face the eye.
  const double h = o.point_px / v.scale;  // cube half size, world units
  const Eigen::Vector3d light = (0.5 * v.right + 0.8 * v.up + 1.0 * v.eye).normalized();
  struct Face {
    Eigen::Vector3d normal, s, t;
    double shade;
  };
  std::vector<Face> faces;
  for (int a = 0; a < 3; ++a) {
    Eigen::Vector3d nrm = Eigen::Vector3d::Zero();
    nrm[a] = v.eye[a] >= 0 ? 1 : -1;
    if (std::abs(v.eye[a]) < 1e-9) continue;  // seen edge-on
    Eigen::Vector3d s = Eigen::Vector3d::Zero(), t = Eigen::Vector3d::Zero();
    s[(a + 1) % 3] = 1, t[(a + 2) % 3] = 1;
    faces.push_back({nrm, s, t, 0.55 + 0.45 * std::max(0.0, nrm.dot(light))});
  }
  double d0 = 1e18, d1 = -1e18;
  for (int k = 0; k < n; ++k) {
    const double d = v.depth(world(xyz.row(k).transpose()));
    d0 = std::min(d0, d), d1 = std::max(d1, d);
  }
  if (pixels) pixels->assign(size_t(n), {});
  const cv::Scalar white(255, 255, 255);
  for (int k : c.order) {
    const Eigen::Vector3d p = world(xyz.row(k).transpose());
    if (pixels) {
      const Eigen::Vector2d q = v.pixel(p);
      (*pixels)[size_t(k)] = cv::Point2f(float(q.x()), float(q.y()));
    }
    const double nearness = d1 > d0 ? (v.depth(p) - d0) / (d1 - d0) : 1;  // 1 = nearest
    const cv::Scalar base = mix(white, c.colour[size_t(k)], 0.5 + 0.5 * nearness);
    for (const Face& f : faces) {
      const Eigen::Vector3d q = p + h * f.normal;
      const cv::Scalar col = base * f.shade;
      for (const auto& corner : kQuad)
        cubes.vertex(v, q + h * (corner[0] * f.s + corner[1] * f.t), col, ss);
    }
  }

  // Panes behind everything in drawing order, then the cubes, then grid and axes (hidden where a
  // cube is in front).
  cv::Mat rgba = draw_flat_batches(W, H, panes, cubes, lines, float(ss));
  cv::Mat big, img;
  cv::cvtColor(rgba, big, cv::COLOR_RGBA2BGR);
  cv::resize(big, img, cv::Size(o.width, o.height), 0, 0, cv::INTER_AREA);

  // Ticks and labels, pointing away from the box centre on the image.
  const Eigen::Vector2d centre = v.pixel(Eigen::Vector3d::Zero());
  const std::array<std::string, 3> names = {o.x_label, o.y_label, o.z_label};
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d from = axis_from[size_t(a)], to = axis_to[size_t(a)];
    const Eigen::Vector2d mid_px = v.pixel((from + to) / 2);
    Eigen::Vector2d out = mid_px - centre;
    if (a == 2) out = {-1, 0};  // the z axis is the leftmost edge: labels to its left
    out = out.norm() > 1e-9 ? out.normalized() : Eigen::Vector2d(0, 1);
    // Extent of a text box along `out` from its centre.
    auto reach = [&](cv::Size sz) {
      return sz.width / 2.0 * std::abs(out.x()) + sz.height / 2.0 * std::abs(out.y());
    };
    double tick_reach = 0;
    for (double t : ticks[size_t(a)]) {
      Eigen::Vector3d p = from;
      p[a] = t;
      const Eigen::Vector2d q = v.pixel(p);
      const Eigen::Vector2d q2 = q + 5 * out;
      cv::line(img, {int(std::lround(q.x())), int(std::lround(q.y()))},
               {int(std::lround(q2.x())), int(std::lround(q2.y()))}, kTickInk, 1, cv::LINE_AA);
      const std::string s = number_text(data_of(a, t));
      const double r = reach(text_size(s, 0.36));
      tick_reach = std::max(tick_reach, 2 * r);
      const Eigen::Vector2d l = q + (9 + r) * out;
      put_text_centred(img, s, {l.x(), l.y()}, 0.36, kTickInk);
    }
    cv::Size label_size = text_size(names[size_t(a)], 0.5);
    if (a == 2) std::swap(label_size.width, label_size.height);
    const Eigen::Vector2d l = mid_px + (14 + tick_reach + reach(label_size)) * out;
    if (a == 2)
      put_text_vertical(img, names[size_t(a)], {int(std::lround(l.x())), int(std::lround(l.y()))},
                        0.5);
    else
      put_text_centred(img, names[size_t(a)], {l.x(), l.y()}, 0.5);
  }
  put_text(img, o.title, {10, 24}, 0.6);
  draw_key(img, cv::Rect(area.x + area.width + 4, kTop, right_panel - 4, area.height), o, c);
  return img;
}

}  // namespace

const std::vector<cv::Scalar>& scatter_palette() {
  static const std::vector<cv::Scalar> p = {
      {180, 119, 31}, {14, 127, 255},  {44, 160, 44},   {40, 39, 214},  {189, 103, 148},
      {75, 86, 140},  {194, 119, 227}, {127, 127, 127}, {34, 189, 188}, {207, 190, 23}};
  return p;
}

cv::Scalar viridis(double t) {
  static const cv::Mat lut = [] {
    cv::Mat ramp(1, 256, CV_8U), out;
    for (int k = 0; k < 256; ++k) ramp.at<uint8_t>(0, k) = uint8_t(k);
    cv::applyColorMap(ramp, out, cv::COLORMAP_VIRIDIS);
    return out;
  }();
  const int k = int(std::lround(std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * 255));
  const cv::Vec3b c = lut.at<cv::Vec3b>(0, k);
  return cv::Scalar(c[0], c[1], c[2]);
}

cv::Mat scatter(const Eigen::MatrixXd& coords, const ScatterOptions& o,
                std::vector<cv::Point2f>* pixels) {
  check_common(coords, o);
  const Colouring c = colouring(o, int(coords.rows()));
  return coords.cols() == 2 ? scatter_2d(coords, o, c, pixels) : scatter_3d(coords, o, c, pixels);
}

}  // namespace xg::viz
