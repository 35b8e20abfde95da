#include "core/objects/families.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>

#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/objects/random.h"

namespace xg {

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using Dims = std::map<std::string, double>;
using Parts = std::vector<Part>;

// Reads a spec's dimensions, failing with the family and the name.
class DimReader {
 public:
  explicit DimReader(const ObjectSpec& spec) : spec_(spec) {}
  // A dimension that must be finite and > 0.
  double operator()(const std::string& name) const {
    auto it = spec_.dims.find(name);
    if (it == spec_.dims.end())
      fail("make_object: family '", spec_.family, "' needs dimension '", name, "'");
    if (!(std::isfinite(it->second) && it->second > 0))
      fail("make_object: family '", spec_.family, "' dimension '", name, "' = ", it->second,
           " is not positive");
    return it->second;
  }
  // A dimension that must lie in [lo, hi].
  double in(const std::string& name, double lo, double hi) const {
    const double v = (*this)(name);
    if (v < lo || v > hi)
      fail("make_object: family '", spec_.family, "' dimension '", name, "' = ", v, " is outside [",
           lo, ", ", hi, "]");
    return v;
  }
  // Fails unless `ok`, naming the relation.
  void require(bool ok, const std::string& relation) const {
    if (!ok) fail("make_object: family '", spec_.family, "' needs ", relation);
  }

 private:
  const ObjectSpec& spec_;
};

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Vector3d(x, y, z);
  return t;
}

Eigen::Isometry3d at(const Eigen::Matrix3d& r, double x, double y, double z) {
  Eigen::Isometry3d t = at(x, y, z);
  t.linear() = r;
  return t;
}

Part box(double x0, double y0, double z0, double x1, double y1, double z1) {
  return make_box_between({x0, y0, z0}, {x1, y1, z1});
}

// Regular polygon of `n` vertices on a circle of radius r, the first at angle `phase`.
std::vector<Vector2d> regular_polygon(int n, double r, double phase, Vector2d centre = {0, 0}) {
  std::vector<Vector2d> p;
  for (int k = 0; k < n; ++k) {
    const double a = phase + 2 * std::numbers::pi * k / n;
    p.push_back(centre + r * Vector2d(std::cos(a), std::sin(a)));
  }
  return p;
}

// Annulus r_in..r_out from z = 0 to `height` as kRoundSegments convex sector prisms, sharing
// the angles of the round parts (see primitives.h).
void annulus(Parts& parts, double r_in, double r_out, double z0, double height) {
  const int n = kRoundSegments;
  for (int j = 0; j < n; ++j) {
    const double a0 = (2 * j + 1 - n) * std::numbers::pi / n;
    const double a1 = j + 1 == n ? -a0 : (2 * j + 3 - n) * std::numbers::pi / n;
    const Vector2d e0(std::cos(a0), std::sin(a0)), e1(std::cos(a1), std::sin(a1));
    parts.push_back(make_prism({r_in * e0, r_out * e0, r_out * e1, r_in * e1}, height / 2,
                               at(0, 0, z0 + height / 2)));
  }
}

struct FamilyDef {
  FamilyInfo info;
  std::function<void(std::mt19937_64&, Dims&)> draw;
  std::function<Parts(const DimReader&)> build;
};

// ---- simple families ----

FamilyDef box_family() {
  return {{"box", Complexity::Simple, false},
          [](std::mt19937_64& g, Dims& d) {
            d["size_x_m"] = uniform(g, 0.02, 0.15);
            d["size_y_m"] = uniform(g, 0.02, 0.12);
            d["size_z_m"] = uniform(g, 0.015, 0.10);
          },
          [](const DimReader& d) {
            const double x = d("size_x_m"), y = d("size_y_m"), z = d("size_z_m");
            return Parts{box(-x / 2, -y / 2, 0, x / 2, y / 2, z)};
          }};
}

FamilyDef cylinder_family() {
  return {{"cylinder", Complexity::Simple, false},
          [](std::mt19937_64& g, Dims& d) {
            d["radius_m"] = uniform(g, 0.01, 0.05);
            d["height_m"] = uniform(g, 0.02, 0.15);
          },
          [](const DimReader& d) {
            const double r = d("radius_m"), h = d("height_m");
            return Parts{make_cylinder(r, h / 2, at(0, 0, h / 2))};
          }};
}

FamilyDef sphere_family() {
  return {{"sphere", Complexity::Simple, false},
          [](std::mt19937_64& g, Dims& d) { d["radius_m"] = uniform(g, 0.01, 0.05); },
          [](const DimReader& d) {
            const double r = d("radius_m");
            return Parts{make_sphere(r, at(0, 0, r))};
          }};
}

FamilyDef capsule_family() {  // lying along x
  return {{"capsule", Complexity::Simple, true},
          [](std::mt19937_64& g, Dims& d) {
            d["radius_m"] = uniform(g, 0.008, 0.03);
            d["length_m"] = uniform(g, 0.02, 0.12);  // straight segment
          },
          [](const DimReader& d) {
            const double r = d("radius_m"), l = d("length_m");
            return Parts{make_capsule(r, l / 2, at(quarter_turn_y(), 0, 0, r))};
          }};
}

FamilyDef ellipsoid_family() {  // semi-axes x >= y >= z, resting on the short axis
  return {{"ellipsoid", Complexity::Simple, true},
          [](std::mt19937_64& g, Dims& d) {
            const double a = uniform(g, 0.02, 0.08);
            const double b = a * uniform(g, 0.5, 1.0);
            const double c = b * uniform(g, 0.4, 1.0);
            d["semi_x_m"] = a;
            d["semi_y_m"] = b;
            d["semi_z_m"] = c;
          },
          [](const DimReader& d) {
            const Vector3d s(d("semi_x_m"), d("semi_y_m"), d("semi_z_m"));
            return Parts{make_ellipsoid(s, at(0, 0, s.z()))};
          }};
}

FamilyDef triangular_prism_family() {  // standing on a triangle
  return {{"triangular_prism", Complexity::Simple, false},
          [](std::mt19937_64& g, Dims& d) {
            d["base_m"] = uniform(g, 0.02, 0.08);
            d["apex_fraction"] = uniform(g, 0.25, 0.75);
            d["apex_height_fraction"] = uniform(g, 0.6, 1.0);
            d["length_m"] = uniform(g, 0.02, 0.12);
          },
          [](const DimReader& d) {
            const double b = d("base_m"), s = d.in("apex_fraction", 0, 1);
            const double h = b * d.in("apex_height_fraction", 0, 2), l = d("length_m");
            return Parts{make_prism({{0, 0}, {b, 0}, {s * b, h}}, l / 2, at(0, 0, l / 2))};
          }};
}

FamilyDef hexagonal_prism_family() {  // standing on a hexagon
  return {{"hexagonal_prism", Complexity::Simple, true},
          [](std::mt19937_64& g, Dims& d) {
            d["circumradius_m"] = uniform(g, 0.01, 0.05);
            d["height_m"] = uniform(g, 0.01, 0.15);
          },
          [](const DimReader& d) {
            const double r = d("circumradius_m"), h = d("height_m");
            return Parts{make_prism(regular_polygon(6, r, 0), h / 2, at(0, 0, h / 2))};
          }};
}

// ---- complex families ----

FamilyDef mug_family() {  // hollow cup standing upright, handle towards +x
  return {{"mug", Complexity::Complex, false},
          [](std::mt19937_64& g, Dims& d) {
            d["radius_m"] = uniform(g, 0.03, 0.05);
            d["height_m"] = uniform(g, 0.06, 0.12);
            d["wall_m"] = uniform(g, 0.003, 0.006);
            d["bottom_m"] = uniform(g, 0.004, 0.008);
            d["handle_reach_m"] = uniform(g, 0.018, 0.03);
            d["handle_thickness_m"] = uniform(g, 0.006, 0.01);
            d["handle_width_m"] = uniform(g, 0.008, 0.016);
          },
          [](const DimReader& d) {
            const double r = d("radius_m"), h = d("height_m"), wall = d("wall_m");
            const double bottom = d("bottom_m"), reach = d("handle_reach_m");
            const double t = d("handle_thickness_m"), w = d("handle_width_m");
            d.require(wall < r / 2, "wall_m < radius_m / 2");
            d.require(bottom < h / 2, "bottom_m < height_m / 2");
            d.require(
                t < reach && 3 * t < 0.65 * h,
                "handle_thickness_m < handle_reach_m and 3 * handle_thickness_m < 0.65 * height_m");
            Parts parts{make_cylinder(r, bottom / 2, at(0, 0, bottom / 2))};
            annulus(parts, r - wall, r, bottom, h - bottom);
            const double x0 = r - wall, x1 = r + reach;  // arms start inside the wall
            const double z0 = 0.2 * h, z1 = 0.85 * h;
            parts.push_back(box(x0, -w / 2, z0, x1, w / 2, z0 + t));
            parts.push_back(box(x0, -w / 2, z1 - t, x1, w / 2, z1));
            parts.push_back(box(x1 - t, -w / 2, z0, x1, w / 2, z1));
            return parts;
          }};
}

FamilyDef l_shape_family() {  // lying flat: arms along +x and +y from a shared corner
  return {{"l_shape", Complexity::Complex, false},
          [](std::mt19937_64& g, Dims& d) {
            d["length_x_m"] = uniform(g, 0.05, 0.15);
            d["length_y_m"] = uniform(g, 0.04, 0.12);
            d["width_m"] = uniform(g, 0.012, 0.035);
            d["thickness_m"] = uniform(g, 0.006, 0.03);
          },
          [](const DimReader& d) {
            const double lx = d("length_x_m"), ly = d("length_y_m"), w = d("width_m");
            const double t = d("thickness_m");
            d.require(w < lx && w < ly, "width_m < length_x_m and length_y_m");
            return Parts{box(0, 0, 0, lx, w, t), box(0, 0, 0, w, ly, t)};
          }};
}

FamilyDef t_shape_family() {  // lying flat: bar along x, stem along -y
  return {{"t_shape", Complexity::Complex, true},
          [](std::mt19937_64& g, Dims& d) {
            d["bar_length_m"] = uniform(g, 0.05, 0.15);
            d["stem_length_m"] = uniform(g, 0.04, 0.12);
            d["width_m"] = uniform(g, 0.012, 0.035);
            d["thickness_m"] = uniform(g, 0.006, 0.03);
          },
          [](const DimReader& d) {
            const double lb = d("bar_length_m"), ls = d("stem_length_m"), w = d("width_m");
            const double t = d("thickness_m");
            d.require(w < lb, "width_m < bar_length_m");
            return Parts{box(-lb / 2, 0, 0, lb / 2, w, t), box(-w / 2, -ls, 0, w / 2, w, t)};
          }};
}

FamilyDef u_shape_family() {  // lying flat: base along x, arms along +y
  return {{"u_shape", Complexity::Complex, false},
          [](std::mt19937_64& g, Dims& d) {
            const double base = uniform(g, 0.05, 0.14);
            d["base_length_m"] = base;
            d["arm_length_m"] = uniform(g, 0.04, 0.12);
            d["width_m"] = uniform(g, 0.012, std::min(0.035, base / 3.5));
            d["thickness_m"] = uniform(g, 0.006, 0.03);
          },
          [](const DimReader& d) {
            const double lb = d("base_length_m"), la = d("arm_length_m"), w = d("width_m");
            const double t = d("thickness_m");
            d.require(3 * w < lb && w < la,
                      "3 * width_m < base_length_m and width_m < arm_length_m");
            return Parts{box(-lb / 2, 0, 0, lb / 2, w, t), box(-lb / 2, 0, 0, -lb / 2 + w, la, t),
                         box(lb / 2 - w, 0, 0, lb / 2, la, t)};
          }};
}

FamilyDef hammer_family() {  // lying flat: handle along x, head across at +x
  return {{"hammer", Complexity::Complex, false},
          [](std::mt19937_64& g, Dims& d) {
            d["handle_length_m"] = uniform(g, 0.10, 0.16);
            d["handle_width_m"] = uniform(g, 0.015, 0.028);
            const double th = uniform(g, 0.012, 0.022);
            d["handle_thickness_m"] = th;
            d["head_length_m"] = uniform(g, 0.05, 0.09);
            d["head_width_m"] = uniform(g, 0.018, 0.032);
            d["head_thickness_m"] = th + uniform(g, 0.004, 0.012);
          },
          [](const DimReader& d) {
            const double lh = d("handle_length_m"), wh = d("handle_width_m");
            const double th = d("handle_thickness_m"), hl = d("head_length_m");
            const double hw = d("head_width_m"), ht = d("head_thickness_m");
            d.require(wh < hl, "handle_width_m < head_length_m");
            return Parts{box(0, -wh / 2, 0, lh, wh / 2, th),
                         box(lh - hw / 2, -hl / 2, 0, lh + hw / 2, hl / 2, ht)};
          }};
}

FamilyDef wrench_family() {  // lying flat: open jaw at +x, solid octagonal end at -x
  return {{"wrench", Complexity::Complex, true},
          [](std::mt19937_64& g, Dims& d) {
            d["handle_length_m"] = uniform(g, 0.08, 0.14);
            d["handle_width_m"] = uniform(g, 0.012, 0.022);
            d["thickness_m"] = uniform(g, 0.004, 0.01);
            d["jaw_opening_m"] = uniform(g, 0.008, 0.02);
            d["jaw_length_m"] = uniform(g, 0.015, 0.025);
            d["jaw_width_m"] = uniform(g, 0.007, 0.012);
            d["end_radius_m"] = uniform(g, 0.012, 0.02);
          },
          [](const DimReader& d) {
            const double l = d("handle_length_m"), hw = d("handle_width_m");
            const double t = d("thickness_m"), o = d("jaw_opening_m"), jl = d("jaw_length_m");
            const double jw = d("jaw_width_m"), re = d("end_radius_m");
            d.require(hw < o + 2 * jw, "handle_width_m < jaw_opening_m + 2 * jaw_width_m");
            d.require(hw < 2 * re * std::cos(std::numbers::pi / 8),
                      "handle_width_m < the end's width");
            const double xb = l / 2, back = jw, ymax = o / 2 + jw;
            return Parts{box(-l / 2, -hw / 2, 0, xb + back / 2, hw / 2, t),    // handle
                         box(xb, -ymax, 0, xb + back, ymax, t),                // jaw back
                         box(xb + back, o / 2, 0, xb + back + jl, ymax, t),    // upper jaw
                         box(xb + back, -ymax, 0, xb + back + jl, -o / 2, t),  // lower jaw
                         make_prism(regular_polygon(8, re, std::numbers::pi / 8), t / 2,
                                    at(-l / 2, 0, t / 2))};  // solid end
          }};
}

FamilyDef spatula_family() {  // lying flat: handle along x, thin blade at +x
  return {{"spatula", Complexity::Complex, false},
          [](std::mt19937_64& g, Dims& d) {
            d["handle_length_m"] = uniform(g, 0.08, 0.12);
            d["handle_width_m"] = uniform(g, 0.012, 0.02);
            d["handle_thickness_m"] = uniform(g, 0.008, 0.015);
            d["blade_length_m"] = uniform(g, 0.05, 0.075);
            d["blade_width_m"] = uniform(g, 0.04, 0.08);
            d["blade_thickness_m"] = uniform(g, 0.003, 0.005);
          },
          [](const DimReader& d) {
            const double lh = d("handle_length_m"), wh = d("handle_width_m");
            const double th = d("handle_thickness_m"), lb = d("blade_length_m");
            const double wb = d("blade_width_m"), tb = d("blade_thickness_m");
            const double overlap = std::min(0.005, lh / 4);
            return Parts{box(0, -wh / 2, 0, lh, wh / 2, th),
                         box(lh - overlap, -wb / 2, 0, lh + lb, wb / 2, tb)};
          }};
}

FamilyDef ring_family() {  // lying flat
  return {{"ring", Complexity::Complex, false},
          [](std::mt19937_64& g, Dims& d) {
            const double r = uniform(g, 0.02, 0.06);
            d["outer_radius_m"] = r;
            d["inner_radius_m"] = r * uniform(g, 0.5, 0.8);
            d["thickness_m"] = uniform(g, 0.005, 0.02);
          },
          [](const DimReader& d) {
            const double ro = d("outer_radius_m"), ri = d("inner_radius_m");
            d.require(ri < ro, "inner_radius_m < outer_radius_m");
            Parts parts;
            annulus(parts, ri, ro, 0, d("thickness_m"));
            return parts;
          }};
}

FamilyDef cross_family() {  // lying flat: bar along x crossing a bar along y
  return {{"cross", Complexity::Complex, false},
          [](std::mt19937_64& g, Dims& d) {
            d["length_x_m"] = uniform(g, 0.05, 0.15);
            d["length_y_m"] = uniform(g, 0.05, 0.15);
            d["cross_fraction"] = uniform(g, 0.3, 0.5);  // where along y the bars cross
            d["width_m"] = uniform(g, 0.012, 0.03);
            d["thickness_m"] = uniform(g, 0.006, 0.025);
          },
          [](const DimReader& d) {
            const double lx = d("length_x_m"), ly = d("length_y_m");
            const double f = d.in("cross_fraction", 0, 1), w = d("width_m");
            const double t = d("thickness_m");
            d.require(w < lx && w < ly, "width_m < both lengths");
            const double yc = -ly / 2 + f * ly;
            return Parts{box(-lx / 2, yc - w / 2, 0, lx / 2, yc + w / 2, t),
                         box(-w / 2, -ly / 2, 0, w / 2, ly / 2, t)};
          }};
}

FamilyDef star_family() {  // lying flat: convex centre polygon plus one triangle per point
  return {{"star", Complexity::Complex, true},
          [](std::mt19937_64& g, Dims& d) {
            d["points"] = static_cast<double>(uniform_int(g, 5, 6));
            const double r = uniform(g, 0.025, 0.08);
            d["outer_radius_m"] = r;
            d["inner_radius_m"] = r * uniform(g, 0.4, 0.55);
            d["thickness_m"] = uniform(g, 0.006, 0.025);
          },
          [](const DimReader& d) {
            const double pts = d.in("points", 3, 12);
            d.require(pts == std::floor(pts), "a whole number of points");
            const int n = static_cast<int>(pts);
            const double ro = d("outer_radius_m"), ri = d("inner_radius_m");
            const double t = d("thickness_m");
            d.require(ri * std::cos(std::numbers::pi / n) < ro,
                      "inner_radius_m * cos(pi / points) < outer_radius_m");
            const auto inner = regular_polygon(n, ri, -std::numbers::pi / n);
            const auto tips = regular_polygon(n, ro, 0);
            Parts parts{make_prism(inner, t / 2, at(0, 0, t / 2))};
            for (int k = 0; k < n; ++k)
              parts.push_back(
                  make_prism({inner[k], tips[k], inner[(k + 1) % n]}, t / 2, at(0, 0, t / 2)));
            return parts;
          }};
}

FamilyDef bottle_family() {  // standing: body, shoulder (frustum), neck, cap
  return {{"bottle", Complexity::Complex, false},
          [](std::mt19937_64& g, Dims& d) {
            const double r = uniform(g, 0.02, 0.04);
            d["radius_m"] = r;
            d["body_height_m"] = uniform(g, 0.06, 0.12);
            d["shoulder_height_m"] = uniform(g, 0.012, 0.03);
            d["neck_radius_m"] = r * uniform(g, 0.35, 0.5);
            d["neck_height_m"] = uniform(g, 0.015, 0.035);
            d["cap_height_m"] = uniform(g, 0.008, 0.015);
          },
          [](const DimReader& d) {
            const double r = d("radius_m"), hb = d("body_height_m"), hs = d("shoulder_height_m");
            const double rn = d("neck_radius_m"), hn = d("neck_height_m");
            const double hc = d("cap_height_m"), rc = 1.2 * rn;
            d.require(rc < r, "1.2 * neck_radius_m < radius_m");
            return Parts{make_cylinder(r, hb / 2, at(0, 0, hb / 2)),
                         make_frustum(r, rn, hs / 2, at(0, 0, hb + hs / 2)),
                         make_cylinder(rn, hn / 2, at(0, 0, hb + hs + hn / 2)),
                         make_cylinder(rc, hc / 2, at(0, 0, hb + hs + hn + hc / 2))};
          }};
}

const std::vector<FamilyDef>& defs() {
  static const std::vector<FamilyDef> all = {box_family(),
                                             cylinder_family(),
                                             sphere_family(),
                                             capsule_family(),
                                             ellipsoid_family(),
                                             triangular_prism_family(),
                                             hexagonal_prism_family(),
                                             mug_family(),
                                             l_shape_family(),
                                             t_shape_family(),
                                             u_shape_family(),
                                             hammer_family(),
                                             wrench_family(),
                                             spatula_family(),
                                             ring_family(),
                                             cross_family(),
                                             star_family(),
                                             bottle_family()};
  return all;
}

const FamilyDef& def(const std::string& family, const char* fn) {
  for (const auto& d : defs())
    if (d.info.name == family) return d;
  fail(fn, ": unknown object family '", family, "'");
}

std::string hex(uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

}  // namespace

std::string split_name(Split split) {
  return split == Split::Train ? "train" : "test";
}

Split parse_split(const std::string& name) {
  if (name == "train") return Split::Train;
  if (name == "test") return Split::Test;
  fail("parse_split: unknown split '", name, "' (train or test)");
}

const std::vector<FamilyInfo>& all_families() {
  static const std::vector<FamilyInfo> infos = [] {
    std::vector<FamilyInfo> v;
    for (const auto& d : defs()) v.push_back(d.info);
    return v;
  }();
  return infos;
}

const FamilyInfo& family_info(const std::string& family) {
  return def(family, "family_info").info;
}

std::vector<std::string> families(Split split) {
  std::vector<std::string> names;
  for (const auto& f : all_families())
    if (split == Split::Test || !f.test_only) names.push_back(f.name);
  return names;
}

ObjectSpec random_spec(const std::string& family, uint64_t seed) {
  const FamilyDef& d = def(family, "random_spec");
  std::mt19937_64 rng(mix64(seed ^ fnv1a64(family)));
  ObjectSpec spec;
  spec.family = family;
  spec.complexity = d.info.complexity;
  spec.seed = seed;
  d.draw(rng, spec.dims);
  return spec;
}

uint64_t split_seed(Split split, uint64_t seed) {
  return mix64(2 * seed + (split == Split::Test ? 1 : 0));
}

ObjectSpec sample_object(Split split, uint64_t seed) {
  const uint64_t s = split_seed(split, seed);
  const auto names = families(split);
  std::mt19937_64 rng(s);
  const auto pick = uniform_int(rng, 0, static_cast<int64_t>(names.size()) - 1);
  return random_spec(names[static_cast<size_t>(pick)], s);
}

Object make_object(const ObjectSpec& spec) {
  const FamilyDef& d = def(spec.family, "make_object");
  Object object;
  object.family = spec.family;
  object.complexity = d.info.complexity;
  object.name = spec.family + "-" + hex(spec.seed);
  object.parts = d.build(DimReader(spec));
  finalize_object(object);
  return object;
}

Object make_object(const std::string& family, uint64_t seed) {
  return make_object(random_spec(family, seed));
}

}  // namespace xg
