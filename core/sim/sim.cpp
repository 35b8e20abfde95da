// Physics trials: MJCF from a world, a spec gripper and a grasp; the top-down grasp sequence.
#include "core/sim/sim.h"

#include <mujoco/mujoco.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <mutex>
#include <numbers>
#include <set>
#include <sstream>

#include "core/common/error.h"
#include "core/gripper/spec_gripper.h"
#include "core/gripper/urdf_gripper.h"
#include "core/objects/hull.h"
#include "core/render/scene_renderer.h"

namespace xg {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kGravity = 9.81;
// Contact groups: objects touch everything; the table touches objects; the gripper touches
// objects only (fingers never touch each other or the table: the fingertips stay above it).
constexpr int kObjectType = 1, kTableType = 2, kGripperType = 4;

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}
std::string vec3(const Eigen::Vector3d& v) {
  return num(v.x()) + " " + num(v.y()) + " " + num(v.z());
}
std::string quat(const Eigen::Matrix3d& r) {
  Eigen::Quaterniond q(r);
  q.normalize();
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}
Eigen::Matrix3d yaw(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}
Eigen::Vector2d rotate2(const Eigen::Vector2d& v, double a) {
  return {std::cos(a) * v.x() - std::sin(a) * v.y(), std::sin(a) * v.x() + std::cos(a) * v.y()};
}

// MuJoCo's hooks: a fatal MuJoCo error becomes xg::Error (the trial's model and data are dropped
// by their owners), warnings are not printed (mjData counts them; run_trial checks the counts).
void install_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = [](const char* msg) { throw Error(std::string("MuJoCo: ") + msg); };
    mju_user_warning = [](const char*) {};
  });
}

// 2D convex hull (monotone chain), counter-clockwise, no collinear points.
std::vector<Eigen::Vector2d> hull2(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// A convex polygon (CCW) extruded from z0 to z1 as a closed outward triangle soup.
TriangleSoup prism_soup(const std::vector<Eigen::Vector2d>& poly, double z0, double z1) {
  TriangleSoup s;
  const size_t n = poly.size();
  auto v = [&](size_t i, double z) { return Eigen::Vector3d(poly[i % n].x(), poly[i % n].y(), z); };
  for (size_t i = 1; i + 1 < n; ++i) {
    s.vertices.insert(s.vertices.end(), {v(0, z1), v(i, z1), v(i + 1, z1)});  // top, CCW
    s.vertices.insert(s.vertices.end(), {v(0, z0), v(i + 1, z0), v(i, z0)});  // bottom
  }
  for (size_t i = 0; i < n; ++i) {
    s.vertices.insert(s.vertices.end(), {v(i, z0), v(i + 1, z0), v(i + 1, z1)});
    s.vertices.insert(s.vertices.end(), {v(i, z0), v(i + 1, z1), v(i, z1)});
  }
  return s;
}

// One finger as MuJoCo sees it, in the hand frame (x, y as the gripper frame, z up from the
// fingertips), metres and radians.
struct FingerModel {
  std::string name;
  bool rotary = false;
  Eigen::Vector2d body_pos{0, 0};        // linear: contact point at full open; rotary: pivot
  Eigen::Vector2d axis{1, 0};            // linear: closing direction
  double sign = 1;                       // rotary: +1 when closing turns counter-clockwise
  double range = 0;                      // joint travel full open -> closed (m or rad)
  double lever_m = 0;                    // rotary: contact distance from the pivot
  std::vector<Eigen::Vector2d> outline;  // pad polygon hull in the body frame at q = 0
  std::vector<Eigen::Vector3d> hull;     // URDF: hull vertices of the finger in the body frame
  bool box = false;                      // the pad is a rectangle: a MuJoCo box
  Eigen::Vector2d box_centre{0, 0}, box_half{0, 0};
  double box_yaw = 0;
};

std::vector<FingerModel> finger_models(const SpecGripper& g) {
  std::vector<FingerModel> out;
  const GripperSpec& spec = g.spec();  // defaults filled in by SpecGripper
  constexpr double kDeg = kPi / 180;
  for (size_t k = 0; k < spec.fingers.size(); ++k) {
    const FingerSpec& f = spec.fingers[k];
    FingerModel fm;
    fm.name = f.name.empty() ? "f" + std::to_string(k + 1) : f.name;
    fm.rotary = f.law == ClosingLaw::kRotary;
    const Eigen::Vector2d root = f.root_mm / 1000.0;
    Eigen::Vector2d offset{0, 0};  // contact point in the body frame at q = 0
    if (fm.rotary) {
      fm.body_pos = f.pivot_mm / 1000.0;
      offset = root - fm.body_pos;
      fm.sign = f.sweep_deg >= 0 ? 1 : -1;
      fm.range = std::abs(f.sweep_deg) * kDeg;
      fm.lever_m = std::max(offset.norm(), 1e-3);
    } else {
      fm.body_pos = root;
      fm.axis = f.close_dir.normalized();
      fm.range = f.travel_mm / 1000.0;
    }
    const double facing = f.facing_deg * kDeg;
    std::vector<Eigen::Vector2d> pts;
    for (const auto& v : f.pad_polygon_mm) pts.push_back(offset + rotate2(v / 1000.0, facing));
    fm.outline = hull2(pts);
    // A rectangle whose sides are the finger frame's axes becomes a box (box-box contacts give
    // several points per pad, a mesh one).
    const auto& poly = f.pad_polygon_mm;
    bool rect = poly.size() == 4;
    for (size_t i = 0; rect && i < 4; ++i) {
      Eigen::Vector2d e = poly[(i + 1) % 4] - poly[i];
      rect = std::abs(e.x()) < 1e-9 || std::abs(e.y()) < 1e-9;
    }
    if (rect) {
      Eigen::Vector2d lo = poly[0], hi = poly[0];
      for (const auto& v : poly) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
      fm.box = (hi - lo).minCoeff() > 0;
      fm.box_centre = offset + rotate2((lo + hi) / 2000.0, facing);
      fm.box_half = (hi - lo) / 2000.0;
      fm.box_yaw = facing;
    }
    out.push_back(std::move(fm));
  }
  return out;
}

// Everything run_trial derives from its inputs before writing MJCF.
struct TrialPlan {
  const SimWorld* world = nullptr;
  std::vector<FingerModel> fingers;
  double opening = 1;        // s in [0, 1]
  Eigen::Vector2d xy{0, 0};  // grasp centre, world
  double angle = 0;
  double z_tip = 0;      // fingertip height at the grasp
  double z_start = 0;    // fingertip height before the descent
  double palm_half = 0;  // palm half extent
  int target = 0;        // index into world->bodies
};

// URDF fingers: each finger's fingertip band (the atlas's footprint: its mesh within band_mm of
// the tip at full open), as the 2D hull of those vertices extruded finger_length up like a spec
// pad, on a slide along the straight line the band's centroid travels from open to closed (exact
// for prismatic jaws, a chord of the arc for linkages and hinges).
std::vector<FingerModel> finger_models(const UrdfGripper& g, const char* fn) {
  const auto open = g.finger_triangles(1.0), closed = g.finger_triangles(0.0);
  const auto& owner = g.triangle_fingers();
  float tip = -1e9f;
  for (const auto& v : open) tip = std::max(tip, v.z());
  const double band = g.sidecar().band_mm / 1000.0;
  std::vector<FingerModel> out;
  for (int k = 0; k < g.finger_count(); ++k) {
    FingerModel fm;
    fm.name = "finger" + std::to_string(k + 1);
    std::vector<Eigen::Vector2d> pts;
    Eigen::Vector2d c_open{0, 0}, c_closed{0, 0};
    for (size_t t = 0; t < owner.size(); ++t) {
      if (owner[t] != k) continue;
      for (int c = 0; c < 3; ++c) {
        const Eigen::Vector3f& v = open[3 * t + size_t(c)];
        if (tip - v.z() > band) continue;
        pts.emplace_back(v.x(), v.y());
        c_open += v.head<2>().cast<double>();
        c_closed += closed[3 * t + size_t(c)].head<2>().cast<double>();
      }
    }
    fm.outline = hull2(pts);
    if (fm.outline.size() < 3)
      fail(fn, ": finger ", k + 1, " of gripper '", g.name(),
           "' has no fingertip area within its band");
    const Eigen::Vector2d travel = (c_closed - c_open) / double(pts.size());
    if (travel.norm() < 1e-4)
      fail(fn, ": finger ", k + 1, " of gripper '", g.name(), "' moves ", travel.norm() * 1000,
           " mm from open to closed; a trial needs closing fingers");
    fm.axis = travel.normalized();
    fm.range = travel.norm();
    out.push_back(std::move(fm));
  }
  return out;
}

std::vector<FingerModel> gripper_fingers(const Gripper& gripper, const SimOptions& o,
                                         const char* fn) {
  if (gripper.finger_count() <= 0)
    fail(fn, ": gripper '", gripper.name(), "' has ", gripper.finger_count(),
         " fingers; a trial needs at least one");
  if (const auto* spec = dynamic_cast<const SpecGripper*>(&gripper)) return finger_models(*spec);
  if (const auto* urdf = dynamic_cast<const UrdfGripper*>(&gripper))
    return finger_models(*urdf, fn);
  fail(fn, ": gripper '", gripper.name(), "' is a ", gripper.kind(),
       " gripper, which physics trials do not model (spec and URDF grippers only)");
}

TrialPlan plan_trial(const SimWorld& world, const Gripper& gripper, const SimGrasp& grasp,
                     const SimOptions& o, const char* fn) {
  validate(o);
  const Gripper& g = gripper;
  std::vector<FingerModel> fingers = gripper_fingers(gripper, o, fn);
  const Scene& scene = world.scene;
  if (world.bodies.empty()) fail(fn, ": the world has no objects");
  if (scene.rows() <= 0 || scene.cols() <= 0 || !(scene.m_per_px > 0))
    fail(fn, ": the world's scene is empty (", scene.cols(), " x ", scene.rows(), " px)");
  if (!std::isfinite(grasp.u_px) || !std::isfinite(grasp.v_px) || grasp.u_px < -0.5 ||
      grasp.v_px < -0.5 || grasp.u_px > scene.cols() - 0.5 || grasp.v_px > scene.rows() - 0.5)
    fail(fn, ": grasp point (", grasp.u_px, ", ", grasp.v_px, ") px is outside the ", scene.cols(),
         " x ", scene.rows(), " px scene");
  if (!std::isfinite(grasp.angle_rad)) fail(fn, ": grasp angle ", grasp.angle_rad, " rad");
  const double span = g.w_max_m() - g.w_min_m();
  const double tol = 1e-6;
  if (!std::isfinite(grasp.width_m) || grasp.width_m < g.w_min_m() - tol ||
      grasp.width_m > g.w_max_m() + tol)
    fail(fn, ": grasp width ", grasp.width_m * 1000, " mm is outside gripper '", g.name(),
         "' range [", g.w_min_m() * 1000, ", ", g.w_max_m() * 1000, "] mm");
  for (const SimBody& b : world.bodies) {
    if (b.object.parts.empty())
      fail(fn, ": object '", b.object.name, "' (label ", b.label, ") has no parts");
    if (!(b.object.volume_m3 > 0) || !std::isfinite(b.object.volume_m3))
      fail(fn, ": object '", b.object.name, "' has volume ", b.object.volume_m3,
           " m^3 (a mass needs a positive volume)");
  }

  TrialPlan p;
  p.world = &world;
  p.fingers = std::move(fingers);
  p.opening = span > 0 ? std::clamp((grasp.width_m - g.w_min_m()) / span, 0.0, 1.0) : 1.0;
  p.xy = scene.pixel_to_world(grasp.u_px, grasp.v_px);
  p.angle = grasp.angle_rad;
  // Highest point within the gripper's reach (the scene's heights, as the grasp saw them).
  const double reach = std::max(g.reach_m(), 0.005);
  double top = 0;
  const Eigen::Vector2d c = scene.world_to_pixel(p.xy.x(), p.xy.y());
  const int r_px = int(std::ceil(reach / scene.m_per_px));
  for (int v = std::max(0, int(c.y()) - r_px); v <= std::min(scene.rows() - 1, int(c.y()) + r_px);
       ++v)
    for (int u = std::max(0, int(c.x()) - r_px); u <= std::min(scene.cols() - 1, int(c.x()) + r_px);
         ++u) {
      if ((Eigen::Vector2d(u, v) - c).norm() * scene.m_per_px > reach) continue;
      if (scene.valid.empty() || scene.valid.at<uint8_t>(v, u))
        top = std::max(top, double(scene.height.at<float>(v, u)));
    }
  p.z_tip = std::max(o.clearance_m, top + o.palm_margin_m - o.finger_length_m);
  p.z_start = std::max(p.z_tip, top) + o.approach_m;
  p.palm_half = reach;
  // The target: the object under the grasp centre, else the one whose centre is nearest.
  int label = 0;
  const int iu = std::clamp(int(std::lround(grasp.u_px)), 0, scene.cols() - 1);
  const int iv = std::clamp(int(std::lround(grasp.v_px)), 0, scene.rows() - 1);
  if (scene.has_ground_truth()) label = scene.objects.at<uint16_t>(iv, iu);
  p.target = -1;
  double best = 1e30;
  for (size_t k = 0; k < world.bodies.size(); ++k) {
    const SimBody& b = world.bodies[k];
    if (label > 0 && b.label == label) {
      p.target = int(k);
      break;
    }
    const Eigen::Vector3d com = b.world_from_object * b.object.com;
    const double d = (com.head<2>() - p.xy).norm();
    if (d < best) best = d, p.target = int(k);
  }
  return p;
}

// Contact impedance: how hard contacts are (MuJoCo solimp d from dmin at zero penetration to
// dmax at `width`). Near 1 the contacts barely give, whatever the masses: MuJoCo scales contact
// softness by the bodies' inertia, so a light object squeezed with tens of newtons would sink
// millimetres into the pads and the table with the default (0.9, 0.95).
std::string solimp(const SimOptions& o) {
  return num(o.contact_dmin) + " " + num(o.contact_dmax) + " 0.001";
}

// Object geoms: primitives as themselves, meshes by their convex hull (validated here, so a
// degenerate part is an xg::Error naming it rather than a MuJoCo compile message).
void write_object(std::ostringstream& assets, std::ostringstream& bodies, const SimBody& b,
                  int index, const SimOptions& o, const char* fn) {
  const Object& obj = b.object;
  const Eigen::Isometry3d& pose = b.world_from_object;
  bodies << "    <body name=\"obj" << index << "\" pos=\"" << vec3(pose.translation())
         << "\" quat=\"" << quat(pose.linear()) << "\">\n      <freejoint name=\"obj" << index
         << "\"/>\n";
  for (size_t k = 0; k < obj.parts.size(); ++k) {
    const Part& part = obj.parts[k];
    const std::string what = std::string(fn) + ": object '" + obj.name + "' part " +
                             std::to_string(k) + " (" + shape_name(part.shape) + ")";
    if (part.mesh.vertices.empty() || part.mesh.vertices.size() % 3 != 0)
      fail(what, " has an empty mesh (", part.mesh.vertices.size(), " vertices)");
    for (const auto& v : part.mesh.vertices)
      if (!v.allFinite()) fail(what, " has a non-finite vertex");
    const Eigen::Vector3d s = part.size;
    auto positive = [&](int n) {
      for (int i = 0; i < n; ++i)
        if (!(s[i] > 0) || !std::isfinite(s[i]))
          fail(what, ": size ", s.transpose(), " m is not positive");
    };
    std::string geom;
    switch (part.shape) {
      case PartShape::Box:
        positive(3);
        geom = "type=\"box\" size=\"" + vec3(s) + "\"";
        break;
      case PartShape::Cylinder:
        positive(2);
        geom = "type=\"cylinder\" size=\"" + num(s.x()) + " " + num(s.y()) + "\"";
        break;
      case PartShape::Sphere:
        positive(1);
        geom = "type=\"sphere\" size=\"" + num(s.x()) + "\"";
        break;
      case PartShape::Capsule:
        positive(2);
        geom = "type=\"capsule\" size=\"" + num(s.x()) + " " + num(s.y()) + "\"";
        break;
      case PartShape::Ellipsoid:
        positive(3);
        geom = "type=\"ellipsoid\" size=\"" + vec3(s) + "\"";
        break;
      case PartShape::ConvexMesh:
      case PartShape::Mesh: {
        ConvexHull hull;
        try {
          hull = convex_hull(part.mesh);
        } catch (const Error& e) {
          fail(what, ": degenerate convex hull: ", e.what());
        }
        if (!(hull.volume_m3 > 1e-12))
          fail(what, ": degenerate convex hull (volume ", hull.volume_m3, " m^3)");
        const std::string name = "o" + std::to_string(index) + "p" + std::to_string(k);
        assets << "    <mesh name=\"" << name << "\" vertex=\"";
        for (const auto& v : hull.vertices) assets << vec3(v) << " ";
        assets << "\"/>\n";
        geom = "type=\"mesh\" mesh=\"" + name + "\"";
        break;
      }
    }
    const bool mesh = part.shape == PartShape::ConvexMesh || part.shape == PartShape::Mesh;
    bodies << "      <geom " << geom;
    if (!mesh)
      bodies << " pos=\"" << vec3(part.pose.translation()) << "\" quat=\""
             << quat(part.pose.linear()) << "\"";
    bodies << " density=\"" << num(o.density_kg_m3) << "\" solimp=\"" << solimp(o) << "\" solref=\""
           << num(o.contact_time_s) << " 1\" friction=\"" << num(o.table_friction)
           << " 0.005 0.0001\" contype=\"" << kObjectType << "\" conaffinity=\""
           << (kObjectType | kTableType | kGripperType) << "\" rgba=\"0.8 0.4 0.2 1\"/>\n";
  }
  bodies << "    </body>\n";
}

std::string build_mjcf(const TrialPlan& p, const Gripper& gripper, const SimOptions& o,
                       const char* fn) {
  std::ostringstream assets, bodies, equality, actuators;
  for (size_t k = 0; k < p.world->bodies.size(); ++k)
    write_object(assets, bodies, p.world->bodies[k], int(k), o, fn);

  const double L = o.finger_length_m, T = o.palm_thickness_m;
  const double m_total = o.hand_mass_kg + o.finger_mass_kg * double(p.fingers.size());
  const double kv = 2 * std::sqrt(o.hand_stiffness_n_m * m_total);
  bodies << "    <body name=\"hand\" pos=\"" << num(p.xy.x()) << " " << num(p.xy.y())
         << " 0\" quat=\"" << quat(yaw(p.angle)) << "\">\n";
  for (const char* axis : {"x", "y", "z"}) {
    const std::string a = std::string(axis) == "x" ? "1 0 0" : axis[0] == 'y' ? "0 1 0" : "0 0 1";
    bodies << "      <joint name=\"h" << axis << "\" type=\"slide\" axis=\"" << a << "\" damping=\""
           << num(kv) << "\"/>\n";
    actuators << "    <position name=\"h" << axis << "\" joint=\"h" << axis << "\" kp=\""
              << num(o.hand_stiffness_n_m) << "\"/>\n";
  }
  const double ph = p.palm_half;
  bodies << "      <inertial pos=\"0 0 " << num(L + T / 2) << "\" mass=\"" << num(o.hand_mass_kg)
         << "\" diaginertia=\"" << vec3(Eigen::Vector3d::Constant(o.hand_mass_kg * ph * ph / 3))
         << "\"/>\n      <geom name=\"palm\" type=\"box\" pos=\"0 0 " << num(L + T / 2)
         << "\" size=\"" << num(ph) << " " << num(ph) << " " << num(T / 2) << "\" contype=\""
         << kGripperType << "\" conaffinity=\"" << kObjectType << "\" rgba=\"0.3 0.3 0.35 1\"/>\n";
  const double damping = o.finger_force_n / o.finger_speed_m_s;
  // Reflected inertia of the finger drive (MuJoCo armature), 4 x timestep x damping: MuJoCo
  // integrates joint damping implicitly but computes constraint forces with the plain inertia,
  // so a finger whose damping outweighs its inertia would push through its joint limits and
  // into objects. A geared finger drive is heavy along its joint anyway.
  const double armature = 4 * o.timestep_s * damping;
  // Joint limits and couplings as hard as the contacts (the same mass scaling applies).
  const std::string limit =
      " solimplimit=\"" + solimp(o) + "\" solreflimit=\"" + num(o.contact_time_s) + " 1\"";
  const double fi = o.finger_mass_kg * 1e-3;
  for (size_t k = 0; k < p.fingers.size(); ++k) {
    const FingerModel& f = p.fingers[k];
    const std::string jn = "f" + std::to_string(k);
    // A grasp at the smallest width starts fully closed; MuJoCo needs a non-empty joint range,
    // so the start stays a hair short of the closed end (the trial then runs, and fails).
    const double q_open = std::min(f.range * (1 - p.opening), f.range * (1 - 1e-6));
    bodies << "      <body name=\"" << jn << "\" pos=\"" << num(f.body_pos.x()) << " "
           << num(f.body_pos.y()) << " 0\">\n";
    if (f.rotary)
      bodies << "        <joint name=\"" << jn << "\" type=\"hinge\" axis=\"0 0 " << num(f.sign)
             << "\" limited=\"true\" range=\"" << num(q_open) << " " << num(f.range)
             << "\" damping=\"" << num(damping * f.lever_m * f.lever_m) << "\" armature=\""
             << num(armature * f.lever_m * f.lever_m) << "\"" << limit << "/>\n";
    else
      bodies << "        <joint name=\"" << jn << "\" type=\"slide\" axis=\"" << num(f.axis.x())
             << " " << num(f.axis.y()) << " 0\" limited=\"true\" range=\"" << num(q_open) << " "
             << num(f.range) << "\" damping=\"" << num(damping) << "\" armature=\"" << num(armature)
             << "\"" << limit << "/>\n";
    bodies << "        <inertial pos=\"0 0 " << num(L / 2) << "\" mass=\"" << num(o.finger_mass_kg)
           << "\" diaginertia=\"" << num(fi) << " " << num(fi) << " " << num(fi) << "\"/>\n";
    const std::string contact = " contype=\"" + std::to_string(kGripperType) + "\" conaffinity=\"" +
                                std::to_string(kObjectType) + "\" condim=\"4\" solimp=\"" +
                                solimp(o) + "\" solref=\"" + num(o.contact_time_s) +
                                " 1\" friction=\"" + num(o.friction) + " " +
                                num(o.torsional_friction_m) + " 0.0001\" rgba=\"0.2 0.2 0.25 1\"";
    if (f.box) {
      bodies << "        <geom name=\"pad" << k << "\" type=\"box\" pos=\"" << num(f.box_centre.x())
             << " " << num(f.box_centre.y()) << " " << num(L / 2) << "\" quat=\""
             << quat(yaw(f.box_yaw)) << "\" size=\"" << num(f.box_half.x()) << " "
             << num(f.box_half.y()) << " " << num(L / 2) << "\"" << contact << "/>\n";
    } else if (!f.hull.empty()) {
      assets << "    <mesh name=\"pad" << k << "\" vertex=\"";
      for (const auto& v : f.hull) assets << vec3(v) << " ";
      assets << "\"/>\n";
      bodies << "        <geom name=\"pad" << k << "\" type=\"mesh\" mesh=\"pad" << k << "\""
             << contact << "/>\n";
    } else {
      if (f.outline.size() < 3)
        fail(fn, ": finger ", k, " ('", f.name, "') of gripper '", gripper.name(),
             "' has a pad with no area");
      assets << "    <mesh name=\"pad" << k << "\" vertex=\"";
      for (const auto& v : f.outline)
        assets << num(v.x()) << " " << num(v.y()) << " 0 " << num(v.x()) << " " << num(v.y()) << " "
               << num(L) << " ";
      assets << "\"/>\n";
      bodies << "        <geom name=\"pad" << k << "\" type=\"mesh\" mesh=\"pad" << k << "\""
             << contact << "/>\n";
    }
    bodies << "      </body>\n";
    const double gear = f.rotary ? f.lever_m : 1.0;
    actuators << "    <motor name=\"" << jn << "\" joint=\"" << jn << "\" gear=\"" << num(gear)
              << "\" ctrllimited=\"true\" ctrlrange=\"" << num(-o.finger_force_n) << " "
              << num(o.finger_force_n) << "\"/>\n";
    if (o.couple_fingers && k > 0)
      equality << "    <joint joint1=\"" << jn << "\" joint2=\"f0\" polycoef=\"0 "
               << num(f.range / p.fingers[0].range) << " 0 0 0\" solimp=\"" << solimp(o)
               << "\" solref=\"" << num(o.contact_time_s) << " 1\"/>\n";
  }
  bodies << "    </body>\n";

  // MuJoCo's buffers sized by the scene: a fixed contact buffer overflows on a crowded table (a
  // ring is 16 convex parts, each with up to 4 table contacts) and MuJoCo then drops contacts,
  // the fingers' among them, so a grasp would read as "not touched". Per object part room for 8
  // contacts, 6 constraint rows a contact (elliptic cones), and a stack for the dense matrices.
  size_t parts = 0;
  for (const auto& b : p.world->bodies) parts += b.object.parts.size();
  const size_t ncon = 150 + 8 * parts, nj = 6 * ncon;
  const size_t nv = 6 * p.world->bodies.size() + 3 + p.fingers.size();
  const size_t nstack = std::max<size_t>(100000, 4 * nj * nv + 10 * nv * nv);
  std::ostringstream x;
  x << "<mujoco model=\"xgrasp-trial\">\n"
    << "  <compiler angle=\"radian\"/>\n"
    << "  <option timestep=\"" << num(o.timestep_s) << "\" gravity=\"0 0 " << num(-kGravity)
    << "\" integrator=\"implicit\" cone=\"" << (o.elliptic_cones ? "elliptic" : "pyramidal")
    << "\" iterations=\"" << o.solver_iterations << "\" tolerance=\"1e-8\">\n"
    << "    <flag multiccd=\"" << (o.multi_ccd ? "enable" : "disable") << "\"/>\n  </option>\n"
    << "  <size njmax=\"" << nj << "\" nconmax=\"" << ncon << "\" nstack=\"" << nstack << "\"/>\n"
    << "  <asset>\n"
    << assets.str() << "  </asset>\n"
    << "  <worldbody>\n"
    << "    <geom name=\"table\" type=\"plane\" size=\"2 2 0.1\" solimp=\"" << solimp(o)
    << "\" solref=\"" << num(o.contact_time_s) << "\" friction=\"" << num(o.table_friction)
    << " 0.005 0.0001\" contype=\"" << kTableType << "\" conaffinity=\"" << kObjectType << "\"/>\n"
    << bodies.str() << "  </worldbody>\n";
  if (!equality.str().empty()) x << "  <equality>\n" << equality.str() << "  </equality>\n";
  x << "  <actuator>\n" << actuators.str() << "  </actuator>\n</mujoco>\n";
  return x.str();
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

ModelPtr compile(const std::string& xml, const char* fn) {
  install_handlers();
  // The XML parser keeps global state in MuJoCo 2.2: one compile at a time.
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "trial.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, int(xml.size())) != 0)
    fail(fn, ": cannot make the MJCF buffer");
  const int i = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[i], xml.data(), xml.size());
  char err[1024] = {0};
  mjModel* m = mj_loadXML(name, vfs.get(), err, sizeof err);
  mj_deleteVFS(vfs.get());
  if (!m) fail(fn, ": MuJoCo could not compile the trial model: ", err);
  return ModelPtr(m);
}

// Masses from the exact volume of the union of the parts (MuJoCo sums overlapping geoms), the
// centre of mass from the object, inertia scaled to match.
void set_masses(mjModel* m, mjData* d, const SimWorld& w, const SimOptions& o) {
  for (size_t k = 0; k < w.bodies.size(); ++k) {
    const int b = mj_name2id(m, mjOBJ_BODY, ("obj" + std::to_string(k)).c_str());
    const Object& obj = w.bodies[k].object;
    const double mass = o.density_kg_m3 * obj.volume_m3;
    const double f = m->body_mass[b] > 0 ? mass / m->body_mass[b] : 1.0;
    m->body_mass[b] = mass;
    for (int i = 0; i < 3; ++i) {
      m->body_inertia[3 * b + i] *= f;
      m->body_ipos[3 * b + i] = obj.com[i];
    }
  }
  mj_setConst(m, d);
}

// Perspective frames through core/render: objects and gripper where MuJoCo has them.
struct FrameRenderer {
  const mjModel* m;
  const TrialPlan* plan;
  std::vector<TriangleSoup> object_mesh;  // object frames
  std::vector<int> object_body;
  std::vector<TriangleSoup> finger_mesh;  // finger body frames
  std::vector<int> finger_body;
  TriangleSoup palm;
  int hand_body = -1;
  CameraRenderOptions cam;

  static Eigen::Isometry3d pose(const mjData* d, int b) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
      t.translation()[r] = d->xpos[3 * b + r];
      for (int c = 0; c < 3; ++c) t.linear()(r, c) = d->xmat[9 * b + 3 * r + c];
    }
    return t;
  }

  cv::Mat render(const mjData* d) const {
    std::vector<RenderItem> items;
    auto add = [&](const TriangleSoup& s, const Eigen::Isometry3d& t, cv::Vec3b colour,
                   uint16_t label) {
      RenderItem it;
      it.colour = colour;
      it.label = label;
      it.mesh.vertices.reserve(s.vertices.size());
      for (const auto& v : s.vertices) it.mesh.vertices.push_back(t * v);
      items.push_back(std::move(it));
    };
    for (size_t k = 0; k < object_mesh.size(); ++k)
      add(object_mesh[k], pose(d, object_body[k]),
          int(k) == plan->target ? cv::Vec3b(40, 120, 230) : cv::Vec3b(160, 140, 90),
          uint16_t(k + 1));
    for (size_t k = 0; k < finger_mesh.size(); ++k)
      add(finger_mesh[k], pose(d, finger_body[k]), cv::Vec3b(60, 60, 70), 0);
    add(palm, pose(d, hand_body), cv::Vec3b(110, 110, 120), 0);
    return render_camera(items, cam).rgb;
  }
};

int body_id(const mjModel* m, const std::string& name) {
  return mj_name2id(m, mjOBJ_BODY, name.c_str());
}

}  // namespace

void validate(const SimOptions& o) {
  auto positive = [](const char* name, double v) {
    if (!(v > 0) || !std::isfinite(v)) fail("SimOptions: ", name, " must be > 0, got ", v);
  };
  auto non_negative = [](const char* name, double v) {
    if (!(v >= 0) || !std::isfinite(v)) fail("SimOptions: ", name, " must be >= 0, got ", v);
  };
  positive("timestep_s", o.timestep_s);
  if (o.timestep_s > 0.01) fail("SimOptions: timestep_s must be <= 0.01, got ", o.timestep_s);
  if (o.solver_iterations < 1 || o.solver_iterations > 1000)
    fail("SimOptions: solver_iterations must be in [1, 1000], got ", o.solver_iterations);
  positive("density_kg_m3", o.density_kg_m3);
  positive("friction", o.friction);
  non_negative("torsional_friction_m", o.torsional_friction_m);
  positive("table_friction", o.table_friction);
  positive("finger_force_n", o.finger_force_n);
  positive("finger_speed_m_s", o.finger_speed_m_s);
  positive("hand_mass_kg", o.hand_mass_kg);
  positive("finger_mass_kg", o.finger_mass_kg);
  positive("hand_stiffness_n_m", o.hand_stiffness_n_m);
  positive("finger_length_m", o.finger_length_m);
  positive("palm_thickness_m", o.palm_thickness_m);
  positive("contact_time_s", o.contact_time_s);
  if (!(o.contact_dmin > 0 && o.contact_dmin < 1 && o.contact_dmax > 0 && o.contact_dmax < 1))
    fail("SimOptions: contact_dmin ", o.contact_dmin, " and contact_dmax ", o.contact_dmax,
         " must be in (0, 1)");
  if (o.contact_time_s < 2 * o.timestep_s)
    fail("SimOptions: contact_time_s ", o.contact_time_s, " must be at least 2 timesteps (",
         2 * o.timestep_s, ")");
  positive("descent_stop_n", o.descent_stop_n);
  non_negative("clearance_m", o.clearance_m);
  non_negative("palm_margin_m", o.palm_margin_m);
  non_negative("approach_m", o.approach_m);
  non_negative("settle_s", o.settle_s);
  positive("descend_speed_m_s", o.descend_speed_m_s);
  positive("close_s", o.close_s);
  non_negative("lift_m", o.lift_m);
  positive("lift_s", o.lift_s);
  non_negative("hold_s", o.hold_s);
  non_negative("shake_amplitude_m", o.shake_amplitude_m);
  positive("shake_hz", o.shake_hz);
  if (o.shake_cycles < 0) fail("SimOptions: shake_cycles must be >= 0, got ", o.shake_cycles);
  non_negative("success_lift_m", o.success_lift_m);
  if (o.success_lift_m > o.lift_m)
    fail("SimOptions: success_lift_m ", o.success_lift_m, " exceeds lift_m ", o.lift_m);
  non_negative("frame_interval_s", o.frame_interval_s);
  if (o.frame_width_px < 16 || o.frame_height_px < 16 || o.frame_width_px > 4096 ||
      o.frame_height_px > 4096)
    fail("SimOptions: frame size ", o.frame_width_px, " x ", o.frame_height_px,
         " px is outside [16, 4096]");
}

SimGrasp sim_grasp(const Gripper& gripper, double u_px, double v_px, int angle_index,
                   int width_index) {
  if (angle_index < 0 || angle_index >= kNumAngles)
    fail("sim_grasp: angle index ", angle_index, " is outside [0, ", kNumAngles, ")");
  if (width_index < 0 || width_index >= kNumWidths)
    fail("sim_grasp: width index ", width_index, " is outside [0, ", kNumWidths, ")");
  return {u_px, v_px, angle_index * kAngleStepDeg * kPi / 180, gripper.width_m(width_index)};
}

std::string trial_mjcf(const SimWorld& world, const Gripper& gripper, const SimGrasp& grasp,
                       const SimOptions& options) {
  const TrialPlan p = plan_trial(world, gripper, grasp, options, "trial_mjcf");
  return build_mjcf(p, gripper, options, "trial_mjcf");
}

SimResult run_trial(const SimWorld& world, const Gripper& gripper, const SimGrasp& grasp,
                    const SimOptions& o) {
  const char* fn = "run_trial";
  const auto t_build = Clock::now();
  const TrialPlan p = plan_trial(world, gripper, grasp, o, fn);
  const std::string xml = build_mjcf(p, gripper, o, fn);
  ModelPtr model = compile(xml, fn);
  mjModel* m = model.get();
  DataPtr data(mj_makeData(m));
  mjData* d = data.get();
  set_masses(m, d, world, o);
  mj_resetData(m, d);

  SimResult r;
  r.target_label = world.bodies[size_t(p.target)].label;
  r.grasp_height_m = p.z_tip;
  const int nf = int(p.fingers.size());
  const int hand = body_id(m, "hand");
  const int target = body_id(m, "obj" + std::to_string(p.target));
  std::vector<int> finger_body(static_cast<size_t>(nf)), finger_act(static_cast<size_t>(nf));
  std::vector<char> is_finger(static_cast<size_t>(m->nbody), 0),
      is_object(static_cast<size_t>(m->nbody), 0);
  for (int k = 0; k < nf; ++k) {
    finger_body[size_t(k)] = body_id(m, "f" + std::to_string(k));
    finger_act[size_t(k)] = mj_name2id(m, mjOBJ_ACTUATOR, ("f" + std::to_string(k)).c_str());
    is_finger[size_t(finger_body[size_t(k)])] = 1;
    const int j = mj_name2id(m, mjOBJ_JOINT, ("f" + std::to_string(k)).c_str());
    d->qpos[m->jnt_qposadr[j]] = m->jnt_range[2 * j];  // the grasp's opening
  }
  for (size_t k = 0; k < world.bodies.size(); ++k)
    is_object[size_t(body_id(m, "obj" + std::to_string(k)))] = 1;
  const int act_x = mj_name2id(m, mjOBJ_ACTUATOR, "hx");
  const int act_y = mj_name2id(m, mjOBJ_ACTUATOR, "hy");
  const int act_z = mj_name2id(m, mjOBJ_ACTUATOR, "hz");
  const int jz = mj_name2id(m, mjOBJ_JOINT, "hz");
  d->qpos[m->jnt_qposadr[jz]] = p.z_start;
  // The hand carries its own weight (gravity compensation on the z slide).
  const double hand_weight = m->body_subtreemass[hand] * kGravity;
  // Velocity feed-forward cancels the servo's damping along a ramp (no lag behind the target).
  const double kv_z = m->dof_damping[m->jnt_dofadr[jz]];
  double target_x = 0, target_y = 0, target_z = p.z_start, speed_z = 0;
  double finger_ctrl = -o.finger_force_n;
  auto set_ctrl = [&] {
    d->ctrl[act_x] = target_x;
    d->ctrl[act_y] = target_y;
    d->ctrl[act_z] = target_z;
    for (int a : finger_act) d->ctrl[a] = finger_ctrl;
    d->qfrc_applied[m->jnt_dofadr[jz]] = hand_weight + kv_z * speed_z;
  };
  set_ctrl();
  mj_forward(m, d);
  r.build_ms = ms_since(t_build);
  const auto t_run = Clock::now();

  std::unique_ptr<FrameRenderer> frames;
  if (o.frames) {
    frames = std::make_unique<FrameRenderer>();
    frames->m = m;
    frames->plan = &p;
    for (size_t k = 0; k < world.bodies.size(); ++k) {
      frames->object_mesh.push_back(world.bodies[k].object.mesh());
      frames->object_body.push_back(body_id(m, "obj" + std::to_string(k)));
    }
    for (int k = 0; k < nf; ++k) {
      const FingerModel& f = p.fingers[size_t(k)];
      frames->finger_mesh.push_back(f.hull.empty() ? prism_soup(f.outline, 0, o.finger_length_m)
                                                   : convex_hull(f.hull).mesh());
      frames->finger_body.push_back(finger_body[size_t(k)]);
    }
    const double ph = p.palm_half;
    frames->palm = prism_soup({{-ph, -ph}, {ph, -ph}, {ph, ph}, {-ph, ph}}, o.finger_length_m,
                              o.finger_length_m + o.palm_thickness_m);
    frames->hand_body = hand;
    CameraRenderOptions& cam = frames->cam;
    cam.noise.enabled = false;
    const int w = o.frame_width_px, h = o.frame_height_px;
    cam.intrinsics = {0.9 * w, 0.9 * w, (w - 1) / 2.0, (h - 1) / 2.0, w, h};
    // Looking along the gripper's y axis (its fingers left and right), 30 degrees down.
    const Eigen::Vector3d look(p.xy.x(), p.xy.y(), p.z_tip + 0.04);
    const Eigen::Vector3d side(-std::sin(p.angle), std::cos(p.angle), 0);
    const double dist = 0.35 + 1.5 * p.palm_half;
    const Eigen::Vector3d eye =
        look - dist * std::cos(kPi / 6) * side + Eigen::Vector3d(0, 0, dist * std::sin(kPi / 6));
    cam.world_from_camera = look_at(eye, look);
  }
  double next_frame = o.frame_interval_s > 0 ? 0 : 1e30;
  auto capture = [&](const std::string& label) {
    if (!frames) return;
    r.frames.push_back(frames->render(d));
    r.frame_labels.push_back(label);
  };
  capture("start");

  // Every phase's length, generously: a trial that steps longer is stuck (never happens with
  // valid options; a guard so that nothing hangs).
  const double planned_s = o.settle_s + (p.z_start - p.z_tip) / o.descend_speed_m_s + 0.1 +
                           o.close_s + o.lift_s + o.hold_s + 2.0 * o.shake_cycles / o.shake_hz +
                           0.1;
  const int max_steps = int(2 * planned_s / o.timestep_s) + 1000;
  auto check_stable = [&] {
    // A full buffer drops contacts or constraints: the outcome would be made up.
    for (int w : {mjWARN_CONTACTFULL, mjWARN_CNSTRFULL})
      if (d->warning[w].number > 0)
        fail(fn, ": MuJoCo's ", w == mjWARN_CONTACTFULL ? "contact" : "constraint",
             " buffer overflowed at step ", r.steps, " (gripper '", gripper.name(), "', object '",
             world.bodies[size_t(p.target)].object.name, "', ", world.bodies.size(), " objects)");
    for (int w : {mjWARN_BADQACC, mjWARN_BADQVEL, mjWARN_BADQPOS})
      if (d->warning[w].number > 0)
        fail(fn, ": the simulation became unstable at step ", r.steps, " (gripper '",
             gripper.name(), "', object '", world.bodies[size_t(p.target)].object.name,
             "'); try a smaller timestep_s");
    if (r.steps > max_steps)
      fail(fn, ": the trial ran past ", max_steps, " steps (gripper '", gripper.name(),
           "', object '", world.bodies[size_t(p.target)].object.name, "')");
  };
  // Steps until simulated time t_end, calling `control(t)` before each step.
  auto run_until = [&](double t_end, const std::function<void(double)>& control) {
    while (d->time < t_end - 0.5 * o.timestep_s) {
      if (control) control(d->time);
      set_ctrl();
      mj_step(m, d);
      // MuJoCo resets the data (time back to 0) when it meets a bad number: stop at once.
      if (++r.steps > max_steps || d->warning[mjWARN_BADQACC].number > 0 ||
          d->warning[mjWARN_BADQVEL].number > 0 || d->warning[mjWARN_BADQPOS].number > 0 ||
          d->warning[mjWARN_CONTACTFULL].number > 0 || d->warning[mjWARN_CNSTRFULL].number > 0)
        check_stable();
      if (frames && d->time >= next_frame) {
        capture("t=" + num(std::round(d->time * 1000) / 1000));
        next_frame += o.frame_interval_s;
      }
    }
    check_stable();
  };
  auto com_z = [&] { return d->xipos[3 * target + 2]; };
  // Upward force (N) of the objects on the gripper.
  auto upward_force = [&] {
    double fz = 0;
    mjtNum f[6];
    for (int i = 0; i < d->ncon; ++i) {
      const mjContact& c = d->contact[i];
      const int b1 = m->geom_bodyid[c.geom1], b2 = m->geom_bodyid[c.geom2];
      const bool g1 = is_finger[size_t(b1)] || b1 == hand, g2 = is_finger[size_t(b2)] || b2 == hand;
      if (g1 == g2) continue;
      mj_contactForce(m, d, i, f);
      // f is in the contact frame (normal, tangents) and acts on geom2.
      const double on2 = f[0] * c.frame[2] + f[1] * c.frame[5] + f[2] * c.frame[8];
      fz += g2 ? on2 : -on2;
    }
    return fz;
  };
  // Finger-target contact points and how many fingers they involve; `any` counts gripper
  // contacts with any object.
  auto count_contacts = [&](int* fingers_touching, int* any) {
    int n = 0, all = 0;
    std::set<int> touching;
    for (int i = 0; i < d->ncon; ++i) {
      const mjContact& c = d->contact[i];
      const int b1 = m->geom_bodyid[c.geom1], b2 = m->geom_bodyid[c.geom2];
      const bool g1 = is_finger[size_t(b1)] || b1 == hand, g2 = is_finger[size_t(b2)] || b2 == hand;
      if ((g1 && is_object[size_t(b2)]) || (g2 && is_object[size_t(b1)])) ++all;
      const int other = is_finger[size_t(b1)] ? b2 : is_finger[size_t(b2)] ? b1 : -1;
      if (other == target) {
        ++n;
        touching.insert(is_finger[size_t(b1)] ? b1 : b2);
      }
    }
    if (fingers_touching) *fingers_touching = int(touching.size());
    if (any) *any = all;
    return n;
  };
  // Where the other objects rest after settling, to measure how far the grasp moved them.
  std::vector<std::pair<int, Eigen::Vector3d>> others_at_rest;
  auto others_rest = [&] {
    for (int b = 0; b < m->nbody; ++b)
      if (is_object[size_t(b)] && b != target)
        others_at_rest.push_back(
            {b, Eigen::Vector3d(d->xipos[3 * b], d->xipos[3 * b + 1], d->xipos[3 * b + 2])});
    r.others = int(others_at_rest.size());
  };
  auto finish = [&](const std::string& outcome) {
    for (const auto& [b, at] : others_at_rest) {
      const Eigen::Vector3d now(d->xipos[3 * b], d->xipos[3 * b + 1], d->xipos[3 * b + 2]);
      r.others_moved_m = std::max(r.others_moved_m, (now - at).norm());
    }
    r.object_height_m = com_z();
    r.lift_m = r.object_height_m - r.rest_height_m;
    r.contacts_end = count_contacts(nullptr, nullptr);
    r.success = outcome == "held";
    r.outcome = outcome;
    r.sim_time_s = d->time;
    capture("end");
    r.run_ms = ms_since(t_run);
    return r;
  };

  // 1. Settle.
  run_until(o.settle_s, nullptr);
  r.rest_height_m = com_z();
  others_rest();
  // 2. Descend to the grasp height, or until the gripper is pushed up by more than
  // descent_stop_n (it landed on something: it stays there, as a force-guarded robot would).
  {
    const double t0 = d->time, dur = (p.z_start - p.z_tip) / o.descend_speed_m_s;
    bool blocked = false;
    run_until(t0 + dur + 0.1, [&](double t) {
      if (blocked) return;
      if (upward_force() > o.descent_stop_n) {
        blocked = true;
        target_z = d->qpos[m->jnt_qposadr[jz]];
        speed_z = 0;
        return;
      }
      const double a = std::min(1.0, (t - t0) / std::max(dur, 1e-9));
      target_z = p.z_start - a * (p.z_start - p.z_tip);
      speed_z = a < 1 ? -o.descend_speed_m_s : 0;
    });
    speed_z = 0;
    r.descent_blocked = blocked;
    r.grasp_height_m = target_z;
    capture("descended");
  }
  // 3. Close: every finger pushes with the force limit until it stalls.
  finger_ctrl = o.finger_force_n;
  run_until(d->time + o.close_s, nullptr);
  int any = 0;
  r.contacts = count_contacts(&r.fingers_touching, &any);
  capture("closed");
  if (r.contacts == 0 && any == 0) return finish("not touched");
  // 4. Lift, 5. hold.
  {
    const double t0 = d->time;
    const double z0 = target_z, v = o.lift_m / o.lift_s;
    run_until(t0 + o.lift_s, [&](double t) {
      const double a = std::min(1.0, (t - t0) / o.lift_s);
      target_z = z0 + a * o.lift_m;
      speed_z = a < 1 ? v : 0;
    });
    target_z = z0 + o.lift_m;
    speed_z = 0;
    capture("lifted");
  }
  run_until(d->time + o.hold_s, nullptr);
  r.held_lift_m = com_z() - r.rest_height_m;
  capture("held");
  if (r.held_lift_m < o.success_lift_m)
    return finish(r.contacts == 0 ? "not touched" : "slipped during lift");
  // 6. Shake along the hand's x, then its y.
  if (o.shake_cycles > 0 && o.shake_amplitude_m > 0) {
    const double w = 2 * kPi * o.shake_hz, half = o.shake_cycles / o.shake_hz;
    const double t0 = d->time;
    run_until(t0 + 2 * half, [&](double t) {
      const double tau = t - t0;
      target_x = tau < half ? o.shake_amplitude_m * std::sin(w * tau) : 0;
      target_y = tau >= half ? o.shake_amplitude_m * std::sin(w * (tau - half)) : 0;
    });
    target_x = target_y = 0;
    run_until(d->time + 0.1, nullptr);
  }
  const double lift = com_z() - r.rest_height_m;
  const int held = count_contacts(nullptr, nullptr);
  return finish(lift >= o.success_lift_m && held > 0 ? "held" : "dropped in shake");
}

std::vector<SimJobResult> run_trials(const std::vector<SimJob>& jobs, const SimOptions& options,
                                     int threads) {
  validate(options);
  install_handlers();
  std::vector<SimJobResult> out(jobs.size());
  const int n = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 1) num_threads(n)
  for (long i = 0; i < long(jobs.size()); ++i) {
    SimJobResult& r = out[size_t(i)];
    try {
      const SimJob& job = jobs[size_t(i)];
      if (!job.world) fail("run_trials: job ", i, " has no world");
      if (!job.gripper) fail("run_trials: job ", i, " has no gripper");
      r.result = run_trial(*job.world, *job.gripper, job.grasp, options);
      r.ok = true;
    } catch (const std::exception& e) {
      r.ok = false;
      r.error = e.what();
    }
  }
  return out;
}

}  // namespace xg
