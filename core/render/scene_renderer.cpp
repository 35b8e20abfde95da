#include "core/render/scene_renderer.h"

#include "core/render/gl_functions.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/common/error.h"
#include "core/render/gl_context.h"
#include "core/render/render_api.h"

namespace xg::gl_impl {

namespace {

// Triangles of all items plus the table, flattened for glDrawArrays, with a shaded colour and a
// label colour per vertex.
struct Batch {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<cv::Vec3b> shaded;  // RGB order for GL
  std::vector<cv::Vec3b> label;   // R = label low byte, G = high byte, B = 255 for objects
};

void add_triangles(Batch& b, const TriangleSoup& mesh, cv::Vec3b bgr, uint16_t label) {
  const Eigen::Vector3d light = Eigen::Vector3d(0.3, -0.4, 1.0).normalized();
  for (size_t t = 0; t + 2 < mesh.vertices.size(); t += 3) {
    const auto& a = mesh.vertices[t];
    const auto& p = mesh.vertices[t + 1];
    const auto& q = mesh.vertices[t + 2];
    Eigen::Vector3d n = (p - a).cross(q - a);
    double len = n.norm();
    double lit = len > 0 ? std::abs(n.dot(light)) / len : 1.0;
    double f = 0.4 + 0.6 * lit;
    cv::Vec3b rgb(uint8_t(std::min(255.0, bgr[2] * f)), uint8_t(std::min(255.0, bgr[1] * f)),
                  uint8_t(std::min(255.0, bgr[0] * f)));
    cv::Vec3b id(uint8_t(label & 0xff), uint8_t(label >> 8), label ? 255 : 0);
    for (const auto* v : {&a, &p, &q}) {
      b.vertices.push_back(v->cast<float>());
      b.shaded.push_back(rgb);
      b.label.push_back(id);
    }
  }
}

void add_table(Batch& b, double half, cv::Vec3b bgr) {
  TriangleSoup quad;
  Eigen::Vector3d c[4] = {{-half, -half, 0}, {half, -half, 0}, {half, half, 0}, {-half, half, 0}};
  quad.vertices = {c[0], c[1], c[2], c[0], c[2], c[3]};
  add_triangles(b, quad, bgr, 0);
}

Batch make_batch(const std::vector<RenderItem>& items, double table_half, cv::Vec3b table) {
  Batch b;
  add_table(b, table_half, table);
  for (const RenderItem& item : items) {
    for (const auto& v : item.mesh.vertices)
      if (!v.allFinite()) fail("render: object ", item.label, " has a non-finite vertex");
    add_triangles(b, item.mesh, item.colour, item.label);
  }
  return b;
}

// Draws the batch twice (shaded colour, then label colour) with depth testing; returns
// RGB, label RGB and the depth buffer, rows bottom-up as GL gives them.
void draw(const Batch& b, int w, int h, std::vector<uint8_t>& rgb, std::vector<uint8_t>& ids,
          std::vector<float>& depth) {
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
  for (int pass = 0; pass < 2; ++pass) {
    glClearColor(0, 0, 0, 0);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glColorPointer(3, GL_UNSIGNED_BYTE, 3, pass == 0 ? b.shaded.data() : b.label.data());
    glDrawArrays(GL_TRIANGLES, 0, GLsizei(b.vertices.size()));
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, pass == 0 ? rgb.data() : ids.data());
  }
  glReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, depth.data());
  glDisableClientState(GL_COLOR_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
  if (GLenum err = glGetError(); err != GL_NO_ERROR) fail("render: OpenGL error ", err);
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

}  // namespace

Scene render_top_down(const std::vector<RenderItem>& items, const TopDownOptions& o) {
  if (o.rows <= 0 || o.cols <= 0 || o.rows > 4096 || o.cols > 4096)
    fail("render_top_down: bad size ", o.cols, " x ", o.rows);
  if (!(o.m_per_px > 0)) fail("render_top_down: resolution must be > 0, got ", o.m_per_px);
  const double half_w = o.cols * o.m_per_px / 2, half_h = o.rows * o.m_per_px / 2;
  Batch b = make_batch(items, std::max(half_w, half_h) * 1.5 + 0.01, o.table_colour);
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
  std::vector<uint8_t> rgb, ids;
  std::vector<float> depth;
  draw(b, o.cols, o.rows, rgb, ids, depth);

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
  s.source = "synthetic";
  return s;
}

RgbdFrame render_camera(const std::vector<RenderItem>& items, const CameraRenderOptions& o) {
  o.intrinsics.validate("render_camera");
  const auto& K = o.intrinsics;
  Batch b = make_batch(items, o.table_half_extent_m, o.table_colour);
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
  std::vector<uint8_t> rgb, ids;
  std::vector<float> depth;
  draw(b, K.width, K.height, rgb, ids, depth);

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
  if (o.noise.enabled) {
    std::mt19937_64 rng(o.seed ^ 0x9e3779b97f4a7c15ULL);
    auto uniform = [&] { return double(rng() >> 11) * (1.0 / 9007199254740992.0); };
    auto gaussian = [&] {  // Box-Muller from the raw generator: identical on every platform
      double u1 = std::max(uniform(), 1e-300), u2 = uniform();
      return std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
    };
    cv::Mat clean = f.depth.clone();
    const int e = o.noise.edge_width_px;
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u) {
        float z = clean.at<float>(v, u);
        if (z <= 0) continue;
        bool edge = false;
        for (int dv = -e; dv <= e && !edge; ++dv)
          for (int du = -e; du <= e && !edge; ++du) {
            int uu = u + du, vv = v + dv;
            if (uu < 0 || vv < 0 || uu >= K.width || vv >= K.height) continue;
            float zz = clean.at<float>(vv, uu);
            edge = zz <= 0 || std::abs(zz - z) > o.noise.edge_jump_m;
          }
        double g = gaussian(), drop = uniform();
        if (edge || drop < o.noise.dropout) {
          f.depth.at<float>(v, u) = 0;
          continue;
        }
        double sigma = o.noise.sigma_base_m + o.noise.sigma_quad_per_m * (z - 0.4) * (z - 0.4);
        f.depth.at<float>(v, u) = float(std::max(0.01, z + sigma * g));
      }
  }
  return f;
}

}  // namespace xg::gl_impl
