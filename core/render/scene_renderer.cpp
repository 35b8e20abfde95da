#include "core/render/scene_renderer.h"

#include "core/render/gl_functions.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "core/common/error.h"
#include "core/objects/random.h"
#include "core/render/gl_context.h"
#include "core/render/render_api.h"

namespace xg::gl_impl {

namespace {

// Triangles of all items plus the table, flattened for glDrawArrays, with a shaded colour, a
// label colour and a surface colour (item index and shade) per vertex.
struct Batch {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<cv::Vec3b> shaded;    // RGB order for GL
  std::vector<cv::Vec3b> label;     // R = label low byte, G = high byte, B = 255 for objects
  std::vector<cv::Vec3b> surface;   // R, G = surface index + 1 (0: nothing drawn), B = shade * 255
  std::vector<Material> materials;  // per surface: 0 the table, k the item k - 1
  std::vector<cv::Vec3b> colours;   // per surface, BGR
  bool patterned = false;           // some surface has a pattern or depth dropout
};

void add_triangles(Batch& b, const TriangleSoup& mesh, cv::Vec3b bgr, uint16_t label,
                   const Material& material, const Lighting& light_model) {
  const Eigen::Vector3d light = light_model.direction.normalized();
  const int index = int(b.materials.size()) + 1;
  b.materials.push_back(material);
  b.colours.push_back(bgr);
  if (material.pattern != Pattern::Flat || material.depth_dropout > 0) b.patterned = true;
  for (size_t t = 0; t + 2 < mesh.vertices.size(); t += 3) {
    const auto& a = mesh.vertices[t];
    const auto& p = mesh.vertices[t + 1];
    const auto& q = mesh.vertices[t + 2];
    Eigen::Vector3d n = (p - a).cross(q - a);
    double len = n.norm();
    double lit = len > 0 ? std::abs(n.dot(light)) / len : 1.0;
    double f = light_model.ambient + light_model.diffuse * lit;
    cv::Vec3b rgb(uint8_t(std::min(255.0, bgr[2] * f)), uint8_t(std::min(255.0, bgr[1] * f)),
                  uint8_t(std::min(255.0, bgr[0] * f)));
    cv::Vec3b id(uint8_t(label & 0xff), uint8_t(label >> 8), label ? 255 : 0);
    cv::Vec3b surf(uint8_t(index & 0xff), uint8_t(index >> 8),
                   uint8_t(std::clamp(f * 127.5, 0.0, 255.0)));  // shade up to 2
    for (const auto* v : {&a, &p, &q}) {
      b.vertices.push_back(v->cast<float>());
      b.shaded.push_back(rgb);
      b.label.push_back(id);
      b.surface.push_back(surf);
    }
  }
}

void add_table(Batch& b, double half, cv::Vec3b bgr, const Material& material,
               const Lighting& light) {
  TriangleSoup quad;
  Eigen::Vector3d c[4] = {{-half, -half, 0}, {half, -half, 0}, {half, half, 0}, {-half, half, 0}};
  quad.vertices = {c[0], c[1], c[2], c[0], c[2], c[3]};
  add_triangles(b, quad, bgr, 0, material, light);
}

Batch make_batch(const std::vector<RenderItem>& items, double table_half, cv::Vec3b table,
                 const Material& table_material, const Lighting& light) {
  if (items.size() > 60000) fail("render: ", items.size(), " items, at most 60000");
  Batch b;
  add_table(b, table_half, table, table_material, light);
  for (const RenderItem& item : items) {
    for (const auto& v : item.mesh.vertices)
      if (!v.allFinite()) fail("render: object ", item.label, " has a non-finite vertex");
    add_triangles(b, item.mesh, item.colour, item.label, item.material, light);
  }
  return b;
}

// Draws the batch twice (shaded colour, then label colour), and a third time with the surface
// colours when `surface` is given, with depth testing; returns RGB, label RGB, surface RGB and
// the depth buffer, rows bottom-up as GL gives them.
void draw(const Batch& b, int w, int h, std::vector<uint8_t>& rgb, std::vector<uint8_t>& ids,
          std::vector<float>& depth, std::vector<uint8_t>* surface = nullptr) {
  OffscreenContext::acquire(w, h);
  glViewport(0, 0, w, h);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
  glDisable(GL_LIGHTING);
  glDisable(GL_STENCIL_TEST);
  glDisable(GL_COLOR_LOGIC_OP);
  glShadeModel(GL_FLAT);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);
  glVertexPointer(3, GL_FLOAT, sizeof(Eigen::Vector3f), b.vertices.data());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  rgb.resize(size_t(w) * h * 4);
  ids.resize(size_t(w) * h * 4);
  depth.resize(size_t(w) * h);
  if (surface) surface->resize(size_t(w) * h * 4);
  const int passes = surface ? 3 : 2;
  for (int pass = 0; pass < passes; ++pass) {
    glClearColor(0, 0, 0, 0);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    const cv::Vec3b* colours = pass == 0   ? b.shaded.data()
                               : pass == 1 ? b.label.data()
                                           : b.surface.data();
    glColorPointer(3, GL_UNSIGNED_BYTE, 3, colours);
    glDrawArrays(GL_TRIANGLES, 0, GLsizei(b.vertices.size()));
    uint8_t* out = pass == 0 ? rgb.data() : pass == 1 ? ids.data() : surface->data();
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, out);
    if (pass == 1) glReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, depth.data());
  }
  glDisableClientState(GL_COLOR_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
  if (GLenum err = glGetError(); err != GL_NO_ERROR) fail("render: OpenGL error ", err);
}

// ---- Procedural patterns ----

uint64_t hash4(int64_t x, int64_t y, int64_t z, uint64_t seed) {
  uint64_t h = mix64(seed ^ (uint64_t(x) * 0x9E3779B97F4A7C15ULL));
  h = mix64(h ^ (uint64_t(y) * 0xC2B2AE3D27D4EB4FULL));
  return mix64(h ^ (uint64_t(z) * 0x165667B19E3779F9ULL));
}

double lattice(int64_t x, int64_t y, int64_t z, uint64_t seed) {
  return double(hash4(x, y, z, seed) >> 11) * 0x1.0p-53;
}

// Trilinear value noise in [0, 1] with smoothstep weights.
double value_noise(const Eigen::Vector3d& p, uint64_t seed) {
  const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const int64_t x = int64_t(fx), y = int64_t(fy), z = int64_t(fz);
  auto s = [](double t) { return t * t * (3 - 2 * t); };
  const double tx = s(p.x() - fx), ty = s(p.y() - fy), tz = s(p.z() - fz);
  double c[2];
  for (int k = 0; k < 2; ++k) {
    const double a = lattice(x, y, z + k, seed) * (1 - tx) + lattice(x + 1, y, z + k, seed) * tx;
    const double b =
        lattice(x, y + 1, z + k, seed) * (1 - tx) + lattice(x + 1, y + 1, z + k, seed) * tx;
    c[k] = a * (1 - ty) + b * ty;
  }
  return c[0] * (1 - tz) + c[1] * tz;
}

// Four octaves of value noise, in [0, 1].
double fbm(const Eigen::Vector3d& p, uint64_t seed) {
  double sum = 0, amp = 0.5, norm = 0, f = 1;
  for (int k = 0; k < 4; ++k) {
    sum += amp * value_noise(p * f, seed + uint64_t(k));
    norm += amp;
    amp *= 0.5;
    f *= 2.03;
  }
  return sum / norm;
}

// The pattern value in [0, 1] at world point p.
double pattern_value(const Material& m, const Eigen::Vector3d& p) {
  const double s = std::max(m.scale_m, 1e-4);
  const Eigen::Vector3d d(std::cos(m.angle_rad), std::sin(m.angle_rad), 0);
  const Eigen::Vector3d e(-d.y(), d.x(), 0);
  const uint64_t seed = mix64(m.seed);
  switch (m.pattern) {
    case Pattern::Flat:
      return 0;
    case Pattern::Noise:
      return fbm(p / s, seed);
    case Pattern::Wood: {  // rings about a line along d through the origin, seen end-on
      const Eigen::Vector3d q = p - p.dot(d) * d;
      const double r = q.norm() / s + 1.5 * fbm(p / (3 * s), seed);
      const double ring = r - std::floor(r);
      return 0.6 * std::pow(ring, 3) +
             0.4 * fbm(Eigen::Vector3d(p.dot(d) / (8 * s), p.dot(e) / (0.3 * s), p.z() / s),
                       seed + 7);
    }
    case Pattern::Laminate: {  // planks 4 s wide across e, each with its own shade
      const double across = p.dot(e) / (4 * s);
      const int64_t plank = int64_t(std::floor(across));
      const double along = p.dot(d) / (40 * s) + lattice(plank, 0, 0, seed);
      const int64_t piece = int64_t(std::floor(along));
      const double shade = lattice(plank, piece, 1, seed);
      const double streak =
          fbm(Eigen::Vector3d(p.dot(d) / (6 * s), p.dot(e) / (0.15 * s), 0), seed + 3);
      const double seam = std::min(across - std::floor(across), along - std::floor(along));
      return std::clamp(0.5 * shade + 0.5 * streak - (seam < 0.02 ? 0.4 : 0.0), 0.0, 1.0);
    }
    case Pattern::Cloth: {
      const double a = std::sin(2 * M_PI * p.dot(d) / s), b = std::sin(2 * M_PI * p.dot(e) / s);
      const double weave = 0.5 + 0.5 * ((a > 0) == (b > 0) ? std::abs(a) : -std::abs(b));
      return std::clamp(0.6 * weave + 0.4 * fbm(p / (4 * s), seed), 0.0, 1.0);
    }
    case Pattern::Stripes: {
      const double t = p.dot(d) / s + 0.3 * fbm(p / (5 * s), seed);
      return t - std::floor(t) < 0.5 ? 0.0 : 1.0;
    }
  }
  return 0;
}

// Recolours every drawn pixel by its surface's albedo at its world point times its shade.
// `surface` is GL's surface pass (rows bottom-up); `world(u, v)` gives the world point of image
// pixel (u, v) (v top-down). Returns per pixel the surface index (0: nothing drawn).
template <class World>
cv::Mat apply_materials(const Batch& b, const std::vector<uint8_t>& surface, int w, int h,
                        cv::Mat& bgr, World world) {
  cv::Mat index(h, w, CV_16U, cv::Scalar(0));
  for (int r = 0; r < h; ++r) {
    const int v = h - 1 - r;
    for (int u = 0; u < w; ++u) {
      const size_t k = (size_t(r) * w + u) * 4;
      const int id = surface[k] | (surface[k + 1] << 8);
      index.at<uint16_t>(v, u) = uint16_t(id);
      if (id == 0 || size_t(id) > b.materials.size()) continue;
      const Material& m = b.materials[size_t(id - 1)];
      const cv::Vec3b c = b.colours[size_t(id - 1)];
      const double shade = surface[k + 2] / 127.5;
      double t = 0;
      if (m.pattern != Pattern::Flat)
        t = std::clamp(m.contrast, 0.0, 1.0) * pattern_value(m, world(u, v));
      cv::Vec3b& out = bgr.at<cv::Vec3b>(v, u);
      for (int ch = 0; ch < 3; ++ch)
        out[ch] = uint8_t(std::clamp((c[ch] * (1 - t) + m.colour2[ch] * t) * shade, 0.0, 255.0));
    }
  }
  return index;
}

void apply_response(cv::Mat& bgr, const ColourResponse& r) {
  if (!r.enabled) return;
  std::mt19937_64 rng(mix64(r.seed ^ 0x51ed270b27b1f3a1ULL));
  auto gaussian = [&] {
    const double u1 = std::max(double(rng() >> 11) * 0x1.0p-53, 1e-300);
    const double u2 = double(rng() >> 11) * 0x1.0p-53;
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
  };
  const double inv_gamma = 1 / std::max(r.gamma, 0.05);
  for (int v = 0; v < bgr.rows; ++v)
    for (int u = 0; u < bgr.cols; ++u) {
      cv::Vec3b& px = bgr.at<cv::Vec3b>(v, u);
      for (int c = 0; c < 3; ++c) {
        const double x = std::clamp(r.exposure * r.gains[c] * px[c] / 255.0, 0.0, 1.0);
        double y = 255 * std::pow(x, inv_gamma);
        if (r.noise_sigma > 0) y += r.noise_sigma * gaussian();
        px[c] = uint8_t(std::clamp(std::lround(y), 0L, 255L));
      }
    }
}

// GL's RGBA rows (bottom-up) as an 8-bit BGR image (top-down).
cv::Mat read_bgr(const std::vector<uint8_t>& rgba, int w, int h) {
  cv::Mat out(h, w, CV_8UC3);
  for (int r = 0; r < h; ++r)
    for (int u = 0; u < w; ++u) {
      size_t k = (size_t(r) * w + u) * 4;
      out.at<cv::Vec3b>(h - 1 - r, u) = {rgba[k + 2], rgba[k + 1], rgba[k]};
    }
  return out;
}

double items_top(const std::vector<RenderItem>& items) {
  double top = 0;
  for (const auto& it : items)
    for (const auto& v : it.mesh.vertices) top = std::max(top, v.z());
  return top;
}

// The sensor model of DepthNoise on a clean depth image. The base model (edges, dropout,
// Gaussian noise) draws from one generator in a fixed order; the real-sensor terms draw from
// their own, so turning them on leaves the base draws as they were.
void add_depth_noise(RgbdFrame& f, const Batch& b, const cv::Mat& surface_index,
                     const CameraRenderOptions& o) {
  const auto& K = o.intrinsics;
  const DepthNoise& n = o.noise;
  std::mt19937_64 rng(o.seed ^ 0x9e3779b97f4a7c15ULL);
  std::mt19937_64 extra(mix64(o.seed ^ 0x2f0c6b1a9d3e4c57ULL));
  auto unit = [](std::mt19937_64& g) { return double(g() >> 11) * (1.0 / 9007199254740992.0); };
  auto uniform = [&] { return unit(rng); };
  auto gaussian = [&] {  // Box-Muller from the raw generator: identical on every platform
    double u1 = std::max(uniform(), 1e-300), u2 = uniform();
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
  };
  cv::Mat clean = f.depth.clone();
  // One-sided shadows: a pixel is hidden from the projector (at baseline_m along camera x) when a
  // pixel on the projector's side maps to the same or a smaller projector column.
  if (n.baseline_m != 0) {
    const double fb = K.fx * n.baseline_m;
    for (int v = 0; v < K.height; ++v) {
      float* row = clean.ptr<float>(v);
      std::vector<uint8_t> shadow(size_t(K.width), 0);
      double best = std::numeric_limits<double>::infinity();
      for (int k = 0; k < K.width; ++k) {
        const int u = fb > 0 ? K.width - 1 - k : k;  // walk away from the projector
        if (row[u] <= 0) continue;
        const double xp = fb > 0 ? u - fb / row[u] : -(u - fb / row[u]);
        if (xp >= best - 1e-9) shadow[size_t(u)] = 1;
        best = std::min(best, xp);
      }
      for (int u = 0; u < K.width; ++u)
        if (shadow[size_t(u)]) row[u] = 0;
    }
  }
  // Holes on dark and on shiny or transparent surfaces.
  if (n.dark_dropout > 0 || b.patterned) {
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u) {
        float& z = clean.at<float>(v, u);
        if (z <= 0) continue;
        if (n.dark_dropout > 0) {
          const cv::Vec3b c = f.rgb.at<cv::Vec3b>(v, u);
          const double lum = (0.114 * c[0] + 0.587 * c[1] + 0.299 * c[2]) / 255;
          // Graded: the darker, the likelier lost, at most dark_dropout (capped at 0.9, so
          // even a black scene keeps some depth).
          const double p = std::min(0.9, n.dark_dropout) * (1 - lum / n.dark_threshold);
          if (lum < n.dark_threshold && unit(extra) < p) z = 0;
        }
        if (!surface_index.empty()) {
          const int id = surface_index.at<uint16_t>(v, u);
          if (id <= 0 || size_t(id) > b.materials.size()) continue;
          const Material& m = b.materials[size_t(id - 1)];
          if (m.depth_dropout <= 0) continue;
          const Eigen::Vector3d c((u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z);
          const Eigen::Vector3d w = o.world_from_camera * c;
          if (value_noise(w / 0.01, mix64(m.seed + 11)) < m.depth_dropout) z = 0;
        }
      }
  }
  const cv::Mat reference = clean.clone();
  const int e = n.edge_width_px;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      float z = reference.at<float>(v, u);
      if (z <= 0) {
        f.depth.at<float>(v, u) = 0;
        continue;
      }
      bool edge = false;
      float other = 0;  // the far or near side of a jump, for a flying pixel
      for (int dv = -e; dv <= e && !edge; ++dv)
        for (int du = -e; du <= e && !edge; ++du) {
          int uu = u + du, vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= K.width || vv >= K.height) continue;
          float zz = reference.at<float>(vv, uu);
          edge = zz <= 0 || std::abs(zz - z) > n.edge_jump_m;
          if (edge) other = zz;
        }
      double g = gaussian(), drop = uniform();
      if (edge && other > 0 && n.flying_pixels > 0 && unit(extra) < n.flying_pixels) {
        const double t = unit(extra);
        f.depth.at<float>(v, u) = float(z + t * (other - z));
        continue;
      }
      if (edge || drop < n.dropout) {
        f.depth.at<float>(v, u) = 0;
        continue;
      }
      double sigma = n.sigma_base_m + n.sigma_quad_per_m * (z - 0.4) * (z - 0.4);
      double noisy = std::max(0.01, z + sigma * g);
      if (n.inverse_depth_step_per_m > 0) {
        const double s = n.inverse_depth_step_per_m;
        noisy = 1 / (std::max(1.0, std::round(1 / noisy / s)) * s);
      }
      f.depth.at<float>(v, u) = float(noisy);
    }
}

}  // namespace

Scene render_top_down(const std::vector<RenderItem>& items, const TopDownOptions& o) {
  if (o.rows <= 0 || o.cols <= 0 || o.rows > 4096 || o.cols > 4096)
    fail("render_top_down: bad size ", o.cols, " x ", o.rows);
  if (!(o.m_per_px > 0)) fail("render_top_down: resolution must be > 0, got ", o.m_per_px);
  const double half_w = o.cols * o.m_per_px / 2, half_h = o.rows * o.m_per_px / 2;
  Batch b = make_batch(items, std::max(half_w, half_h) * 1.5 + 0.01, o.table_colour,
                       o.table_material, o.light);
  const double top = items_top(items) + 0.01, bottom = -0.01;
  OffscreenContext::acquire(o.cols, o.rows);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  // Camera looks down -z from above: eye z = top - world z... so near = 0 at z = top.
  glOrtho(o.centre_xy.x() - half_w, o.centre_xy.x() + half_w, o.centre_xy.y() - half_h,
          o.centre_xy.y() + half_h, 0, top - bottom);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glTranslated(0, 0, -top);
  std::vector<uint8_t> rgb, ids, surface;
  std::vector<float> depth;
  draw(b, o.cols, o.rows, rgb, ids, depth, b.patterned ? &surface : nullptr);

  Scene s;
  s.m_per_px = o.m_per_px;
  s.rgb = read_bgr(rgb, o.cols, o.rows);
  s.height.create(o.rows, o.cols, CV_32F);
  s.valid = cv::Mat(o.rows, o.cols, CV_8U, cv::Scalar(255));
  s.objects = cv::Mat(o.rows, o.cols, CV_16U, cv::Scalar(0));
  for (int r = 0; r < o.rows; ++r) {
    int v = o.rows - 1 - r;
    for (int u = 0; u < o.cols; ++u) {
      size_t k = size_t(r) * o.cols + u;
      double z = top - double(depth[k]) * (top - bottom);
      s.height.at<float>(v, u) = float(std::max(0.0, z));
      if (ids[k * 4 + 2] == 255)
        s.objects.at<uint16_t>(v, u) = uint16_t(ids[k * 4] | (ids[k * 4 + 1] << 8));
    }
  }
  // Table pixels read as exactly 0 (the depth buffer's quantisation is about 1e-7 of the range).
  for (int v = 0; v < o.rows; ++v)
    for (int u = 0; u < o.cols; ++u)
      if (!s.objects.at<uint16_t>(v, u)) s.height.at<float>(v, u) = 0;
  if (b.patterned)
    apply_materials(b, surface, o.cols, o.rows, s.rgb, [&](int u, int v) {
      return Eigen::Vector3d(o.centre_xy.x() - half_w + (u + 0.5) * o.m_per_px,
                             o.centre_xy.y() + half_h - (v + 0.5) * o.m_per_px,
                             s.height.at<float>(v, u));
    });
  apply_response(s.rgb, o.response);
  s.source = "synthetic";
  return s;
}

RgbdFrame render_camera(const std::vector<RenderItem>& items, const CameraRenderOptions& o) {
  o.intrinsics.validate("render_camera");
  const auto& K = o.intrinsics;
  Batch b = make_batch(items, o.table_half_extent_m, o.table_colour, o.table_material, o.light);
  const double near = 0.05, far = 10.0;
  OffscreenContext::acquire(K.width, K.height);
  // Pinhole projection in GL terms: camera frame x right, y down, z forward; GL eye looks down
  // -z with y up, so flip y and z.
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  const double l = -(K.cx + 0.5) * near / K.fx, r = (K.width - K.cx - 0.5) * near / K.fx;
  const double t = (K.cy + 0.5) * near / K.fy, btm = -(K.height - K.cy - 0.5) * near / K.fy;
  glFrustum(l, r, btm, t, near, far);
  glMatrixMode(GL_MODELVIEW);
  Eigen::Matrix4d flip = Eigen::Matrix4d::Identity();
  flip(1, 1) = -1;
  flip(2, 2) = -1;
  Eigen::Matrix4d view = flip * o.world_from_camera.inverse().matrix();
  glLoadMatrixd(view.data());  // Eigen is column-major, as GL expects
  std::vector<uint8_t> rgb, ids, surface;
  std::vector<float> depth;
  draw(b, K.width, K.height, rgb, ids, depth, b.patterned ? &surface : nullptr);

  RgbdFrame f;
  f.intrinsics = K;
  f.world_from_camera = o.world_from_camera;
  f.has_pose = true;
  f.rgb = read_bgr(rgb, K.width, K.height);
  f.depth = cv::Mat(K.height, K.width, CV_32F, cv::Scalar(0));
  for (int rr = 0; rr < K.height; ++rr) {
    int v = K.height - 1 - rr;
    for (int u = 0; u < K.width; ++u) {
      size_t k = size_t(rr) * K.width + u;
      double d = depth[k];
      if (d < 1.0) f.depth.at<float>(v, u) = float(near * far / (far - d * (far - near)));
    }
  }
  cv::Mat surface_index;
  if (b.patterned)
    surface_index = apply_materials(b, surface, K.width, K.height, f.rgb, [&](int u, int v) {
      const double z = f.depth.at<float>(v, u);
      const Eigen::Vector3d c((u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z);
      return Eigen::Vector3d(o.world_from_camera * c);
    });
  if (o.noise.enabled) add_depth_noise(f, b, surface_index, o);
  apply_response(f.rgb, o.response);
  if (o.rgb_shift_px != cv::Point(0, 0)) {  // colour/depth misregistration
    cv::Mat shifted;
    const int dx = o.rgb_shift_px.x, dy = o.rgb_shift_px.y;
    cv::Mat pad;
    const int mx = std::abs(dx), my = std::abs(dy);
    cv::copyMakeBorder(f.rgb, pad, my, my, mx, mx, cv::BORDER_REPLICATE);
    pad(cv::Rect(mx - dx, my - dy, K.width, K.height)).copyTo(shifted);
    f.rgb = shifted;
  }
  return f;
}

}  // namespace xg::gl_impl
