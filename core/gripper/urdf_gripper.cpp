#include "core/gripper/urdf_gripper.h"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>
#include <set>

#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/gripper/check.h"
#include "core/gripper/mesh.h"
#include "core/gripper/spec.h"
#include "core/io/atomic_file.h"
#include "core/render/slab_renderer.h"

namespace fs = std::filesystem;

namespace xg {

struct UrdfGripper::Impl {
  urdf::ModelInterfaceSharedPtr model;
  // Finger geometry per link, in the link frame (metres), 3 vertices per triangle.
  std::map<std::string, std::vector<Eigen::Vector3d>> finger_geometry;
  Eigen::Matrix3d view;  // rows: x axis, y axis, approach (base frame -> view frame)
  Eigen::Vector3d centre;

  std::map<std::string, Eigen::Isometry3d> link_poses(const std::map<std::string, double>& q) const;
};

namespace {

Eigen::Isometry3d to_eigen(const urdf::Pose& p) {
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return t;
}

std::string where(const UrdfSidecar& s) {
  return "urdf gripper '" + (s.origin.empty() ? s.urdf_path : s.origin) + "': ";
}

// Collects urdfdom's console messages during a parse so they can go into our error message
// instead of stderr.
class ParseLog : public console_bridge::OutputHandler {
 public:
  ParseLog() { console_bridge::useOutputHandler(this); }
  ~ParseLog() override { console_bridge::restorePreviousOutputHandler(); }
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR)
      errors += (errors.empty() ? "" : "; ") + text;
  }
  std::string errors;
};

fs::path resolve_mesh(const std::string& filename, const fs::path& urdf_dir) {
  std::string name = filename;
  if (name.rfind("file://", 0) == 0) name = name.substr(7);
  if (name.rfind("package://", 0) == 0) {
    std::string rest = name.substr(10);
    size_t slash = rest.find('/');
    std::string inner = slash == std::string::npos ? rest : rest.substr(slash + 1);
    for (fs::path base = urdf_dir; !base.empty(); base = base.parent_path()) {
      if (fs::exists(base / inner)) return base / inner;
      if (base == base.parent_path()) break;
    }
    return urdf_dir / inner;
  }
  fs::path p(name);
  return p.is_absolute() ? p : urdf_dir / p;
}

void add_box(const Eigen::Vector3d& half, std::vector<Eigen::Vector3d>& out) {
  // 6 faces x 2 triangles.
  static const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                                  {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  auto corner = [&](int k) {
    return Eigen::Vector3d((k & 4 ? 1 : -1) * half.x(), (k & 2 ? 1 : -1) * half.y(),
                           (k & 1 ? 1 : -1) * half.z());
  };
  for (const auto& f : faces)
    for (int t : {0, 2}) {
      out.push_back(corner(f[0]));
      out.push_back(corner(f[t == 0 ? 1 : 2]));
      out.push_back(corner(f[t == 0 ? 2 : 3]));
    }
}

void add_cylinder(double r, double len, std::vector<Eigen::Vector3d>& out) {
  const int n = 32;
  for (int i = 0; i < n; ++i) {
    double a0 = 2 * std::numbers::pi * i / n, a1 = 2 * std::numbers::pi * (i + 1) / n;
    Eigen::Vector3d p0(r * std::cos(a0), r * std::sin(a0), 0),
        p1(r * std::cos(a1), r * std::sin(a1), 0);
    Eigen::Vector3d lo(0, 0, -len / 2), hi(0, 0, len / 2);
    out.insert(out.end(), {p0 + lo, p1 + lo, p1 + hi, p0 + lo, p1 + hi, p0 + hi});
    out.insert(out.end(), {lo, p1 + lo, p0 + lo, hi, p0 + hi, p1 + hi});
  }
}

void add_sphere(double r, std::vector<Eigen::Vector3d>& out) {
  const int lat = 12, lon = 24;
  auto pt = [&](int i, int j) {
    double th = std::numbers::pi * i / lat, ph = 2 * std::numbers::pi * j / lon;
    return Eigen::Vector3d(r * std::sin(th) * std::cos(ph), r * std::sin(th) * std::sin(ph),
                           r * std::cos(th));
  };
  for (int i = 0; i < lat; ++i)
    for (int j = 0; j < lon; ++j)
      out.insert(out.end(), {pt(i, j), pt(i + 1, j), pt(i + 1, j + 1), pt(i, j), pt(i + 1, j + 1),
                             pt(i, j + 1)});
}

// urdfdom (TinyXML underneath) and the forward kinematics recurse: bound the XML's nesting and
// the number of links and joints before either sees the file, so a hostile URDF is an error, not
// a stack overflow.
constexpr int kMaxXmlDepth = 256;
constexpr size_t kMaxUrdfElements = 10000;

void check_urdf_text(const std::string& xml, const UrdfSidecar& sc) {
  int depth = 0, deepest = 0;
  size_t links = 0, joints = 0;
  for (size_t i = xml.find('<'); i != std::string::npos; i = xml.find('<', i + 1)) {
    if (i + 1 >= xml.size()) break;
    const char next = xml[i + 1];
    if (next == '!' || next == '?') {
      // A comment, CDATA or declaration: skip to its end.
      const char* end = xml.compare(i, 4, "<!--") == 0 ? "-->" : ">";
      const size_t e = xml.find(end, i);
      if (e == std::string::npos) break;
      i = e;
      continue;
    }
    const size_t close = xml.find('>', i);
    if (close == std::string::npos) break;
    if (next == '/') {
      --depth;
    } else {
      if (xml.compare(i + 1, 4, "link") == 0) ++links;
      if (xml.compare(i + 1, 5, "joint") == 0) ++joints;
      if (xml[close - 1] != '/') deepest = std::max(deepest, ++depth);
    }
    i = close;
  }
  if (deepest > kMaxXmlDepth)
    fail(where(sc), "'", sc.urdf_path, "' nests its XML ", deepest, " levels deep (at most ",
         kMaxXmlDepth, ")");
  if (links > kMaxUrdfElements || joints > kMaxUrdfElements)
    fail(where(sc), "'", sc.urdf_path, "' has ", links, " links and ", joints, " joints (at most ",
         kMaxUrdfElements, " each)");
}

}  // namespace

std::map<std::string, Eigen::Isometry3d> UrdfGripper::Impl::link_poses(
    const std::map<std::string, double>& q) const {
  std::map<std::string, Eigen::Isometry3d> poses;
  std::function<void(const urdf::LinkConstSharedPtr&, const Eigen::Isometry3d&)> walk =
      [&](const urdf::LinkConstSharedPtr& link, const Eigen::Isometry3d& pose) {
        poses[link->name] = pose;
        for (const auto& joint : link->child_joints) {
          Eigen::Isometry3d t = pose * to_eigen(joint->parent_to_joint_origin_transform);
          auto it = q.find(joint->name);
          double v = it == q.end() ? 0.0 : it->second;
          Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
          if (axis.norm() > 0) axis.normalize();
          if (joint->type == urdf::Joint::REVOLUTE || joint->type == urdf::Joint::CONTINUOUS)
            t.rotate(Eigen::AngleAxisd(v, axis));
          else if (joint->type == urdf::Joint::PRISMATIC)
            t.translate(axis * v);
          auto child = model->getLink(joint->child_link_name);
          if (child) walk(child, t);
        }
      };
  walk(model->getRoot(), Eigen::Isometry3d::Identity());
  return poses;
}

UrdfGripper::~UrdfGripper() = default;

double UrdfGripper::drive(double s) const {
  if (gap_at_drive_mm_.size() < 2) return s;
  const std::vector<double>& g = gap_at_drive_mm_;
  const double target =
      sidecar_.w_min_mm + std::clamp(s, 0.0, 1.0) * (sidecar_.w_max_mm - sidecar_.w_min_mm);
  if (target <= g.front()) return 0.0;
  if (target >= g.back()) return 1.0;
  // First sample at or above the target; linear between it and the one before.
  const size_t k = size_t(std::lower_bound(g.begin(), g.end(), target) - g.begin());
  const double step = 1.0 / double(g.size() - 1);
  const double span = g[k] - g[k - 1];
  const double f = span > 0 ? (target - g[k - 1]) / span : 1.0;
  return (double(k - 1) + f) * step;
}

std::map<std::string, double> UrdfGripper::joint_values(double s) const {
  std::map<std::string, double> q = sidecar_.held_joints;
  const double d = drive(s);
  for (const auto& [name, range] : sidecar_.closing_joints)
    q[name] = range.closed + d * (range.open - range.closed);
  // Mimic joints follow their masters (chains of mimics resolved by repeating).
  for (int pass = 0; pass < 4; ++pass)
    for (const auto& [name, joint] : impl_->model->joints_)
      if (joint->mimic && !sidecar_.closing_joints.count(name)) {
        auto it = q.find(joint->mimic->joint_name);
        if (it != q.end()) q[name] = joint->mimic->multiplier * it->second + joint->mimic->offset;
      }
  return q;
}

std::vector<Eigen::Vector3f> UrdfGripper::finger_triangles(double s) const {
  auto poses = impl_->link_poses(joint_values(s));
  std::vector<Eigen::Vector3f> out;
  for (const auto& [link, verts] : impl_->finger_geometry) {
    const Eigen::Isometry3d& pose = poses.at(link);
    for (const auto& v : verts)
      out.push_back((impl_->view * (pose * v - impl_->centre)).cast<float>());
  }
  return out;
}

std::vector<std::string> UrdfGripper::finger_link_names() const {
  std::vector<std::string> names;
  for (const auto& kv : impl_->finger_geometry) names.push_back(kv.first);
  return names;
}

void UrdfGripper::rasterize_fingers(double s, const FootprintGrid& grid,
                                    std::vector<Bitmap>& out) const {
  auto tris = finger_triangles(s);
  float tip = -1e9f;
  for (const auto& v : tris) tip = std::max(tip, v.z());
  // A hair beyond the tip so the tip surface itself lies inside the slab.
  render_slab(tris, triangle_finger_, grid, tip - sidecar_.band_mm / 1000.0, tip + 1e-5, out);
}

std::shared_ptr<UrdfGripper> UrdfGripper::load(const UrdfSidecar& sc) {
  std::shared_ptr<UrdfGripper> g(new UrdfGripper());
  g->sidecar_ = sc;
  g->impl_ = std::make_unique<Impl>();
  g->name_ = sc.name;
  g->source_ = sc.source;
  g->w_min_m_ = sc.w_min_mm / 1000.0;
  g->w_max_m_ = sc.w_max_mm / 1000.0;
  if (const std::string bad = gripper_name_problem(sc.name); !bad.empty()) fail(where(sc), bad);
  if (!(sc.w_min_mm >= 0) || !(sc.w_max_mm > sc.w_min_mm))
    fail(where(sc), "w_min_mm/w_max_mm must satisfy 0 <= w_min < w_max, got ", sc.w_min_mm, ", ",
         sc.w_max_mm);
  if (!(sc.band_mm > 0)) fail(where(sc), "band_mm must be > 0, got ", sc.band_mm);
  if (sc.closing_joints.empty()) fail(where(sc), "joints is empty: name the closing joints");

  std::string xml = read_file(sc.urdf_path, where(sc) + "urdf");
  check_urdf_text(xml, sc);
  urdf::ModelInterfaceSharedPtr model;
  std::string parse_errors;
  {
    ParseLog log;
    model = urdf::parseURDF(xml);
    parse_errors = log.errors;
  }
  if (!model)
    fail(where(sc), "'", sc.urdf_path, "' is not a valid URDF: ",
         parse_errors.empty() ? "urdfdom could not parse it" : parse_errors);
  g->impl_->model = model;
  // urdfdom keeps the last parent of a link that two joints name as their child; the tree is
  // then not the file's. Refuse it.
  {
    std::map<std::string, std::string> parent_joint;
    for (const auto& [name, joint] : model->joints_) {
      auto [it, fresh] = parent_joint.emplace(joint->child_link_name, name);
      if (!fresh)
        fail(where(sc), "link '", joint->child_link_name, "' has two parents (joints '", it->second,
             "' and '", name, "'); a URDF is a tree");
    }
  }

  // Frame: rows x, y = x × approach... so that the view looks along the approach axis.
  Eigen::Vector3d a = sc.approach, x = sc.closing_axis;
  if (a.norm() < 1e-9 || !a.allFinite()) fail(where(sc), "approach must be a non-zero vector");
  a.normalize();
  x -= a * x.dot(a);
  if (x.norm() < 1e-6) fail(where(sc), "closing_axis must not be parallel to approach");
  x.normalize();
  Eigen::Vector3d y = x.cross(a);
  g->impl_->view.row(0) = x;
  g->impl_->view.row(1) = y;
  g->impl_->view.row(2) = a;
  g->impl_->centre = sc.centre_mm / 1000.0;

  // Closing joints must exist; finger links are the subtrees they (and their mimics) move.
  std::set<std::string> moving;
  for (const auto& [name, range] : sc.closing_joints) {
    auto joint = model->getJoint(name);
    if (!joint) fail(where(sc), "joint '", name, "' is not in '", sc.urdf_path, "'");
    if (joint->mimic)
      fail(where(sc), "joints.", name, " is a mimic joint (it follows '", joint->mimic->joint_name,
           "'): name the joint it follows instead");
    if (joint->type == urdf::Joint::FIXED || joint->type == urdf::Joint::FLOATING ||
        joint->type == urdf::Joint::PLANAR)
      fail(where(sc), "joints.", name, " is not a revolute, continuous or prismatic joint");
    moving.insert(name);
  }
  for (const auto& [name, value] : sc.held_joints)
    if (!model->getJoint(name)) fail(where(sc), "held joint '", name, "' is not in the URDF");
  for (const auto& [name, joint] : model->joints_)
    if (joint->mimic && moving.count(joint->mimic->joint_name)) moving.insert(name);
  std::set<std::string> finger_links(sc.finger_links.begin(), sc.finger_links.end());
  for (const auto& l : finger_links)
    if (!model->getLink(l)) fail(where(sc), "finger link '", l, "' is not in the URDF");
  if (finger_links.empty()) {
    std::function<void(const std::string&)> add = [&](const std::string& link) {
      finger_links.insert(link);
      for (const auto& j : model->getLink(link)->child_joints) add(j->child_link_name);
    };
    for (const auto& name : moving) add(model->getJoint(name)->child_link_name);
  }

  uint64_t h = fnv1a64(sc.measured_widths ? "urdf-gripper-v2-measured" : "urdf-gripper-v1");
  h = fnv1a64(xml, h);
  for (const auto& [n, r] : sc.closing_joints) {
    h = fnv1a64(n, h);
    h = fnv1a64_bytes(&r, sizeof r, h);
  }
  for (const auto& [n, v] : sc.held_joints) {
    h = fnv1a64(n, h);
    h = fnv1a64_bytes(&v, sizeof v, h);
  }
  for (const Eigen::Vector3d* v : {&sc.approach, &sc.closing_axis, &sc.centre_mm})
    h = fnv1a64_bytes(v->data(), sizeof(double) * 3, h);
  for (double v : {sc.band_mm, sc.w_min_mm, sc.w_max_mm}) h = fnv1a64_bytes(&v, sizeof v, h);
  h = fnv1a64(std::string_view(sc.use_visual ? "visual" : "collision"), h);

  const fs::path urdf_dir = fs::path(sc.urdf_path).parent_path();
  for (const auto& link_name : finger_links) {
    auto link = model->getLink(link_name);
    std::vector<std::pair<urdf::Pose, urdf::GeometrySharedPtr>> shapes;
    if (!sc.use_visual)
      for (const auto& c : link->collision_array) shapes.emplace_back(c->origin, c->geometry);
    if (shapes.empty())
      for (const auto& v : link->visual_array) shapes.emplace_back(v->origin, v->geometry);
    std::vector<Eigen::Vector3d> verts;
    for (const auto& [origin, geom] : shapes) {
      if (!geom) continue;
      std::vector<Eigen::Vector3d> local;
      if (geom->type == urdf::Geometry::MESH) {
        auto mesh = std::dynamic_pointer_cast<urdf::Mesh>(geom);
        fs::path file = resolve_mesh(mesh->filename, urdf_dir);
        if (!fs::exists(file))
          fail(where(sc), "mesh '", mesh->filename, "' of link '", link_name, "' not found at '",
               file.string(), "'");
        std::string bytes = read_file(file.string(), where(sc) + "mesh");
        h = fnv1a64(bytes, h);
        local = load_mesh(file.string(), {mesh->scale.x, mesh->scale.y, mesh->scale.z}).vertices;
      } else if (geom->type == urdf::Geometry::BOX) {
        auto box = std::dynamic_pointer_cast<urdf::Box>(geom);
        add_box(Eigen::Vector3d(box->dim.x, box->dim.y, box->dim.z) / 2, local);
      } else if (geom->type == urdf::Geometry::CYLINDER) {
        auto cyl = std::dynamic_pointer_cast<urdf::Cylinder>(geom);
        add_cylinder(cyl->radius, cyl->length, local);
      } else if (geom->type == urdf::Geometry::SPHERE) {
        add_sphere(std::dynamic_pointer_cast<urdf::Sphere>(geom)->radius, local);
      }
      Eigen::Isometry3d t = to_eigen(origin);
      for (const auto& v : local) verts.push_back(t * v);
    }
    if (!verts.empty()) g->impl_->finger_geometry[link_name] = std::move(verts);
  }
  if (g->impl_->finger_geometry.empty())
    fail(where(sc), "the closing joints move no link with geometry (no fingers to draw)");
  g->hash_ = h;

  // Reach (triangles near the band) and speed (vertex displacement per unit s), sampled.
  const int samples = 10;
  std::vector<Eigen::Vector3f> prev;
  for (int k = 0; k <= samples; ++k) {
    double s = double(k) / samples;
    auto tris = g->finger_triangles(s);
    float tip = -1e9f;
    for (const auto& v : tris) tip = std::max(tip, v.z());
    float top = tip - float(sc.band_mm / 1000.0) - 0.002f;
    for (size_t t = 0; t + 2 < tris.size(); t += 3) {
      float zmax = std::max({tris[t].z(), tris[t + 1].z(), tris[t + 2].z()});
      if (zmax < top) continue;
      for (int c = 0; c < 3; ++c)
        g->reach_m_ = std::max(g->reach_m_, double(tris[t + c].head<2>().norm()));
    }
    if (!prev.empty()) {
      double d = 0;
      for (size_t v = 0; v < tris.size(); ++v)
        d = std::max(d, double((tris[v] - prev[v]).head<2>().norm()));
      g->max_speed_m_ = std::max(g->max_speed_m_, d * samples * 1.5);
    }
    prev = std::move(tris);
  }
  g->reach_m_ *= 1.05;

  // Fingers: connected pieces of the open footprint at 1 mm; each finger link joins the piece
  // its own band footprint overlaps most (links outside the band join finger 0, unseen).
  FootprintGrid grid{2 * int(std::ceil(g->reach_m_ / 0.001)) + 3, 0.001};
  const size_t link_count = g->impl_->finger_geometry.size();
  std::vector<uint8_t> link_of_triangle;  // links numbered in finger_geometry's order
  uint8_t link_index = 0;
  for (const auto& entry : g->impl_->finger_geometry)
    link_of_triangle.insert(link_of_triangle.end(), entry.second.size() / 3, link_index++);
  std::vector<Bitmap> per_link(link_count, Bitmap(grid.size, grid.size));
  {
    auto tris = g->finger_triangles(1.0);
    float tip = -1e9f;
    for (const auto& v : tris) tip = std::max(tip, v.z());
    // The renderer takes 8 parts at a time.
    for (size_t first = 0; first < link_count; first += 8) {
      std::vector<Eigen::Vector3f> batch;
      std::vector<uint8_t> batch_part;
      for (size_t t = 0; t < link_of_triangle.size(); ++t)
        if (link_of_triangle[t] >= first && link_of_triangle[t] < first + 8) {
          batch.insert(batch.end(), tris.begin() + long(3 * t), tris.begin() + long(3 * t + 3));
          batch_part.push_back(uint8_t(link_of_triangle[t] - first));
        }
      std::vector<Bitmap> out(std::min<size_t>(8, link_count - first),
                              Bitmap(grid.size, grid.size));
      render_slab(batch, batch_part, grid, tip - sc.band_mm / 1000.0, tip + 1e-5, out);
      for (size_t k = 0; k < out.size(); ++k) per_link[first + k] = std::move(out[k]);
    }
  }
  cv::Mat img(grid.size, grid.size, CV_8U, cv::Scalar(0));
  for (const Bitmap& b : per_link)
    for (int yy = 0; yy < grid.size; ++yy)
      for (int xx = 0; xx < grid.size; ++xx)
        if (b.get(xx, yy)) img.at<uchar>(yy, xx) = 255;
  cv::Mat labels, stats, centroids;
  int n = cv::connectedComponentsWithStats(img, labels, stats, centroids, 8);
  std::vector<int> piece_finger(size_t(n), -1);
  for (int c = 1; c < n; ++c)
    if (stats.at<int>(c, cv::CC_STAT_AREA) >= 4) piece_finger[size_t(c)] = g->finger_count_++;
  if (g->finger_count_ == 0)
    fail(where(sc), "the fingertip band is empty at full open (check approach and band_mm)");
  if (g->finger_count_ > 8) fail(where(sc), g->finger_count_, " fingers; at most 8 are supported");
  std::vector<uint8_t> finger_of_link(link_count, 0);
  for (size_t l = 0; l < link_count; ++l) {
    std::vector<int> votes(size_t(g->finger_count_), 0);
    for (int yy = 0; yy < grid.size; ++yy)
      for (int xx = 0; xx < grid.size; ++xx)
        if (per_link[l].get(xx, yy)) {
          int f = piece_finger[size_t(labels.at<int>(yy, xx))];
          if (f >= 0) ++votes[size_t(f)];
        }
    finger_of_link[l] = uint8_t(std::max_element(votes.begin(), votes.end()) - votes.begin());
  }
  for (uint8_t l : link_of_triangle) g->triangle_finger_.push_back(finger_of_link[l]);

  if (sc.measured_widths && g->finger_count_ >= 2) {
    // The gap along the joints' way, made monotone (a running maximum) for the search in drive().
    constexpr int kDriveSamples = 49;
    std::vector<double> drives;
    for (int k = 0; k < kDriveSamples; ++k) drives.push_back(double(k) / (kDriveSamples - 1));
    std::vector<double> gaps = measure_gaps_mm(*g, drives);
    bool finite = true;
    for (double v : gaps) finite = finite && std::isfinite(v);
    if (finite) {
      // Each edge is read on a 0.5 mm grid, so the raw gaps carry a quarter-millimetre
      // staircase; a smooth fit removes it where the gap is smooth (prismatic and revolute
      // fingers alike) and the raw values stay where it is not (fingers that meet and stop).
      constexpr int kDegree = 5;
      Eigen::MatrixXd basis(kDriveSamples, kDegree + 1);
      Eigen::VectorXd values(kDriveSamples);
      for (int k = 0; k < kDriveSamples; ++k) {
        for (int d = 0; d <= kDegree; ++d) basis(k, d) = std::pow(2 * drives[size_t(k)] - 1, d);
        values(k) = gaps[size_t(k)];
      }
      Eigen::VectorXd fitted = basis * basis.colPivHouseholderQr().solve(values);
      if ((fitted - values).cwiseAbs().maxCoeff() <= 1.0)
        for (int k = 0; k < kDriveSamples; ++k) gaps[size_t(k)] = fitted(k);
      for (size_t k = 1; k < gaps.size(); ++k) gaps[k] = std::max(gaps[k], gaps[k - 1]);
      // A gap that does not grow from closed to open leaves the joints linear; the check
      // reports the fingers that do not move or move outward.
      if (gaps.back() - gaps.front() > 1.0) {
        g->gap_at_drive_mm_ = std::move(gaps);
        // Speed per unit s changes with the mapping: sample it finely.
        const int samples = 96;
        std::vector<Eigen::Vector3f> prev;
        double speed = 0;
        for (int k = 0; k <= samples; ++k) {
          auto tris = g->finger_triangles(double(k) / samples);
          if (!prev.empty())
            for (size_t v = 0; v < tris.size(); ++v)
              speed = std::max(speed, double((tris[v] - prev[v]).head<2>().norm()) * samples);
          prev = std::move(tris);
        }
        g->max_speed_m_ = std::max(g->max_speed_m_, speed * 1.25);
      }
    }
  }
  return g;
}

}  // namespace xg
