#include "core/scene/synthetic.h"

#include <algorithm>
#include <cmath>

#include "core/common/error.h"
#include "core/objects/random.h"
#include "core/objects/rest_pose.h"

namespace xg {

namespace {

const cv::Vec3b kPalette[] = {{40, 60, 200},   {60, 170, 60},  {200, 120, 40}, {40, 190, 220},
                              {170, 60, 160},  {200, 200, 60}, {90, 90, 90},   {30, 120, 240},
                              {230, 230, 230}, {120, 40, 40}};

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

  out.scene = render_top_down(out.items, o.view);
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
    Eigen::Vector3d eye =
        target + dist * Eigen::Vector3d(std::sin(tilt) * std::cos(az),
                                        std::sin(tilt) * std::sin(az), std::cos(tilt));
    cam.world_from_camera = look_at(eye, target);
    cam.seed = o.seed * 2 + 1;
    out.camera = render_camera(out.items, cam);
    out.scene.camera = out.camera.intrinsics;
    out.scene.world_from_camera = out.camera.world_from_camera;
  }
  return out;
}

}  // namespace xg
