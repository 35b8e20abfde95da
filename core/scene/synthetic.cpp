#include "core/scene/synthetic.h"

#include <algorithm>
#include <cmath>

#include "core/common/error.h"
#include "core/objects/primitives.h"
#include "core/objects/random.h"
#include "core/objects/rest_pose.h"

namespace xg {

namespace {

const cv::Vec3b kPalette[] = {{40, 60, 200},   {60, 170, 60},  {200, 120, 40}, {40, 190, 220},
                              {170, 60, 160},  {200, 200, 60}, {90, 90, 90},   {30, 120, 240},
                              {230, 230, 230}, {120, 40, 40}};

// ---- Realism (SceneRealism) ----

cv::Vec3b hsv_bgr(double h_deg, double sat, double val) {
  h_deg = std::fmod(std::fmod(h_deg, 360) + 360, 360);
  const double c = val * sat, x = c * (1 - std::abs(std::fmod(h_deg / 60, 2) - 1)), m = val - c;
  double r = 0, g = 0, b = 0;
  switch (int(h_deg / 60) % 6) {
    case 0:
      r = c, g = x;
      break;
    case 1:
      r = x, g = c;
      break;
    case 2:
      g = c, b = x;
      break;
    case 3:
      g = x, b = c;
      break;
    case 4:
      r = x, b = c;
      break;
    default:
      r = c, b = x;
      break;
  }
  auto q = [&](double t) { return uint8_t(std::clamp(std::lround(255 * (t + m)), 0L, 255L)); };
  return {q(b), q(g), q(r)};
}

cv::Vec3b scaled(cv::Vec3b c, double f) {
  return {uint8_t(std::clamp(c[0] * f, 0.0, 255.0)), uint8_t(std::clamp(c[1] * f, 0.0, 255.0)),
          uint8_t(std::clamp(c[2] * f, 0.0, 255.0))};
}

// Any colour: hue uniform, a third nearly grey, brightness 0.08-1.
cv::Vec3b random_colour(std::mt19937_64& r) {
  const double h = uniform(r, 0, 360);
  const double sat = uniform(r, 0, 1) < 0.33 ? uniform(r, 0, 0.15) : uniform(r, 0.2, 1);
  return hsv_bgr(h, sat, uniform(r, 0.08, 1));
}

// Table tops: plain, mottled, wood, laminate or cloth; mostly unsaturated or wood tones.
void random_table(std::mt19937_64& r, cv::Vec3b& colour, Material& m) {
  const double kind = uniform(r, 0, 1);
  m.seed = uint32_t(r());
  m.angle_rad = uniform(r, 0, M_PI);
  m.contrast = uniform(r, 0.3, 1);
  if (kind < 0.2 || kind >= 0.45) {  // wood-like tones for wood and laminate, else anything
    colour = kind < 0.2
                 ? random_colour(r)
                 : hsv_bgr(uniform(r, 15, 45), uniform(r, 0.25, 0.75), uniform(r, 0.25, 0.9));
  } else {
    colour = hsv_bgr(uniform(r, 0, 360), uniform(r, 0, 0.35), uniform(r, 0.1, 0.95));
  }
  m.colour2 = uniform(r, 0, 1) < 0.7 ? scaled(colour, uniform(r, 0.5, 1.4)) : random_colour(r);
  if (kind < 0.2) {
    m.pattern = Pattern::Flat;
  } else if (kind < 0.45) {
    m.pattern = Pattern::Noise;
    m.scale_m = uniform(r, 0.003, 0.05);
  } else if (kind < 0.65) {
    m.pattern = Pattern::Wood;
    m.scale_m = uniform(r, 0.004, 0.02);
  } else if (kind < 0.85) {
    m.pattern = Pattern::Laminate;
    m.scale_m = uniform(r, 0.01, 0.04);
  } else {
    m.pattern = Pattern::Cloth;
    m.scale_m = uniform(r, 0.002, 0.008);
    colour = random_colour(r);
    m.colour2 = scaled(colour, uniform(r, 0.6, 0.9));
  }
}

void random_object_look(std::mt19937_64& r, const SceneRealism& z, RenderItem& item) {
  item.colour = random_colour(r);
  Material& m = item.material;
  m.seed = uint32_t(r());
  if (uniform(r, 0, 1) < z.textured_object_fraction) {
    const double kind = uniform(r, 0, 1);
    m.pattern = kind < 0.4 ? Pattern::Noise : kind < 0.75 ? Pattern::Stripes : Pattern::Cloth;
    m.scale_m = uniform(r, 0.003, 0.03);
    m.angle_rad = uniform(r, 0, M_PI);
    m.contrast = uniform(r, 0.3, 1);
    m.colour2 =
        uniform(r, 0, 1) < 0.5 ? random_colour(r) : scaled(item.colour, uniform(r, 0.3, 1.6));
  }
  if (uniform(r, 0, 1) < z.shiny_object_fraction) m.depth_dropout = uniform(r, 0.2, 0.9);
}

struct SensorModel {
  const char* name;
  int width, height;
  double fx_lo, fx_hi;
  double sigma_base, sigma_quad, baseline, inverse_step, flying, dark_threshold, dark_dropout,
      dropout;
  int edge_px, max_shift_px;
};

// Common RGB-D sensors at 640 px (colour-aligned depth unless said otherwise). Each value is
// scaled by 0.7-1.3 per scene.
const SensorModel kSensors[] = {
    {"realsense-d435", 640, 480, 600, 620, 0.001, 0.003, 0.05, 0.004, 0.3, 0.12, 0.5, 0.01, 1, 3},
    {"realsense-d435-depth", 640, 480, 380, 392, 0.001, 0.003, 0.05, 0.004, 0.3, 0.12, 0.5, 0.01, 1,
     3},
    {"realsense-sr300", 640, 480, 470, 620, 0.0007, 0.004, 0.025, 0.002, 0.3, 0.2, 0.7, 0.015, 1,
     3},
    {"kinect-v1", 640, 480, 520, 585, 0.0015, 0.0025, 0.075, 0.0028, 0.2, 0.1, 0.4, 0.01, 1, 4},
    {"kinect-azure-nfov", 640, 576, 500, 510, 0.0008, 0.0015, 0.0, 0.0, 0.6, 0.15, 0.6, 0.005, 0,
     2},
    {"structured-light", 640, 480, 560, 620, 0.0002, 0.0005, 0.12, 0.0003, 0.1, 0.08, 0.5, 0.003, 0,
     1},
};

// Four walls of a bin whose inside is the canvas grown by `gap` on each side.
std::vector<RenderItem> bin_walls(std::mt19937_64& r, double half_x, double half_y,
                                  const Eigen::Vector2d& c, cv::Vec3b colour, const Material& m) {
  const double gap = uniform(r, 0.0, 0.03), height = uniform(r, 0.05, 0.2), t = 0.01;
  const double ix = half_x + gap, iy = half_y + gap;
  std::vector<RenderItem> out;
  const Eigen::Vector3d lo[4] = {
      {-ix - t, -iy - t, 0}, {ix, -iy - t, 0}, {-ix - t, -iy - t, 0}, {-ix - t, iy, 0}};
  const Eigen::Vector3d hi[4] = {{-ix, iy + t, height},
                                 {ix + t, iy + t, height},
                                 {ix + t, -iy, height},
                                 {ix + t, iy + t, height}};
  for (int k = 0; k < 4; ++k) {
    RenderItem w;
    const Eigen::Vector3d off(c.x(), c.y(), 0);
    w.mesh = make_box_between(lo[k] + off, hi[k] + off).mesh;
    w.colour = colour;
    w.material = m;
    w.material.angle_rad += M_PI / 2;
    out.push_back(std::move(w));
  }
  return out;
}

}  // namespace

SyntheticScene generate_scene(const SyntheticSceneOptions& o) {
  if (o.max_objects < 1 || o.max_objects > 20)
    fail("generate_scene: max_objects must be in [1, 20], got ", o.max_objects);
  std::mt19937_64 rng(mix64(o.seed * 0x2545F4914F6CDD1DULL + (o.split == Split::Test ? 1 : 0)));
  int wanted = 1;
  if (o.max_objects > 1 && uniform(rng, 0, 1) < o.multi_fraction)
    wanted = int(uniform_int(rng, 2, o.max_objects));
  const bool each_once = o.each_user_object_once && !o.user_objects.empty();
  if (each_once) wanted = int(o.user_objects.size());
  const double half_x = o.view.cols * o.view.m_per_px / 2,
               half_y = o.view.rows * o.view.m_per_px / 2;
  const double edge = 0.012;  // keep objects this far inside the view

  SyntheticScene out;
  std::vector<std::pair<Eigen::Vector2d, double>> placed;  // centre, footprint radius
  std::vector<uint64_t> seeds;
  uint64_t object_seed = o.seed * 64;
  const int attempts = each_once ? 40 * wanted : 40;
  for (int attempt = 0; attempt < attempts && int(out.objects.size()) < wanted; ++attempt) {
    ObjectSpec spec;
    Object obj;
    if (o.user_objects.empty()) {
      spec = sample_object(o.split, object_seed++);
      obj = make_object(spec);
    } else if (each_once) {
      obj = o.user_objects[out.objects.size()];
    } else {
      obj = o.user_objects[size_t(uniform_int(rng, 0, int64_t(o.user_objects.size()) - 1))];
    }
    Eigen::Isometry3d pose;
    if (o.rest_pose_rank >= 0) {
      RestPoses rest = compute_rest_poses(obj);
      std::vector<const RestFace*> ranked;
      for (const auto& f : rest.stable) ranked.push_back(&f);
      std::stable_sort(ranked.begin(), ranked.end(), [](const RestFace* a, const RestFace* b) {
        return a->probability > b->probability;
      });
      const RestFace* face = ranked[std::min<size_t>(size_t(o.rest_pose_rank), ranked.size() - 1)];
      pose = rest_pose_on_face(rest, face->hull_face, uniform(rng, 0, 2 * M_PI));
    } else {
      pose = random_rest_pose(obj, rng);
    }
    double radius = 0;
    for (const auto& v : obj.mesh().vertices)
      radius = std::max(radius, (pose * v).head<2>().norm());
    if (radius > std::min(half_x, half_y) - edge) continue;  // too big for this view
    bool ok = false;
    Eigen::Vector2d centre;
    for (int tries = 0; tries < 30 && !ok; ++tries) {
      centre = {uniform(rng, -half_x + edge + radius, half_x - edge - radius),
                uniform(rng, -half_y + edge + radius, half_y - edge - radius)};
      if (out.objects.empty()) centre *= 0.5;  // the first object near the middle
      ok = true;
      for (const auto& [c, r] : placed) ok = ok && (c - centre).norm() > r + radius + o.gap_m;
    }
    if (!ok) continue;
    pose.pretranslate(Eigen::Vector3d(centre.x(), centre.y(), 0) +
                      Eigen::Vector3d(o.view.centre_xy.x(), o.view.centre_xy.y(), 0));
    placed.push_back({centre, radius});
    RenderItem item;
    for (const auto& v : obj.mesh().vertices) item.mesh.vertices.push_back(pose * v);
    item.label = uint16_t(out.objects.size() + 1);
    item.colour = kPalette[uniform_int(rng, 0, std::size(kPalette) - 1)];
    out.items.push_back(std::move(item));
    out.poses.push_back(pose);
    out.objects.push_back(std::move(obj));
    seeds.push_back(spec.seed);
  }
  if (out.objects.empty())
    fail("generate_scene: no object fits a ", o.view.cols, " x ", o.view.rows, " px view");
  if (each_once && int(out.objects.size()) < wanted)
    fail("generate_scene: placed ", out.objects.size(), " of the ", wanted, " objects ('",
         o.user_objects[out.objects.size()].name, "' did not fit a ", o.view.cols, " x ",
         o.view.rows, " px view at ", o.view.m_per_px * 1000, " mm/px beside the others)");

  // Realism: everything from a generator of its own, after the objects were placed.
  const SceneRealism& z = o.realism;
  std::mt19937_64 look(mix64(o.seed ^ 0x7265616c69736d21ULL) + (o.split == Split::Test ? 1 : 0));
  TopDownOptions view = o.view;
  const size_t n_main = out.objects.size();
  if (z.enabled) {
    for (auto& item : out.items) random_object_look(look, z, item);
    // Objects cut by the canvas edge, labelled like the others (they are objects; the canvas
    // shows part of them).
    if (o.user_objects.empty() && uniform(look, 0, 1) < z.edge_object_fraction) {
      const int wanted_edge = int(uniform_int(look, 1, 2));
      for (int tries = 0, added = 0; tries < 8 && added < wanted_edge; ++tries) {
        ObjectSpec spec = sample_object(o.split, o.seed * 64 + 40 + uint64_t(tries));
        Object obj = make_object(spec);
        Eigen::Isometry3d pose = random_rest_pose(obj, look);
        double radius = 0;
        for (const auto& v : obj.mesh().vertices)
          radius = std::max(radius, (pose * v).head<2>().norm());
        if (radius > 0.6 * std::min(half_x, half_y)) continue;
        const int side = int(uniform_int(look, 0, 3));
        const double along = uniform(look, -0.9, 0.9), across = uniform(look, -0.6, 0.3) * radius;
        const Eigen::Vector2d centre =
            side < 2 ? Eigen::Vector2d((side == 0 ? -1 : 1) * (half_x + across), along * half_y)
                     : Eigen::Vector2d(along * half_x, (side == 2 ? -1 : 1) * (half_y + across));
        bool ok = true;
        for (const auto& [c, r] : placed) ok = ok && (c - centre).norm() > r + radius + o.gap_m;
        if (!ok) continue;
        pose.pretranslate(Eigen::Vector3d(centre.x() + o.view.centre_xy.x(),
                                          centre.y() + o.view.centre_xy.y(), 0));
        placed.push_back({centre, radius});
        RenderItem item;
        for (const auto& v : obj.mesh().vertices) item.mesh.vertices.push_back(pose * v);
        item.label = uint16_t(out.objects.size() + 1);
        random_object_look(look, z, item);
        out.items.push_back(std::move(item));
        out.poses.push_back(pose);
        out.objects.push_back(std::move(obj));
        seeds.push_back(spec.seed);
        ++added;
      }
    }
    random_table(look, view.table_colour, view.table_material);
    const Eigen::Vector2d c = o.view.centre_xy;
    if (uniform(look, 0, 1) < z.bin_fraction) {  // a tote: floor and walls of one plastic
      const cv::Vec3b plastic =
          uniform(look, 0, 1) < 0.6
              ? hsv_bgr(uniform(look, 0, 360), uniform(look, 0.5, 1), uniform(look, 0.25, 0.9))
              : hsv_bgr(0, 0, uniform(look, 0.05, 0.95));
      view.table_colour = plastic;
      view.table_material = Material{};
      view.table_material.pattern = Pattern::Noise;
      view.table_material.colour2 = scaled(plastic, uniform(look, 0.7, 1.2));
      view.table_material.scale_m = uniform(look, 0.002, 0.02);
      view.table_material.contrast = uniform(look, 0, 0.6);
      view.table_material.seed = uint32_t(look());
      const cv::Vec3b wall = uniform(look, 0, 1) < 0.75 ? plastic : random_colour(look);
      out.surroundings = bin_walls(look, half_x, half_y, c, wall, view.table_material);
    } else if (uniform(look, 0, 1) < z.clutter_fraction) {  // distractors beyond the canvas
      const int n = int(uniform_int(look, 1, 4));
      for (int k = 0; k < n; ++k) {
        Object obj = make_object(sample_object(o.split, o.seed * 64 + 48 + uint64_t(k)));
        Eigen::Isometry3d pose = random_rest_pose(obj, look);
        double radius = 0;
        for (const auto& v : obj.mesh().vertices)
          radius = std::max(radius, (pose * v).head<2>().norm());
        const int side = int(uniform_int(look, 0, 3));
        const double along = uniform(look, -1.3, 1.3), out_by = radius + uniform(look, 0.003, 0.08);
        const Eigen::Vector2d at =
            side < 2 ? Eigen::Vector2d((side == 0 ? -1 : 1) * (half_x + out_by), along * half_y)
                     : Eigen::Vector2d(along * half_x, (side == 2 ? -1 : 1) * (half_y + out_by));
        pose.pretranslate(Eigen::Vector3d(at.x() + c.x(), at.y() + c.y(), 0));
        RenderItem item;
        for (const auto& v : obj.mesh().vertices) item.mesh.vertices.push_back(pose * v);
        random_object_look(look, z, item);
        out.surroundings.push_back(std::move(item));
      }
    }
    const double elevation = uniform(look, 25, 90) * M_PI / 180,
                 light_az = uniform(look, 0, 2 * M_PI);
    view.light.direction = {std::cos(elevation) * std::cos(light_az),
                            std::cos(elevation) * std::sin(light_az), std::sin(elevation)};
    view.light.ambient = uniform(look, 0.15, 0.6);
    view.light.diffuse = uniform(look, 0.3, 0.9);
    view.response.enabled = true;
    view.response.exposure = std::exp(uniform(look, std::log(0.6), std::log(1.6)));
    view.response.gains = {uniform(look, 0.75, 1.25), uniform(look, 0.9, 1.1),
                           uniform(look, 0.75, 1.25)};
    view.response.gamma = uniform(look, 0.8, 1.25);
    view.response.noise_sigma = uniform(look, 0, 5);
    view.response.seed = o.seed * 2 + 7;
  }

  out.scene = render_top_down(out.items, view);
  if (out.objects.size() > n_main) {  // drop edge objects that left no pixel on the canvas
    std::vector<int> pixels(out.objects.size() + 1, 0);
    for (int v = 0; v < out.scene.objects.rows; ++v)
      for (int u = 0; u < out.scene.objects.cols; ++u)
        ++pixels[out.scene.objects.at<uint16_t>(v, u)];
    bool dropped = false;
    for (size_t k = out.objects.size(); k-- > n_main;)
      if (pixels[k + 1] == 0) {
        out.items.erase(out.items.begin() + long(k));
        out.poses.erase(out.poses.begin() + long(k));
        out.objects.erase(out.objects.begin() + long(k));
        seeds.erase(seeds.begin() + long(k));
        dropped = true;
      }
    if (dropped) {
      for (size_t k = 0; k < out.items.size(); ++k) out.items[k].label = uint16_t(k + 1);
      out.scene = render_top_down(out.items, view);
    }
  }
  for (size_t k = 0; k < out.objects.size(); ++k) {
    const Object& obj = out.objects[k];
    out.scene.object_info.push_back(
        {int(k + 1), obj.family, obj.complexity == Complexity::Complex, seeds[k]});
  }
  if (o.render_camera) {
    CameraRenderOptions cam = o.camera;
    // A camera 0.45-0.65 m away, up to 25 degrees off vertical, looking at the scene centre.
    double dist = uniform(rng, 0.45, 0.65), tilt = uniform(rng, 0, 25) * M_PI / 180,
           az = uniform(rng, 0, 2 * M_PI);
    Eigen::Vector3d target(o.view.centre_xy.x(), o.view.centre_xy.y(), 0);
    std::vector<RenderItem> seen = out.items;
    if (z.enabled) {
      cam.table_colour = view.table_colour;
      cam.table_material = view.table_material;
      cam.light = view.light;
      cam.response = view.response;
      cam.response.seed = o.seed * 2 + 9;
      seen.insert(seen.end(), out.surroundings.begin(), out.surroundings.end());
      out.sensor = "default";
      if (uniform(look, 0, 1) >= z.classic_camera_fraction) {
        // A common sensor 0.4-1.2 m above the table, up to 45 degrees off vertical, aimed within
        // 3 cm of the scene centre.
        const SensorModel& sm = kSensors[uniform_int(look, 0, int64_t(std::size(kSensors)) - 1)];
        out.sensor = sm.name;
        const double height = uniform(look, 0.4, 1.2);
        tilt = uniform(look, 0, 45) * M_PI / 180;
        az = uniform(look, 0, 2 * M_PI);
        dist = height / std::cos(tilt);
        target += Eigen::Vector3d(uniform(look, -0.03, 0.03), uniform(look, -0.03, 0.03), 0);
        const double fx = uniform(look, sm.fx_lo, sm.fx_hi);
        cam.intrinsics = {fx,
                          fx * uniform(look, 0.995, 1.005),
                          (sm.width - 1) / 2.0 + uniform(look, -0.02, 0.02) * sm.width,
                          (sm.height - 1) / 2.0 + uniform(look, -0.02, 0.02) * sm.height,
                          sm.width,
                          sm.height};
        auto j = [&] { return uniform(look, 0.7, 1.3); };
        DepthNoise& n = cam.noise;
        n.sigma_base_m = sm.sigma_base * j();
        n.sigma_quad_per_m = sm.sigma_quad * j();
        n.baseline_m = sm.baseline * j() * (uniform(look, 0, 1) < 0.5 ? -1 : 1);
        n.inverse_depth_step_per_m = sm.inverse_step * j();
        n.flying_pixels = std::min(1.0, sm.flying * j());
        n.dark_threshold = sm.dark_threshold * j();
        n.dark_dropout = std::min(1.0, sm.dark_dropout * j());
        n.dropout = sm.dropout * j();
        n.edge_width_px = int(uniform_int(look, 0, sm.edge_px));
        cam.rgb_shift_px = {int(uniform_int(look, -sm.max_shift_px, sm.max_shift_px)),
                            int(uniform_int(look, -sm.max_shift_px, sm.max_shift_px))};
      }
    }
    Eigen::Vector3d eye =
        target + dist * Eigen::Vector3d(std::sin(tilt) * std::cos(az),
                                        std::sin(tilt) * std::sin(az), std::cos(tilt));
    cam.world_from_camera = look_at(eye, target);
    cam.seed = o.seed * 2 + 1;
    out.camera = render_camera(seen, cam);
    out.scene.camera = out.camera.intrinsics;
    out.scene.world_from_camera = out.camera.world_from_camera;
  }
  return out;
}

}  // namespace xg
